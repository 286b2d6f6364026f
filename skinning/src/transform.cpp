#include "spherig/transform.h"

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

namespace spherig {

glm::mat4 compose(const Transform& t) {
  const glm::mat3 r = glm::mat3_cast(t.rotation);
  glm::mat4 m(1.0f);
  m[0] = glm::vec4(r[0] * t.scale.x, 0.0f);
  m[1] = glm::vec4(r[1] * t.scale.y, 0.0f);
  m[2] = glm::vec4(r[2] * t.scale.z, 0.0f);
  m[3] = glm::vec4(t.translation, 1.0f);
  return m;
}

Transform decompose(const glm::mat4& m) {
  Transform t;
  t.translation = glm::vec3(m[3]);
  glm::vec3 c[3] = {glm::vec3(m[0]), glm::vec3(m[1]), glm::vec3(m[2])};
  for (int i = 0; i < 3; ++i) t.scale[i] = glm::length(c[i]);
  if (glm::dot(glm::cross(c[0], c[1]), c[2]) < 0.0f) t.scale.x = -t.scale.x;
  glm::mat3 r(1.0f);
  for (int i = 0; i < 3; ++i)
    if (t.scale[i] != 0.0f) r[i] = c[i] / t.scale[i];
  t.rotation = glm::normalize(glm::quat_cast(r));
  return t;
}

}  // namespace spherig
