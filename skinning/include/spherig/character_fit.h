// Fitting a loaded character in its bind pose: regions from the skeleton, a traversal axis per
// region, the body fit of lib/body_fit.h, and the joint each sphere follows.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "spherig/body_fit.h"
#include "spherig/character.h"
#include "spherig/regions.h"
#include "spherig/result.h"

namespace spherig {

struct CharacterFitOptions {
  BodyFitOptions body;
  uint32_t torso_per_level = 2;  // p for the torso
  uint32_t limb_per_level = 1;   // p for every other region
  // Per-region sphere budgets by region name ("torso", "left_hand", ...).
  std::vector<std::pair<std::string, uint32_t>> region_budgets;
};

struct CharacterFit {
  RegionMap regions;
  std::vector<uint32_t> triangle_region;  // region of each bind-mesh triangle
  std::vector<RegionFitSpec> specs;       // one per region, label = region index
  BodyFit body;
  std::vector<uint32_t> sphere_joint;     // skeleton node each sphere follows (dominant weight)
};

// Regions and their triangle labels for `character` (what `spherig regions` prints).
void character_regions(const Character& character, RegionMap& regions, std::vector<uint32_t>& triangle_region);

// Regions, triangle labels and one traversal spec per region with triangles (budgets applied),
// without fitting: CharacterFit::body stays empty. Errors: an unknown region name in the budgets.
Result<CharacterFit> plan_character_fit(const Character& character, const CharacterFitOptions& options);

// Fits `character` in its bind pose (bind_mesh, see character.h). Errors: invalid options,
// an unknown region name in the budgets, and whatever fit_body reports.
Result<CharacterFit> fit_character(const Character& character, const CharacterFitOptions& options);

}  // namespace spherig
