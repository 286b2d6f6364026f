// Sphere files: the JSON that `spherig fit` writes (spheres, their defining contacts, regions,
// joints; format in docs/refit.md) and the compact binary binding (.sphb, sphere_binding.h)
// named by it. The runtime loads both through load_spheres. nlohmann stays in sphere_file.cpp.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "spherig/character.h"
#include "spherig/character_fit.h"
#include "spherig/result.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_set.h"

namespace spherig {

inline constexpr int kSphereFileVersion = 1;

// The part of a sphere file the runtime needs (spherig fit adds parameters, region reports and
// metrics beside it; readers ignore members they do not know).
struct SphereFile {
  std::string source;            // the glTF file the spheres were fitted to, as given to spherig fit
  float diagonal = 0.0f;         // D of the bind mesh (model units)
  uint32_t mesh_vertices = 0;    // bind-mesh vertex and triangle counts; 0 = not recorded
  uint32_t mesh_triangles = 0;
  SphereSet set;                 // FittedSphere::region indexes region_names
  std::vector<std::string> region_names;
  std::vector<std::string> sphere_joints;  // per sphere: the skeleton node it follows (rigid mode)
  std::string binding_file;      // the .sphb, relative to the JSON's directory; empty = none
};

// The file's content for a fit of `character` (binding_file left empty).
SphereFile sphere_file_from_fit(const Character& character, const CharacterFit& fit, const std::string& source);

// The JSON document of `file` (members: version, generator, source, pose, space, diagonal, mesh,
// spheres[], binding), floats written so that parse_sphere_file gets the same bits back.
std::string sphere_file_json(const SphereFile& file);

// Parses a sphere file; `name` prefixes every message ("spheres.json: spheres[3].contacts[2]:
// ..."). Rejects invalid JSON, a missing or mistyped member, another version, non-finite or
// negative values, an unknown method, a level/method mismatch, a sphere without contacts.
Result<SphereFile> parse_sphere_file(std::string_view text, const std::string& name);

// Reads and parses `path`.
Result<SphereFile> read_sphere_file(const std::string& path);

// Spheres, binding and rigid joints ready for CharacterRefit::create.
struct LoadedSpheres {
  SphereFile file;
  SphereBinding binding;
  std::vector<uint32_t> sphere_joint;  // skeleton node per sphere
};

// Reads `path`, checks it against `character` (mesh counts, contact triangles, joint names),
// then loads the binding it names (deserialize_binding; its rest spheres must equal the file's
// bit for bit) or, when it names none, binds the file's spheres to the bind mesh.
Result<LoadedSpheres> load_spheres(const std::string& path, const Character& character);

}  // namespace spherig
