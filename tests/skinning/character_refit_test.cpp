// CharacterRefit on real characters: the rest spheres come back at the bind pose, every defining
// point stays inside its sphere on every frame of every clip (closed form; Ceres within 1e-4 D),
// the rigid baseline is the rest sphere moved by its joint, and a frame allocates nothing.
// Points are checked against an independent reference: the full-mesh LBS of the frame.
#include "spherig/character_refit.h"

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/humanoid_fixture.h"
#include "spherig/gltf_loader.h"
#include "spherig/metrics.h"
#include "spherig/skinning.h"
#include "support/allocation_counter.h"

namespace spherig {
namespace {

namespace fs = std::filesystem;

using Fitted = test::FittedCharacter;
using test::fit_file;
using test::frame_times;
using test::make_refit;

const Fitted& humanoid() { return test::fitted_humanoid(); }

// Largest penetration (model units, > 0 = outside) of a defining point, rebuilt from the
// full-mesh skin of the frame, beyond its slack.
double worst_penetration(const CharacterRefit& refit, std::span<const glm::vec3> full_skin) {
  const SphereBinding& b = refit.binding();
  std::vector<glm::vec3> bound(b.vertices.size()), points(b.point_count());
  for (size_t j = 0; j < b.vertices.size(); ++j) bound[j] = full_skin[b.vertices[j]];
  evaluate_points(b, bound, points);
  double worst = -INFINITY;
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    const Sphere& s = refit.spheres()[k];
    for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i)
      worst = std::max(worst, glm::distance(glm::dvec3(s.center), glm::dvec3(points[i])) - double(s.radius) -
                                  double(b.point_slack[i]));
  }
  return worst;
}

// Plays every clip at 30 fps and returns the worst penetration over all frames (share of D).
double worst_penetration_over_clips(CharacterRefit refit, const Fitted& f) {
  std::vector<glm::vec3> full(f.character.vertex_count());
  double worst = -INFINITY;
  uint32_t frames = 0;
  for (const Clip& clip : f.character.clips) {
    refit.reset();
    for (float t : frame_times(clip, 30.0)) {
      const Status s = refit.update(&clip, t);
      EXPECT_TRUE(s.ok()) << clip.name << " t " << t << ": " << s.message();
      skin_positions(f.character, refit.pose().skinning, full);
      worst = std::max(worst, worst_penetration(refit, full));
      ++frames;
    }
  }
  EXPECT_GT(frames, 0u);
  return worst / f.fit.body.diagonal;
}

double worst_penetration_over_clips(const Fitted& f, RefitMode mode) {
  return worst_penetration_over_clips(make_refit(f, mode), f);
}

std::vector<glm::mat4> identity_skinning(const Character& c) { return std::vector<glm::mat4>(c.slots.size(), glm::mat4(1.0f)); }

TEST(CharacterRefit, ReproducesTheRestSpheresAtTheBindPose) {
  // Identity skinning matrices: rigid is exact; the closed form sees the LBS sum of weighted
  // copies of each bind position (w_1 p + w_2 p rounds), so it matches to float rounding. On the
  // exact bind positions the binding is bit-exact (tests/lib/sphere_binding_test.cpp).
  const Fitted& f = humanoid();
  for (RefitMode mode : {RefitMode::kClosed, RefitMode::kRigid}) {
    CharacterRefit refit = make_refit(f, mode);
    ASSERT_TRUE(refit.update(identity_skinning(f.character)).ok());
    ASSERT_EQ(refit.spheres().size(), f.fit.body.set.spheres.size());
    const float tolerance = mode == RefitMode::kRigid ? 0.0f : 1e-6f * f.fit.body.diagonal;
    for (size_t k = 0; k < refit.spheres().size(); ++k) {
      const Sphere& want = f.fit.body.set.spheres[k].sphere;
      EXPECT_LE(glm::distance(refit.spheres()[k].center, want.center), tolerance) << "sphere " << k;
      EXPECT_LE(std::abs(refit.spheres()[k].radius - want.radius), tolerance) << "sphere " << k;
    }
  }
}

TEST(CharacterRefit, RestPoseWithoutClipGivesTheRestSpheresToRounding) {
  // The default node pose reproduces the bind pose to ~1e-5 in these files (character.h).
  const Fitted& f = humanoid();
  CharacterRefit refit = make_refit(f, RefitMode::kClosed);
  ASSERT_TRUE(refit.update(nullptr, 0.0f).ok());
  for (size_t k = 0; k < refit.spheres().size(); ++k) {
    const Sphere& want = f.fit.body.set.spheres[k].sphere;
    EXPECT_LT(glm::distance(refit.spheres()[k].center, want.center), 1e-5f * f.fit.body.diagonal) << "sphere " << k;
    EXPECT_NEAR(refit.spheres()[k].radius, want.radius, 1e-5f * f.fit.body.diagonal) << "sphere " << k;
  }
}

