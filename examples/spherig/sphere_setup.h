// The spheres of a character for the play, picture and export commands: loaded from spherig
// fit's files or fitted now, with each sphere's region (an index into the character's regions)
// and, for the commands that colour contacts, a self-collision query over them with the default
// filter and the rest fit's contact offsets (--offsets none|mean|p90|max|direction, as spherig
// bench; direction by default, as the runtime rig).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fit_options.h"
#include "spherig/character.h"
#include "spherig/regions.h"
#include "spherig/self_collision.h"
#include "spherig/result.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_collider.h"

namespace spherig::cli {

struct CharacterSpheres {
  RegionMap regions;                   // character_regions of the character
  SphereBinding binding;
  std::vector<uint32_t> sphere_joint;  // skeleton node per sphere (rigid mode)
  std::vector<uint32_t> sphere_region; // index into regions.regions per sphere
  SphereCollider collider;             // self contacts (add_self_collider), default filter
};

// Loads `spheres_path` (when not empty; its region names must be regions of the character) or
// fits with `fit`. With `rebind` the spheres are bound with those options (a file's own binding
// is replaced); without, a file keeps its binding and a fit gets the default one. Errors name
// the file or the option.
Result<CharacterSpheres> character_spheres(const Character& character, const std::string& spheres_path,
                                           const FitArguments& fit, const std::optional<BindOptions>& rebind = {});

// Builds `s.collider` (default filter) with the contact offsets `offsets` of its rest spheres
// (rig_contact_offsets, character_rig.h). Errors name the character.
Status add_self_collider(const Character& character, CharacterSpheres& s, SurfaceOffset offsets);

// --offsets VALUE: none, mean, p90, max or direction. Errors name the option.
Result<SurfaceOffset> parse_offsets(const std::string& value);
// Registers --offsets (default: what `value` holds) into `value`.
void add_offsets_option(CLI::App& cmd, std::string& value);

// Per sphere 1 when in self-contact with another sphere this frame (flags.size() == spheres);
// `skinning`: this frame's skinning matrices (CharacterRefit::pose), the frames of direction
// offsets.
Status contact_flags(CharacterSpheres& s, std::span<const Sphere> spheres, std::span<const glm::mat4> skinning,
                     std::vector<Contact>& scratch, std::vector<RegionPairContact>& summary, std::span<uint8_t> flags);

}  // namespace spherig::cli
