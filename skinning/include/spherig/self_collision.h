// Self-collision of a character, on its spheres and on its exact mesh (DESIGN.md §2
// self-collision; METRICS.md "Self-collision against exact ground truth"). One collision filter
// from the region tree decides the tested region pairs (the items) for both sides:
// - spheres: SphereCollider (sphere_collider.h) on this frame's spheres; a pair is in contact
//   when some sphere of one region overlaps some sphere of the other (depth >= -margin; margin 0
//   by default, the METRICS rule "overlaps"), or, after calibrate(), when they come within the
//   per-sphere offsets measured on the rest fit (SurfaceOffset);
// - exact: the fully skinned mesh, ExactContactQuery (exact_contact.h, Embree 3 rtcCollide +
//   exact triangle tests) with τ = 0.5 % of the rest-pose diagonal D.
// Sized once; per frame, query_spheres, pose_mesh and query_exact allocate nothing of their own
// (Embree's BVH refit may). The character must outlive the object.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "spherig/character.h"
#include "spherig/collision_filter.h"
#include "spherig/contact.h"
#include "spherig/exact_contact.h"
#include "spherig/regions.h"
#include "spherig/result.h"
#include "spherig/sphere.h"
#include "spherig/sphere_collider.h"

namespace spherig {

// τ as a fraction of D (METRICS.md).
inline constexpr float kExactContactThreshold = 0.005f;

// How calibrate() sets each sphere's contact offset from the rest fit (SphereCollider::
// set_offsets): o = τ/2 − e, e a statistic of the sphere's surface offsets s over its exposed
// Fibonacci points (256, those inside no other sphere of its own region or of a region the
// filter never tests against it, e.g. across a joint; s = distance to the rest mesh, > 0
// outside the mesh, < 0 inside: the surface lies beyond the sphere there). Two spheres with
// e = 0 then touch when their gap is <= τ, the exact rule; a sphere that pokes out by e acts
// e smaller. Every statistic is raised to at least the largest s of the probes that lie inside
// a sphere of a tested region at rest (an overlap present at rest counts only where the
// surfaces meet). A sphere without exposed points gets e = 0.
enum class SurfaceOffset : uint8_t {
  kNone,  // o = 0: the METRICS rule, contact iff the spheres overlap
  kMean,  // e = mean s: the sphere's average radial error
  kP90,   // e = 90th percentile of s: its overhang but for the worst tenth of the probes
  kMax,   // e = max s: its overhang
  // Direction offsets (SphereCollider::set_direction_offsets): in each of kContactOffsetGrid²
  // bins of directions in the sphere's frame, e = the largest s of the bin's exposed probes
  // (kBinSamples² per bin, spread over it), at most the kP90 e of the whole sphere (over all
  // its probes): a sphere acts smaller only on the side where it pokes out, by its worst
  // overhang on that side, never more than kP90 would make it. Bins with no exposed probe take
  // that kP90 e. The default (docs/self_collision.md: grids and samples tried).
  kDirection,
};
// Direction offsets: bins per side of the octahedral map (16: 256 bins, about 13° across),
// probes per side of a bin.
inline constexpr uint32_t kContactOffsetGrid = 16;
inline constexpr uint32_t kBinSamples = 4;

struct SelfCollisionOptions {
  uint32_t hops = kDefaultFilterHops;  // region-tree hops excluded (collision_filter.h)
  std::vector<std::string> include;    // "a:b" region names, tested even within `hops`
  std::vector<std::string> exclude;    // "a:b" region names, never tested
  float margin = 0.0f;                 // sphere contact margin as a fraction of D (>= 0)
  float threshold = kExactContactThreshold;  // exact τ as a fraction of D (>= 0)
  // Sphere queries: the skin of the collider's candidate list as a fraction of D (in [0, 1];
  // SphereCollider::set_coherence; same contacts), for frames queried in order; 0: off.
  float coherence = 0.0f;
};

// Tallies of items (frame, region pair): sphere contact vs exact contact.
struct ItemCounts {
  uint64_t items = 0, tp = 0, fp = 0, fn = 0;
  void add(const ItemCounts& o) { items += o.items, tp += o.tp, fp += o.fp, fn += o.fn; }
  double precision() const { return tp + fp ? double(tp) / double(tp + fp) : 1.0; }  // 1 when nothing reported
  double recall() const { return tp + fn ? double(tp) / double(tp + fn) : 1.0; }      // 1 when nothing to find
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0;
  }
};

class SelfCollision {
 public:
  // `regions` and `triangle_region` as from character_regions / fit_character (region ids index
  // regions.regions; triangle_region has one entry per bind-mesh triangle); sphere_region and
  // sphere_joint give each sphere's region and skeleton node (same length, the sphere order of
  // every later query). Errors: size mismatches, a region id out of range, an unknown name or a
  // bad pair in include/exclude, a negative or non-finite margin/threshold, a coherence outside
  // [0, 1], and those of CollisionFilter / SphereCollider / ExactContactQuery creation.
  static Result<SelfCollision> create(const Character& character, const RegionMap& regions,
                                      std::span<const uint32_t> triangle_region,
                                      std::span<const uint32_t> sphere_region, std::span<const uint32_t> sphere_joint,
                                      const SelfCollisionOptions& options = {});

