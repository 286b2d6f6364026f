// Sphere collision queries (DESIGN.md §2, self-collision): a character's spheres against each
// other (broad phase + exact sphere–sphere narrow phase, filtered by region pair) and against
// external spheres and capsules. Sized once for the character; per frame, a query writes into
// caller-owned spans and allocates nothing.
// Broad phase: a two-level box hierarchy refitted per frame (van den Bergen, "Efficient
// collision detection of complex deformable models using AABB trees", JGT 1997), whose top
// level is the regions, the unit the filter works on; below it the allowed region pairs are
// compiled once into contiguous blocks (spheres by region, 4-float rows; swept sides as arrays) that the
// narrow phase sweeps with branch-free, vectorisable loops. Sort and sweep on the axis of
// largest centre variance (I-COLLIDE, Cohen et al., I3D 1995) was measured 11x slower at 200
// spheres and 36x at 1000 in collision_benchmark before it was removed: on any axis a body
// projects most regions onto one interval (T-pose: torso, head, legs on x; both arms on y).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "spherig/collision_filter.h"
#include "spherig/contact.h"
#include "spherig/result.h"
#include "spherig/sphere.h"

namespace spherig {

// Candidate pair generation for self queries. kRegionBoxes: per-frame box of each region; for
// each tested region pair whose boxes overlap, each sphere of one side that overlaps the other
// side's box is swept against all of the other side. kAllowedPairs: the same sweep over every
// allowed region pair, no boxes (the filter's pair list compiled once, tested brute force).
// kAllPairs tests every sphere pair through the filter: the reference. Same results.
enum class BroadPhase : uint8_t { kRegionBoxes, kAllowedPairs, kAllPairs };

// What a query writes to its contact span.
enum class ContactMode : uint8_t {
  kAll,                   // every contact; self: in summary order (region pair), then by the id
                          // of the sphere in the pair's lower region, then in the higher one;
                          // world: (a, kind, b)
  kAny,                   // stops at the first contact found (which one: deterministic,
                          // unspecified); writes it if there is room; no summary
  kDeepestPerRegionPair,  // self only: one contact per region pair, the deepest (ties: the pair
                          // whose spheres come first by centre, then radius, so the answer does
                          // not depend on the spheres' order), in (region_a, region_b) order
};

struct ContactQuery {
  ContactMode mode = ContactMode::kAll;
  float margin = 0.0f;  // >= 0, model units: pairs with a gap <= margin count (depth >= -margin)
  // With direction offsets (set_direction_offsets): this frame's frame matrices, indexed by the
  // spheres' frame slots (e.g. the skinning matrices of the spheres' joints); ignored otherwise.
  std::span<const glm::mat4> frames = {};
};

// Direction offsets: per sphere, one offset per bin of an octahedral map of the unit sphere
// (Engelhardt & Dachsbacher, "Octahedron environment maps", VMV 2008) cut into grid × grid
// square bins, in a frame that turns with the sphere. Octahedral: a lookup is two divisions,
// no trigonometry; bins of comparable solid angle.
inline constexpr uint32_t kMaxOffsetGrid = 16;
// Bin in [0, grid²) of direction v (any length; the zero or a non-finite vector: bin 0).
uint32_t direction_bin(const glm::vec3& v, uint32_t grid);
// The unit direction at (u, v) in [0, 1]² of `bin` (0.5, 0.5: its centre); bin < grid².
glm::vec3 bin_direction(uint32_t bin, uint32_t grid, float u, float v);
// Model-space direction v in the frame of m's 3×3 part: m⁻¹ v up to a positive factor (by
// cofactors, no division); 0 when that part is singular (or not finite).
glm::vec3 to_frame(const glm::mat4& m, const glm::vec3& v);

// How much a query found and wrote.
struct ContactCounts {
  uint32_t contacts = 0;            // written to the contact span
  uint32_t contacts_found = 0;      // that exist (kDeepestPerRegionPair: region pairs in contact)
  uint32_t region_pairs = 0;        // written to the summary span
  uint32_t region_pairs_found = 0;  // region pairs in contact
  // True when a span was too short and entries were dropped.
  bool truncated() const { return contacts < contacts_found || region_pairs < region_pairs_found; }
};

// Largest sphere count a collider accepts (keeps every count within uint32).
inline constexpr uint32_t kMaxColliderSpheres = 65536;

// Queries on one character's spheres. Not thread-safe: a query uses the collider's scratch.
class SphereCollider {
 public:
  SphereCollider() = default;