TEST(CharacterRefit, ClosedFormKeepsEveryDefiningPointInsideOnEveryFrameOfTheHumanoid) {
  const Fitted& f = humanoid();
  ASSERT_EQ(f.character.clips.size(), 4u);
  // Tolerance: the reference rebuilds points from a full skin (same float formula), so 1e-7 D.
  EXPECT_LE(worst_penetration_over_clips(f, RefitMode::kClosed), 1e-7);
}

TEST(CharacterRefit, ClosedFormKeepsEveryDefiningPointInsideOnEveryFrameOfEverySharedCharacter) {
  const fs::path root = SPHERIG_SHARED_DATA_DIR;
  if (!fs::exists(root)) GTEST_SKIP() << "shared data absent: " << root;
  for (const char* file : {"CesiumMan/CesiumMan.glb", "RiggedFigure/RiggedFigure.glb", "BrainStem/BrainStem.glb",
                           "Fox/Fox.glb", "SimpleSkin/SimpleSkin.gltf"}) {
    SCOPED_TRACE(file);
    const Fitted f = fit_file((root / file).string());
    ASSERT_FALSE(f.character.clips.empty());
    EXPECT_LE(worst_penetration_over_clips(f, RefitMode::kClosed), 1e-7);
  }
}

TEST(CharacterRefit, PointFrameKeepsEveryDefiningPointInsideOnEveryFrameOfCesiumMan) {
  // BindOptions::point_frame turns level offsets with three of their points instead of one
  // triangle; the radius rule is the same, so containment must hold as with the default.
  const fs::path cesium = fs::path(SPHERIG_SHARED_DATA_DIR) / "CesiumMan/CesiumMan.glb";
  if (!fs::exists(cesium)) GTEST_SKIP() << "shared data absent: " << cesium;
  const Fitted f = fit_file(cesium.string());
  ASSERT_TRUE(f.ok);
  BindOptions options;
  options.point_frame = true;
  auto binding = bind_spheres(f.character.bind_mesh, f.fit.body.set, options);
  ASSERT_TRUE(binding.ok()) << binding.error().message;
  uint32_t spread = 0, level = 0;
  for (uint32_t k = 0; k < binding.value().sphere_count(); ++k) {
    spread += binding.value().frames[k] == OffsetFrame::kPoints;
    level += binding.value().rules[k] != CentreRule::kTangent;
  }
  EXPECT_GT(spread, level * 3 / 4) << spread << " of " << level << " level spheres";
  auto refit = CharacterRefit::create(f.character, std::move(binding).value(), f.fit.sphere_joint, {});
  ASSERT_TRUE(refit.ok()) << refit.error().message;
  EXPECT_LE(worst_penetration_over_clips(std::move(refit).value(), f), 1e-7);
}

// Largest |sum_i w_i d_i| - max_i |d_i| over the kAffine spheres of `b` (share of `diagonal`),
// d_i = (p_i - q_i) - mean_j (p_j - q_j) the motion of point i beyond the points' common
// translation: > 0 when an affine centre moved farther than its farthest-moving point, which
// only weights outside [0, 1] allow (negative weights amplify the points' motion).
double worst_affine_amplification(const SphereBinding& b, std::span<const glm::vec3> p, std::span<const glm::vec3> q,
                                  float diagonal) {
  double worst = -INFINITY;
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    if (b.rules[k] != CentreRule::kAffine) continue;
    const uint32_t first = b.first_point(k), n = b.point_count(k);
    glm::dvec3 mean(0.0);
    for (uint32_t i = first; i < first + n; ++i) mean += (glm::dvec3(p[i]) - glm::dvec3(q[i])) / double(n);
    glm::dvec3 moved(0.0);
    double farthest = 0.0;
    for (uint32_t i = first; i < first + n; ++i) {
      const glm::dvec3 d = glm::dvec3(p[i]) - glm::dvec3(q[i]) - mean;
      moved += double(b.point_centre_weights[i]) * d;
      farthest = std::max(farthest, glm::length(d));
    }
    worst = std::max(worst, (glm::length(moved) - farthest) / double(diagonal));
  }
  return worst;
}

