#include "spherig/collision_filter.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "lib/test_collision.h"

namespace spherig {
namespace {

using namespace test;

CollisionFilter humanoid(const CollisionFilterSettings& s = {}) {
  auto f = CollisionFilter::create(kHumanoidParents, s);
  EXPECT_TRUE(f.ok()) << f.error().message;
  return std::move(f).value();
}

// Tree distance by walking both regions to the root (independent of the filter's search).
uint32_t tree_distance(std::span<const int32_t> parents, uint32_t a, uint32_t b) {
  std::vector<uint32_t> up_a;  // a, parent(a), ..., root
  for (int32_t r = int32_t(a); r >= 0; r = parents[r]) up_a.push_back(uint32_t(r));
  uint32_t steps_b = 0;
  for (int32_t r = int32_t(b); r >= 0; r = parents[r], ++steps_b)
    for (uint32_t k = 0; k < up_a.size(); ++k)
      if (up_a[k] == uint32_t(r)) return k + steps_b;
  return UINT32_MAX;
}

TEST(CollisionFilter, DefaultExcludesParentChildOnly) {
  const CollisionFilter f = humanoid();
  EXPECT_EQ(kDefaultFilterHops, 1u);
  EXPECT_FALSE(f.allows(kLeftUpperArm, kLeftForearm));  // the bent elbow
  EXPECT_FALSE(f.allows(kLeftForearm, kLeftUpperArm));
  EXPECT_FALSE(f.allows(kTorso, kLeftUpperArm));
  EXPECT_FALSE(f.allows(kTorso, kRightThigh));
  EXPECT_FALSE(f.allows(kLeftShin, kLeftFoot));
  EXPECT_TRUE(f.allows(kLeftThigh, kRightThigh));  // siblings through the torso
  EXPECT_TRUE(f.allows(kLeftHand, kLeftUpperArm)); // grandparent
  EXPECT_TRUE(f.allows(kHead, kRightUpperArm));
  EXPECT_TRUE(f.allows(kLeftHand, kRightHand));    // clap
  EXPECT_TRUE(f.allows(kLeftHand, kTorso));        // hands on hips
}

TEST(CollisionFilter, SameRegionIsNeverTested) {
  for (uint32_t hops : {0u, 1u, 5u}) {
    const CollisionFilter f = humanoid({.hops = hops});
    for (uint32_t r = 0; r < f.region_count(); ++r) EXPECT_FALSE(f.allows(r, r)) << r;
  }
}

TEST(CollisionFilter, MatchesTreeDistanceForEveryHopCount) {
  for (uint32_t hops = 0; hops <= 7; ++hops) {
    const CollisionFilter f = humanoid({.hops = hops});
    for (uint32_t a = 0; a < kHumanoidRegions; ++a)
      for (uint32_t b = 0; b < kHumanoidRegions; ++b)
        EXPECT_EQ(f.allows(a, b), a != b && tree_distance(kHumanoidParents, a, b) > hops) << hops << " " << a << " " << b;
  }
}

TEST(CollisionFilter, RandomTreesAndForestsMatchTreeDistance) {
  Random rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const uint32_t n = 1 + rng.below(40);
    // Parents after children too (regions.h does not promise parent-before-child order).
    std::vector<uint32_t> order(n);
    for (uint32_t i = 0; i < n; ++i) order[i] = i;
    for (uint32_t i = n; i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
    std::vector<int32_t> parents(n, -1);
    for (uint32_t k = 1; k < n; ++k)
      if (rng.below(8) != 0) parents[order[k]] = int32_t(order[rng.below(k)]);
    const uint32_t hops = rng.below(4);
    auto f = CollisionFilter::create(parents, {.hops = hops});
    ASSERT_TRUE(f.ok()) << f.error().message;
    for (uint32_t a = 0; a < n; ++a)
      for (uint32_t b = 0; b < n; ++b)
        ASSERT_EQ(f.value().allows(a, b), a != b && tree_distance(parents, a, b) > hops) << trial;
  }
}

TEST(CollisionFilter, IncludeOverridesTheHopRule) {
  const RegionPair include[] = {{kLeftForearm, kLeftUpperArm}};
  const CollisionFilter f = humanoid({.include = include});
  EXPECT_TRUE(f.allows(kLeftUpperArm, kLeftForearm));
  EXPECT_TRUE(f.allows(kLeftForearm, kLeftUpperArm));
  EXPECT_FALSE(f.allows(kRightUpperArm, kRightForearm));
}

TEST(CollisionFilter, ExcludeRemovesPairsTheHopRuleKeeps) {
  const RegionPair exclude[] = {{kLeftThigh, kRightThigh}, {kHead, kLeftUpperArm}};
  const CollisionFilter f = humanoid({.exclude = exclude});
  EXPECT_FALSE(f.allows(kRightThigh, kLeftThigh));
  EXPECT_FALSE(f.allows(kLeftUpperArm, kHead));
  EXPECT_TRUE(f.allows(kHead, kRightUpperArm));
  EXPECT_EQ(f.allowed_pairs().size(), humanoid().allowed_pairs().size() - 2);
}

TEST(CollisionFilter, AllowedPairsAreOrdered) {
  const auto pairs = humanoid().allowed_pairs();
  ASSERT_FALSE(pairs.empty());
  for (size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_LT(pairs[i].a, pairs[i].b);
    if (i > 0) {
      EXPECT_TRUE(pairs[i - 1].a < pairs[i].a || (pairs[i - 1].a == pairs[i].a && pairs[i - 1].b < pairs[i].b));
    }
  }
  // 14 regions: 91 pairs, 13 tree edges.
  EXPECT_EQ(pairs.size(), 91u - 13u);
}

TEST(CollisionFilter, EmptyTreeIsValid) {
  auto f = CollisionFilter::create({});
  ASSERT_TRUE(f.ok());
  EXPECT_EQ(f.value().region_count(), 0u);
  EXPECT_TRUE(f.value().allowed_pairs().empty());
}

TEST(CollisionFilter, RejectsParentOutOfRangeOrSelf) {
  const int32_t out_of_range[] = {-1, 5};
  auto f = CollisionFilter::create(out_of_range);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("region_parents[1]"), std::string::npos) << f.error().message;
  const int32_t self[] = {-1, 1};
  EXPECT_FALSE(CollisionFilter::create(self).ok());
  const int32_t below[] = {-2};
  EXPECT_FALSE(CollisionFilter::create(below).ok());
}

TEST(CollisionFilter, RejectsCycles) {
  const int32_t cycle[] = {-1, 2, 3, 1};
  auto f = CollisionFilter::create(cycle);
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("cycle"), std::string::npos) << f.error().message;
}