  // Sized for sphere_regions.size() spheres. sphere_regions[i] < filter.region_count() and
  // sphere_joints[i] (any caller joint id, copied into contacts) are per sphere and fixed.
  // Fails on size mismatch, a region out of range, or more than kMaxColliderSpheres spheres.
  static Result<SphereCollider> create(std::span<const uint32_t> sphere_regions,
                                       std::span<const uint32_t> sphere_joints, CollisionFilter filter,
                                       BroadPhase broad_phase = BroadPhase::kRegionBoxes);

  uint32_t sphere_count() const { return uint32_t(regions_.size()); }
  const CollisionFilter& filter() const { return filter_; }
  // Most contacts a self query can find: sphere pairs whose regions the filter allows.
  uint32_t contact_bound() const { return contact_bound_; }
  // Most region pairs a self query can report: allowed pairs with spheres on both sides.
  uint32_t region_pair_bound() const { return uint32_t(pair_regions_.size()); }

  // Per-sphere contact offsets (model units, finite, any sign; all 0 after create): self
  // spheres a, b are in contact iff |c_b - c_a| <= r_a + r_b + o_a + o_b + margin, i.e. a sphere
  // acts as if its radius were r + o (e.g. o < 0 for a sphere that pokes out of the surface it
  // stands for). Contact.depth stays the geometric r_a + r_b - |c_b - c_a|. World queries ignore
  // offsets. Errors: wrong count, a non-finite offset.
  Status set_offsets(std::span<const float> offsets);
  // Per sphere, the largest offset (with direction offsets: over its bins).
  std::span<const float> offsets() const { return offsets_; }

  // Direction offsets instead (replacing set_offsets'): sphere i has table[i·grid² + bin] in
  // direction bin `bin` (direction_bin) of its frame, frames[frame_slots[i]] of the query
  // (to_frame), and self spheres a, b are in contact iff, with u = c_b − c_a,
  // |u| <= r_a + r_b + o_a(bin of u in a's frame) + o_b(bin of −u in b's frame) + margin: each
  // sphere acts with the offset of the side that faces the other. The collider copies the table,
  // or with `borrow` keeps a view of it (a crowd's colliders share their rig's: ~1 KB per
  // sphere), which must then outlive the collider and its copies. Errors: grid 0 or above
  // kMaxOffsetGrid, a wrong table or slot count, a non-finite offset.
  Status set_direction_offsets(std::span<const float> table, uint32_t grid, std::span<const uint32_t> frame_slots,
                               bool borrow = false);
  uint32_t offset_grid() const { return grid_; }  // 0: scalar offsets
  std::span<const float> direction_offsets() const {
    return borrowed_table_.empty() ? std::span<const float>(table_) : borrowed_table_;
  }

  // Temporal coherence, for frames played in order: with skin s > 0 (model units), a query
  // keeps a list of the sphere pairs within reach + 2s (a Verlet list: Verlet, Phys. Rev. 159,
  // 1967), where reach is the contact rule's r_a + r_b + o_a + o_b + margin, and narrow-phases
  // only those while it holds: while every centre has moved since the list was built by at
  // most s, up to one translation shared by all, and every radius grew by at most s (together:
  // half the per-axis range of the centres' displacements, as a vector, plus the largest radius
  // growth, is <= s). Otherwise, or after forget_coherence(), a change of margin or offsets, or
  // a list longer than the room kept for it, the query builds the list anew (or, while lists
  // serve no query but the one that built them, waits up to 8 queries from scratch before it
  // tries again: motion faster than the skin, e.g. a walk's swinging feet). Same results as
  // without, bit for bit, and the same validation and errors on every query. kAllPairs (the
  // reference) ignores it. 0 (the default): every query from scratch. Error: s < 0 or not finite.
  Status set_coherence(float skin);
  float coherence() const { return skin_; }
  // The next query builds the list anew (e.g. after a cut: nothing to gain from testing it).
  void forget_coherence() {
    list_valid_ = false;
    wait_ = 0;
    backoff_ = 1;
  }
  // Lists built since create (coherence on): a query that keeps the list adds nothing.
  uint64_t coherence_builds() const { return builds_; }

