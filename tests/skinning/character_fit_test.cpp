#include "spherig/character_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>

#include "spherig/gltf_loader.h"
#include "spherig/metrics.h"

namespace spherig {
namespace {

const std::string kHumanoid = std::string(SPHERIG_DATA_DIR) + "/humanoid.glb";

// The default character, loaded and fitted once per process.
const Character& humanoid() {
  static const Character c = [] {
    auto r = load_character(kHumanoid);
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? std::move(r).value() : Character{};
  }();
  return c;
}

const CharacterFit& humanoid_fit() {
  static const CharacterFit f = [] {
    auto r = fit_character(humanoid(), CharacterFitOptions{});
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? std::move(r).value() : CharacterFit{};
  }();
  return f;
}

glm::vec3 contact_point(const TriangleMesh& m, const SurfaceSample& c) {
  const glm::uvec3 t = m.triangles[c.triangle];
  return (1.0f - c.barycentric.x - c.barycentric.y) * m.positions[t.x] + c.barycentric.x * m.positions[t.y] +
         c.barycentric.y * m.positions[t.z];
}

TEST(CharacterFit, HumanoidMeetsTheRestPoseGoalsOnTheMetricsProtocol) {
  const CharacterFit& f = humanoid_fit();
  ASSERT_FALSE(f.body.set.spheres.empty());
  EXPECT_LE(f.body.set.spheres.size(), 128u);
  std::vector<Sphere> spheres;
  for (const FittedSphere& s : f.body.set.spheres) spheres.push_back(s.sphere);
  auto m = evaluate_sphere_set(humanoid().bind_mesh, spheres, f.body.diagonal);
  ASSERT_TRUE(m.ok()) << m.error().message;
  const SphereSetMetrics& r = m.value();
  EXPECT_GE(r.coverage[1], 0.995);                     // coverage(0.5 % D)
  EXPECT_LE(r.percent_of_diagonal(r.hausdorff), 2.5);  // two-sided Hausdorff
  ASSERT_TRUE(r.volume.has_value());
  EXPECT_LE(r.volume->outside, 0.15);
  EXPECT_GE(r.volume->iou, 0.80);
}

TEST(CharacterFit, EverySphereHasItsRegionJointAndDefiningPointsInside) {
  const CharacterFit& f = humanoid_fit();
  const Character& c = humanoid();
  ASSERT_EQ(f.sphere_joint.size(), f.body.set.spheres.size());
  for (size_t s = 0; s < f.body.set.spheres.size(); ++s) {
    const FittedSphere& fs = f.body.set.spheres[s];
    ASSERT_GT(fs.contact_count, 0u);
    // The joint it follows belongs to its region (dominant skin weight of its points).
    EXPECT_EQ(f.regions.joint_region[f.sphere_joint[s]], fs.region) << "sphere " << s;
    for (const SurfaceSample& p : f.body.set.contacts_of(s)) {
      EXPECT_EQ(f.triangle_region[p.triangle], fs.region);
      EXPECT_TRUE(contains(fs.sphere, contact_point(c.bind_mesh, p), 1e-5f * f.body.diagonal)) << "sphere " << s;
    }
  }
}

TEST(CharacterFit, HumanoidRegionsAreTheFourteenBodyParts) {
  const CharacterFit& f = humanoid_fit();
  EXPECT_TRUE(f.regions.humanoid);
  EXPECT_EQ(f.regions.regions.size(), 14u);
  EXPECT_EQ(f.specs.size(), 14u);
  for (const RegionFitReport& r : f.body.regions) EXPECT_GT(r.spheres, 0u) << f.regions.regions[r.label].name;
  // The torso is traversed with two spheres per level, limbs with one.
  for (const RegionFitSpec& s : f.specs)
    EXPECT_EQ(s.per_level, f.regions.regions[s.label].part == BodyPart::kTorso ? 2u : 1u);
}

TEST(CharacterFit, SameCharacterSameSpheresBitForBit) {
  auto again = fit_character(humanoid(), CharacterFitOptions{});
  ASSERT_TRUE(again.ok());
  const SphereSet &a = humanoid_fit().body.set, &b = again.value().body.set;
  ASSERT_EQ(a.spheres.size(), b.spheres.size());
  EXPECT_EQ(std::memcmp(a.spheres.data(), b.spheres.data(), a.spheres.size() * sizeof(FittedSphere)), 0);
  ASSERT_EQ(a.contacts.size(), b.contacts.size());
  EXPECT_EQ(std::memcmp(a.contacts.data(), b.contacts.data(), a.contacts.size() * sizeof(SurfaceSample)), 0);
}

TEST(CharacterFit, BudgetsOverallAndPerRegionAreHonouredExactly) {
  CharacterFitOptions o;
  o.body.max_spheres = 32;
  o.region_budgets = {{"torso", 3}, {"left_hand", 1}};
  auto r = fit_character(humanoid(), o);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const CharacterFit& f = r.value();
  EXPECT_EQ(f.body.set.spheres.size(), 32u);
  uint32_t torso = 0, left_hand = 0;
  for (const FittedSphere& s : f.body.set.spheres) {
    torso += f.regions.regions[s.region].name == "torso";
    left_hand += f.regions.regions[s.region].name == "left_hand";
  }
  EXPECT_LE(torso, 3u);
  EXPECT_EQ(left_hand, 1u);
}

TEST(CharacterFit, UnknownRegionInABudgetIsRefusedByName) {
  CharacterFitOptions o;
  o.region_budgets = {{"tail", 2}};
  auto r = fit_character(humanoid(), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("tail"), std::string::npos);
}

// Every shared character fits; the open robot reports its misses instead of failing, and the
// flat two-joint strip (no volume for a disk to traverse) gets what little it can.
TEST(CharacterFit, EverySharedCharacterFits) {
  const std::filesystem::path dir = SPHERIG_SHARED_DATA_DIR;
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " absent";
  for (const char* file : {"CesiumMan/CesiumMan.glb", "RiggedFigure/RiggedFigure.glb", "Fox/Fox.glb",
                           "BrainStem/BrainStem.glb", "SimpleSkin/SimpleSkin.gltf"}) {
    auto c = load_character((dir / file).string());
    ASSERT_TRUE(c.ok()) << c.error().message;
    auto f = fit_character(c.value(), CharacterFitOptions{});  // the default budget
    ASSERT_TRUE(f.ok()) << file << ": " << f.error().message;
    EXPECT_GT(f.value().body.set.spheres.size(), 0u) << file;
    EXPECT_LE(f.value().body.set.spheres.size(), std::max<size_t>(kDefaultMaxSpheres, f.value().specs.size())) << file;
    if (std::string(file).find("SimpleSkin") == std::string::npos) {
      EXPECT_GE(f.value().body.sample_coverage_final, 0.5) << file;
    }
  }
}

}  // namespace
}  // namespace spherig