TEST(CharacterRefit, AffineCentresMoveNoFartherThanTheirPointsOnEveryFrameOfCesiumMan) {
  // CesiumMan's chest spheres are bound to 4 near-coplanar points; minimum-norm affine weights
  // (-4.0 .. 4.2 there before session 5) moved a centre up to several times as far as its points
  // and swelled the sphere (worst Hausdorff 3.7x rest). Convex weights cannot: checked against
  // the bind-pose points on every frame (the bound holds for any motion, rigid or not).
  const fs::path cesium = fs::path(SPHERIG_SHARED_DATA_DIR) / "CesiumMan/CesiumMan.glb";
  if (!fs::exists(cesium)) GTEST_SKIP() << "shared data absent: " << cesium;
  const Fitted f = fit_file(cesium.string());
  ASSERT_TRUE(f.ok);
  CharacterRefit refit = make_refit(f, RefitMode::kClosed);
  const SphereBinding& b = refit.binding();
  std::vector<glm::vec3> bind(b.vertices.size()), rest(b.point_count());
  for (size_t j = 0; j < b.vertices.size(); ++j) bind[j] = f.character.bind_mesh.positions[b.vertices[j]];
  evaluate_points(b, bind, rest);
  uint32_t affine = 0;
  for (uint32_t k = 0; k < b.sphere_count(); ++k) affine += b.rules[k] == CentreRule::kAffine;
  ASSERT_GT(affine, 0u);
  double worst = -INFINITY;
  for (const Clip& clip : f.character.clips)
    for (float t : frame_times(clip, 30.0)) {
      ASSERT_TRUE(refit.update(&clip, t).ok());
      worst = std::max(worst, worst_affine_amplification(b, refit.points(), rest, f.fit.body.diagonal));
    }
  // Float weights sum to 1 within a few ulps (times the mean motion, < D): allow 1e-5 of D.
  EXPECT_LE(worst, 1e-5);
}

TEST(CharacterRefit, CeresRefinementKeepsContainmentWithinATenThousandthOfD) {
  const Fitted& f = humanoid();
  EXPECT_LE(worst_penetration_over_clips(f, RefitMode::kCeres), 1e-4);
  const fs::path cesium = fs::path(SPHERIG_SHARED_DATA_DIR) / "CesiumMan/CesiumMan.glb";
  if (!fs::exists(cesium)) GTEST_SKIP() << "shared data absent: " << cesium;
  EXPECT_LE(worst_penetration_over_clips(fit_file(cesium.string()), RefitMode::kCeres), 1e-4);
}

TEST(CharacterRefit, CeresRefinementChangesSpheresAndATimeCapKeepsTheClosedForm) {
  const Fitted& f = humanoid();
  CharacterRefit refit = make_refit(f, RefitMode::kCeres);
  const Clip& clip = f.character.clips[0];
  ASSERT_TRUE(refit.update(&clip, clip.start + 0.5f).ok());
  uint32_t refined = 0, moved = 0, level = 0;
  for (size_t k = 0; k < refit.spheres().size(); ++k) {
    refined += refit.refine_status()[k] != RefineStatus::kClosedFormKept;
    moved += refit.spheres()[k].center != refit.closed_form()[k].center;
    level += refit.binding().rules[k] != CentreRule::kTangent;
    // Refinement never inflates a sphere (a larger result keeps the closed form).
    EXPECT_LE(refit.spheres()[k].radius, refit.closed_form()[k].radius) << k;
  }
  // Gap spheres are copied; of the level spheres, those whose refinement would grow keep theirs.
  // With 3 bound points per level sphere about a quarter are refined (23 % over the walk clip).
  EXPECT_GE(5 * refined, level);
  EXPECT_GT(moved, 0u);

  CharacterRefitOptions capped = refit.options();
  capped.refine.time_cap_ms = 1e-9;  // expires before the first sphere after the first
  refit.set_options(capped);
  ASSERT_TRUE(refit.update(&clip, clip.start + 0.6f).ok());
  uint32_t kept = 0;
  for (size_t k = 0; k < refit.spheres().size(); ++k) {
    if (refit.refine_status()[k] != RefineStatus::kClosedFormKept) continue;
    ++kept;
    EXPECT_EQ(refit.spheres()[k].center, refit.closed_form()[k].center);
    EXPECT_EQ(refit.spheres()[k].radius, refit.closed_form()[k].radius);
  }
  EXPECT_GE(kept, refit.spheres().size() - 1);
}

