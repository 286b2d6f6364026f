// ExactContactQuery: triangle-level contact between region pairs of a posed mesh, the exact
// ground truth of METRICS.md "Self-collision against exact ground truth". Two regions touch
// when a triangle of one intersects a triangle of the other (triangles_intersect) or their
// distance is <= a threshold τ (METRICS: 0.5 % of the rest-pose bounding-box diagonal D);
// triangle pairs sharing a vertex, after welding bit-identical rest positions, never count.
//
// Built once for a topology (triangles, labels); per frame, update() takes the posed vertex
// positions and refits one Embree BVH per region, and query() runs Embree's rtcCollide on the
// two regions' BVHs with the exact tests in the callback (triangle_tests.h). Intersection is
// exact; "distance <= τ" is decided in double, so a pair at exactly τ may go either way.
// Elbow benchmark (tests/benchmarks/exact_contact_benchmark.cpp, 2 × 12.9k triangles): 3.7 ms
// per frame (0.6 ms in kFirst mode) against 116 ms for all pairs of τ-grown boxes, same results.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>

#include <glm/vec3.hpp>

#include "spherig/collision_filter.h"  // RegionPair: two different labels (order irrelevant)
#include "spherig/mesh.h"
#include "spherig/result.h"

namespace spherig {

// What query() found for one region pair.
struct ExactPairContact {
  bool contact = false;           // intersecting_pairs + close_pairs > 0
  uint32_t intersecting_pairs = 0;  // triangle pairs with a common point (exact test)
  uint32_t close_pairs = 0;         // triangle pairs apart but at distance <= τ
  // Least distance over all counted triangle pairs: 0 when some pair intersects, +infinity
  // when no pair is within τ (distances beyond τ are never computed).
  double min_distance = std::numeric_limits<double>::infinity();
  // The surfaces of the two regions cross or touch: an interpenetration indicator (for closed
  // bodies crossing surfaces mean overlapping volumes; depth is mesh_query.h's job).
  bool penetrating() const { return intersecting_pairs > 0; }
};

enum class ExactContactMode {
  kFull,   // every triangle pair counted, min_distance exact
  kFirst,  // stops testing at the first contact: `contact` exact, counts and min_distance partial
};

// Candidate search: Embree's BVH collision (the fast path) or every triangle pair whose
// τ-grown boxes overlap (the O(n·m) reference and benchmark baseline). Same results.
enum class ContactBroadPhase { kEmbreeCollide, kBoxAllPairs };

class ExactContactQuery {
 public:
  // `mesh` gives the topology and the rest positions used for welding (vertices split at rest
  // stay "shared" in every pose) and are the current frame until update(); `region_of_triangle[t]` labels
  // triangle t (any values). `threshold` is τ in model units, finite and >= 0. Errors: label
  // count != triangle count, a vertex index out of range, a non-finite position or
  // threshold, an Embree failure. The mesh is copied; it need not outlive the query.
  static Result<ExactContactQuery> create(const TriangleMesh& mesh,
                                          std::span<const uint32_t> region_of_triangle,
                                          float threshold);

  ExactContactQuery(ExactContactQuery&&) noexcept;
  ExactContactQuery& operator=(ExactContactQuery&&) noexcept;
  ExactContactQuery(const ExactContactQuery&) = delete;
  ExactContactQuery& operator=(const ExactContactQuery&) = delete;
  ~ExactContactQuery();

  // Takes this frame's positions (one per mesh vertex, copied) and refits the region BVHs.
  // Errors: wrong count or a non-finite position (the previous frame is then kept).
  // Allocates nothing of its own (Embree's refit may).
  Status update(std::span<const glm::vec3> positions);

  // Fills out[i] for pairs[i]; out.size() must equal pairs.size(). A label without triangles
  // gives no contact. Errors: size mismatch, a pair with a == b. Allocates nothing of its own.
  // Runs on the calling thread (Embree device "threads=1").
  Status query(std::span<const RegionPair> pairs, std::span<ExactPairContact> out,
               ExactContactMode mode = ExactContactMode::kFull,
               ContactBroadPhase broad_phase = ContactBroadPhase::kEmbreeCollide) const;

  // τ as given to create().
  float threshold() const;
  // Number of vertices update() expects.
  uint32_t vertex_count() const;

  struct Impl;  // opaque, defined in exact_contact.cpp (keeps Embree out of this header)

 private:
  explicit ExactContactQuery(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace spherig
