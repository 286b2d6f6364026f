#include "float_sphere.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace spherig::detail {

Sphere float_sphere(const glm::dvec3& center, std::span<const glm::vec3> points) {
  // volatile: GCC 12.2 at -O2 (SLP vectorizer) dropped the float round trip of the centre,
  // measuring the radius about the unrounded centre, so points ended up one ulp outside.
  volatile float x = float(center.x), y = float(center.y), z = float(center.z);
  Sphere out;
  out.center = glm::vec3(x, y, z);
  const glm::dvec3 c{double(x), double(y), double(z)};
  double r2 = 0.0;
  for (const glm::vec3& p : points) {
    const glm::dvec3 d = glm::dvec3(p) - c;
    r2 = std::max(r2, glm::dot(d, d));
  }
  const double r = std::sqrt(r2);
  out.radius = float(r);
  if (double(out.radius) < r) out.radius = std::nextafter(out.radius, std::numeric_limits<float>::infinity());
  return out;
}

}  // namespace spherig::detail
