// Building a SphereRig (sphere_rig.h) from a loaded glTF character: from a fresh fit, from
// spherig fit's sphere file, or from parts. The offline half of the runtime path: this needs
// the character (gltf_loader.h); the rig it makes does not.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "spherig/character.h"
#include "spherig/character_fit.h"
#include "spherig/regions.h"
#include "spherig/result.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_rig.h"

namespace spherig {

// The rig of `binding` on `character`: the skin of its bound vertices, every skin slot as a
// joint (named after its skeleton node), the region tree of `regions`, per sphere its region
// (an index into regions.regions) and its joint (the first slot of skeleton node
// sphere_joint[k]). diagonal = D of the bind mesh. Errors: an invalid binding or a bound
// vertex out of range, size mismatches, a region out of range, a node that no slot uses.
Result<SphereRig> make_sphere_rig(const Character& character, const SphereBinding& binding,
                                  std::span<const uint32_t> sphere_joint, std::span<const uint32_t> sphere_region,
                                  const RegionMap& regions);

// Fits `character` (fit_character), binds the spheres and makes their rig.
Result<SphereRig> fit_sphere_rig(const Character& character, const CharacterFitOptions& options = {});

// The rig of a sphere file written by spherig fit (load_spheres: its binding, joints and region
// names, checked against `character`). Errors name the file.
Result<SphereRig> load_sphere_rig(const std::string& spheres_path, const Character& character);

}  // namespace spherig
