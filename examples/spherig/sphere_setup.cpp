#include "sphere_setup.h"

#include <algorithm>

#include "spherig/character_fit.h"
#include "spherig/character_rig.h"
#include "spherig/collision_filter.h"
#include "spherig/sphere_file.h"

namespace spherig::cli {

Result<CharacterSpheres> character_spheres(const Character& character, const std::string& spheres_path,
                                           const FitArguments& fit, SurfaceOffset offsets) {
  CharacterSpheres s;
  std::vector<uint32_t> triangle_region;
  character_regions(character, s.regions, triangle_region);
  if (!spheres_path.empty()) {
    auto loaded = load_spheres(spheres_path, character);
    if (!loaded) return Error{loaded.error().message};
    for (const FittedSphere& fs : loaded.value().file.set.spheres) {
      const std::string& name = loaded.value().file.region_names.at(fs.region);
      const auto it = std::find_if(s.regions.regions.begin(), s.regions.regions.end(),
                                   [&](const Region& r) { return r.name == name; });
      if (it == s.regions.regions.end())
        return Error{spheres_path + ": region " + name + " is not a region of " + character.source_path};
      s.sphere_region.push_back(uint32_t(it - s.regions.regions.begin()));
    }
    s.binding = std::move(loaded.value().binding);
    s.sphere_joint = std::move(loaded.value().sphere_joint);
  } else {
    auto options = parse_fit_arguments(fit);
    if (!options) return Error{options.error().message};
    auto fitted = fit_character(character, options.value());
    if (!fitted) return Error{character.source_path + ": " + fitted.error().message};
    auto b = bind_spheres(character.bind_mesh, fitted.value().body.set);
    if (!b) return Error{character.source_path + ": " + b.error().message};
    s.binding = std::move(b).value();
    s.sphere_joint = fitted.value().sphere_joint;
    for (const FittedSphere& fs : fitted.value().body.set.spheres) s.sphere_region.push_back(fs.region);
  }
  std::vector<int32_t> parents;
  for (const Region& r : s.regions.regions) parents.push_back(r.parent);
  auto filter = CollisionFilter::create(parents);
  if (!filter) return Error{character.source_path + ": regions: " + filter.error().message};
  auto collider = SphereCollider::create(s.sphere_region, s.sphere_joint, std::move(filter).value());
  if (!collider) return Error{collider.error().message};
  s.collider = std::move(collider).value();
  auto o = rig_contact_offsets(character, s.binding, s.sphere_joint, s.sphere_region, offsets);
  if (!o) return Error{character.source_path + ": contact offsets: " + o.error().message};
  if (offsets != SurfaceOffset::kDirection) {
    if (Status st = s.collider.set_offsets(o.value()); !st) return Error{st.message()};
    return s;
  }
  // Direction offsets turn with the first skin slot of each sphere's joint, as in the rig.
  std::vector<uint32_t> slots;
  for (uint32_t node : s.sphere_joint) {
    const auto it = std::find_if(character.slots.begin(), character.slots.end(),
                                 [&](const SkinSlot& slot) { return slot.node == node; });
    if (it == character.slots.end()) return Error{"joint node " + std::to_string(node) + " is not a skinning joint"};
    slots.push_back(uint32_t(it - character.slots.begin()));
  }
  if (Status st = s.collider.set_direction_offsets(o.value(), kContactOffsetGrid, slots); !st)
    return Error{st.message()};
  return s;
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
