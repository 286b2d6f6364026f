// Minimum enclosing ball of a point set (method M2 of DESIGN.md §1.6), exact up to rounding.
// Welzl, "Smallest enclosing disks (balls and ellipsoids)", LNCS 555, 1991, in its
// randomised-incremental (nested loop) form: expected linear time, depth bounded by 4.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "spherig/result.h"
#include "spherig/sphere.h"

namespace spherig {

// The smallest ball containing a point set, with the points that pin it down.
struct MinBall {
  Sphere sphere;                     // radius rounded up so every input point is inside
  std::array<uint32_t, 4> support{};  // indices into the input, ascending; first support_size valid
  uint32_t support_size = 0;          // 1..4; 0 only for an empty input (sphere is then 0, r = 0)
};

// Minimum enclosing ball of `points`, cold start. Allocates its own scratch (offline use).
// Fails only on non-finite coordinates (the message names the index).
Result<MinBall> min_ball(std::span<const glm::vec3> points);

// The same ball, allocation-free for per-frame use. `scratch` must hold >= points.size()
// entries (it is overwritten). `warm_support` (e.g. last frame's MinBall::support, may be
// empty) is tried first, which makes the search nearly linear when the set moved little;
// entries >= points.size() and repeats are ignored. In general position the result (support
// and sphere bits) does not depend on the warm start.
// Fails on a short scratch or non-finite coordinates.
Result<MinBall> min_ball(std::span<const glm::vec3> points, std::span<const uint32_t> warm_support,
                         std::span<uint32_t> scratch);

}  // namespace spherig
