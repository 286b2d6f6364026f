// Fit parameters at their limits on data/humanoid.glb (issue 8): each either fits valid spheres
// (finite, radius >= 0, every defining point inside after the bind-pose refit, the budget held)
// or is refused by fit_character / validate_body_fit with one message naming the parameter.
// CLI forms of the same limits: tests/CMakeLists.txt (cli_fit_limit_*).
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/humanoid_fixture.h"
#include "skinning/refit_invariants.h"
#include "spherig/character_fit.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "spherig/metrics.h"

namespace spherig {
namespace {

const Character& humanoid() { return test::humanoid_character(); }

float diagonal() { return bounding_box_diagonal(humanoid().bind_mesh); }

// Fits with `options` and checks the result's invariants.
void expect_valid_fit(const CharacterFitOptions& options) {
  auto fit = fit_character(humanoid(), options);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  const CharacterFit& f = fit.value();
  ASSERT_FALSE(f.body.set.spheres.empty());
  EXPECT_EQ(f.body.max_spheres, total_budget(options.body, f.specs.size()));
  if (f.body.max_spheres) {
    EXPECT_LE(f.body.set.spheres.size(), f.body.max_spheres);
  }
  for (const FittedSphere& s : f.body.set.spheres) EXPECT_TRUE(test::valid_sphere(s.sphere));
  CharacterRefitOptions refit_options;
  refit_options.refine.diagonal = f.body.diagonal;
  auto refit = CharacterRefit::create(humanoid(), f, refit_options);
  ASSERT_TRUE(refit.ok()) << refit.error().message;
  ASSERT_TRUE(refit.value().update(nullptr, 0.0f).ok());
  for (const Sphere& s : refit.value().spheres()) EXPECT_TRUE(test::valid_sphere(s));
  EXPECT_LE(test::worst_penetration(refit.value()), 1e-7 * f.body.diagonal);
}

// Expects fit_character to refuse `options` with a message containing every fragment.
void expect_refused(const CharacterFitOptions& options, std::initializer_list<const char*> fragments) {
  auto fit = fit_character(humanoid(), options);
  ASSERT_FALSE(fit.ok()) << "accepted; expected an error about " << *fragments.begin();
  for (const char* f : fragments)
    EXPECT_NE(fit.error().message.find(f), std::string::npos) << "'" << f << "' not in: " << fit.error().message;
  EXPECT_EQ(fit.error().message.find('\n'), std::string::npos) << "one line: " << fit.error().message;
}

CharacterFitOptions with_rays(uint32_t rays, uint32_t p) {
  CharacterFitOptions o;
  o.body.rays = rays;
  o.torso_per_level = o.limb_per_level = p;
  return o;
}

TEST(FitLimits, ThreeRaysFit) { expect_valid_fit(with_rays(3, 1)); }

TEST(FitLimits, ThreeRaysAreRefusedWhenPDoesNotDivideThem) {
  CharacterFitOptions o = with_rays(3, 1);
  o.torso_per_level = 2;
  expect_refused(o, {"per_level", "2", "3"});
}

TEST(FitLimits, TwoRaysAreRefused) { expect_refused(with_rays(2, 1), {"rays", "2"}); }

TEST(FitLimits, AThousandRaysFit) { expect_valid_fit(with_rays(1000, 2)); }

TEST(FitLimits, RaysPastTheDiskLimitAreRefused) { expect_refused(with_rays(70000, 1), {"rays", "65536"}); }

TEST(FitLimits, PNotDividingTheRaysIsRefused) {
  CharacterFitOptions o;
  o.limb_per_level = 3;  // 80 rays
  expect_refused(o, {"per_level", "3", "80"});
}

TEST(FitLimits, TinyDeltaIsRefusedBeforeCastingAnything) {
  // 1e-6 D would mean ~10^5 levels per region: refused by the per-region ray limit.
  CharacterFitOptions o;
  o.body.delta = 1e-6f * diagonal();
  expect_refused(o, {"delta", "levels"});
}

TEST(FitLimits, SmallDeltaFits) {
  CharacterFitOptions o;
  o.body.delta = 1e-3f * diagonal();
  expect_valid_fit(o);
}

TEST(FitLimits, DeltaOfTheWholeDiagonalAndMoreFits) {
  for (float k : {1.0f, 10.0f}) {
    SCOPED_TRACE(k);
    CharacterFitOptions o;
    o.body.delta = k * diagonal();
    expect_valid_fit(o);
  }
}

TEST(FitLimits, PenetrationDepthZeroAndNearOneFit) {
  for (float pd : {0.0f, 0.99f}) {
    SCOPED_TRACE(pd);
    CharacterFitOptions o;
    o.body.pd = pd;
    expect_valid_fit(o);
  }
}

TEST(FitLimits, BudgetOfOneSpherePerRegionFitsAndOneLessIsRefused) {
  auto plan = plan_character_fit(humanoid(), CharacterFitOptions{});
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  const uint32_t regions = uint32_t(plan.value().specs.size());
  ASSERT_EQ(regions, 14u);
  CharacterFitOptions o;
  o.body.max_spheres = regions;
  expect_valid_fit(o);
  auto fit = fit_character(humanoid(), o);
  ASSERT_TRUE(fit.ok());
  std::vector<uint32_t> per_region(regions, 0);
  for (const FittedSphere& s : fit.value().body.set.spheres) ++per_region.at(s.region);
  for (uint32_t r = 0; r < regions; ++r) EXPECT_EQ(per_region[r], 1u) << "region " << r;
  o.body.max_spheres = regions - 1;
  expect_refused(o, {"max-spheres", "13", "14"});
}

TEST(FitLimits, NonFiniteParametersAreRefusedByName) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (float bad : {nan, inf, -inf}) {
    SCOPED_TRACE(bad);
    CharacterFitOptions o;
    o.body.delta = bad;
    expect_refused(o, {"delta"});
    o = {};
    o.body.pd = bad;
    expect_refused(o, {"pd"});
    o = {};
    o.body.max_overhang = bad;
    expect_refused(o, {"max-overhang"});
    o = {};
    o.body.coverage_epsilon = bad;
    expect_refused(o, {"coverage epsilon"});
    o = {};
    o.body.coverage_target = bad;
    expect_refused(o, {"coverage target"});
  }
}

TEST(FitLimits, GapSampleCountsOutOfRangeAreRefusedByName) {
  CharacterFitOptions o;
  o.body.gap_samples = 0;
  expect_refused(o, {"gap samples"});
  o.body.gap_samples = 2000000000u;  // would allocate 2e9 samples and take minutes
  expect_refused(o, {"gap samples"});
}

}  // namespace
}  // namespace spherig
