// Character: a loaded skinned glTF character, the contract between the loader and everything
// that poses, skins, fits or binds. Plain data, no tinygltf types.
//
// Spaces. "Bind space" is the space of the stored POSITION/NORMAL values of the skinned
// primitives: a vertex there is where it lands when every skinning matrix is identity.
// "Model space" is the space of the chosen glTF scene's root (node world matrices composed
// from the scene roots down). Skinning maps bind space to model space:
//   p_model = sum_k w_k * world(slot_node[j_k]) * inverse_bind[j_k] * p_bind.
// Following glTF, the transform of the node that instantiates the skinned mesh is not applied.
// For every file in ../shared/data the default node pose reproduces the bind pose, so the
// rest-pose model-space mesh equals bind_mesh to ~1e-5; do not assume it in general
// (compute it through pose_sampler.h with no clip).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "spherig/clip.h"
#include "spherig/mesh.h"
#include "spherig/transform.h"

namespace spherig {

// A node of the skeleton: a skin joint, or a non-joint ancestor of one (needed for world
// matrices).
struct SkeletonNode {
  std::string name;           // glTF node name, or "node<index>" when unnamed
  int32_t parent = -1;        // index into Skeleton::nodes, always < own index; -1 at a scene root
  uint32_t gltf_node = 0;     // index into the file's nodes[]
  bool is_joint = false;      // referenced by some skin's joints[]
  // Rest local transform. Nodes given by a `matrix` keep the exact matrix in rest_matrix
  // (used when no channel drives the node) and its TRS decomposition in rest.
  Transform rest;
  glm::mat4 rest_matrix{1.0f};  // always == compose(rest) for TRS nodes
};

// Nodes in parent-before-child order, so world matrices are one forward pass.
struct Skeleton {
  std::vector<SkeletonNode> nodes;
};

// A skinning slot: one (skin, joint) pair. Vertex joint ids index slots, so characters with
// several skins share one id space.
struct SkinSlot {
  uint32_t node = 0;             // index into Skeleton::nodes
  uint32_t skin = 0;             // glTF skins[] index
  uint32_t joint = 0;            // index into that skin's joints[]
  glm::mat4 inverse_bind{1.0f};  // identity when the skin has no inverseBindMatrices
};

// Where merged vertex v came from.
struct VertexSource {
  uint32_t mesh = 0;       // glTF meshes[] index
  uint32_t primitive = 0;  // index into that mesh's primitives[]
  uint32_t vertex = 0;     // element index in the primitive's POSITION accessor
};

// One merged source primitive: its vertices and triangles are contiguous ranges.
struct PrimitiveRange {
  uint32_t node = 0;  // glTF node that instantiates the mesh (a mesh used twice appears twice)
  uint32_t mesh = 0;
  uint32_t primitive = 0;
  uint32_t first_vertex = 0;
  uint32_t vertex_count = 0;  // == the POSITION accessor's count
  uint32_t first_triangle = 0;
  uint32_t triangle_count = 0;
};

struct Character {
  std::string source_path;  // the file it was loaded from

  // Bind-space mesh: all triangle primitives of all skinned mesh nodes, merged in
  // (node, primitive) order; vertices keep each primitive's POSITION order.
  TriangleMesh bind_mesh;
  // One unit normal per vertex, or empty when some primitive has no NORMAL.
  std::vector<glm::vec3> normals;

  // Influences: a fixed count K per character, 4, or 8 when any primitive has JOINTS_1.
  // Vertex v's k-th influence is joints[v * K + k] (a SkinSlot index) with weights[v * K + k].
  // Weights are >= 0, sum to 1, sorted descending; unused entries have weight 0 and joint 0.
  uint32_t influences_per_vertex = 4;
  std::vector<uint16_t> joints;
  std::vector<float> weights;

  std::vector<VertexSource> vertex_sources;  // one per vertex
  std::vector<PrimitiveRange> primitives;    // in merge order

  Skeleton skeleton;
  std::vector<SkinSlot> slots;
  std::vector<Clip> clips;

  // Things that were skipped or ignored (points/lines primitives, morph targets, weights
  // channels, ...), each naming the glTF object. Loading still succeeded.
  std::vector<std::string> warnings;

  uint32_t vertex_count() const { return uint32_t(bind_mesh.positions.size()); }
};

// The first skinning slot of joint node `node`: the one whose matrix moves a sphere bound to
// that joint (rigid refit, direction offsets). Empty when the node is not a skinning joint.
inline std::optional<uint32_t> first_slot(const Character& character, uint32_t node) {
  for (uint32_t slot = 0; slot < character.slots.size(); ++slot)
    if (character.slots[slot].node == node) return slot;
  return std::nullopt;
}

}  // namespace spherig
