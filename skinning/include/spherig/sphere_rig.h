// SphereRig: everything a game runtime needs to refit and query one character's spheres, with
// no glTF file and no tinygltf (docs/api.md). `spherig fit` writes it as NAME.sphr beside the
// sphere file and the binding; make_sphere_rig (character_rig.h) builds it from a loaded
// character. Immutable once loaded: every RigInstance (rig_instance.h) of the character reads
// the same SphereRig, which must outlive them.
//
// The .sphb binding holds only vertex ids; a runtime also needs the bind-space positions and
// skin influences of those vertices, the joint list the engine's matrices follow (names and
// inverse bind matrices) and the region tree of the collision filter. The rig holds them with
// the binding verbatim.
//
// Joint matrices. A rig joint is a skin slot of the glTF file (character.h): for a character
// with one skin, joint j is the skin's joints[j]. Per frame the engine supplies per joint either
//   - a skinning matrix, world(joint) * inverse_binds[j], bind space to model space, or
//   - a world matrix (the joint node's model-space transform); the rig applies inverse_binds.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "spherig/result.h"
#include "spherig/sphere_binding.h"

namespace spherig {

struct SphereRig {
  SphereBinding binding;  // the spheres' binding (sphere_binding.h), as in the .sphb

  // Skin of the bound vertices, in binding.vertices order (index j = binding slot j).
  uint32_t influences = 4;               // K per vertex: 4 or 8
  std::vector<glm::vec3> bind_positions;  // bind space, model units
  std::vector<uint16_t> joints;          // K per vertex, indices into joint_names
  std::vector<float> weights;            // K per vertex, >= 0, sum 1, descending (unused: 0)

  // Joints: the order of the engine's matrices.
  std::vector<std::string> joint_names;  // skeleton node name of each skin slot
  std::vector<glm::mat4> inverse_binds;  // per joint: model space to the joint's bind space

  // Regions (collision filter tree) and per sphere its region and joint.
  std::vector<std::string> region_names;
  std::vector<int32_t> region_parents;   // parent region, -1 at a root
  std::vector<uint32_t> sphere_regions;  // per sphere, < region_names.size()
  std::vector<uint32_t> sphere_joints;   // per sphere, < joint_names.size(): the joint it follows
                                         // in rigid mode, and the joint id in its contacts
  float diagonal = 0.0f;  // D of the bind mesh (model units, > 0): the unit of relative margins
  // The contact offsets of the rest fit (model units, finite, any sign; empty: none), so that two
  // spheres touch when the surfaces they stand for come within 0.5 % of D. Grid 0: one per
  // sphere (SphereCollider::set_offsets); grid g > 0: g² per sphere, direction offsets in the
  // frame of the sphere's joint's skinning matrix (set_direction_offsets; make_sphere_rig:
  // SelfCollision::calibrate with SurfaceOffset::kDirection). RigInstance applies them unless
  // RigOptions::offsets is false.
  std::vector<float> contact_offsets;
  uint32_t contact_offset_grid = 0;  // <= kMaxOffsetGrid

  uint32_t joint_count() const { return uint32_t(joint_names.size()); }
  uint32_t sphere_count() const { return binding.sphere_count(); }
  uint32_t vertex_count() const { return uint32_t(binding.vertices.size()); }
};

// Checks sizes, ranges and finiteness (what RigInstance relies on): the binding's own checks,
// one bind position and K influences per bound vertex (K 4 or 8), joint ids < joint_count(),
// weights finite and >= 0, one inverse bind per joint (finite), region parents in range and
// acyclic, per-sphere regions and joints in range, diagonal finite and > 0, contact offsets
// empty or one per sphere and bin (grid² bins, 1 for grid 0), finite, grid <= kMaxOffsetGrid.
Status validate_rig(const SphereRig& rig);

// Binary form (.sphr): "SPHR", kRigFormatVersion, the arrays above, the binding as its SPHB
// blob (serialize_binding), little-endian (byte_stream.h), then an FNV-1a 64 checksum of
// everything before. Version 2 added the contact offsets, version 3 their direction grid,
// version 4 carries SPHB format 4 (a frame kind per sphere); an older file is refused with a
// message to re-run spherig fit.
inline constexpr uint32_t kRigFormatVersion = 4;
std::vector<uint8_t> serialize_rig(const SphereRig& rig);
// Reads serialize_rig's output; safe for untrusted bytes. Rejects a wrong magic or version, a
// truncated file or trailing bytes, a checksum mismatch and an invalid rig, saying which.
Result<SphereRig> deserialize_rig(std::span<const uint8_t> bytes);
// Reads and deserialises a .sphr file; messages start with the path.
Result<SphereRig> read_rig_file(const std::string& path);

}  // namespace spherig
