// Linear blend skinning (Magnenat-Thalmann, Laperrière, Thalmann, "Joint-dependent local
// deformations for hand animation and object grasping", Graphics Interface 1988; the
// formulation of glTF 2.0 §3.7.3). Per vertex the K weighted 3x4 matrices are blended, then
// applied once: 12 multiply-adds per influence plus 9 for the point, in straight-line code
// the compiler vectorises over matrix columns.
#include "spherig/skinning.h"

#include <cassert>
#include <cmath>
#include <cstring>
#include <vector>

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

// The influences skin_point uses: those before the first weight <= 0, at least one.
uint32_t used_influences(const float* weights, uint32_t k) {
  uint32_t c = 1;
  while (c < k && weights[c] > 0.0f) ++c;
  return c;
}

// Packs the listed points (positions[i], K influences at joints/weights + i * K), stably
// grouped by used influence count.
PackedSkin pack(std::span<const uint32_t> ids, const glm::vec3* positions, uint32_t k, const uint16_t* joints,
                const float* weights) {
  PackedSkin out;
  std::vector<uint32_t> count(ids.size());
  out.group_first.assign(k + 1, 0);
  out.joint_first.assign(k, 0);
  for (size_t i = 0; i < ids.size(); ++i) ++out.group_first[(count[i] = used_influences(weights + size_t(ids[i]) * k, k))];
  // Prefix sums: group c starts after every smaller group.
  uint32_t vertices = 0, influences = 0;
  for (uint32_t c = 1; c <= k; ++c) {
    const uint32_t n = out.group_first[c];
    out.group_first[c - 1] = vertices;
    out.joint_first[c - 1] = influences;
    vertices += n;
    influences += c * n;
  }
  out.group_first[k] = vertices;
  out.positions.resize(vertices);
  out.target.resize(vertices);
  out.joints.resize(influences);
  out.weights.resize(influences);
  std::vector<uint32_t> next(out.group_first.begin(), out.group_first.end() - 1);
  for (size_t i = 0; i < ids.size(); ++i) {
    const uint32_t c = count[i], slot = next[c - 1]++;
    const size_t from = size_t(ids[i]) * k, to = out.joint_first[c - 1] + size_t(c) * (slot - out.group_first[c - 1]);
    out.positions[slot] = positions[ids[i]];
    out.target[slot] = uint32_t(i);
    for (uint32_t j = 0; j < c; ++j) out.joints[to + j] = joints[from + j], out.weights[to + j] = weights[from + j];
  }
  return out;
}

// Four floats in one SIMD register where the target has them (GCC/Clang vector extension; each
// lane is the IEEE operation GLM's scalar code does, so the bits are the same).
using Float4 = float __attribute__((vector_size(16)));

Float4 load4(const float* p) {
  Float4 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Skins group C of a pack: skin_point's formula on whole matrix columns, exactly C influences.
template <uint32_t C>
void skin_group(const PackedSkin& pack, const glm::mat4* m, glm::vec3* out) {
  const uint32_t first = pack.group_first[C - 1], n = pack.group_first[C] - first;
  const glm::vec3* p = pack.positions.data() + first;
  const uint32_t* target = pack.target.data() + first;
  const uint16_t* j = pack.joints.data() + pack.joint_first[C - 1];
  const float* w = pack.weights.data() + pack.joint_first[C - 1];
  for (uint32_t i = 0; i < n; ++i, j += C, w += C) {
    const glm::vec3 q = p[i];
    auto term = [&](uint32_t k) {
      const float* s = &m[j[k]][0][0];
      return w[k] * (((load4(s) * q.x + load4(s + 4) * q.y) + load4(s + 8) * q.z) + load4(s + 12));
    };
    Float4 acc = term(0);
#pragma GCC unroll 8
    for (uint32_t k = 1; k < C; ++k) acc += term(k);
    out[target[i]] = glm::vec3(acc[0], acc[1], acc[2]);
  }
}

}  // namespace

PackedSkin pack_skin(const Character& character, std::span<const uint32_t> vertices) {
  for ([[maybe_unused]] uint32_t v : vertices) assert(v < character.vertex_count());
  return pack(vertices, character.bind_mesh.positions.data(), character.influences_per_vertex, character.joints.data(),
              character.weights.data());
}

PackedSkin pack_skin(std::span<const glm::vec3> bind_positions, uint32_t influences, std::span<const uint16_t> joints,
                     std::span<const float> weights) {
  assert(influences == 4 || influences == 8);
  assert(joints.size() == influences * bind_positions.size() && weights.size() == joints.size());
  std::vector<uint32_t> ids(bind_positions.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = uint32_t(i);
  return pack(ids, bind_positions.data(), influences, joints.data(), weights.data());
}

void skin_packed(const PackedSkin& pack, std::span<const glm::mat4> skinning, std::span<glm::vec3> out) {
  assert(out.size() == pack.size());
  const glm::mat4* m = skinning.data();
  glm::vec3* o = out.data();
  const size_t groups = pack.joint_first.size();
  if (groups == 0) return;  // a default-constructed pack
  skin_group<1>(pack, m, o);
  if (groups >= 2) skin_group<2>(pack, m, o);
  if (groups >= 3) skin_group<3>(pack, m, o);
  if (groups >= 4) skin_group<4>(pack, m, o);
  if (groups >= 5) skin_group<5>(pack, m, o);
  if (groups >= 6) skin_group<6>(pack, m, o);
  if (groups >= 7) skin_group<7>(pack, m, o);
  if (groups >= 8) skin_group<8>(pack, m, o);
}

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
