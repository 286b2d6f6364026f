// Loading glTF 2.0 files (.gltf with external or data-URI buffers, .glb) into a Character or,
// for files without a skin, a static model-space mesh. tinygltf stays inside gltf_loader.cpp.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "spherig/character.h"
#include "spherig/mesh.h"
#include "spherig/result.h"

namespace spherig {

struct LoadOptions {
  // glTF scene to use; -1: the file's default scene, else scene 0.
  int32_t scene = -1;
};

// Loads the skinned character of the chosen scene: every triangle primitive of every mesh
// node that has a skin, merged (see character.h for spaces and layout). Fails, with a message
// "<file>: <glTF object>: <problem>", on unreadable or malformed files, on data that would
// make the character wrong (out-of-range indices or joints, NaN/Inf, all-zero weights,
// cycles in the node graph, decreasing key times) and with "not a skinned character" when
// the scene holds no skinned mesh. Never throws; never returns a partial character.
Result<Character> load_character(const std::string& path, const LoadOptions& options = {});

// One mesh primitive of a static scene.
struct StaticPrimitive {
  uint32_t node = 0;
  uint32_t mesh = 0;
  uint32_t primitive = 0;
  uint32_t first_vertex = 0;
  uint32_t vertex_count = 0;
  uint32_t first_triangle = 0;
  uint32_t triangle_count = 0;
};

// Every triangle primitive of every mesh node of the scene, in model space (node world
// matrices applied, skins ignored). What `spherig info` reports for a file without a skin.
struct SceneMeshes {
  TriangleMesh mesh;
  std::vector<StaticPrimitive> primitives;
  uint32_t mesh_count = 0;           // distinct glTF meshes used by the scene
  uint32_t skinned_mesh_nodes = 0;   // mesh nodes with a skin (0: load_character will fail)
  std::vector<std::string> warnings;
};

// Loads the scene's meshes without skinning. Same validation and error format as
// load_character, except that a file without skins is fine.
Result<SceneMeshes> load_scene_meshes(const std::string& path, const LoadOptions& options = {});

// The same two loads from the bytes of a .glb or .gltf held in memory; `name` stands for the
// file in messages. Nothing is read from disk: a buffer or image with an external URI fails as
// missing (data: URIs and the GLB BIN chunk work). The bytes need only live during the call.
Result<Character> load_character_from_memory(std::span<const uint8_t> bytes, const std::string& name,
                                             const LoadOptions& options = {});
Result<SceneMeshes> load_scene_meshes_from_memory(std::span<const uint8_t> bytes, const std::string& name,
                                                  const LoadOptions& options = {});

}  // namespace spherig