TEST(CollisionFilter, RejectsBadLists) {
  const RegionPair out[] = {{0, 1}, {3, 14}};
  auto f = CollisionFilter::create(kHumanoidParents, {.exclude = out});
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.error().message.find("exclude[1]"), std::string::npos) << f.error().message;
  const RegionPair self[] = {{4, 4}};
  EXPECT_FALSE(CollisionFilter::create(kHumanoidParents, {.include = self}).ok());
  const RegionPair in[] = {{2, 3}}, ex[] = {{3, 2}};
  auto both = CollisionFilter::create(kHumanoidParents, {.include = in, .exclude = ex});
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.error().message.find("also exclude[0]"), std::string::npos) << both.error().message;
}

const std::vector<std::string> kNames = {"torso", "head", "left_hand", "chain_mixamorig:Tail", "mixamorig"};

TEST(ParseRegionPairs, NamesBecomeIds) {
  const std::vector<std::string> s = {"torso:head", " left_hand : torso ", "chain_mixamorig:Tail:head"};
  auto p = parse_region_pairs(s, kNames);
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_EQ(p.value(), (std::vector<RegionPair>{{0, 1}, {2, 0}, {3, 1}}));
}

TEST(ParseRegionPairs, RejectsUnknownNames) {
  const std::vector<std::string> s = {"torso:head", "torso:left_foot"};
  auto p = parse_region_pairs(s, kNames);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("pair 1"), std::string::npos) << p.error().message;
  EXPECT_NE(p.error().message.find("\"left_foot\""), std::string::npos) << p.error().message;
}

TEST(ParseRegionPairs, RejectsMissingColonAndAmbiguity) {
  const std::vector<std::string> no_colon = {"torso"};
  EXPECT_FALSE(parse_region_pairs(no_colon, kNames).ok());
  // With names {"a", "a:a"}, "a:a:a" splits into two known names at either ':'.
  const std::vector<std::string> names = {"a", "a:a"}, ambiguous = {"a:a:a"};
  auto p = parse_region_pairs(ambiguous, names);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("ambiguous"), std::string::npos) << p.error().message;
}

}  // namespace
}  // namespace spherig
