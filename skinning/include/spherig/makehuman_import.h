// MakeHuman import (issue 10): the hm08 base mesh (base.obj), a rig whose joint positions are
// defined by mesh vertices, and its skin weights, turned into a Character.
//
// Two rig formats are read, told apart by their keys:
//  * classic MakeHuman .mhskel (JSON: "bones" {name: {head, tail, parent, rotation_plane}},
//    "joints" {joint: [vertex ids]}, "planes" {plane: [3 joints]}): a joint sits at the mean of
//    its vertices; a bone's rest frame has Y along head→tail and X towards the normal of its
//    rotation plane (MakeHuman's skeleton convention);
//  * MPFB2 rig.*.json ({bone: {head, tail, parent, roll}} with head/tail given by strategy
//    CUBE (mean of the vertices of the OBJ group "joint-..."), VERTEX or MEAN): the frames
//    follow Blender's bone convention (Y along the bone, rolled by `roll`), the rig being
//    authored in Blender's Z-up space and mapped to the OBJ's Y-up space here.
// Weights (.mhw or MPFB2 weights.*.json, both {"weights": {bone: [[vertex, weight], ...]}}) are
// pruned to the 4 largest per vertex and renormalised; a vertex without weights goes to the
// root bone. Only the OBJ group "body" is kept (helper and joint-cube groups are dropped; the
// joint cubes still locate the joints), quads split into two triangles, vertices renumbered in
// file order. Units stay those of the file (hm08: decimetres) unless `scale` says otherwise.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/vec3.hpp>

#include "spherig/character.h"
#include "spherig/result.h"

namespace spherig {

// The OBJ as MakeHuman uses it: every vertex of the file, and the faces of each group.
struct MakeHumanObj {
  std::string path;
  std::vector<glm::vec3> positions;  // all "v" lines, in file order
  struct Group {
    std::string name;
    std::vector<std::vector<uint32_t>> faces;  // 0-based vertex ids, 3 or more per face
  };
  std::vector<Group> groups;  // in file order; faces before any "g" line go to group ""
  const Group* find(const std::string& name) const;
};

// One bone of a rig, in the OBJ's space and units.
struct RigBone {
  std::string name;
  int32_t parent = -1;       // index into MakeHumanRig::bones, < own index; -1 for a root
  glm::dvec3 head{0.0};
  glm::dvec3 tail{0.0};
  glm::dmat3 frame{1.0};     // rest orientation: columns are the bone's X, Y (along the bone), Z
};

struct MakeHumanRig {
  std::string path;
  std::string format;          // "mhskel" or "mpfb2"
  std::vector<RigBone> bones;  // parent-before-child
};

// Per bone name, its (vertex, weight) pairs, as stored.
struct MakeHumanWeights {
  std::string path;
  std::vector<std::pair<std::string, std::vector<std::pair<uint32_t, float>>>> bones;
};

// Reads a Wavefront OBJ (v, f, g lines; vt/vn/usemtl/s/o and comments ignored; negative face
// indices resolved). Errors name the file and line: unreadable file, a malformed number, a
// face with fewer than 3 vertices or an index out of range.
Result<MakeHumanObj> read_makehuman_obj(const std::string& path);

// Reads a .mhskel or MPFB2 rig file and places its joints on `obj`. Errors name the file and
// the JSON key: not JSON, neither format, a missing or unknown parent (or a cycle), a joint
// vertex out of range, an unknown joint/plane/cube group, a zero-length bone.
Result<MakeHumanRig> read_makehuman_rig(const std::string& path, const MakeHumanObj& obj);

// Reads a .mhw or MPFB2 weights file. Errors name the file and the key: not JSON, no
// "weights" object, an entry that is not [vertex >= 0, finite weight >= 0].
Result<MakeHumanWeights> read_makehuman_weights(const std::string& path);

struct MakeHumanImportOptions {
  std::string body_group = "body";  // the OBJ group kept as the skin
  float scale = 1.0f;               // multiplies every position (0.1: hm08 decimetres to metres)
};

// Builds the Character: bind mesh (the body group, area-weighted vertex normals), one node and
// one skin slot per bone (rest TRS from the bone frames, inverse bind = inverse rest world
// matrix), 4 influences per vertex. Errors: no such body group, a weights bone that is not in
// the rig, a weights vertex out of range of the OBJ, more than 65535 bones, scale <= 0.
Result<Character> build_makehuman_character(const MakeHumanObj& obj, const MakeHumanRig& rig,
                                            const MakeHumanWeights& weights,
                                            const MakeHumanImportOptions& options = {});

// read_makehuman_obj + read_makehuman_rig + read_makehuman_weights + build_makehuman_character.
Result<Character> import_makehuman(const std::string& obj_path, const std::string& rig_path,
                                   const std::string& weights_path,
                                   const MakeHumanImportOptions& options = {});

}  // namespace spherig
