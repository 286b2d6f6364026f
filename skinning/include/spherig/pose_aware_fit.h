// Pose-aware choice of a character's fit (beyond the paper; docs/refit.md "Session 7"). The fit
// stays in the bind pose, but when the character has clips a few candidate settings of the
// torso (spheres per level p, and rays per disk, which are every region's) are each fitted, bound with the default
// binding, refitted closed-form on frames sampled evenly over every clip and measured there
// (METRICS.md coverage(0.5 %) and Hausdorff, fewer surface samples); the candidate that meets
// most of issue 5's play goals on those frames (worst coverage >= 99 % and >= rest - 0.5, worst
// Hausdorff <= 1.5 x rest), then (short of both) has the lowest worst Hausdorff over rest, wins;
// ties keep the earlier candidate, so a default fit that meets every goal stays. Candidates
// that miss issue 4's rest goals (coverage(0.5 %) >= 99.5 %, Hausdorff <= 2.5 % D) lose to any
// that meets them. Each candidate is also fitted against the sampled frames' posed meshes
// (posed_overhangs): its gap and level spheres are shrunk where, moved as the runtime will move
// them, they would stick out of those meshes (docs/refit.md "Session 8"). Deterministic (every
// step is); costs one fit and a few measured frames per candidate.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "spherig/character.h"
#include "spherig/character_fit.h"
#include "spherig/result.h"

namespace spherig {

struct PoseAwareFitOptions {
  // (torso spheres per level, rays per disk of every region); p must divide the rays, and a
  // candidate whose rays the limbs' p does not divide is skipped. The first is the default
  // fit's, so a tie keeps it.
  std::vector<std::pair<uint32_t, uint32_t>> torso_candidates = {{2, 80}, {3, 81}, {4, 80}, {5, 80}};
  uint32_t frames_per_clip = 16;    // sampled evenly over each clip, both ends included (>= 2; 1 on a one-pose clip)
  uint32_t surface_samples = 20000;  // per measured frame (METRICS.md uses 100,000 for reports)
  // Each torso candidate is fitted once per entry, in this order: 0 = in the bind pose only,
  // else against the sampled frames' posed meshes (sampled_poses), no gap or level sphere meant
  // to stick out of them by more than this (fraction of D; BodyFitOptions::posed_overhang). The
  // unpriced fits come first, so a tie keeps them (the humanoid's default, the Fox's rest
  // goals); 1.45 % of D gives CesiumMan its play goals (docs/refit.md "Session 8").
  std::vector<float> posed_overhangs = {0.0f, 0.0145f};
};

// One candidate's figures on the sampled frames (coverage in %, Hausdorff in % of D).
struct PoseAwareCandidate {
  uint32_t torso_per_level = 0, rays = 0;
  float posed_overhang = 0;  // the entry of posed_overhangs it was fitted with
  double rest_coverage = 0, rest_hausdorff = 0;    // the rest spheres on the bind mesh
  double worst_coverage = 0, worst_hausdorff = 0;  // over the sampled frames
  bool rest_goals = false;  // coverage >= 99.5 % and Hausdorff <= 2.5 % D at rest
  uint32_t play_goals = 0;  // 0..2: the coverage goal, the Hausdorff goal
};

struct PoseAwareFit {
  CharacterFit fit;                           // the chosen candidate's
  // In the options' order (posed_overhangs outer, torso_candidates inner), skipped ones left out
  // (empty: no clips).
  std::vector<PoseAwareCandidate> candidates;
  uint32_t chosen = 0;
};

// The bind mesh's positions skinned at frames_per_clip frames spread evenly over each clip (both
// ends included; one frame for a clip of duration 0, a single pose), clip by clip: the frames the candidates are measured on and, with a
// posed_overhangs entry, priced on (BodyFitOptions::posed_positions). Empty for frames_per_clip < 2.
std::vector<std::vector<glm::vec3>> sampled_poses(const Character& character, uint32_t frames_per_clip);

// Fits `character` once per candidate (options otherwise as given) and keeps the best (above).
// Without clips: fit_character(character, options), no candidates. Errors: no candidate,
// frames_per_clip < 2, surface_samples 0, and whatever fit_character or the metrics report.
Result<PoseAwareFit> fit_character_in_poses(const Character& character, const CharacterFitOptions& options,
                                            const PoseAwareFitOptions& pose_options = {});

}  // namespace spherig
