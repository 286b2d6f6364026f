// Linear blend skinning (Magnenat-Thalmann, Laperrière, Thalmann, "Joint-dependent local
// deformations for hand animation and object grasping", Graphics Interface 1988; the
// formulation of glTF 2.0 §3.7.3). Per vertex the K weighted 3x4 matrices are blended, then
// applied once: 12 multiply-adds per influence plus 9 for the point, in straight-line code
// the compiler vectorises over matrix columns.
#include "spherig/skinning.h"

#include <cassert>
#include <cmath>

namespace spherig {
namespace {

// Blends the influences of one vertex into m[12]: the 3x4 affine part, column-major.
template <uint32_t K>
inline void blend(const glm::mat4* skinning, const uint16_t* joints, const float* weights, float* m) {
  for (int i = 0; i < 12; ++i) m[i] = 0.0f;
  for (uint32_t k = 0; k < K; ++k) {
    const float w = weights[k];
    const glm::mat4& s = skinning[joints[k]];
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 3; ++r) m[c * 3 + r] += w * s[c][r];
  }
}

template <uint32_t K>
inline glm::vec3 skin_point(const glm::mat4* skinning, const uint16_t* joints, const float* weights,
                            const glm::vec3& p) {
  float m[12];
  blend<K>(skinning, joints, weights, m);
  return glm::vec3(m[0] * p.x + m[3] * p.y + m[6] * p.z + m[9],
                   m[1] * p.x + m[4] * p.y + m[7] * p.z + m[10],
                   m[2] * p.x + m[5] * p.y + m[8] * p.z + m[11]);
}

template <uint32_t K>
void skin_all(const Character& c, const glm::mat4* skinning, glm::vec3* out) {
  const glm::vec3* p = c.bind_mesh.positions.data();
  const uint16_t* j = c.joints.data();
  const float* w = c.weights.data();
  const size_t n = c.bind_mesh.positions.size();
  for (size_t v = 0; v < n; ++v) out[v] = skin_point<K>(skinning, j + v * K, w + v * K, p[v]);
}

template <uint32_t K>
void skin_subset(const Character& c, const glm::mat4* skinning, std::span<const uint32_t> ids,
                 glm::vec3* out) {
  const glm::vec3* p = c.bind_mesh.positions.data();
  const uint16_t* j = c.joints.data();
  const float* w = c.weights.data();
  for (size_t i = 0; i < ids.size(); ++i) {
    const size_t v = ids[i];
    assert(v < c.bind_mesh.positions.size());
    out[i] = skin_point<K>(skinning, j + v * K, w + v * K, p[v]);
  }
}

}  // namespace

void skin_positions(const Character& character, std::span<const glm::mat4> skinning,
                    std::span<glm::vec3> out) {
  assert(out.size() == character.bind_mesh.positions.size());
  assert(skinning.size() == character.slots.size());
  if (character.influences_per_vertex == 8) skin_all<8>(character, skinning.data(), out.data());
  else skin_all<4>(character, skinning.data(), out.data());
}

void skin_positions(const Character& character, std::span<const glm::mat4> skinning,
                    std::span<const uint32_t> vertices, std::span<glm::vec3> out) {
  assert(out.size() == vertices.size());
  assert(skinning.size() == character.slots.size());
  if (character.influences_per_vertex == 8) skin_subset<8>(character, skinning.data(), vertices, out.data());
  else skin_subset<4>(character, skinning.data(), vertices, out.data());
}

void skin_normals(const Character& character, std::span<const glm::mat4> skinning,
                  std::span<glm::vec3> out) {
  assert(character.normals.size() == character.bind_mesh.positions.size());
  assert(out.size() == character.normals.size());
  const uint32_t K = character.influences_per_vertex;
  for (size_t v = 0; v < character.normals.size(); ++v) {
    glm::mat3 m(0.0f);
    for (uint32_t k = 0; k < K; ++k)
      m += character.weights[v * K + k] * glm::mat3(skinning[character.joints[v * K + k]]);
    const glm::vec3 n = m * character.normals[v];
    const float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
    out[v] = len > 0.0f ? n / len : n;
  }
}

}  // namespace spherig
