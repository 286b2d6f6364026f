// A small BVH (Biovision hierarchy) reader and its mapping onto a Character's skeleton.
//
// BVH semantics used: every joint's rest frame is aligned with the file's axes; a frame's
// rotation channels, in the order listed (intrinsic: "Xrotation Yrotation Zrotation" is
// Rx·Ry·Rz, degrees), rotate the joint in those axes. A Z-up file (its offsets mostly along Z,
// as MakeHuman's poses) is mapped to Y-up by (x, y, z) -> (x, z, -y). On a character whose
// rest frames differ, joint j matched by name gets the model-space rotation D_j·F_j, with D_j
// the BVH's accumulated rotation and F_j the character's rest world rotation; unmatched nodes
// keep their rest local rotation. Translation channels are not applied (the characters' roots
// rarely sit where a pose file's root does).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/character.h"
#include "spherig/clip.h"
#include "spherig/result.h"

namespace spherig {

struct BvhJoint {
  std::string name;          // "" for an End Site
  int32_t parent = -1;       // index into BvhFile::joints, < own index
  glm::vec3 offset{0.0f};
  std::vector<std::string> channels;  // e.g. "Xposition", "Zrotation"
  uint32_t first_channel = 0;         // column of channels[0] in a frame row
};

struct BvhFile {
  std::vector<BvhJoint> joints;  // in file order (parents first)
  uint32_t frame_count = 0;
  float frame_time = 0.0f;       // seconds
  uint32_t channel_count = 0;    // values per frame
  std::vector<float> values;     // frame-major, frame_count × channel_count
};

// Parses a BVH file. Errors name the file and line: unreadable file, unexpected token, a
// channel name not X/Y/Z position/rotation, a frame with the wrong number of values, a
// non-finite number, frame count 0.
Result<BvhFile> read_bvh(const std::string& path);

// The BVH's frames as a clip of `character` (one rotation channel per matched node, LINEAR,
// keys at i·frame_time). `matched` receives the number of BVH joints whose name is a node
// name. Errors: no joint name matches.
Result<Clip> bvh_clip(const BvhFile& bvh, const Character& character, const std::string& name, uint32_t* matched = nullptr);

}  // namespace spherig
