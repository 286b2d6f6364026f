// Level selection with penetration depth PD (DESIGN.md §1.7, paper §4.3): level 0's spheres
// are kept; each later level is compared with the last kept level and kept iff their overlap
// is <= PD, else discarded (the disk moves on). Pure function over arrays.
#pragma once

#include <cstdint>
#include <span>

#include "spherig/result.h"
#include "spherig/sphere.h"

namespace spherig {

// Overlap of two spheres as a share of the smaller diameter: penetration
// r_a + r_b - |c_a - c_b| over 2 min(r_a, r_b), clamped to [0, 1]. 0: apart or touching;
// 0.5: half the smaller sphere's diameter is inside the other; 1: concentric with equal radii,
// or the smaller one entirely inside. A zero-radius sphere overlaps 1 if strictly inside the
// other, else 0. Radii must be >= 0.
double sphere_overlap(const Sphere& a, const Sphere& b);

// Overlap of two sphere sets: the largest sphere_overlap over pairs (a in `a`, b in `b`);
// 0 when either set is empty.
double set_overlap(std::span<const Sphere> a, std::span<const Sphere> b);

// Chooses the levels to keep. Level h's spheres are spheres[level_offsets[h],
// level_offsets[h + 1]) (so level_offsets holds levels + 1 ascending entries, starting at 0 and
// ending at spheres.size(); empty means no levels). PD in [0, 1): a level is kept iff its
// overlap with the last kept level is <= pd (equality keeps it). Levels without spheres (all
// rays missed) are never kept and never become the reference; the first level with spheres
// is kept as "level 0". Writes the kept level indices, ascending, to kept_levels (>= levels
// entries) and returns how many.
// A larger pd never keeps fewer levels when the overlap with a kept level never grows with the
// level distance (levels stacked along the axis); on adversarial sets it can (tested).
// Fails on malformed offsets, pd outside [0, 1), a short kept_levels, or a negative or
// non-finite sphere.
Result<uint32_t> select_levels(std::span<const Sphere> spheres,
                               std::span<const uint32_t> level_offsets, double pd,
                               std::span<uint32_t> kept_levels);

}  // namespace spherig
