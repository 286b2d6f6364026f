// Building a SphereRig (sphere_rig.h) from a loaded glTF character: from a fresh fit, from
// spherig fit's sphere file, or from parts. The offline half of the runtime path: this needs
// the character (gltf_loader.h); the rig it makes does not.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "spherig/character.h"
#include "spherig/character_fit.h"
#include "spherig/regions.h"
#include "spherig/result.h"
#include "spherig/self_collision.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_rig.h"

namespace spherig {

// The rig of `binding` on `character`: the skin of its bound vertices, every skin slot as a
// joint (named after its skeleton node), the region tree of `regions`, per sphere its region
// (an index into regions.regions) and its joint (the first slot of skeleton node
// sphere_joint[k]). diagonal = D of the bind mesh; contact_offsets from rig_contact_offsets
// (kDirection, grid kContactOffsetGrid). `regions` must be character_regions(character) (what fit_character and
// load_spheres use). Errors: an invalid binding or a bound vertex out of range, size
// mismatches, a region out of range or other regions, a node that no slot uses, those of
// rig_contact_offsets.
Result<SphereRig> make_sphere_rig(const Character& character, const SphereBinding& binding,
                                  std::span<const uint32_t> sphere_joint, std::span<const uint32_t> sphere_region,
                                  const RegionMap& regions);

// Per-sphere contact offsets (model units, sphere order) of `binding` on `character`:
// SelfCollision::calibrate (self_collision.h, default SelfCollisionOptions) on the spheres of
// the closed-form refit at the rest pose; kDirection: kContactOffsetGrid² per sphere, in the
// frame of the skinning matrix of the first skin slot of its joint (the rig's sphere_joints).
// sphere_joint are skeleton nodes, sphere_region index character_regions(character). kNone
// gives zeros. Errors: those of SelfCollision::create, CharacterRefit::create and calibrate.
Result<std::vector<float>> rig_contact_offsets(const Character& character, const SphereBinding& binding,
                                               std::span<const uint32_t> sphere_joint,
                                               std::span<const uint32_t> sphere_region,
                                               SurfaceOffset method = SurfaceOffset::kDirection);

// Fits `character` (fit_character), binds the spheres and makes their rig.
Result<SphereRig> fit_sphere_rig(const Character& character, const CharacterFitOptions& options = {});

// The rig of a sphere file written by spherig fit (load_spheres: its binding, joints and region
// names, checked against `character`). Errors name the file.
Result<SphereRig> load_sphere_rig(const std::string& spheres_path, const Character& character);

}  // namespace spherig
