// Transform: a node's local translation, rotation and scale, and conversions to matrices.
#pragma once

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace spherig {

// Local transform of a node: matrix = T * R * S (glTF order).
struct Transform {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // (w, x, y, z), unit length
  glm::vec3 scale{1.0f};
};

// T * R * S as a matrix. Allocation-free; rotation must be unit length.
glm::mat4 compose(const Transform& t);

// Splits an affine matrix into T, R, S. Exact for T*R*S matrices; for a matrix with shear the
// result is the nearest such product (shear lost). A negative determinant flips scale.x.
// A column of zero length gives scale 0 there and an identity-like rotation.
Transform decompose(const glm::mat4& m);

}  // namespace spherig
