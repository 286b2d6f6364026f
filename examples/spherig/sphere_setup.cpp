#include "sphere_setup.h"

#include <algorithm>

#include "spherig/character_fit.h"
#include "spherig/character_rig.h"
#include "spherig/collision_filter.h"
#include "spherig/sphere_file.h"

namespace spherig::cli {

Result<CharacterSpheres> character_spheres(const Character& character, const std::string& spheres_path,
                                           const FitArguments& fit, const std::optional<BindOptions>& rebind) {
  CharacterSpheres s;
  std::vector<uint32_t> triangle_region;
  character_regions(character, s.regions, triangle_region);
  const SphereSet* set = nullptr;
  std::optional<LoadedSpheres> loaded;
  std::optional<CharacterFit> fitted;
  if (!spheres_path.empty()) {
    auto l = load_spheres(spheres_path, character);
    if (!l) return Error{l.error().message};
    loaded.emplace(std::move(l).value());
    std::vector<uint32_t> file_regions;
    for (const FittedSphere& fs : loaded->file.set.spheres) file_regions.push_back(fs.region);
    auto mapped = map_sphere_regions(file_regions, loaded->file.region_names, s.regions);
    if (!mapped) return Error{spheres_path + ": " + mapped.error().message + " (" + character.source_path + ")"};
    s.sphere_region = std::move(mapped).value();
    s.binding = std::move(loaded->binding);
    s.sphere_joint = std::move(loaded->sphere_joint);
    set = &loaded->file.set;
  } else {
    auto options = parse_fit_arguments(fit);
    if (!options) return Error{options.error().message};
    auto f = fit_character(character, options.value());
    if (!f) return Error{character.source_path + ": " + f.error().message};
    fitted.emplace(std::move(f).value());
    s.sphere_joint = fitted->sphere_joint;
    for (const FittedSphere& fs : fitted->body.set.spheres) s.sphere_region.push_back(fs.region);
    set = &fitted->body.set;
  }
  if (fitted || rebind) {
    auto b = bind_spheres(character.bind_mesh, *set, rebind.value_or(BindOptions{}));
    if (!b) return Error{(spheres_path.empty() ? character.source_path : spheres_path) + ": " + b.error().message};
    s.binding = std::move(b).value();
  }
  return s;
}

Status add_self_collider(const Character& character, CharacterSpheres& s, SurfaceOffset offsets) {
  std::vector<int32_t> parents;
  for (const Region& r : s.regions.regions) parents.push_back(r.parent);
  auto filter = CollisionFilter::create(parents);
  if (!filter) return Error{character.source_path + ": regions: " + filter.error().message};
  auto collider = SphereCollider::create(s.sphere_region, s.sphere_joint, std::move(filter).value());
  if (!collider) return Error{collider.error().message};
  s.collider = std::move(collider).value();
  auto o = rig_contact_offsets(character, s.binding, s.sphere_joint, s.sphere_region, offsets);
  if (!o) return Error{character.source_path + ": contact offsets: " + o.error().message};
  if (offsets != SurfaceOffset::kDirection) return s.collider.set_offsets(o.value());
  // Direction offsets turn with the first skin slot of each sphere's joint, as in the rig.
  std::vector<uint32_t> slots;
  for (uint32_t node : s.sphere_joint) {
    const std::optional<uint32_t> slot = first_slot(character, node);
    if (!slot) return Error{"joint node " + std::to_string(node) + " is not a skinning joint"};
    slots.push_back(*slot);
  }
  return s.collider.set_direction_offsets(o.value(), kContactOffsetGrid, slots);
}

Result<SurfaceOffset> parse_offsets(const std::string& value) {
  if (value == "none") return SurfaceOffset::kNone;
  if (value == "mean") return SurfaceOffset::kMean;
  if (value == "p90") return SurfaceOffset::kP90;
  if (value == "max") return SurfaceOffset::kMax;
  if (value == "direction") return SurfaceOffset::kDirection;
  return Error{"--offsets " + value + ": expected none, mean, p90, max or direction"};
}

void add_offsets_option(CLI::App& cmd, std::string& value) {
  cmd.add_option("--offsets", value,
                 "per-sphere contact offsets from the rest fit (self_collision.h): none (plain overlap), mean, p90, max or direction")
      ->capture_default_str();
}

Status contact_flags(CharacterSpheres& s, std::span<const Sphere> spheres, std::span<const glm::mat4> skinning,
                     std::vector<Contact>& scratch, std::vector<RegionPairContact>& summary, std::span<uint8_t> flags) {
  scratch.resize(s.collider.contact_bound());
  summary.resize(s.collider.region_pair_bound());
  ContactQuery query;
  query.frames = skinning;
  auto counts = s.collider.collide_self(spheres, query, scratch, summary);
  if (!counts) return Error{counts.error().message};
  std::fill(flags.begin(), flags.end(), uint8_t(0));
  for (uint32_t i = 0; i < counts.value().contacts; ++i) flags[scratch[i].a] = flags[scratch[i].b] = 1;
  return {};
}

}  // namespace spherig::cli