  // Self contacts of this frame's spheres (sphere_count() entries, same order as at create).
  // Contact rule: the offsets above (contact iff depth >= -(margin + o_a + o_b)); with direction
  // offsets query.frames must hold every frame slot.
  // Writes contacts (size contact_bound() for all of them; a shorter span keeps the first in
  // kAll order) and the per-region-pair summary (size region_pair_bound(); a shorter span keeps the
  // first pairs) in (region_a, region_b) order; the summary always counts every contact.
  // Fails on a wrong sphere count, a non-finite centre, a negative or non-finite radius, a
  // negative or non-finite margin, or too few frames.
  Result<ContactCounts> collide_self(std::span<const Sphere> spheres, const ContactQuery& query,
                                     std::span<Contact> contacts, std::span<RegionPairContact> summary);

  // Contacts of this frame's spheres with external spheres and capsules (b = index in its own
  // span, kind says which; region_b = joint_b = kNoId), all N × M pairs tested after a bounding
  // box cull. kAll order: (a, kind, b); a short span keeps the first. Size the span with
  // world_contact_bound(). Fails as collide_self, on a bad external shape, or on
  // kDeepestPerRegionPair.
  Result<ContactCounts> collide_world(std::span<const Sphere> spheres, std::span<const Sphere> world_spheres,
                                      std::span<const Capsule> world_capsules, const ContactQuery& query,
                                      std::span<Contact> contacts) const;
  // Most contacts collide_world can find.
  size_t world_contact_bound(size_t world_spheres, size_t world_capsules) const {
    return regions_.size() * (world_spheres + world_capsules);
  }

 private:
  struct PairState {
    uint32_t count;
    float max_depth;
    uint32_t a, b;
  };
  struct SlotRange {  // a summary slot's two regions as padded member ranges [a0, a1) × [b0, b1)
    uint32_t a0, a1, b0, b1;
  };
  struct Sink;  // what a self query writes (sphere_collider.cpp)
  // Spheres a < b in contact under the direction offsets (the reference and the sweep's last test).
  bool touch_directional(uint32_t a, uint32_t b, const Sink& sink);
  // This query's rows of frame f's inverse (to_frame), computed on first use.
  const float* frame_rows(uint32_t f, const Sink& sink);
  // Validates spheres and gathers them by region into packed_ (reach: r + offset + reach_pad)
  // and the region boxes; an error names the first bad sphere.
  inline Status gather(std::span<const Sphere> spheres, float reach_pad);  // defined in the .cpp, its only user
  // Sweeps the region pairs whose boxes overlap (kRegionBoxes) or all of them (kAllowedPairs),
  // in slot order; false when sweep stopped.
  template <bool kCollect>
  bool sweep_pairs(Sink& sink);
  // Tests every sphere of slot's lower region (with kRegionBoxes: those whose box meets the
  // other region's box) against every sphere of the higher one; false when a kAny query stops
  // (kCollect: appends the pairs that pass to list_ instead; false when it is full).
  template <bool kCollect>
  bool sweep(uint32_t slot, bool cull, Sink& sink);
  // Coherence: whether the list answers for spheres: kBroken (moved beyond the skin, invalid
  // spheres, no list), kSame (the list's own spheres: a second query of its frame), kMoved.
  enum class ListCheck : uint8_t { kBroken, kSame, kMoved };
  ListCheck check_list(std::span<const Sphere> spheres, float half_margin) const;
  // Coherence: builds list_ from spheres (validating them); list_valid_ says whether it fit.
  Status build_list(std::span<const Sphere> spheres, float half_margin);
  // One sphere contact a < b of `slot`: its pair's tally and, unless only the deepest per pair
  // is wanted, the contact itself; false when a kAny query has its contact.
  bool record(uint32_t slot, uint32_t a, uint32_t b, Sink& sink);

