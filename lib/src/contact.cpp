// Exact sphere–sphere and sphere–segment geometry for the contact records (DESIGN.md §2).
#include "spherig/contact.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include <glm/geometric.hpp>

namespace spherig {

namespace {

// |v|, or 0 when |v|² < FLT_MIN: there the direction is noise (and v / d may overflow).
float centre_distance(const glm::vec3& v) {
  const float d2 = glm::dot(v, v);
  return d2 >= FLT_MIN ? std::sqrt(d2) : 0.0f;
}

}  // namespace

void sphere_contact_geometry(const glm::vec3& ca, float ra, const glm::vec3& cb, float rb, Contact& out) {
  const glm::vec3 v = cb - ca;
  const float d = centre_distance(v);
  out.normal = d > 0.0f ? v / d : kFallbackNormal;
  out.depth = ra + rb - d;
  out.point = 0.5f * ((ca + ra * out.normal) + (cb - rb * out.normal));
}

float sphere_contact_depth(const glm::vec3& ca, float ra, const glm::vec3& cb, float rb) {
  return ra + rb - centre_distance(cb - ca);
}

glm::vec3 closest_on_segment(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p) {
  const glm::vec3 d = p1 - p0;
  const float dd = glm::dot(d, d);
  if (!(dd > 0.0f)) return p0;
  const float t = std::clamp(glm::dot(p - p0, d) / dd, 0.0f, 1.0f);
  return p0 + t * d;
}

}  // namespace spherig
