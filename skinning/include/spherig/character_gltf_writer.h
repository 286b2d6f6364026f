// Writing a Character as a binary glTF 2.0 file (.glb): one mesh with one triangle primitive
// (POSITION, NORMAL when present, JOINTS_0/WEIGHTS_0 or also _1 for 8 influences), every
// skeleton node as a TRS node, one skin over the slots with their inverse binds, and one
// animation per clip (channels and interpolation as stored). For characters built in memory
// (MakeHuman import, authored clips); a loaded file's materials and textures are not carried.
// tinygltf stays in character_gltf_writer.cpp.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "spherig/character.h"
#include "spherig/result.h"

namespace spherig {

// Written to an animation's extras: the time (seconds, on the clip's axis) at which two named
// groups of regions touch, e.g. {"clap", 1.3, {"left_hand"}, {"right_hand"}}.
struct ClipContactNote {
  std::string clip;
  float time = 0.0f;
  std::vector<std::string> regions_a;
  std::vector<std::string> regions_b;
};

// Writes `character` to `path` (through a temporary file and a rename). Errors: no vertices or
// triangles, more than 65535 slots, joints/weights arrays of the wrong size, a slot or channel
// naming a node out of range, a clip without keys, a write failure (naming the path).
Status write_character_glb(const Character& character, std::span<const ClipContactNote> notes, const std::string& path);

}  // namespace spherig