TEST(CharacterRefit, RigidBaselineIsTheRestSphereMovedByItsJointsSkinningMatrix) {
  const Fitted& f = humanoid();
  CharacterRefit refit = make_refit(f, RefitMode::kRigid);
  // At the rest pose (skinning ~ identity) and on a clip frame.
  for (const Clip* clip : {static_cast<const Clip*>(nullptr), &f.character.clips[1]}) {
    ASSERT_TRUE(refit.update(clip, clip ? clip->start + 1.0f : 0.0f).ok());
    for (size_t k = 0; k < refit.spheres().size(); ++k) {
      const uint32_t slot = refit.sphere_slots()[k];
      EXPECT_EQ(f.character.slots[slot].node, f.fit.sphere_joint[k]);
      const Sphere& rest = f.fit.body.set.spheres[k].sphere;
      const glm::vec3 want = glm::vec3(refit.pose().skinning[slot] * glm::vec4(rest.center, 1.0f));
      EXPECT_LT(glm::distance(refit.spheres()[k].center, want), 1e-6f * f.fit.body.diagonal) << "sphere " << k;
      EXPECT_NEAR(refit.spheres()[k].radius, rest.radius, 1e-6f * f.fit.body.diagonal) << "sphere " << k;
      if (!clip) {
        EXPECT_LT(glm::distance(refit.spheres()[k].center, rest.center), 1e-5f * f.fit.body.diagonal);
      }
    }
  }
}

TEST(CharacterRefit, AFrameAllocatesNothingInAnyMode) {
  const Fitted& f = humanoid();
  for (RefitMode mode : {RefitMode::kClosed, RefitMode::kCeres, RefitMode::kRigid}) {
    CharacterRefit refit = make_refit(f, mode);
    const Clip& clip = f.character.clips[0];
    const std::vector<float> times = frame_times(clip, 30.0);
    ASSERT_TRUE(refit.update(&clip, clip.start).ok());  // first frame: cold M2 start, no previous
    const uint64_t before = test::allocation_count();
    bool ok = true;
    for (float t : times) ok = refit.update(&clip, t).ok() && ok;
    refit.reset();
    ok = refit.update(&clip, clip.start).ok() && ok;
    EXPECT_EQ(test::allocation_count(), before) << "mode " << int(mode);
    EXPECT_TRUE(ok);
  }
}

TEST(CharacterRefit, IsDeterministic) {
  const Fitted& f = humanoid();
  for (RefitMode mode : {RefitMode::kClosed, RefitMode::kCeres}) {
    CharacterRefit a = make_refit(f, mode), b = make_refit(f, mode);
    const Clip& clip = f.character.clips[2];
    for (float t : frame_times(clip, 10.0)) {
      ASSERT_TRUE(a.update(&clip, t).ok());
      ASSERT_TRUE(b.update(&clip, t).ok());
      for (size_t k = 0; k < a.spheres().size(); ++k) {
        ASSERT_EQ(a.spheres()[k].center, b.spheres()[k].center);
        ASSERT_EQ(a.spheres()[k].radius, b.spheres()[k].radius);
      }
    }
  }
}

TEST(CharacterRefit, RejectsABindingOfAnotherMeshAndBadJoints) {
  const Fitted& f = humanoid();
  auto binding = bind_spheres(f.character.bind_mesh, f.fit.body.set);
  ASSERT_TRUE(binding.ok());
  CharacterRefitOptions options;
  auto short_joints = CharacterRefit::create(f.character, binding.value(),
                                             std::span(f.fit.sphere_joint).first(3), options);
  ASSERT_FALSE(short_joints.ok());
  EXPECT_NE(short_joints.error().message.find("sphere joints"), std::string::npos) << short_joints.error().message;

  std::vector<uint32_t> joints = f.fit.sphere_joint;
  joints[0] = uint32_t(f.character.skeleton.nodes.size());  // no slot uses it
  auto bad_joint = CharacterRefit::create(f.character, binding.value(), joints, options);
  ASSERT_FALSE(bad_joint.ok());
  EXPECT_NE(bad_joint.error().message.find("spheres[0]"), std::string::npos) << bad_joint.error().message;

  SphereBinding other = binding.value();
  other.vertices.back() = f.character.vertex_count() + 5;
  auto out_of_range = CharacterRefit::create(f.character, other, f.fit.sphere_joint, options);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.error().message.find("out of range"), std::string::npos) << out_of_range.error().message;
}

}  // namespace
}  // namespace spherig
