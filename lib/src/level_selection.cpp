// Level selection by penetration depth: paper reference/000_80fc8036f0cb3815.txt §4.3 and §6
// ("PD = 0 if non-overlap exists, and 0.50 if the half of the spheres are overlapped"),
// DESIGN.md §1.7. Overlap is measured against the smaller sphere's diameter.
#include "spherig/level_selection.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

namespace spherig {

double sphere_overlap(const Sphere& a, const Sphere& b) {
  const double d = glm::distance(glm::dvec3(a.center), glm::dvec3(b.center));
  const double penetration = double(a.radius) + double(b.radius) - d;
  if (penetration <= 0.0) return 0.0;
  const double small = std::min(a.radius, b.radius);
  if (small <= 0.0) return 1.0;
  return std::min(1.0, penetration / (2.0 * small));
}

double set_overlap(std::span<const Sphere> a, std::span<const Sphere> b) {
  double worst = 0.0;
  for (const Sphere& x : a)
    for (const Sphere& y : b) worst = std::max(worst, sphere_overlap(x, y));
  return worst;
}

Result<uint32_t> select_levels(std::span<const Sphere> spheres,
                               std::span<const uint32_t> level_offsets, double pd,
                               std::span<uint32_t> kept_levels) {
  if (!(pd >= 0.0 && pd < 1.0)) return Error{"select_levels: pd " + std::to_string(pd) + " is outside [0, 1)"};
  if (level_offsets.empty()) return 0u;
  const uint32_t levels = uint32_t(level_offsets.size() - 1);
  if (level_offsets[0] != 0 || level_offsets[levels] != spheres.size())
    return Error{"select_levels: level_offsets must start at 0 and end at " + std::to_string(spheres.size()) +
                 " (the sphere count)"};
  for (uint32_t h = 0; h < levels; ++h)
    if (level_offsets[h + 1] < level_offsets[h])
      return Error{"select_levels: level_offsets[" + std::to_string(h + 1) + "] decreases"};
  if (kept_levels.size() < levels)
    return Error{"select_levels: kept_levels holds " + std::to_string(kept_levels.size()) + ", need " +
                 std::to_string(levels)};
  for (uint32_t i = 0; i < spheres.size(); ++i) {
    const Sphere& s = spheres[i];
    if (!std::isfinite(s.center.x) || !std::isfinite(s.center.y) || !std::isfinite(s.center.z) ||
        !std::isfinite(s.radius) || s.radius < 0.0f)
      return Error{"select_levels: spheres[" + std::to_string(i) + "] is not finite or has a negative radius"};
  }

  auto level = [&](uint32_t h) {
    return spheres.subspan(level_offsets[h], level_offsets[h + 1] - level_offsets[h]);
  };
  uint32_t kept = 0;
  for (uint32_t h = 0; h < levels; ++h) {
    if (level(h).empty()) continue;
    if (kept == 0 || set_overlap(level(h), level(kept_levels[kept - 1])) <= pd) kept_levels[kept++] = h;
  }
  return kept;
}

}  // namespace spherig
