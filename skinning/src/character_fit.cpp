// Character → regions → axes → body fit (DESIGN.md §2), in the bind pose.
#include "spherig/character_fit.h"

#include <algorithm>

#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

namespace spherig {
namespace {

// Bind-space position of each skeleton node that is a skin joint (the inverse of its inverse
// bind matrix); other nodes stay unset.
std::vector<std::pair<bool, glm::vec3>> bind_joint_positions(const Character& character) {
  std::vector<std::pair<bool, glm::vec3>> pos(character.skeleton.nodes.size(), {false, glm::vec3(0.0f)});
  for (const SkinSlot& slot : character.slots)
    if (!pos[slot.node].first) pos[slot.node] = {true, glm::vec3(glm::inverse(slot.inverse_bind)[3])};
  return pos;
}

}  // namespace

void character_regions(const Character& character, RegionMap& regions, std::vector<uint32_t>& triangle_region) {
  std::vector<std::string> names;
  std::vector<int32_t> parents;
  for (const SkeletonNode& n : character.skeleton.nodes) {
    names.push_back(n.name);
    parents.push_back(n.parent);
  }
  regions = classify_joints(names, parents);
  std::vector<uint32_t> slot_node;
  for (const SkinSlot& s : character.slots) slot_node.push_back(s.node);
  triangle_region = label_triangles(character.bind_mesh.triangles, character.influences_per_vertex, character.joints,
                                    character.weights, slot_node, regions);
}

Result<CharacterFit> plan_character_fit(const Character& character, const CharacterFitOptions& options) {
  CharacterFit out;
  character_regions(character, out.regions, out.triangle_region);
  const auto joint_pos = bind_joint_positions(character);
  const TriangleMesh& mesh = character.bind_mesh;

  std::vector<std::vector<uint32_t>> region_tris(out.regions.regions.size());
  for (uint32_t t = 0; t < out.triangle_region.size(); ++t) region_tris[out.triangle_region[t]].push_back(t);
  for (uint32_t r = 0; r < out.regions.regions.size(); ++r) {
    const Region& region = out.regions.regions[r];
    RegionFitSpec spec;
    spec.label = r;
    spec.per_level = region.part == BodyPart::kTorso ? options.torso_per_level : options.limb_per_level;
    // Traversal starts at the end nearest the region's first joint when it has a position.
    glm::vec3 hint(0.0f);
    const auto [known, p] = joint_pos[region.first_joint];
    if (known) hint = p;
    spec.axis = principal_axis(mesh, region_tris[r], hint);
    if (!known) spec.axis = principal_axis(mesh, region_tris[r], spec.axis.origin - spec.axis.direction);
    out.specs.push_back(spec);
  }
  // (Not a structured binding: clang 14, the fuzz build's compiler, cannot capture one.)
  for (const auto& entry : options.region_budgets) {
    const std::string& name = entry.first;
    auto it = std::find_if(out.regions.regions.begin(), out.regions.regions.end(),
                           [&](const Region& r) { return r.name == name; });
    if (it == out.regions.regions.end()) return Error{"max-spheres: no region named '" + name + "'"};
    out.specs[size_t(it - out.regions.regions.begin())].max_spheres = entry.second;
  }
  // Regions without triangles need no sphere and count against no budget.
  std::vector<RegionFitSpec> used;
  for (const RegionFitSpec& s : out.specs)
    if (!region_tris[s.label].empty()) used.push_back(s);
  out.specs = std::move(used);
  return out;
}

Result<CharacterFit> fit_character(const Character& character, const CharacterFitOptions& options) {
  auto planned = plan_character_fit(character, options);
  if (!planned) return planned.error();
  CharacterFit out = std::move(planned).value();
  const TriangleMesh& mesh = character.bind_mesh;
  auto body = fit_body(mesh, out.triangle_region, out.specs, options.body);
  if (!body) return body.error();
  out.body = std::move(body).value();

  // Each sphere follows the joint of its region with the most skin weight over its defining
  // points (its region was chosen by the same weights, summed per region).
  const uint32_t k = character.influences_per_vertex;
  std::vector<float> score(character.skeleton.nodes.size());
  for (size_t s = 0; s < out.body.set.spheres.size(); ++s) {
    std::fill(score.begin(), score.end(), 0.0f);
    for (const SurfaceSample& c : out.body.set.contacts_of(s)) {
      const glm::uvec3 tri = mesh.triangles[c.triangle];
      const float bary[3] = {1.0f - c.barycentric.x - c.barycentric.y, c.barycentric.x, c.barycentric.y};
      for (int corner = 0; corner < 3; ++corner)
        for (uint32_t i = 0; i < k; ++i) {
          const size_t at = size_t(tri[corner]) * k + i;
          score[character.slots[character.joints[at]].node] += bary[corner] * character.weights[at];
        }
    }
    const uint32_t region = out.body.set.spheres[s].region;
    for (size_t j = 0; j < score.size(); ++j)
      if (out.regions.joint_region[j] != region) score[j] = -1.0f;
    out.sphere_joint.push_back(uint32_t(std::max_element(score.begin(), score.end()) - score.begin()));
  }
  return out;
}

}  // namespace spherig
