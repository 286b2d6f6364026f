// Invariants of a refitted frame, shared by the reliability tests: spheres finite with radius
// >= 0, and every defining point inside its sphere (within its slack).
#pragma once

#include <cmath>

#include <glm/geometric.hpp>

#include "spherig/character_refit.h"

namespace spherig::test {

inline bool valid_sphere(const Sphere& s) {
  return std::isfinite(s.center.x) && std::isfinite(s.center.y) && std::isfinite(s.center.z) &&
         std::isfinite(s.radius) && s.radius >= 0.0f;
}

// Largest (distance - radius - slack) of a defining point of the last frame, in model units
// (<= 0: every point inside), from the refit's own points (kClosed and kCeres modes).
inline double worst_penetration(const CharacterRefit& refit) {
  const SphereBinding& b = refit.binding();
  double worst = -INFINITY;
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    const Sphere& s = refit.spheres()[k];
    for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i)
      worst = std::max(worst, glm::distance(glm::dvec3(s.center), glm::dvec3(refit.points()[i])) -
                                  double(s.radius) - double(b.point_slack[i]));
  }
  return worst;
}

}  // namespace spherig::test
