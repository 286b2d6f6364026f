// Collision filter (DESIGN.md §2, self-collision): which region pairs a self-collision query
// tests. Built once from the region tree; a pair lookup is one bit of a region × region matrix.
// Spheres of one region always overlap their neighbours by construction, and so do the
// spheres of skeleton-adjacent regions around the joint between them, so those pairs are
// excluded: the same region, and regions within `hops` edges of each other in the region tree.
// Explicit lists then adjust the result, as MuJoCo's <exclude> and SMPLify's pair lists do.
#pragma once

#include <cassert>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "spherig/result.h"

namespace spherig {

// Default hop distance: 1 excludes parent–child regions only (upper arm–forearm, so a bent
// elbow reports nothing; torso–thigh; shin–foot). Two hops would also exclude hand vs upper arm
// and the two thighs (siblings through the torso), which are real contacts users ask about
// (hand on shoulder, thighs pressed together), so they stay tested; rigs whose grandparent
// regions overlap at rest add them to `exclude`.
inline constexpr uint32_t kDefaultFilterHops = 1;

// An unordered pair of region ids.
struct RegionPair {
  uint32_t a = 0;
  uint32_t b = 0;
  bool operator==(const RegionPair&) const = default;
};

struct CollisionFilterSettings {
  uint32_t hops = kDefaultFilterHops;  // pairs within this many tree edges are excluded (0: only same region)
  std::span<const RegionPair> include{};  // tested even when within `hops` (overrides the hop rule)
  std::span<const RegionPair> exclude{};  // never tested (added to the hop rule)
};

// Region pairs tested for self-collision. Immutable after create().
class CollisionFilter {
 public:
  CollisionFilter() = default;

  // Builds the filter. region_parents[r] is r's parent region, -1 for a root (several roots:
  // regions of different trees are infinitely many hops apart). Fails on a parent out of
  // range or equal to its region, a cycle, a list pair naming a region out of range, a region
  // paired with itself in `include`, or a pair present in both lists.
  static Result<CollisionFilter> create(std::span<const int32_t> region_parents,
                                        const CollisionFilterSettings& settings = {});

  // Number of regions.
  uint32_t region_count() const { return regions_; }
  // True when spheres of regions a and b are tested against each other; a, b < region_count()
  // (asserted). Symmetric; false for a == b.
  bool allows(uint32_t a, uint32_t b) const {
    assert(a < regions_ && b < regions_);
    const size_t bit = size_t(a) * regions_ + b;
    return (bits_[bit >> 6] >> (bit & 63)) & 1u;
  }
  // The tested pairs, a < b, in (a, b) order.
  std::vector<RegionPair> allowed_pairs() const;

 private:
  uint32_t regions_ = 0;
  std::vector<uint64_t> bits_;  // row-major region_count × region_count bit matrix
};

// Parses "a:b" strings into region pairs using `names` (region id = index in names). A name
// may itself contain ':' as long as only one split gives two known names; leading and trailing
// spaces around each name are ignored. Fails naming the string's index and the unknown or
// ambiguous name.
Result<std::vector<RegionPair>> parse_region_pairs(std::span<const std::string> pairs,
                                                   std::span<const std::string> names);

}  // namespace spherig
