// Fitting a whole body in the rest pose (DESIGN.md §1–2): every region is traversed by a disk
// of rays along its own axis, each level's contact points are split into arcs and bounded by
// spheres (M1, M2 or M1-A), levels are kept by penetration depth; then level spheres that
// stick out are trimmed, the gaps are closed and the sphere budget is honoured.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "spherig/mesh.h"
#include "spherig/region_axis.h"
#include "spherig/result.h"
#include "spherig/sphere_set.h"

namespace spherig {

// The total sphere budget when none is asked for: the fit goals (docs/fitting.md) are set at it.
inline constexpr uint32_t kDefaultMaxSpheres = 128;
// BodyFitOptions::max_spheres meaning "the default budget": kDefaultMaxSpheres, or one sphere per
// region when a character has more regions than that (an asked-for budget below the number of
// regions is an error; the default never is).
inline constexpr uint32_t kDefaultBudget = UINT32_MAX;

// How one region is traversed.
struct RegionFitSpec {
  uint32_t label = 0;        // region label in the per-triangle labels
  RegionAxis axis;           // traversal axis, e.g. principal_axis()
  uint32_t per_level = 1;    // p: arcs (spheres) per level; must divide the ray count
  uint32_t max_spheres = 0;  // budget of this region; 0 = none
};

struct BodyFitOptions {
  uint32_t rays = 80;               // N_r per disk, >= 3
  float delta = 0.0f;               // level step δ (model units); 0 = default_delta per region
  FitMethod method = FitMethod::kM2;
  float pd = 0.3f;                  // penetration depth in [0, 1)
  bool gap_fill = true;             // close gaps after the paper's levels
  float max_overhang = 0.01f;       // trim level spheres sticking out further (fraction of D); 0 = off
  float coverage_epsilon = 0.005f;  // as a fraction of the bounding-box diagonal D
  float coverage_target = 0.997f;   // share of gap samples the gap pass aims to cover
  uint32_t max_spheres = kDefaultBudget;  // total budget; 0 = none; see kDefaultBudget
  uint32_t gap_samples = 50000;     // the gap pass's own surface samples
  uint64_t gap_seed = 3;            // their seed (not METRICS.md's 1, so figures stay honest)
  uint32_t min_arc_hits = 3;        // an arc with fewer hits gets no sphere at that level
  // Gap candidates per medial ball: its radius plus each of these (fractions of D); a ball
  // allowed to stick out a little covers a much wider patch of a flat or convex surface.
  std::vector<float> gap_inflation = {0.0f, 0.005f, 0.01f};
  float outside_weight = 0.6f;      // coverage share a gap sphere must win per outside-volume share it adds
  uint32_t gap_shifts = 1;          // extra candidates from seeds moved to the middle of their patch
  uint32_t refill_rounds = 8;       // within a budget: drop the weakest spheres and cover again (0 = off)
  // Within a budget that stops the gap pass short: pattern search on every sphere's centre and
  // radius (polish_spheres), outside volume priced at this weight (as outside_weight); 0 = off.
  float polish_weight = 0.4f;
  uint32_t polish_sweeps = 2;       // passes of that search over the whole set
  // Within a budget that stops the gap pass short, after polish: joint descent on every sphere
  // (descend_union), steps tried (0 = off), outside volume priced at this weight (as outside_weight);
  // not with posed_positions (its level-sphere moves are not priced on the poses).
  uint32_t descent_steps = 32;
  float descent_weight = 0.16f;
  bool tighten = true;              // at the end, shrink radii as far as coverage and defining points allow
  // Posed copies of the mesh's positions (the same triangles: e.g. skinned frames of the
  // character's clips, filled by skinning/pose_aware_fit), with gap_fill: level spheres and
  // spares that, bound and refitted on a copy, stick out of it by more than posed_overhang
  // (fraction of D) shrink first (trim_posed_overhang); gap candidates are shrunk or dropped until,
  // following their touched triangle, none does (GapFillOptions::posed), and polish keeps gap
  // spheres so (PolishOptions::posed). Empty or 0 = off: the rest-pose fit, bit for bit.
  std::vector<std::vector<glm::vec3>> posed_positions;
  float posed_overhang = 0.0f;
  // Called with the share of the fit done, in [0, 1], rising, from the calling thread (e.g. a
  // progress bar); empty = none. It must not touch the fit's inputs.
  std::function<void(double)> progress;
  uint32_t build_threads = 1;       // threads for the ray caster's BVH build; results do not depend on it
};

// What the traversal of one region did.
struct RegionFitReport {
  uint32_t label = 0;
  float delta = 0.0f;
  uint32_t levels = 0;        // levels cast
  uint32_t kept_levels = 0;   // levels whose spheres were kept
  uint32_t rays = 0;          // rays cast
  uint32_t misses = 0;        // rays that hit nothing (holes, open ends, region borders)
  uint32_t spheres = 0;       // spheres in the final set (levels and gap spheres)
  std::vector<glm::vec3> centreline;
};

struct BodyFit {
  SphereSet set;
  std::vector<RegionFitReport> regions;  // in the order of the specs
  float diagonal = 0.0f;                 // D of the mesh's bounding box
  uint32_t max_spheres = 0;              // the total budget applied (total_budget); 0 = none
  uint32_t level_spheres = 0;            // spheres from the paper's levels
  uint32_t gap_spheres = 0;              // added by the gap pass
  uint32_t removed_for_budget = 0;
  uint32_t refill_rounds = 0;            // refill rounds that raised coverage (and were kept)
  uint32_t polished = 0;                 // spheres moved by polish_spheres
  uint32_t descended = 0;                // spheres moved by descend_union
  uint32_t tightened = 0;                // spheres shrunk by tighten_radii
  uint32_t trimmed = 0;                  // level spheres shrunk for overhang (at rest, then posed: some twice)
  uint32_t dropped = 0;                  // level spheres removed by trimming
  double sample_coverage_levels = 0.0;   // gap-sample coverage after the levels
  double sample_coverage_final = 0.0;    // and at the end
};

// The total budget fit_body applies for `regions` regions: options.max_spheres, with
// kDefaultBudget resolved to max(kDefaultMaxSpheres, regions).
uint32_t total_budget(const BodyFitOptions& options, size_t regions);

// Checks options and specs (ray count, p dividing it, PD range, δ, budgets: the total must
// allow one sphere per region, coverage and gap-sample settings; NaN/Inf refused). The message
// names the parameter. A δ so small that a region would need more than 2^22 rays is refused
// by fit_body ("raise delta") before any ray of that region is cast.
Status validate_body_fit(std::span<const RegionFitSpec> regions, const BodyFitOptions& options);

// Fits `mesh` (one label per triangle). Regions without triangles get no sphere. Output order:
// by spec order, then level, then arc; gap spheres follow the level spheres of their region.
// Deterministic. Errors: invalid options, labels of the wrong size, a non-finite mesh.
Result<BodyFit> fit_body(const TriangleMesh& mesh, std::span<const uint32_t> labels,
                         std::span<const RegionFitSpec> regions, const BodyFitOptions& options);

}  // namespace spherig
