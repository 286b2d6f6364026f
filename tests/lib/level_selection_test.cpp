#include "spherig/level_selection.h"

#include <gtest/gtest.h>

#include <vector>

#include "spherig/random.h"

namespace spherig {
namespace {

// Levels stacked along z: level h holds one sphere per lateral offset, all of radius r.
struct Levels {
  std::vector<Sphere> spheres;
  std::vector<uint32_t> offsets{0};
  void add(std::vector<Sphere> level) {
    spheres.insert(spheres.end(), level.begin(), level.end());
    offsets.push_back(uint32_t(spheres.size()));
  }
};

Levels stack(const std::vector<float>& heights, float r, const std::vector<float>& lateral = {0.0f}) {
  Levels l;
  for (float z : heights) {
    std::vector<Sphere> level;
    for (float x : lateral) level.push_back({{x, 0.0f, z}, r});
    l.add(level);
  }
  return l;
}

std::vector<uint32_t> select(const Levels& l, double pd) {
  std::vector<uint32_t> kept(l.offsets.size());
  Result<uint32_t> n = select_levels(l.spheres, l.offsets, pd, kept);
  EXPECT_TRUE(n.ok()) << (n.ok() ? "" : n.error().message);
  kept.resize(n.ok() ? n.value() : 0);
  return kept;
}

TEST(SphereOverlap, ClosedForms) {
  const Sphere unit{{0, 0, 0}, 1.0f};
  EXPECT_EQ(sphere_overlap(unit, {{3, 0, 0}, 1.0f}), 0.0);    // apart
  EXPECT_EQ(sphere_overlap(unit, {{2, 0, 0}, 1.0f}), 0.0);    // touching
  EXPECT_EQ(sphere_overlap(unit, {{1.5f, 0, 0}, 1.0f}), 0.25);
  EXPECT_EQ(sphere_overlap(unit, {{1, 0, 0}, 1.0f}), 0.5);
  EXPECT_EQ(sphere_overlap(unit, {{0, 0, 0}, 1.0f}), 1.0);    // concentric, equal radii
  EXPECT_EQ(sphere_overlap(unit, {{0, 3, 0}, 3.0f}), 0.5);    // 1 of the small diameter 2
  EXPECT_EQ(sphere_overlap(unit, {{1, 0, 0}, 5.0f}), 1.0);    // small inside big: clamped
  EXPECT_EQ(sphere_overlap({{0.5f, 0, 0}, 0.0f}, unit), 1.0);  // a point inside
  EXPECT_EQ(sphere_overlap({{1, 0, 0}, 0.0f}, unit), 0.0);     // a point on the surface
  EXPECT_EQ(sphere_overlap(unit, {{1.5f, 0, 0}, 1.0f}), sphere_overlap({{1.5f, 0, 0}, 1.0f}, unit));
}

TEST(SetOverlap, IsTheWorstPairAndZeroForAnEmptySet) {
  const std::vector<Sphere> a = {{{0, 0, 0}, 1.0f}, {{10, 0, 0}, 1.0f}};
  const std::vector<Sphere> b = {{{0, 0, 5}, 1.0f}, {{10, 0, 1}, 1.0f}};
  EXPECT_EQ(set_overlap(a, b), 0.5);
  EXPECT_EQ(set_overlap(a, {}), 0.0);
}

TEST(SelectLevels, PdZeroKeepsOnlyNonOverlappingLevels) {
  // Unit spheres every 0.5: only levels 2 apart (touching) are free of overlap.
  const Levels l = stack({0, 0.5f, 1, 1.5f, 2, 2.5f, 3, 3.5f, 4}, 1.0f);
  EXPECT_EQ(select(l, 0.0), (std::vector<uint32_t>{0, 4, 8}));
}

TEST(SelectLevels, PdExactlyAtTheOverlapKeepsTheLevel) {
  const Levels l = stack({0, 0.5f, 1, 1.5f, 2, 2.5f, 3}, 1.0f);
  EXPECT_EQ(select(l, 0.25), (std::vector<uint32_t>{0, 3, 6}));     // d = 1.5: overlap 0.25
  EXPECT_EQ(select(l, 0.2499), (std::vector<uint32_t>{0, 4}));
  EXPECT_EQ(select(l, 0.5), (std::vector<uint32_t>{0, 2, 4, 6}));   // d = 1: overlap 0.5
  EXPECT_EQ(select(l, 0.75), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5, 6}));
}

