// RayCaster: nearest-hit ray casting on a labelled triangle mesh (Embree 3), where a ray only
// sees the triangles of the region it asks for (DESIGN.md §1.3, §2 "per-region traversal").
//
// One Embree scene for the character: each region's triangles form their own bottom-level
// scene (own BVH), instanced with the identity transform into one top-level scene. A region
// query traces that region's BVH directly, so other regions cost nothing (no masks, no filter
// callbacks, no limit on the number of regions); kAnyRegion traces the top-level scene.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/mesh.h"
#include "spherig/result.h"

namespace spherig {

// Triangle id of a ray that hit nothing.
inline constexpr uint32_t kNoTriangle = UINT32_MAX;
// Region argument meaning "every triangle of the mesh"; not allowed as a label.
inline constexpr uint32_t kAnyRegion = UINT32_MAX;

// A ray: points origin + t·direction for t in [0, max_distance]. The direction need not be
// unit, but distances are then in units of |direction|. Non-finite rays report a miss.
struct Ray {
  glm::vec3 origin{0.0f};
  glm::vec3 direction{0.0f, 0.0f, 1.0f};
  float max_distance = std::numeric_limits<float>::infinity();
};

// The nearest hit of a ray. The hit point is origin + distance·direction, equivalently
// (1-u-v)·p0 + u·p1 + v·p2 with p0, p1, p2 the triangle's vertices in the mesh's order
// (Embree's convention), up to float rounding.
struct RayHit {
  uint32_t triangle = kNoTriangle;  // index into TriangleMesh::triangles, kNoTriangle on a miss
  float u = 0.0f;
  float v = 0.0f;
  float distance = 0.0f;  // t of the hit; meaningless on a miss
  bool hit() const { return triangle != kNoTriangle; }
};

// How rays are handed to Embree. All modes return bit-identical hits (see the tests); on 80-ray
// disks kPacket16 and kStream are ~1.3x faster than kSingle (tests/benchmarks/ray_caster_benchmark.cpp).
enum class RayBatching { kSingle, kPacket16, kStream };

struct RayCasterOptions {
  // Threads Embree may use to build the BVHs (the "threads=" device setting). Queries run on the
  // calling thread. Results do not depend on it.
  uint32_t build_threads = 1;
};

class RayCaster {
 public:
  // Builds the scene. `region_of_triangle[t]` is triangle t's label (any value but kAnyRegion;
  // labels need not be dense). Errors: label count != triangle count, a vertex index out of
  // range, a non-finite vertex position, an Embree failure. Degenerate triangles are accepted
  // and never hit. The mesh is copied; it need not outlive the caster.
  static Result<RayCaster> create(const TriangleMesh& mesh,
                                  std::span<const uint32_t> region_of_triangle,
                                  const RayCasterOptions& options = {});

  RayCaster(RayCaster&&) noexcept;
  RayCaster& operator=(RayCaster&&) noexcept;
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;
  ~RayCaster();

  // Writes the nearest hit of rays[i] among `region`'s triangles (or all of them for
  // kAnyRegion) to hits[i]. hits.size() must equal rays.size(). A region with no triangle gives
  // misses. Allocates nothing; safe to call from several threads at once.
  void cast(uint32_t region, std::span<const Ray> rays, std::span<RayHit> hits,
            RayBatching batching = RayBatching::kPacket16) const;

  // True when some triangle carries `label`.
  bool has_region(uint32_t label) const;
  // The labels present, ascending.
  std::span<const uint32_t> regions() const;
  // The triangles labelled `label`, ascending; empty for an unknown label.
  std::span<const uint32_t> region_triangles(uint32_t label) const;
  // Number of triangles of the mesh the caster was built from.
  uint32_t triangle_count() const;

 private:
  struct Impl;
  explicit RayCaster(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace spherig
