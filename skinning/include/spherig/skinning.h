// Linear blend skinning (LBS) into caller-provided arrays. Per-frame code: allocates nothing.
//
//   out = sum_k weights[v*K + k] * skinning[joints[v*K + k]] * bind_position[v]
//
// with K = character.influences_per_vertex and skinning matrices from pose_sampler.h
// (world * inverse_bind, affine: the last row is taken as 0 0 0 1). Output is in model space.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "spherig/character.h"

namespace spherig {

// Skins every vertex. out.size() must be character.vertex_count(); skinning.size() must be
// character.slots.size().
void skin_positions(const Character& character, std::span<const glm::mat4> skinning,
                    std::span<glm::vec3> out);

// Skins only the listed vertices: out[i] is vertex vertices[i] (ids < vertex_count(), any
// order, repeats allowed). out.size() must equal vertices.size(). Cost is per listed vertex.
void skin_positions(const Character& character, std::span<const glm::mat4> skinning,
                    std::span<const uint32_t> vertices, std::span<glm::vec3> out);

// Skins points that carry their own influences (K = influences per point, 4 or 8): the same
// kernel as skin_positions, for runtimes that keep only the bound vertices (sphere_rig.h).
// joints.size() and weights.size() must be K * bind_positions.size(), joint ids <
// skinning.size(), out.size() == bind_positions.size().
void skin_points(std::span<const glm::vec3> bind_positions, uint32_t influences, std::span<const uint16_t> joints,
                 std::span<const float> weights, std::span<const glm::mat4> skinning, std::span<glm::vec3> out);

// A fixed list of vertices with their influences, repacked once for the per-frame subset skin:
// grouped by influence count (the number of weights before the first one <= 0, at least 1) so
// the kernel has no branch per influence, and contiguous instead of scattered over the mesh.
struct PackedSkin {
  // Group c (c = 1..K) is packed vertices [group_first[c - 1], group_first[c]), each with c
  // joints and weights at joint_first[c - 1] + c * (index within the group).
  std::vector<uint32_t> group_first;  // K + 1 entries
  std::vector<uint32_t> joint_first;  // K entries
  std::vector<glm::vec3> positions;   // bind positions, packed order
  std::vector<uint32_t> target;       // packed vertex i is written to out[target[i]]
  std::vector<uint16_t> joints;
  std::vector<float> weights;

  uint32_t size() const { return uint32_t(positions.size()); }
};

// Packs `vertices` (ids < vertex_count(), any order, repeats allowed) of `character`; out[i] of
// skin_packed is then vertex vertices[i].
PackedSkin pack_skin(const Character& character, std::span<const uint32_t> vertices);

// Packs points with their own influences (skin_points' arguments); out[i] is point i.
PackedSkin pack_skin(std::span<const glm::vec3> bind_positions, uint32_t influences, std::span<const uint16_t> joints,
                     std::span<const float> weights);

// Skins a packed list: the same bits as skin_positions / skin_points on the unpacked vertices.
// out.size() must be pack.size(), joint ids < skinning.size(). Allocates nothing.
void skin_packed(const PackedSkin& pack, std::span<const glm::mat4> skinning, std::span<glm::vec3> out);

// The bind mesh's triangles on skinned positions: a posed copy of the whole mesh (allocates;
// for measuring and picturing a frame, not for the per-frame refit).
TriangleMesh skinned_mesh(const Character& character, std::span<const glm::mat4> skinning);

// Skins normals with the same blended matrices (upper 3x3, renormalised; exact for rotations
// and uniform scale). Requires character.normals; out.size() == vertex_count().
void skin_normals(const Character& character, std::span<const glm::mat4> skinning,
                  std::span<glm::vec3> out);

}  // namespace spherig
