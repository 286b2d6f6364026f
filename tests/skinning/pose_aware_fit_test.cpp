// fit_character_in_poses on the humanoid: the candidates' figures against an independent
// measurement (the runtime's CharacterRefit, its packed subset skin, on skinned_mesh), the chosen
// fit equal to a plain fit with its settings, the choice by the documented order, no clips.
#include "spherig/pose_aware_fit.h"

#include <cmath>
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "skinning/humanoid_fixture.h"
#include "spherig/character_refit.h"
#include "spherig/metrics.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"
#include "spherig/surface_sampling.h"

namespace spherig {
namespace {

PoseAwareFitOptions quick() {
  PoseAwareFitOptions o;
  o.torso_candidates = {{2, 80}, {4, 80}};
  o.frames_per_clip = 2;
  o.surface_samples = 3000;
  return o;
}

// Worst coverage(0.5 %) in % and Hausdorff in % of D of `fit` over the frames quick() samples,
// through CharacterRefit.
std::pair<double, double> worst_by_runtime(const Character& character, const CharacterFit& fit,
                                           const PoseAwareFitOptions& o) {
  auto made = CharacterRefit::create(character, fit, {});
  EXPECT_TRUE(made.ok());
  CharacterRefit& refit = made.value();
  const auto samples = sample_surface(character.bind_mesh, o.surface_samples, 1).value();
  MetricsOptions m;
  m.coverage_epsilons = {0.005f};
  m.volume_points = 0;
  double coverage = 100.0, hausdorff = 0.0;
  std::vector<glm::vec3> points(samples.size());
  for (const Clip& clip : character.clips)
    for (uint32_t k = 0; k < o.frames_per_clip; ++k) {
      EXPECT_TRUE(refit.update(&clip, clip.start + clip.duration * float(k) / float(o.frames_per_clip - 1)).ok());
      const TriangleMesh posed = skinned_mesh(character, refit.pose().skinning);
      evaluate_samples(posed.positions, posed.triangles, samples, points);
      const auto r = evaluate_sphere_set(posed, refit.spheres(), fit.body.diagonal, points, m).value();
      coverage = std::min(coverage, 100.0 * r.coverage[0]);
      hausdorff = std::max(hausdorff, r.percent_of_diagonal(r.hausdorff));
    }
  return {coverage, hausdorff};
}

TEST(PoseAwareFit, MeasuresEveryCandidateAndKeepsTheBest) {
  const Character& character = test::humanoid_character();
  ASSERT_FALSE(character.clips.empty());
  const PoseAwareFitOptions o = quick();
  auto got = fit_character_in_poses(character, CharacterFitOptions{}, o);
  ASSERT_TRUE(got.ok()) << got.error().message;
  const PoseAwareFit& p = got.value();
  const size_t torsos = o.torso_candidates.size();
  ASSERT_EQ(p.candidates.size(), torsos * o.posed_overhangs.size());
  ASSERT_LT(p.chosen, p.candidates.size());
  for (size_t i = 0; i < p.candidates.size(); ++i) {
    const PoseAwareCandidate& c = p.candidates[i];
    EXPECT_EQ(c.torso_per_level, o.torso_candidates[i % torsos].first);
    EXPECT_EQ(c.rays, o.torso_candidates[i % torsos].second);
    EXPECT_EQ(c.posed_overhang, o.posed_overhangs[i / torsos]);
    CharacterFitOptions options;
    options.torso_per_level = c.torso_per_level;
    options.body.rays = c.rays;
    // The priced candidates are fitted against the sampled frames' posed meshes.
    if (c.posed_overhang > 0.0f) options.body.posed_positions = sampled_poses(character, o.frames_per_clip);
    options.body.posed_overhang = c.posed_overhang;
    const CharacterFit plain = fit_character(character, options).value();
    const auto [coverage, hausdorff] = worst_by_runtime(character, plain, o);
    // The same frames and samples; the runtime's packed skin rounds like skin_positions.
    EXPECT_NEAR(c.worst_coverage, coverage, 1e-9) << i;
    EXPECT_NEAR(c.worst_hausdorff, hausdorff, 1e-4) << i;
    const uint32_t goals = uint32_t(c.worst_coverage >= 99.0 && c.worst_coverage >= c.rest_coverage - 0.5) +
                           uint32_t(c.worst_hausdorff <= 1.5 * c.rest_hausdorff);
    EXPECT_EQ(c.play_goals, goals) << i;
    EXPECT_EQ(c.rest_goals, c.rest_coverage >= 99.5 && c.rest_hausdorff <= 2.5) << i;
    if (i == p.chosen) {
      ASSERT_EQ(p.fit.body.set.spheres.size(), plain.body.set.spheres.size());
      for (size_t k = 0; k < plain.body.set.spheres.size(); ++k) {
        EXPECT_EQ(std::memcmp(&p.fit.body.set.spheres[k].sphere, &plain.body.set.spheres[k].sphere, sizeof(Sphere)), 0)
            << k;
      }
    }
  }
  // No candidate beats the chosen one: rest goals, then play goals, then (short of both play
  // goals) worst Hausdorff / rest; an earlier candidate as good stays.
  const PoseAwareCandidate& best = p.candidates[p.chosen];
  for (size_t i = 0; i < p.candidates.size(); ++i) {
    const PoseAwareCandidate& c = p.candidates[i];
    if (c.rest_goals != best.rest_goals) {
      EXPECT_TRUE(best.rest_goals);
    } else if (c.play_goals != best.play_goals) {
      EXPECT_GT(best.play_goals, c.play_goals);
    } else if (best.play_goals == 2) {
      EXPECT_LE(p.chosen, i);
    } else {
      EXPECT_LE(best.worst_hausdorff / best.rest_hausdorff, c.worst_hausdorff / c.rest_hausdorff);
    }
  }
}

// The posed meshes are the clips' frames, both ends included (against skinned_mesh of a pose
// sampled independently), and the whole choice gives the same spheres bit for bit on every run.
TEST(PoseAwareFit, SampledPosesAreTheClipsFramesAndTheChoiceIsDeterministic) {
  const Character& character = test::humanoid_character();
  const auto poses = sampled_poses(character, 3);
  ASSERT_EQ(poses.size(), 3 * character.clips.size());
  Pose pose = make_pose(character);
  for (size_t c = 0; c < character.clips.size(); ++c) {
    const Clip& clip = character.clips[c];
    for (uint32_t k = 0; k < 3; ++k) {
      sample_pose(character, &clip, clip.start + 0.5f * clip.duration * float(k), TimeWrap::kClamp, pose);
      const TriangleMesh posed = skinned_mesh(character, pose.skinning);
      ASSERT_EQ(poses[3 * c + k].size(), posed.positions.size());
      const size_t bytes = posed.positions.size() * sizeof(glm::vec3);
      EXPECT_EQ(std::memcmp(poses[3 * c + k].data(), posed.positions.data(), bytes), 0) << c << " " << k;
    }
  }
  EXPECT_TRUE(sampled_poses(character, 1).empty());
  // A clip of duration 0 (one pose, as a BVH pose imports) gives that pose once.
  Character still = character;
  still.clips[0].duration = 0.0f;
  const auto still_poses = sampled_poses(still, 3);
  ASSERT_EQ(still_poses.size(), 3 * character.clips.size() - 2);
  sample_pose(still, &still.clips[0], still.clips[0].start, TimeWrap::kClamp, pose);
  const TriangleMesh first = skinned_mesh(still, pose.skinning);
  EXPECT_EQ(std::memcmp(still_poses[0].data(), first.positions.data(), first.positions.size() * sizeof(glm::vec3)), 0);
  EXPECT_EQ(std::memcmp(still_poses[1].data(), poses[3].data(), first.positions.size() * sizeof(glm::vec3)), 0);
  PoseAwareFitOptions o = quick();
  o.torso_candidates = {{2, 80}};
  const PoseAwareFit a = fit_character_in_poses(character, CharacterFitOptions{}, o).value();
  const PoseAwareFit b = fit_character_in_poses(character, CharacterFitOptions{}, o).value();
  ASSERT_EQ(a.fit.body.set.spheres.size(), b.fit.body.set.spheres.size());
  EXPECT_EQ(std::memcmp(a.fit.body.set.spheres.data(), b.fit.body.set.spheres.data(),
                        a.fit.body.set.spheres.size() * sizeof(FittedSphere)), 0);
}

TEST(PoseAwareFit, WithoutClipsItIsThePlainFit) {
  Character character = test::humanoid_character();
  character.clips.clear();
  auto got = fit_character_in_poses(character, CharacterFitOptions{}, quick());
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_TRUE(got.value().candidates.empty());
  const CharacterFit plain = fit_character(character, CharacterFitOptions{}).value();
  ASSERT_EQ(got.value().fit.body.set.spheres.size(), plain.body.set.spheres.size());
  for (size_t k = 0; k < plain.body.set.spheres.size(); ++k)
    EXPECT_EQ(std::memcmp(&got.value().fit.body.set.spheres[k].sphere, &plain.body.set.spheres[k].sphere, sizeof(Sphere)), 0);
}

TEST(PoseAwareFit, RejectsBadOptionsNamingThem) {
  const Character& character = test::humanoid_character();
  PoseAwareFitOptions o = quick();
  o.frames_per_clip = 1;
  auto r = fit_character_in_poses(character, CharacterFitOptions{}, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("frames_per_clip"), std::string::npos) << r.error().message;
  o = quick();
  o.torso_candidates = {{3, 80}};  // 3 does not divide 80
  r = fit_character_in_poses(character, CharacterFitOptions{}, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("candidate torso=3 rays 80"), std::string::npos) << r.error().message;
  o.torso_candidates.clear();
  EXPECT_FALSE(fit_character_in_poses(character, CharacterFitOptions{}, o).ok());
  o = quick();
  o.posed_overhangs = {std::nanf("")};
  r = fit_character_in_poses(character, CharacterFitOptions{}, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("posed overhang"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace spherig
