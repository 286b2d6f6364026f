// Linear blend skinning (LBS) into caller-provided arrays. Per-frame code: allocates nothing.
//
//   out = sum_k weights[v*K + k] * skinning[joints[v*K + k]] * bind_position[v]
//
// with K = character.influences_per_vertex and skinning matrices from pose_sampler.h
// (world * inverse_bind, affine: the last row is taken as 0 0 0 1). Output is in model space.
#pragma once

#include <cstdint>
#include <span>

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

// The bind mesh's triangles on skinned positions: a posed copy of the whole mesh (allocates;
// for measuring and picturing a frame, not for the per-frame refit).
TriangleMesh skinned_mesh(const Character& character, std::span<const glm::mat4> skinning);

// Skins normals with the same blended matrices (upper 3x3, renormalised; exact for rotations
// and uniform scale). Requires character.normals; out.size() == vertex_count().
void skin_normals(const Character& character, std::span<const glm::mat4> skinning,
                  std::span<glm::vec3> out);

}  // namespace spherig
