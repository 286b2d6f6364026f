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

// Skins one point: transforms it by each influencing 3x4 matrix and blends the results.
// Weights are sorted descending, so the first zero weight ends the loop: rigid vertices
// (one influence) cost one matrix. Always inlined: GCC at -O2 kept it a call per vertex (31 % of
// the closed-form refit in perf).
template <uint32_t K>
[[gnu::always_inline]] inline glm::vec3 skin_point(const glm::mat4* skinning, const uint16_t* joints, const float* weights,
                            const glm::vec3& p) {
  const glm::mat4& s0 = skinning[joints[0]];
  glm::vec4 acc = weights[0] * (s0[0] * p.x + s0[1] * p.y + s0[2] * p.z + s0[3]);
  for (uint32_t k = 1; k < K && weights[k] > 0.0f; ++k) {
    const glm::mat4& s = skinning[joints[k]];
    acc += weights[k] * (s[0] * p.x + s[1] * p.y + s[2] * p.z + s[3]);
  }
  return glm::vec3(acc);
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

TriangleMesh skinned_mesh(const Character& character, std::span<const glm::mat4> skinning) {
  TriangleMesh mesh;
  mesh.triangles = character.bind_mesh.triangles;
  mesh.positions.resize(character.vertex_count());
  skin_positions(character, skinning, mesh.positions);
  return mesh;
}

void skin_positions(const Character& character, std::span<const glm::mat4> skinning,
                    std::span<const uint32_t> vertices, std::span<glm::vec3> out) {
  assert(out.size() == vertices.size());
  assert(skinning.size() == character.slots.size());
  if (character.influences_per_vertex == 8) skin_subset<8>(character, skinning.data(), vertices, out.data());
  else skin_subset<4>(character, skinning.data(), vertices, out.data());
}

void skin_points(std::span<const glm::vec3> bind_positions, uint32_t influences, std::span<const uint16_t> joints,
                 std::span<const float> weights, std::span<const glm::mat4> skinning, std::span<glm::vec3> out) {
  assert(influences == 4 || influences == 8);
  assert(joints.size() == influences * bind_positions.size() && weights.size() == joints.size());
  assert(out.size() == bind_positions.size());
  const glm::mat4* m = skinning.data();
  const uint16_t* j = joints.data();
  const float* w = weights.data();
  if (influences == 8) {
    for (size_t v = 0; v < out.size(); ++v) out[v] = skin_point<8>(m, j + v * 8, w + v * 8, bind_positions[v]);
  } else {
    for (size_t v = 0; v < out.size(); ++v) out[v] = skin_point<4>(m, j + v * 4, w + v * 4, bind_positions[v]);
  }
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
