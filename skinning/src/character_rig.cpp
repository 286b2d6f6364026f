// A SphereRig from a character: copies the bound vertices' skin and the regions out of the
// loaded glTF data, so the runtime never needs the file again.
#include "spherig/character_rig.h"

#include "spherig/character_refit.h"
#include "spherig/metrics.h"
#include "spherig/self_collision.h"
#include "spherig/sphere_file.h"

namespace spherig {

Result<SphereRig> make_sphere_rig(const Character& character, const SphereBinding& binding,
                                  std::span<const uint32_t> sphere_joint, std::span<const uint32_t> sphere_region,
                                  const RegionMap& regions) {
  if (Status s = validate_binding(binding); !s) return Error{s.message()};
  const uint32_t spheres = binding.sphere_count();
  if (sphere_joint.size() != spheres || sphere_region.size() != spheres)
    return Error{"rig: " + std::to_string(sphere_joint.size()) + " sphere joints and " +
                 std::to_string(sphere_region.size()) + " sphere regions for " + std::to_string(spheres) + " spheres"};
  SphereRig rig;
  rig.binding = binding;
  const uint32_t k = character.influences_per_vertex;
  rig.influences = k;
  for (uint32_t v : binding.vertices) {
    if (v >= character.vertex_count())
      return Error{"rig: bound vertex " + std::to_string(v) + " out of range (" +
                   std::to_string(character.vertex_count()) + " vertices; was it bound to another mesh?)"};
    rig.bind_positions.push_back(character.bind_mesh.positions[v]);
    rig.joints.insert(rig.joints.end(), character.joints.begin() + size_t(v) * k,
                      character.joints.begin() + size_t(v + 1) * k);
    rig.weights.insert(rig.weights.end(), character.weights.begin() + size_t(v) * k,
                       character.weights.begin() + size_t(v + 1) * k);
  }
  for (const SkinSlot& slot : character.slots) {
    rig.joint_names.push_back(character.skeleton.nodes.at(slot.node).name);
    rig.inverse_binds.push_back(slot.inverse_bind);
  }
  for (const Region& r : regions.regions) {
    rig.region_names.push_back(r.name);
    rig.region_parents.push_back(r.parent);
  }
  for (uint32_t s = 0; s < spheres; ++s) {
    if (sphere_region[s] >= regions.regions.size())
      return Error{"rig: spheres[" + std::to_string(s) + "]: region " + std::to_string(sphere_region[s]) +
                   " out of range"};
    rig.sphere_regions.push_back(sphere_region[s]);
    const std::optional<uint32_t> slot = first_slot(character, sphere_joint[s]);
    if (!slot)
      return Error{"rig: spheres[" + std::to_string(s) + "]: joint node " + std::to_string(sphere_joint[s]) +
                   " is not a skinning joint"};
    rig.sphere_joints.push_back(*slot);
  }
  rig.diagonal = bounding_box_diagonal(character.bind_mesh);
  RegionMap own;
  std::vector<uint32_t> triangle_region;
  character_regions(character, own, triangle_region);
  bool same = own.regions.size() == regions.regions.size();
  for (size_t r = 0; same && r < own.regions.size(); ++r)
    same = own.regions[r].name == regions.regions[r].name && own.regions[r].parent == regions.regions[r].parent;
  if (!same) return Error{"rig: the regions are not character_regions of " + character.source_path};
  auto offsets = rig_contact_offsets(character, binding, sphere_joint, sphere_region, SurfaceOffset::kDirection);
  if (!offsets) return Error{"rig: contact offsets: " + offsets.error().message};
  rig.contact_offsets = std::move(offsets).value();
  rig.contact_offset_grid = kContactOffsetGrid;
  if (Status s = validate_rig(rig); !s) return Error{s.message()};
  return rig;
}

Result<std::vector<float>> rig_contact_offsets(const Character& character, const SphereBinding& binding,
                                               std::span<const uint32_t> sphere_joint,
                                               std::span<const uint32_t> sphere_region, SurfaceOffset method) {
  RegionMap regions;
  std::vector<uint32_t> triangle_region;
  character_regions(character, regions, triangle_region);
  auto sc = SelfCollision::create(character, regions, triangle_region, sphere_region, sphere_joint);
  if (!sc) return sc.error();
  // The rest spheres in model space, as the queries see them (bind space may differ).
  auto refit = CharacterRefit::create(character, binding, sphere_joint, CharacterRefitOptions{});
  if (!refit) return refit.error();
  if (Status s = refit.value().update(nullptr, 0.0f); !s) return Error{"rest pose: " + s.message()};
  // Direction offsets turn with the skinning matrix of the sphere's joint: the rig's sphere_joints.
  return sc.value().calibrate(refit.value().spheres(), method, refit.value().pose().skinning,
                              refit.value().sphere_slots());
}

Result<SphereRig> fit_sphere_rig(const Character& character, const CharacterFitOptions& options) {
  auto fit = fit_character(character, options);
  if (!fit) return Error{character.source_path + ": " + fit.error().message};
  auto binding = bind_spheres(character.bind_mesh, fit.value().body.set);
  if (!binding) return Error{character.source_path + ": " + binding.error().message};
  std::vector<uint32_t> regions;
  for (const FittedSphere& s : fit.value().body.set.spheres) regions.push_back(s.region);
  return make_sphere_rig(character, binding.value(), fit.value().sphere_joint, regions, fit.value().regions);
}

Result<SphereRig> load_sphere_rig(const std::string& spheres_path, const Character& character) {
  auto loaded = load_spheres(spheres_path, character);
  if (!loaded) return loaded.error();
  RegionMap regions;
  std::vector<uint32_t> triangle_region;
  character_regions(character, regions, triangle_region);
  std::vector<uint32_t> file_regions;
  for (const FittedSphere& s : loaded.value().file.set.spheres) file_regions.push_back(s.region);
  auto sphere_region = map_sphere_regions(file_regions, loaded.value().file.region_names, regions);
  if (!sphere_region) return Error{spheres_path + ": " + sphere_region.error().message};
  auto rig = make_sphere_rig(character, loaded.value().binding, loaded.value().sphere_joint, sphere_region.value(), regions);
  if (!rig) return Error{spheres_path + ": " + rig.error().message};
  return rig;
}

}  // namespace spherig