TEST(SelectLevels, EveryPairOfALevelCounts) {
  // Two spheres per level side by side; the new level's left sphere overlaps the kept right one.
  Levels l;
  l.add({{{0, 0, 0}, 1.0f}, {{2, 0, 0}, 1.0f}});
  l.add({{{-10, 0, 2}, 1.0f}, {{0.5f, 0, 1.5f}, 1.0f}});  // overlaps level 0 through the pair
  l.add({{{0, 0, 3}, 1.0f}, {{2, 0, 3}, 1.0f}});
  EXPECT_EQ(select(l, 0.0), (std::vector<uint32_t>{0, 2}));
}

TEST(SelectLevels, EmptyLevelsAreSkippedAndNeverTheReference) {
  Levels l;
  l.add({});
  l.add({{{0, 0, 0}, 1.0f}});
  l.add({});
  l.add({{{0, 0, 1}, 1.0f}});  // overlaps level 1 by 0.5
  l.add({{{0, 0, 2}, 1.0f}});
  EXPECT_EQ(select(l, 0.0), (std::vector<uint32_t>{1, 4}));
  EXPECT_EQ(select(Levels{}, 0.3).size(), 0u);
}

TEST(SelectLevels, LargerPdNeverKeepsFewerLevelsOnStackedLevels) {
  Random rng(31);
  for (int trial = 0; trial < 100; ++trial) {
    std::vector<float> heights;
    float z = 0;
    for (int h = 0; h < 40; ++h) heights.push_back(z += float(0.05 + 0.5 * rng.uniform()));
    std::vector<float> lateral;
    for (uint32_t k = 0, p = 1u << rng.below(3); k < p; ++k) lateral.push_back(float(3 * rng.uniform()));
    const Levels l = stack(heights, float(0.3 + rng.uniform()), lateral);
    size_t previous = 0;
    for (double pd = 0.0; pd < 1.0; pd += 0.05) {
      const size_t kept = select(l, pd).size();
      EXPECT_GE(kept, previous) << "trial " << trial << " pd " << pd;
      previous = kept;
    }
  }
}

TEST(SelectLevels, LargerPdCanKeepFewerLevelsOnAdversarialSets) {
  // Level 1 (big) overlaps level 0 by 0.3; levels 2 and 3 are small spheres inside level 1
  // but far from level 0 and from each other. PD 0.2 skips 1 and keeps 2, 3; PD 0.35 keeps 1,
  // which then shadows 2 and 3.
  Levels l;
  l.add({{{0, 0, 0}, 1.0f}});
  l.add({{{3.4f, 0, 0}, 3.0f}});
  l.add({{{5.5f, 0, 0}, 0.5f}});
  l.add({{{3.4f, 2.2f, 0}, 0.5f}});
  EXPECT_EQ(select(l, 0.2), (std::vector<uint32_t>{0, 2, 3}));
  EXPECT_EQ(select(l, 0.35), (std::vector<uint32_t>{0, 1}));
}

TEST(SelectLevels, RejectsMalformedInputWithAMessage) {
  const Levels l = stack({0, 1, 2}, 1.0f);
  std::vector<uint32_t> kept(3);
  auto message = [&](std::span<const Sphere> s, std::span<const uint32_t> o, double pd, std::span<uint32_t> k) {
    Result<uint32_t> r = select_levels(s, o, pd, k);
    EXPECT_FALSE(r.ok());
    return r.ok() ? std::string() : r.error().message;
  };
  EXPECT_NE(message(l.spheres, l.offsets, 1.0, kept).find("pd"), std::string::npos);
  EXPECT_NE(message(l.spheres, l.offsets, -0.1, kept).find("pd"), std::string::npos);
  const std::vector<uint32_t> bad_end = {0, 1, 2, 4};
  EXPECT_NE(message(l.spheres, bad_end, 0.3, kept).find("end at 3"), std::string::npos);
  const std::vector<uint32_t> decreasing = {0, 2, 1, 3};
  EXPECT_NE(message(l.spheres, decreasing, 0.3, kept).find("level_offsets[2]"), std::string::npos);
  EXPECT_NE(message(l.spheres, l.offsets, 0.3, std::span(kept).first(2)).find("kept_levels"), std::string::npos);
  std::vector<Sphere> negative = l.spheres;
  negative[1].radius = -1.0f;
  EXPECT_NE(message(negative, l.offsets, 0.3, kept).find("spheres[1]"), std::string::npos);
}

}  // namespace
}  // namespace spherig
