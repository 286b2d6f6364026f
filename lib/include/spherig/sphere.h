// Sphere: the primitive every fitted set is made of.
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace spherig {

// A ball in model units.
struct Sphere {
  glm::vec3 center{0.0f};
  float radius = 0.0f;
};

// True when `p` is inside `s` or within `tolerance` (model units) of its surface.
inline bool contains(const Sphere& s, const glm::vec3& p, float tolerance = 0.0f) {
  return glm::distance(s.center, p) <= s.radius + tolerance;
}

}  // namespace spherig