  CollisionFilter filter_;
  BroadPhase broad_phase_ = BroadPhase::kRegionBoxes;
  std::vector<uint32_t> regions_, joints_;
  std::vector<float> offsets_;
  uint32_t grid_ = 0;                 // direction offsets: bins per side (0: none)
  std::vector<float> table_;          // sphere × grid² offsets (a copy)
  std::span<const float> borrowed_table_;  // or the caller's (set_direction_offsets' borrow)
  std::vector<uint32_t> frame_slots_;  // per sphere
  // Per sphere, 5 bounds of its offset: the largest over each quadrant's bins (direction_bin
  // quadrant), then over all bins; a pair fails against them before any bin is looked up.
  std::vector<float> quadrant_max_;
  std::vector<float> smallest_offset_;  // per sphere, over all its bins: a pair within it needs no bin
  uint32_t frame_bound_ = 0;           // 1 + the largest frame slot
  std::vector<RegionPair> pair_regions_;  // per slot, in (a, b) order
  std::vector<SlotRange> slot_ranges_;    // per slot
  uint32_t contact_bound_ = 0;
  // Members: the spheres by region in ascending id, each region padded to a multiple of 4 with
  // members that never touch (id kNoId, centre +inf, reach -inf).
  std::vector<uint32_t> members_, region_begin_, region_end_;  // region_end_: real members
  std::vector<float> member_offset_;  // 4-float rows (-0, -0, -0, offset) in members_ order
  // Region culling: region a's box against the 4-region block `block` above it, whose tested
  // partners of a are the lanes in `mask`, the lowest with summary slot first_slot.
  struct CullTest {
    uint32_t a, block, mask, first_slot;
  };
  std::vector<CullTest> cull_tests_;  // in (a, block) order; blocks without a partner of a left out
  // Per query, each region's box: in 4-region blocks of lo x, y, z, hi x, y, z (padding regions
  // never overlap), and per region the same 6 values each repeated 4 times (one side of a test).
  std::vector<float> region_boxes_, region_splats_;
  // Per-query scratch, sized at create, in members_ order: 4-float rows (x, y, z, reach: r +
  // offset + margin / 2) and, filled per region when a sweep first needs that region as its
  // higher side, the same as structure of arrays.
  std::vector<float> packed_, x_, y_, z_, reach_;
  std::vector<uint8_t> soa_ready_;  // per region, this query
  // Direction offsets: per frame slot, the columns of its inverse (16 floats) and the query that
  // computed them (query_stamp_).
  std::vector<float> frame_rows_;
  std::vector<uint32_t> frame_stamp_;
  uint32_t query_stamp_ = 0;
  std::vector<PairState> pairs_;
  // Slots with contacts this query, in slot order: the first touched_count_ of touched_. Sized
  // (not reserved) at create, so a copied collider keeps room for every slot.
  std::vector<uint32_t> touched_;
  uint32_t touched_count_ = 0;
  // Coherence: the candidate pairs (slot, a < b) in kAll order, the first list_size_ of list_
  // (sized at set_coherence), and the spheres, half margin and extent (the largest |centre|
  // coordinate + radius + |offset| + half margin, for the rounding slack) they were found with.
  struct ListedPair {
    uint32_t slot, a, b;
  };
  float skin_ = 0.0f;
  float max_abs_offset_ = 0.0f;
  std::vector<ListedPair> list_;
  uint32_t list_size_ = 0;
  bool list_valid_ = false;
  float list_half_margin_ = 0.0f, list_extent_ = 0.0f;
  std::vector<float> list_spheres_;  // 4 floats per sphere, create's order
  uint64_t builds_ = 0;
  // Backoff: queries the list served since its build; queries left to answer from scratch
  // before the next build; the next wait.
  static constexpr uint32_t kMaxBackoff = 8;
  uint32_t list_uses_ = 0, wait_ = 0, backoff_ = 1;
};

}  // namespace spherig