  // The items of one frame: the filter's region pairs (a < b, in (a, b) order).
  std::span<const RegionPair> pairs() const { return pairs_; }
  const CollisionFilter& filter() const { return collider_.filter(); }
  float diagonal() const { return diagonal_; }    // D of the rest pose (model units)
  float threshold() const { return threshold_; }  // τ in model units
  float margin() const { return margin_; }        // sphere margin in model units
  std::span<const float> offsets() const { return collider_.offsets(); }  // per sphere (largest bin); 0 before calibrate

  // Per-sphere contact offsets from the rest-pose spheres (model space, create's sphere order)
  // against the rest-pose mesh, so that a sphere pair counts as a contact when the surfaces
  // the spheres stand for come within τ (SurfaceOffset). Call once, before the queries.
  // kDirection also needs the rest pose's frames (e.g. its skinning matrices) and each sphere's
  // frame slot in them (e.g. CharacterRefit::sphere_slots); the queries then need this frame's.
  // Returns the offsets (model units; kDirection: sphere × kContactOffsetGrid² bins). Errors:
  // wrong count, a bad sphere, a frame slot out of range, Embree failures.
  Result<std::vector<float>> calibrate(std::span<const Sphere> rest_spheres, SurfaceOffset method,
                                       std::span<const glm::mat4> rest_frames = {},
                                       std::span<const uint32_t> frame_slots = {});

  // Sphere contacts of this frame's spheres (sphere_count entries, create's order). Fills
  // contacts() (kDeepestPerRegionPair: the deepest contact of each touching pair, all a region
  // pair item needs; kAll: every sphere contact), summary() and sphere_contact(). `frames`:
  // this frame's, as given to calibrate (kDirection only). Errors: kAny, those of
  // SphereCollider::collide_self.
  Status query_spheres(std::span<const Sphere> spheres, ContactMode mode = ContactMode::kDeepestPerRegionPair,
                       std::span<const glm::mat4> frames = {});
  // After a cut (a new clip, a jump in time): the next query_spheres starts from scratch.
  void forget_coherence() { collider_.forget_coherence(); }
  // Candidate lists built by the sphere queries so far (SphereCollider::coherence_builds).
  uint64_t coherence_builds() const { return collider_.coherence_builds(); }
  // Full-mesh LBS with `skinning` (one matrix per character slot) and the BVH refit of every
  // region. Errors: a wrong matrix count, a non-finite skinned position.
  Status pose_mesh(std::span<const glm::mat4> skinning);
  // Exact contact of every pair on the last posed mesh (the rest pose before any pose_mesh).
  // kFirst decides contact only; kFull also counts triangle pairs and finds min_distance.
  Status query_exact(ExactContactMode mode = ExactContactMode::kFull);

  std::span<const Contact> contacts() const { return std::span(contacts_).first(counts_.contacts); }
  std::span<const RegionPairContact> summary() const { return std::span(summary_).first(counts_.region_pairs); }
  // Per pair (pairs() order): 1 when the spheres touch, from the last query_spheres.
  std::span<const uint8_t> sphere_contact() const { return sphere_contact_; }
  // Per pair (pairs() order), from the last query_exact.
  std::span<const ExactPairContact> exact() const { return exact_; }
  // The posed full mesh of the last pose_mesh.
  std::span<const glm::vec3> positions() const { return positions_; }

  // Items of the last sphere and exact queries.
  ItemCounts count_items() const;

 private:
  SelfCollision() = default;

  const Character* character_ = nullptr;
  SphereCollider collider_;
  std::optional<ExactContactQuery> exact_query_;  // optional: it has no empty state
  std::vector<RegionPair> pairs_;
  std::vector<uint32_t> pair_index_;  // region × region -> index into pairs_
  uint32_t region_count_ = 0;
  float diagonal_ = 0.0f, threshold_ = 0.0f, margin_ = 0.0f;
  std::vector<Contact> contacts_;
  std::vector<RegionPairContact> summary_;
  ContactCounts counts_;
  std::vector<uint8_t> sphere_contact_;
  std::vector<ExactPairContact> exact_;
  std::vector<glm::vec3> positions_;
  std::vector<glm::vec3> rest_positions_;
  std::vector<uint32_t> sphere_region_;

};

// Region of each sphere of a sphere file (region ids index `names`, spherig fit's region names)
// in `regions`. Errors: a name that `regions` does not have, an id out of range of `names`.
Result<std::vector<uint32_t>> map_sphere_regions(std::span<const uint32_t> file_regions,
                                                 std::span<const std::string> names, const RegionMap& regions);

}  // namespace spherig
