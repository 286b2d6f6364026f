#include "spherig/sphere_collider.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <tuple>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "lib/test_collision.h"

namespace spherig {
namespace {

using namespace test;

CollisionFilter humanoid_filter(const CollisionFilterSettings& s = {}) {
  return CollisionFilter::create(kHumanoidParents, s).value();
}

SphereCollider make_collider(const SphereLayout& l, BroadPhase bp = BroadPhase::kRegionBoxes,
                             const CollisionFilter& f = humanoid_filter()) {
  auto c = SphereCollider::create(l.regions, l.joints, f, bp);
  EXPECT_TRUE(c.ok()) << c.error().message;
  return std::move(c).value();
}

struct Query {
  std::vector<Contact> contacts;
  std::vector<RegionPairContact> summary;
  ContactCounts counts;
};

Query run(SphereCollider& c, std::span<const Sphere> spheres, ContactQuery q = {}) {
  Query r;
  r.contacts.resize(c.contact_bound());
  r.summary.resize(c.region_pair_bound());
  auto counts = c.collide_self(spheres, q, r.contacts, r.summary);
  EXPECT_TRUE(counts.ok()) << counts.error().message;
  r.counts = counts.value();
  r.contacts.resize(r.counts.contacts);
  r.summary.resize(r.counts.region_pairs);
  return r;
}

// Every filtered pair within reach, by the definition (double loop, any order of discovery).
std::vector<std::pair<uint32_t, uint32_t>> brute_force(const SphereLayout& l, const CollisionFilter& f, float margin) {
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (uint32_t a = 0; a < l.spheres.size(); ++a)
    for (uint32_t b = a + 1; b < l.spheres.size(); ++b) {
      const glm::vec3 v = l.spheres[b].center - l.spheres[a].center;
      const float reach = l.spheres[a].radius + l.spheres[b].radius + margin;
      if (f.allows(l.regions[a], l.regions[b]) && glm::dot(v, v) <= reach * reach) out.push_back({a, b});
    }
  return out;
}

bool same_bits(const Contact& x, const Contact& y) {
  return x.a == y.a && x.b == y.b && x.region_a == y.region_a && x.region_b == y.region_b &&
         x.joint_a == y.joint_a && x.joint_b == y.joint_b && x.kind == y.kind &&
         std::memcmp(&x.depth, &y.depth, sizeof(float)) == 0 &&
         std::memcmp(&x.normal, &y.normal, sizeof(glm::vec3)) == 0 &&
         std::memcmp(&x.point, &y.point, sizeof(glm::vec3)) == 0;
}

// Random layouts of `n` spheres over the humanoid regions in several distributions.
enum class Spread { kUniform, kBody, kClustered, kCoincident, kLine, kWildRadii };

SphereLayout random_layout(uint32_t n, Spread spread, uint64_t seed) {
  if (spread == Spread::kBody) return body_layout(n, seed);
  Random rng(seed);
  SphereLayout l;
  const auto u = [&rng](float lo, float hi) { return lo + (hi - lo) * float(rng.uniform()); };
  for (uint32_t i = 0; i < n; ++i) {
    Sphere s;
    switch (spread) {
      case Spread::kUniform: s = {{u(0, 2), u(0, 2), u(0, 2)}, u(0, 0.15f)}; break;
      case Spread::kClustered: {
        const float k = float(rng.below(4));
        s = {{k + u(0, 0.1f), 0.5f * k + u(0, 0.1f), u(0, 0.1f)}, u(0, 0.03f)};
        break;
      }
      case Spread::kCoincident: s = {{0.25f, -1.0f, 3.0f}, u(0, 0.1f)}; break;
      case Spread::kLine: s = {{u(-1, 1), 0.0f, 0.0f}, u(0, 0.02f)}; break;
      case Spread::kWildRadii:
        s = {{u(-100, 100), u(-100, 100), u(-100, 100)}, rng.below(10) == 0 ? u(0, 60) : u(0, 1e-3f)};
        break;
      case Spread::kBody: break;
    }
    l.spheres.push_back(s);
    l.regions.push_back(rng.below(kHumanoidRegions));
    l.joints.push_back(rng.below(100));
  }
  return l;
}

// Contacts sorted by (a, b), for comparison with brute_force.
std::vector<std::pair<uint32_t, uint32_t>> sorted_pairs(const std::vector<Contact>& contacts) {
  std::vector<std::pair<uint32_t, uint32_t>> out;
  for (const Contact& c : contacts) out.push_back({c.a, c.b});
  std::sort(out.begin(), out.end());
  return out;
}

TEST(SphereCollider, BroadPhaseFindsExactlyTheBruteForcePairs) {
  const CollisionFilter f = humanoid_filter();
  for (uint32_t n : {0u, 1u, 2u, 50u, 500u})
    for (Spread spread : {Spread::kUniform, Spread::kBody, Spread::kClustered, Spread::kCoincident, Spread::kLine,
                          Spread::kWildRadii})
      for (float margin : {0.0f, 0.01f}) {
        const SphereLayout l = random_layout(n, spread, 100 * n + uint64_t(spread));
        SphereCollider boxes = make_collider(l, BroadPhase::kRegionBoxes), all = make_collider(l, BroadPhase::kAllPairs);
        SphereCollider allowed = make_collider(l, BroadPhase::kAllowedPairs);
        const Query s = run(boxes, l.spheres, {.margin = margin}), a = run(all, l.spheres, {.margin = margin});
        const Query p = run(allowed, l.spheres, {.margin = margin});
        const auto expected = brute_force(l, f, margin);
        const std::string what = "n " + std::to_string(n) + " spread " + std::to_string(int(spread)) + " margin " +
                                 std::to_string(margin);
        ASSERT_EQ(s.contacts.size(), expected.size()) << what;
        ASSERT_EQ(a.contacts.size(), expected.size()) << what;
        ASSERT_EQ(p.contacts.size(), expected.size()) << what;
        ASSERT_EQ(s.counts.contacts_found, expected.size()) << what;
        ASSERT_FALSE(s.counts.truncated()) << what;
        ASSERT_EQ(sorted_pairs(s.contacts), expected) << what;
        for (size_t i = 0; i < expected.size(); ++i) {  // same order and bits in every broad phase
          ASSERT_TRUE(same_bits(s.contacts[i], a.contacts[i])) << what;
          ASSERT_TRUE(same_bits(p.contacts[i], a.contacts[i])) << what;
        }
        if (spread == Spread::kCoincident && n == 500) {
          EXPECT_EQ(expected.size(), boxes.contact_bound());  // every allowed pair
        }
      }
}

// Region culling tests each region against the 4-region blocks above it that hold a tested
// partner: with many regions (past one 64-bit word) and sparse random filters, some blocks have
// none and partners skip lanes; the contacts stay those of the brute force, bit for bit.
TEST(SphereCollider, RegionCullingMatchesBruteForceOnManyRegionsAndSparseFilters) {
  size_t found = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    Random rng(seed);
    const uint32_t regions = seed <= 6 ? 5 + rng.below(60) : 65 + rng.below(40);  // half past 64
    std::vector<int32_t> parents(regions, -1);
    for (uint32_t r = 1; r < regions; ++r) parents[r] = rng.below(4) == 0 ? -1 : int32_t(rng.below(r));
    std::vector<RegionPair> exclude;
    for (uint32_t a = 0; a < regions; ++a)
      for (uint32_t b = a + 1; b < regions; ++b)
        if (rng.below(3) == 0) exclude.push_back({a, b});
    const CollisionFilter f = CollisionFilter::create(parents, {.hops = rng.below(3), .exclude = exclude}).value();
    SphereLayout l;
    const uint32_t n = 1 + rng.below(400);
    const auto u = [&rng](float lo, float hi) { return lo + (hi - lo) * float(rng.uniform()); };
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t r = rng.below(regions);  // each region a small cluster somewhere in the box
      const float k = float(r % 7), m = float(r % 5);
      l.spheres.push_back({{0.3f * k + u(0, 0.4f), 0.4f * m + u(0, 0.4f), u(0, 0.5f)}, u(0, 0.08f)});
      l.regions.push_back(r);
      l.joints.push_back(i);
    }
    for (float margin : {0.0f, 0.02f}) {
      SphereCollider boxes = make_collider(l, BroadPhase::kRegionBoxes, f), all = make_collider(l, BroadPhase::kAllPairs, f);
      const Query s = run(boxes, l.spheres, {.margin = margin}), a = run(all, l.spheres, {.margin = margin});
      const std::string what = "seed " + std::to_string(seed) + " regions " + std::to_string(regions);
      ASSERT_EQ(sorted_pairs(s.contacts), brute_force(l, f, margin)) << what;
      found += s.contacts.size();
      ASSERT_EQ(s.contacts.size(), a.contacts.size()) << what;
      for (size_t i = 0; i < s.contacts.size(); ++i) ASSERT_TRUE(same_bits(s.contacts[i], a.contacts[i])) << what;
      ASSERT_EQ(s.summary.size(), a.summary.size()) << what;
      for (size_t i = 0; i < s.summary.size(); ++i) {
        EXPECT_EQ(s.summary[i].region_a, a.summary[i].region_a) << what;
        EXPECT_EQ(s.summary[i].region_b, a.summary[i].region_b) << what;
        EXPECT_EQ(s.summary[i].count, a.summary[i].count) << what;
      }
      const Query any = run(boxes, l.spheres, {.mode = ContactMode::kAny, .margin = margin});
      EXPECT_EQ(any.counts.contacts_found, s.contacts.empty() ? 0u : 1u) << what;
    }
  }
  EXPECT_GT(found, 0u);  // the layouts do touch
}

TEST(SphereCollider, ContactsComeInSummaryOrderThenByIdOnEachSide) {
  const SphereLayout l = random_layout(400, Spread::kClustered, 12);
  SphereCollider c = make_collider(l);
  const Query q = run(c, l.spheres);
  ASSERT_GT(q.contacts.size(), 50u);
  // (lower region, higher region, id in the lower region, id in the higher region).
  const auto key = [](const Contact& x) {
    const bool a_low = x.region_a < x.region_b;
    return std::make_tuple(std::min(x.region_a, x.region_b), std::max(x.region_a, x.region_b), a_low ? x.a : x.b,
                           a_low ? x.b : x.a);
  };
  for (size_t i = 1; i < q.contacts.size(); ++i) EXPECT_LT(key(q.contacts[i - 1]), key(q.contacts[i])) << i;
}

TEST(SphereCollider, ContactFieldsFollowTheLayout) {
  const SphereLayout l = random_layout(300, Spread::kUniform, 3);
  SphereCollider c = make_collider(l);
  const Query q = run(c, l.spheres);
  ASSERT_FALSE(q.contacts.empty());
  for (const Contact& x : q.contacts) {
    EXPECT_LT(x.a, x.b);
    EXPECT_EQ(x.kind, ContactKind::kSelf);
    EXPECT_EQ(x.region_a, l.regions[x.a]);
    EXPECT_EQ(x.region_b, l.regions[x.b]);
    EXPECT_EQ(x.joint_a, l.joints[x.a]);
    EXPECT_EQ(x.joint_b, l.joints[x.b]);
    const Sphere &a = l.spheres[x.a], &b = l.spheres[x.b];
    EXPECT_NEAR(x.depth, a.radius + b.radius - glm::distance(a.center, b.center), 1e-5f);
    EXPECT_GE(x.depth, -1e-6f);
    EXPECT_NEAR(glm::length(x.normal), 1.0f, 1e-5f);
    EXPECT_GT(glm::dot(x.normal, b.center - a.center), 0.0f);
  }
}

TEST(SphereCollider, SummaryCountsAndMaxDepthPerRegionPair) {
  const SphereLayout l = random_layout(400, Spread::kUniform, 4);
  SphereCollider c = make_collider(l);
  const Query q = run(c, l.spheres);
  std::map<std::pair<uint32_t, uint32_t>, std::pair<uint32_t, float>> expected;
  for (const Contact& x : q.contacts) {
    auto& e = expected[{std::min(x.region_a, x.region_b), std::max(x.region_a, x.region_b)}];
    e.second = e.first == 0 ? x.depth : std::max(e.second, x.depth);
    ++e.first;
  }
  ASSERT_EQ(q.summary.size(), expected.size());
  ASSERT_EQ(q.counts.region_pairs_found, expected.size());
  size_t i = 0;
  for (const auto& [pair, e] : expected) {  // std::map order = (region_a, region_b)
    const RegionPairContact& s = q.summary[i++];
    EXPECT_EQ(std::make_pair(s.region_a, s.region_b), pair);
    EXPECT_EQ(s.count, e.first);
    EXPECT_EQ(s.max_depth, e.second);
  }
}

TEST(SphereCollider, DeepestModeGivesTheDeepestContactOfEachPair) {
  const SphereLayout l = random_layout(400, Spread::kClustered, 5);
  SphereCollider c = make_collider(l);
  const Query all = run(c, l.spheres);
  const Query deepest = run(c, l.spheres, {.mode = ContactMode::kDeepestPerRegionPair});
  ASSERT_EQ(deepest.contacts.size(), all.summary.size());
  EXPECT_EQ(deepest.counts.contacts_found, all.summary.size());
  for (size_t i = 0; i < all.summary.size(); ++i) {
    const RegionPairContact& s = all.summary[i];
    const Contact& d = deepest.contacts[i];
    EXPECT_EQ(std::make_pair(d.a, d.b), std::make_pair(s.deepest_a, s.deepest_b));
    EXPECT_EQ(d.depth, s.max_depth);
    // Smallest (a, b) among the contacts of that depth in the pair.
    const auto it = std::find_if(all.contacts.begin(), all.contacts.end(), [&](const Contact& x) {
      return std::min(x.region_a, x.region_b) == s.region_a && std::max(x.region_a, x.region_b) == s.region_b &&
             x.depth == s.max_depth;
    });
    ASSERT_NE(it, all.contacts.end());
    EXPECT_TRUE(same_bits(*it, d));
  }
}

TEST(SphereCollider, AnyModeStopsAtOneRealContact) {
  const SphereLayout l = random_layout(200, Spread::kUniform, 6);
  SphereCollider c = make_collider(l);
  const Query all = run(c, l.spheres);
  const Query any = run(c, l.spheres, {.mode = ContactMode::kAny});
  ASSERT_EQ(any.contacts.size(), 1u);
  EXPECT_EQ(any.counts.contacts_found, 1u);
  EXPECT_TRUE(any.summary.empty());
  EXPECT_TRUE(std::any_of(all.contacts.begin(), all.contacts.end(), [&](const Contact& x) { return same_bits(x, any.contacts[0]); }));
  const SphereLayout apart = random_layout(50, Spread::kLine, 7);
  SphereLayout far = apart;
  for (uint32_t i = 0; i < far.spheres.size(); ++i) far.spheres[i] = {{float(i), 0, 0}, 0.1f};
  SphereCollider cf = make_collider(far);
  EXPECT_TRUE(run(cf, far.spheres, {.mode = ContactMode::kAny}).contacts.empty());
}

TEST(SphereCollider, ShortSpansKeepTheFirstContactsAndCountAll) {
  const SphereLayout l = random_layout(300, Spread::kUniform, 8);
  SphereCollider c = make_collider(l);
  const Query full = run(c, l.spheres);
  ASSERT_GT(full.contacts.size(), 20u);
  for (size_t cap : {size_t(0), size_t(1), size_t(7), full.contacts.size() - 1}) {
    std::vector<Contact> out(cap);
    std::vector<RegionPairContact> summary(2);
    const ContactCounts n = c.collide_self(l.spheres, {}, out, summary).value();
    EXPECT_EQ(n.contacts, cap);
    EXPECT_EQ(n.contacts_found, full.contacts.size());
    EXPECT_TRUE(n.truncated());
    for (size_t i = 0; i < cap; ++i) EXPECT_TRUE(same_bits(out[i], full.contacts[i])) << cap << " " << i;
    EXPECT_EQ(n.region_pairs, 2u);
    EXPECT_EQ(n.region_pairs_found, full.summary.size());
    EXPECT_EQ(summary[1].count, full.summary[1].count);
  }
}

TEST(SphereCollider, ResultsDoNotDependOnPreviousFrames) {
  // A collider reused over frames must agree bit for bit with a fresh one (no state leaks).
  SphereLayout l = body_layout(200, 9);
  SphereCollider warm = make_collider(l);
  Random rng(10);
  for (int frame = 0; frame < 30; ++frame) {
    const float step = frame == 15 ? 1.0f : 0.01f;  // one jump, and an axis change
    for (Sphere& s : l.spheres) {
      s.center += step * glm::vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
      if (frame == 20) s.center = {s.center.y, s.center.x, s.center.z};
    }
    SphereCollider fresh = make_collider(l);
    const Query w = run(warm, l.spheres), f = run(fresh, l.spheres);
    ASSERT_EQ(w.contacts.size(), f.contacts.size()) << frame;
    for (size_t i = 0; i < w.contacts.size(); ++i) ASSERT_TRUE(same_bits(w.contacts[i], f.contacts[i])) << frame;
    ASSERT_EQ(w.summary.size(), f.summary.size());
    ASSERT_EQ(brute_force(l, humanoid_filter(), 0.0f).size(), w.contacts.size()) << frame;
  }
}

SphereLayout two(const Sphere& a, const Sphere& b) {
  return {{a, b}, {kLeftHand, kRightHand}, {21, 42}};
}

// Two hand-hand sphere pairs at exactly the same depth (0.5): the deepest-per-pair answer is
// the same pair of spheres whichever of the four orders they are given in.
TEST(SphereCollider, DeepestPerPairBreaksDepthTiesByGeometryNotByOrder) {
  const std::vector<Sphere> spheres = {{{0.0f, 0.0f, 0.0f}, 1.0f}, {{1.5f, 0.0f, 0.0f}, 1.0f},
                                       {{0.0f, 4.0f, 0.0f}, 1.0f}, {{1.5f, 4.0f, 0.0f}, 1.0f}};
  const std::vector<uint32_t> regions = {kLeftHand, kRightHand, kLeftHand, kRightHand};
  std::vector<std::pair<glm::vec3, glm::vec3>> answers;
  for (const std::vector<uint32_t>& order : {std::vector<uint32_t>{0, 1, 2, 3}, {2, 3, 0, 1}, {3, 2, 1, 0}, {1, 0, 3, 2}}) {
    SphereLayout l;
    for (uint32_t k : order) l.spheres.push_back(spheres[k]), l.regions.push_back(regions[k]), l.joints.push_back(0);
    SphereCollider c = make_collider(l);
    const Query q = run(c, l.spheres, {.mode = ContactMode::kDeepestPerRegionPair});
    ASSERT_EQ(q.contacts.size(), 1u);
    EXPECT_EQ(q.contacts[0].depth, 0.5f);
    EXPECT_EQ(q.summary[0].count, 2u);
    const glm::vec3 p = l.spheres[q.contacts[0].a].center, r = l.spheres[q.contacts[0].b].center;
    answers.push_back({glm::min(p, r), glm::max(p, r)});
  }
  for (const auto& a : answers) EXPECT_EQ(a, answers[0]);
  EXPECT_EQ(answers[0].first.y, 0.0f);  // the pair at y = 0 comes first by centre
}

TEST(SphereCollider, OverlapAlongXHasClosedFormDepthNormalAndPoint) {
  const SphereLayout l = two({{1.0f, 2.0f, 3.0f}, 0.3f}, {{1.5f, 2.0f, 3.0f}, 0.3f});
  SphereCollider c = make_collider(l);
  const Query q = run(c, l.spheres);
  ASSERT_EQ(q.contacts.size(), 1u);
  const Contact& x = q.contacts[0];
  EXPECT_EQ(x.a, 0u);
  EXPECT_EQ(x.b, 1u);
  EXPECT_EQ(x.joint_a, 21u);
  EXPECT_EQ(x.joint_b, 42u);
  EXPECT_NEAR(x.depth, 0.1f, 1e-6f);
  EXPECT_EQ(x.normal, glm::vec3(1, 0, 0));
  // Overlap segment [1.5 - 0.3, 1.0 + 0.3] on x: midpoint 1.25.
  EXPECT_NEAR(x.point.x, 1.25f, 1e-6f);
  EXPECT_EQ(x.point.y, 2.0f);
  EXPECT_EQ(x.point.z, 3.0f);
  ASSERT_EQ(q.summary.size(), 1u);
  EXPECT_EQ(q.summary[0].region_a, kLeftHand);
  EXPECT_EQ(q.summary[0].region_b, kRightHand);
  EXPECT_EQ(q.summary[0].count, 1u);
}

TEST(SphereCollider, NormalPointsFromTheLowerIdToTheHigher) {
  const SphereLayout l = two({{0.0f, 1.0f, 0.0f}, 0.5f}, {{0.0f, 0.4f, 0.0f}, 0.2f});
  SphereCollider c = make_collider(l);
  const Contact x = run(c, l.spheres).contacts.at(0);
  EXPECT_EQ(x.normal, glm::vec3(0, -1, 0));
  EXPECT_NEAR(x.depth, 0.1f, 1e-6f);
  EXPECT_NEAR(x.point.y, 0.55f, 1e-6f);  // overlap segment [0.5, 0.6]
}

TEST(SphereCollider, CoincidentCentresUseTheFallbackNormal) {
  const SphereLayout l = two({{0.5f, 0.5f, 0.5f}, 0.2f}, {{0.5f, 0.5f, 0.5f}, 0.1f});
  SphereCollider c = make_collider(l);
  const Contact x = run(c, l.spheres).contacts.at(0);
  EXPECT_EQ(x.normal, kFallbackNormal);
  EXPECT_FLOAT_EQ(x.depth, 0.3f);
  // Overlap segment [0.5 - 0.1, 0.5 + 0.2] along the fallback normal.
  EXPECT_NEAR(x.point.x, 0.55f, 1e-6f);
}

TEST(SphereCollider, TouchingExactlyIsAContactOfDepthZero) {
  const SphereLayout touching = two({{0, 0, 0}, 1.0f}, {{2, 0, 0}, 1.0f});
  SphereCollider c = make_collider(touching);
  const Query q = run(c, touching.spheres);
  ASSERT_EQ(q.contacts.size(), 1u);
  EXPECT_EQ(q.contacts[0].depth, 0.0f);
  EXPECT_EQ(q.contacts[0].point, glm::vec3(1, 0, 0));
  const SphereLayout apart = two({{0, 0, 0}, 1.0f}, {{2.01f, 0, 0}, 1.0f});
  EXPECT_TRUE(run(c, apart.spheres).contacts.empty());
  const Query m = run(c, apart.spheres, {.margin = 0.02f});  // a gap within the margin counts
  ASSERT_EQ(m.contacts.size(), 1u);
  EXPECT_NEAR(m.contacts[0].depth, -0.01f, 1e-6f);
}

TEST(SphereCollider, FilteredPairsAreNotReported) {
  SphereLayout l = two({{0, 0, 0}, 1.0f}, {{0.5f, 0, 0}, 1.0f});
  l.regions = {kLeftUpperArm, kLeftForearm};
  SphereCollider c = make_collider(l);
  EXPECT_EQ(c.contact_bound(), 0u);
  EXPECT_TRUE(run(c, l.spheres).contacts.empty());
  const RegionPair include[] = {{kLeftUpperArm, kLeftForearm}};
  SphereCollider ci = make_collider(l, BroadPhase::kRegionBoxes, humanoid_filter({.include = include}));
  EXPECT_EQ(run(ci, l.spheres).contacts.size(), 1u);
}

TEST(SphereCollider, BoundsCountFilteredPairs) {
  const SphereLayout l = body_layout(28, 1);  // two spheres per humanoid region
  SphereCollider c = make_collider(l);
  EXPECT_EQ(c.region_pair_bound(), 78u);
  EXPECT_EQ(c.contact_bound(), 78u * 4u);
}

TEST(SphereCollider, RejectsBadInput) {
  const SphereLayout l = two({{0, 0, 0}, 1.0f}, {{0.5f, 0, 0}, 1.0f});
  SphereCollider c = make_collider(l);
  std::vector<Contact> out(4);
  std::vector<Sphere> s = l.spheres;
  EXPECT_FALSE(c.collide_self(std::span(s).first(1), {}, out, {}).ok());
  s[1].center.y = std::numeric_limits<float>::quiet_NaN();
  auto r = c.collide_self(s, {}, out, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("spheres[1]"), std::string::npos) << r.error().message;
  s = l.spheres;
  s[0].radius = -1.0f;
  EXPECT_FALSE(c.collide_self(s, {}, out, {}).ok());
  EXPECT_FALSE(c.collide_self(l.spheres, {.margin = -0.1f}, out, {}).ok());
  const uint32_t bad_region[] = {0, 14}, joints[] = {0, 0}, one_joint[] = {0};
  EXPECT_FALSE(SphereCollider::create(bad_region, joints, humanoid_filter()).ok());
  EXPECT_FALSE(SphereCollider::create(l.regions, one_joint, humanoid_filter()).ok());
}

// The query validates all lanes of every sphere in vector code: each non-finite component and
// each negative radius is refused, naming the sphere; -0 and FLT_MAX values are accepted.
TEST(SphereCollider, RejectsEveryNonFiniteValueAndNegativeRadius) {
  const SphereLayout l = random_layout(40, Spread::kUniform, 5);
  SphereCollider c = make_collider(l);
  std::vector<Contact> out(c.contact_bound());
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (uint32_t i : {0u, 17u, 39u})
    for (uint32_t lane = 0; lane < 4; ++lane) {
      for (float bad : {nan, inf, -inf, lane == 3 ? -1e-45f : nan, lane == 3 ? -2.0f : -inf}) {
        std::vector<Sphere> s = l.spheres;
        (lane < 3 ? s[i].center[int(lane)] : s[i].radius) = bad;
        auto r = c.collide_self(s, {}, out, {});
        ASSERT_FALSE(r.ok()) << "sphere " << i << " lane " << lane << " value " << bad;
        EXPECT_NE(r.error().message.find("spheres[" + std::to_string(i) + "]"), std::string::npos) << r.error().message;
      }
      for (float good : {-0.0f, 0.0f, lane == 3 ? 3e38f : -3e38f}) {
        std::vector<Sphere> s = l.spheres;
        (lane < 3 ? s[i].center[int(lane)] : s[i].radius) = good;
        EXPECT_TRUE(c.collide_self(s, {}, out, {}).ok()) << "sphere " << i << " lane " << lane << " value " << good;
      }
    }
}

TEST(SphereCollider, EmptyAndSingleSetsHaveNoContacts) {
  for (uint32_t n : {0u, 1u}) {
    const SphereLayout l = random_layout(n, Spread::kUniform, 11);
    SphereCollider c = make_collider(l);
    const Query q = run(c, l.spheres);
    EXPECT_TRUE(q.contacts.empty());
    EXPECT_TRUE(q.summary.empty());
    EXPECT_FALSE(q.counts.truncated());
  }
}

// Character vs world.

std::vector<Contact> world(SphereCollider& c, std::span<const Sphere> spheres, std::span<const Sphere> ws,
                           std::span<const Capsule> wc, ContactQuery q = {}) {
  std::vector<Contact> out(c.world_contact_bound(ws.size(), wc.size()));
  auto n = c.collide_world(spheres, ws, wc, q, out);
  EXPECT_TRUE(n.ok()) << n.error().message;
  out.resize(n.value().contacts);
  return out;
}

TEST(SphereColliderWorld, SphereObstacleHasClosedFormContact) {
  const SphereLayout l = two({{0, 0, 0}, 0.1f}, {{1, 0, 0}, 0.3f});
  SphereCollider c = make_collider(l);
  const Sphere ws[] = {{{1, 0.5f, 0}, 0.3f}};
  const auto out = world(c, l.spheres, ws, {});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].a, 1u);
  EXPECT_EQ(out[0].b, 0u);
  EXPECT_EQ(out[0].kind, ContactKind::kWorldSphere);
  EXPECT_EQ(out[0].region_a, kRightHand);
  EXPECT_EQ(out[0].joint_a, 42u);
  EXPECT_EQ(out[0].region_b, kNoId);
  EXPECT_EQ(out[0].joint_b, kNoId);
  EXPECT_NEAR(out[0].depth, 0.1f, 1e-6f);
  EXPECT_EQ(out[0].normal, glm::vec3(0, 1, 0));
  EXPECT_NEAR(out[0].point.y, 0.25f, 1e-6f);  // overlap [0.2, 0.3]
}

TEST(SphereColliderWorld, CapsuleSideAndCapHaveClosedFormContacts) {
  // Capsule along y from 0 to 2, radius 0.5; one sphere beside it, one beyond its top cap.
  const SphereLayout l = two({{1.0f, 1.0f, 0.0f}, 0.6f}, {{0.0f, 3.0f, 0.0f}, 0.6f});
  SphereCollider c = make_collider(l);
  const Capsule wc[] = {{{0, 0, 0}, {0, 2, 0}, 0.5f}};
  const auto out = world(c, l.spheres, {}, wc);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].kind, ContactKind::kWorldCapsule);
  EXPECT_NEAR(out[0].depth, 0.1f, 1e-6f);
  EXPECT_EQ(out[0].normal, glm::vec3(-1, 0, 0));
  EXPECT_NEAR(out[0].point.x, 0.45f, 1e-6f);  // overlap [0.4, 0.5]
  EXPECT_EQ(out[0].point.y, 1.0f);
  EXPECT_EQ(out[1].a, 1u);
  EXPECT_NEAR(out[1].depth, 0.1f, 1e-6f);
  EXPECT_EQ(out[1].normal, glm::vec3(0, -1, 0));
  EXPECT_NEAR(out[1].point.y, 2.45f, 1e-6f);
  // A degenerate capsule is a sphere; a sphere centred on the axis uses the fallback normal.
  const Capsule point[] = {{{1, 1.5f, 0}, {1, 1.5f, 0}, 0.2f}}, through[] = {{{1, 0, 0}, {1, 2, 0}, 0.1f}};
  const auto p = world(c, l.spheres, {}, point);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NEAR(p[0].depth, 0.3f, 1e-6f);
  const auto t = world(c, l.spheres, {}, through);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].normal, kFallbackNormal);
}

TEST(SphereColliderWorld, MatchesBruteForceInOrder) {
  const SphereLayout l = body_layout(150, 12);
  SphereCollider c = make_collider(l);
  Random rng(13);
  const auto u = [&rng](float lo, float hi) { return lo + (hi - lo) * float(rng.uniform()); };
  std::vector<Sphere> ws;
  std::vector<Capsule> wc;
  for (int i = 0; i < 10; ++i) ws.push_back({{u(-1, 1), u(-0.5f, 2.5f), u(-0.5f, 0.5f)}, u(0, 0.2f)});
  for (int i = 0; i < 10; ++i)
    wc.push_back({{u(-1, 1), u(-0.5f, 2.5f), u(-0.5f, 0.5f)}, {u(-1, 1), u(-0.5f, 2.5f), u(-0.5f, 0.5f)}, u(0, 0.1f)});
  ws.push_back({{50, 50, 50}, 1.0f});  // culled
  const auto out = world(c, l.spheres, ws, wc);
  std::vector<std::tuple<uint32_t, ContactKind, uint32_t>> expected;
  for (uint32_t a = 0; a < l.spheres.size(); ++a) {
    const Sphere& s = l.spheres[a];
    for (uint32_t k = 0; k < ws.size(); ++k)
      if (glm::distance(s.center, ws[k].center) <= s.radius + ws[k].radius) expected.push_back({a, ContactKind::kWorldSphere, k});
    for (uint32_t k = 0; k < wc.size(); ++k)
      if (glm::distance(s.center, closest_on_segment(wc[k].p0, wc[k].p1, s.center)) <= s.radius + wc[k].radius)
        expected.push_back({a, ContactKind::kWorldCapsule, k});
  }
  ASSERT_GT(expected.size(), 5u);
  ASSERT_EQ(out.size(), expected.size());
  for (size_t i = 0; i < out.size(); ++i) EXPECT_EQ(std::make_tuple(out[i].a, out[i].kind, out[i].b), expected[i]);
  std::vector<Contact> any(1);
  EXPECT_EQ(c.collide_world(l.spheres, ws, wc, {.mode = ContactMode::kAny}, any).value().contacts_found, 1u);
  EXPECT_FALSE(c.collide_world(l.spheres, ws, wc, {.mode = ContactMode::kDeepestPerRegionPair}, any).ok());
  wc[3].radius = -1.0f;
  EXPECT_FALSE(c.collide_world(l.spheres, ws, wc, {}, any).ok());
}

TEST(SphereCollider, OffsetsActAsRadiusChangesInTheContactRule) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const SphereLayout l = random_layout(300, Spread::kBody, 20 + seed);
    Random rng(seed);
    std::vector<float> offsets;
    SphereLayout grown = l;  // plain spheres of radius r + o (> 0 here) follow the same rule
    for (size_t i = 0; i < l.spheres.size(); ++i) {
      offsets.push_back(float(rng.uniform() - 0.6) * 0.4f * l.spheres[i].radius);  // -24 % .. +16 % of r
      grown.spheres[i].radius += offsets.back();
    }
    for (BroadPhase bp : {BroadPhase::kRegionBoxes, BroadPhase::kAllowedPairs, BroadPhase::kAllPairs}) {
      SphereCollider c = make_collider(l, bp);
      ASSERT_TRUE(c.set_offsets(offsets).ok());
      const Query q = run(c, l.spheres);
      EXPECT_EQ(sorted_pairs(q.contacts), brute_force(grown, humanoid_filter(), 0.0f)) << int(bp);
      for (const Contact& x : q.contacts) {  // depth stays geometric
        const float d = glm::distance(l.spheres[x.a].center, l.spheres[x.b].center);
        EXPECT_NEAR(x.depth, l.spheres[x.a].radius + l.spheres[x.b].radius - d, 1e-5f);
        EXPECT_GE(x.depth, -(offsets[x.a] + offsets[x.b]) - 1e-5f);
      }
    }
  }
  // Offsets that cancel both radii: no contact even for coincident centres.
  SphereLayout l = two({{0, 0, 0}, 0.1f}, {{0, 0, 0}, 0.1f});
  SphereCollider c = make_collider(l);
  EXPECT_EQ(run(c, l.spheres).contacts.size(), 1u);
  ASSERT_TRUE(c.set_offsets(std::vector<float>{-0.1f, -0.15f}).ok());
  EXPECT_TRUE(run(c, l.spheres).contacts.empty());
  EXPECT_FALSE(c.set_offsets(std::vector<float>{0.0f}).ok());
  EXPECT_FALSE(c.set_offsets(std::vector<float>{0.0f, NAN}).ok());
}

TEST(DirectionBins, EveryPointOfABinMapsBackToIt) {
  for (uint32_t grid : {1u, 2u, 5u, 8u, 16u}) {
    std::vector<uint32_t> hits(grid * grid, 0);
    for (uint32_t b = 0; b < grid * grid; ++b)
      for (float u : {0.05f, 0.5f, 0.95f})
        for (float v : {0.05f, 0.5f, 0.95f}) {
          const glm::vec3 d = bin_direction(b, grid, u, v);
          EXPECT_NEAR(glm::length(d), 1.0f, 1e-6f);
          EXPECT_EQ(direction_bin(d, grid), b) << "grid " << grid << " bin " << b << " at " << u << ", " << v;
          EXPECT_EQ(direction_bin(7.5f * d, grid), b);  // any length
          ++hits[direction_bin(d, grid)];
        }
    EXPECT_TRUE(std::all_of(hits.begin(), hits.end(), [](uint32_t h) { return h == 9; })) << grid;
  }
  // The poles: +z is the middle of the map, −z its corners (grid 2: +z touches all four bins'
  // shared corner, so take directions just off the axes).
  EXPECT_EQ(direction_bin({0.01f, 0.01f, 1.0f}, 2), 3u);
  EXPECT_EQ(direction_bin({-0.01f, -0.01f, 1.0f}, 2), 0u);
  EXPECT_EQ(direction_bin({0.01f, 0.01f, -1.0f}, 4), 15u);   // folds to the (+x, +y) corner
  EXPECT_EQ(direction_bin({-0.01f, -0.01f, -1.0f}, 4), 0u);  // the (−x, −y) corner
  EXPECT_EQ(direction_bin({1.0f, 0.01f, 0.0f}, 4), 11u);     // (+x, a little +y): last column, row 2
  EXPECT_EQ(direction_bin(glm::vec3(0.0f), 8), 0u);
  EXPECT_EQ(direction_bin(glm::vec3(NAN, 0.0f, 1.0f), 8), 0u);
}

TEST(DirectionBins, ToFrameInvertsTheLinearPartUpToAPositiveFactor) {
  Random rng(5);
  for (int k = 0; k < 50; ++k) {
    const glm::vec3 axis = glm::normalize(glm::vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5));
    glm::mat4 m = glm::rotate(glm::mat4(1.0f), float(6.0 * rng.uniform()), axis);
    m = glm::scale(m, glm::vec3(0.5f + float(rng.uniform()), 0.5f + float(rng.uniform()), 2.0f));
    if (k % 2) m = glm::scale(m, glm::vec3(-1.0f, 1.0f, 1.0f));  // a mirror: det < 0
    m[3] = glm::vec4(3.0f, -2.0f, 1.0f, 1.0f);                   // the translation plays no part
    const glm::vec3 local = glm::normalize(glm::vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5));
    const glm::vec3 back = to_frame(m, glm::vec3(m * glm::vec4(local, 0.0f)));
    EXPECT_GT(glm::dot(back, local), 0.0f);
    EXPECT_NEAR(glm::length(glm::normalize(back) - local), 0.0f, 1e-5f) << k;
  }
  glm::mat4 flat(1.0f);
  flat[2] = glm::vec4(0.0f);
  EXPECT_EQ(to_frame(flat, {1.0f, 2.0f, 3.0f}), glm::vec3(0.0f));
}

// Per sphere: `value` in the bin of direction `local` of its frame.
struct Side {
  glm::vec3 local;
  float value;
};
// A table of `grid`² offsets per sphere, all `rest` but one bin per sphere.
std::vector<float> one_bin_table(uint32_t grid, const std::vector<Side>& sides, float rest) {
  std::vector<float> t;
  for (const Side& side : sides) {
    std::vector<float> own(grid * grid, rest);
    own[direction_bin(side.local, grid)] = side.value;
    t.insert(t.end(), own.begin(), own.end());
  }
  return t;
}

TEST(SphereCollider, DirectionOffsetsUseTheSideThatFacesTheOtherSphere) {
  // Unit spheres 3 apart on x: a gap of 1. Sphere 0 reaches 0.625 further towards +x of its
  // frame, sphere 1 0.5 towards −x of its own; everywhere else both act 0.5 smaller. (Binary
  // fractions: the sums are exact. An odd grid: the axes fall inside bins, not on their edges.)
  SphereLayout l = two({{0, 0, 0}, 1.0f}, {{3, 0, 0}, 1.0f});
  SphereCollider c = make_collider(l);
  const uint32_t grid = 7;
  const std::vector<uint32_t> slots = {0, 1};
  const std::vector<glm::mat4> identity(2, glm::mat4(1.0f));
  ASSERT_TRUE(c.set_direction_offsets(one_bin_table(grid, {{{1, 0, 0}, 0.625f}, {{-1, 0, 0}, 0.5f}}, -0.5f), grid, slots)
                  .ok());
  EXPECT_EQ(c.offsets()[0], 0.625f);  // the broad phase's bound: the largest bin
  EXPECT_EQ(c.offset_grid(), grid);
  const Query q = run(c, l.spheres, {.frames = identity});
  ASSERT_EQ(q.contacts.size(), 1u);
  EXPECT_EQ(q.contacts[0].depth, -1.0f);  // depth stays geometric
  // 0.625 + 0.25 < 1: apart, unless a margin of 0.125 closes the gap exactly.
  ASSERT_TRUE(c.set_direction_offsets(one_bin_table(grid, {{{1, 0, 0}, 0.625f}, {{-1, 0, 0}, 0.25f}}, -0.5f), grid, slots)
                  .ok());
  EXPECT_TRUE(run(c, l.spheres, {.frames = identity}).contacts.empty());
  EXPECT_EQ(run(c, l.spheres, {.margin = 0.125f, .frames = identity}).contacts.size(), 1u);
  // Sphere 0's frame turned 90° about z: its +x side now faces +y, so sphere 1 on +x meets its
  // −y side (−0.5: apart), and sphere 1 moved to +y meets the 0.625 side with its own −y (−0.5):
  // they reach 2.125.
  ASSERT_TRUE(c.set_direction_offsets(one_bin_table(grid, {{{1, 0, 0}, 0.625f}, {{0, 1, 0}, 0.5f}}, -0.5f), grid, slots)
                  .ok());
  std::vector<glm::mat4> turned = identity;
  turned[0] = glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 0, 1));
  EXPECT_TRUE(run(c, l.spheres, {.frames = turned}).contacts.empty());
  EXPECT_EQ(run(c, l.spheres, {.frames = identity}).contacts.size(), 0u);  // 0.625 − 0.5 < 1 either way
  l.spheres[1].center = {0, 2.125f, 0};
  EXPECT_EQ(run(c, l.spheres, {.frames = turned}).contacts.size(), 1u);
  EXPECT_TRUE(run(c, l.spheres, {.frames = identity}).contacts.empty());  // unturned: its −0.5 side
  l.spheres[1].center = {0, 2.13f, 0};
  EXPECT_TRUE(run(c, l.spheres, {.frames = turned}).contacts.empty());
  // Scalar offsets again: the direction table is dropped.
  ASSERT_TRUE(c.set_offsets(std::vector<float>{0.0f, 0.0f}).ok());
  EXPECT_EQ(c.offset_grid(), 0u);
  EXPECT_TRUE(run(c, l.spheres).contacts.empty());
}

TEST(SphereCollider, DirectionOffsetsMatchTheRuleByBruteForceInEveryBroadPhase) {
  for (uint64_t seed : {1u, 2u, 3u}) {
    const SphereLayout l = random_layout(300, Spread::kClustered, 40 + seed);
    Random rng(seed);
    const uint32_t grid = 4 + uint32_t(seed), bins = grid * grid, frames_n = 100;  // joints: below(100)
    std::vector<float> table;
    for (size_t i = 0; i < l.spheres.size(); ++i)
      for (uint32_t b = 0; b < bins; ++b) table.push_back(float(rng.uniform() - 0.6) * 0.5f * l.spheres[i].radius);
    std::vector<glm::mat4> frames;
    for (uint32_t f = 0; f < frames_n; ++f) {
      const glm::vec3 axis{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
      frames.push_back(glm::rotate(glm::mat4(1.0f), float(6.0 * rng.uniform()), glm::normalize(axis)));
    }
    // The rule by definition, over every allowed pair.
    std::vector<std::pair<uint32_t, uint32_t>> expected;
    const CollisionFilter f = humanoid_filter();
    for (uint32_t a = 0; a < l.spheres.size(); ++a)
      for (uint32_t b = a + 1; b < l.spheres.size(); ++b) {
        if (!f.allows(l.regions[a], l.regions[b])) continue;
        const glm::vec3 v = l.spheres[b].center - l.spheres[a].center;
        const float oa = table[a * bins + direction_bin(to_frame(frames[l.joints[a]], v), grid)];
        const float ob = table[b * bins + direction_bin(to_frame(frames[l.joints[b]], -v), grid)];
        const float sum = (l.spheres[a].radius + oa) + (l.spheres[b].radius + ob);
        if (sum >= 0.0f && glm::dot(v, v) <= sum * sum) expected.push_back({a, b});
      }
    ASSERT_GT(expected.size(), 20u);
    std::vector<Query> results;
    for (BroadPhase bp : {BroadPhase::kRegionBoxes, BroadPhase::kAllowedPairs, BroadPhase::kAllPairs}) {
      for (bool borrow : {false, true}) {
        SphereCollider c = make_collider(l, bp);
        ASSERT_TRUE(c.set_direction_offsets(table, grid, l.joints, borrow).ok());
        // A borrowed table is the caller's (a crowd shares its rig's); a copied one is not.
        EXPECT_EQ(c.direction_offsets().data() == table.data(), borrow);
        SphereCollider copy = c;  // a copy keeps the same table
        results.push_back(run(copy, l.spheres, {.frames = frames}));
        EXPECT_EQ(sorted_pairs(results.back().contacts), expected)
            << "seed " << seed << " broad phase " << int(bp) << " borrow " << borrow;
      }
    }
    for (const Query& r : results) {
      ASSERT_EQ(r.contacts.size(), results[0].contacts.size());
      for (size_t i = 0; i < r.contacts.size(); ++i) EXPECT_TRUE(same_bits(r.contacts[i], results[0].contacts[i]));
    }
  }
}

// The rule by definition for spheres 0 < 1 of `l` (direction_bin of to_frame, as documented).
bool direction_rule(const SphereLayout& l, std::span<const float> table, uint32_t grid,
                    std::span<const glm::mat4> frames) {
  const glm::vec3 v = l.spheres[1].center - l.spheres[0].center;
  const uint32_t bins = grid * grid;
  const float oa = table[direction_bin(to_frame(frames[0], v), grid)];
  const float ob = table[bins + direction_bin(to_frame(frames[1], -v), grid)];
  const float sum = (l.spheres[0].radius + oa) + (l.spheres[1].radius + ob);
  return sum >= 0.0f && glm::dot(v, v) <= sum * sum;
}

TEST(SphereCollider, DirectionOffsetsDecideAsTheRuleOnAxesZerosAndDegenerateFrames) {
  // The collider rejects a pair against per-quadrant bounds before it looks bins up; the bins
  // on the quadrants' edges (axes, signed zeros, a y so small that its quotient is -0 and the
  // lower half's fold moves it across, the zero direction's bin 0) must still decide. Each
  // sphere reaches 0.3 in the bin that faces the other and -0.4 everywhere else, so a wrong
  // bound loses the contact at 2.55 apart; at 2.65 there is none.
  const float tiny = std::numeric_limits<float>::denorm_min();
  const std::vector<glm::vec3> directions = {
      {1, 0, 0},  {-1, 0, 0}, {0, 1, 0},     {0, -1, 0},  {0, 0, 1},   {0, 0, -1},     {-0.0f, 1, -1},
      {1, -0.0f, -1}, {1, -tiny, -1}, {-tiny, 1, -1}, {-tiny, -tiny, -1}, {1, 1, 1}, {-1, -1, -1},
      {0.3f, -0.2f, -0.9f}, {-0.7f, 0.1f, 0.2f}, {0, 0, 0}};
  glm::mat4 mirror = glm::scale(glm::mat4(1.0f), glm::vec3(-1.0f, 1.0f, 1.0f)), flat(1.0f);
  flat[2] = glm::vec4(0.0f);
  const glm::mat4 turned = glm::rotate(glm::mat4(1.0f), 2.0f, glm::normalize(glm::vec3(1, 2, 3)));
  const std::vector<std::vector<glm::mat4>> frame_sets = {
      {glm::mat4(1.0f), glm::mat4(1.0f)}, {mirror, turned}, {flat, glm::mat4(1.0f)}, {turned, flat}};
  const std::vector<uint32_t> slots = {0, 1};
  uint32_t contacts = 0;
  for (uint32_t grid : {1u, 2u, 5u, 16u}) {
    for (const std::vector<glm::mat4>& frames : frame_sets) {
      for (const glm::vec3& u : directions) {
        for (float apart : {2.55f, 2.65f}) {
          const float scale = glm::length(u) > 0.0f ? apart / glm::length(u) : 0.0f;
          SphereLayout l = two({{0, 0, 0}, 1.0f}, {u * scale, 1.0f});
          if (scale > 0.0f && u.y == -tiny) l.spheres[1].center.y = -tiny;  // keep the subnormal
          const glm::vec3 v = l.spheres[1].center;
          const std::vector<float> table = one_bin_table(
              grid, {{to_frame(frames[0], v), 0.3f}, {to_frame(frames[1], -v), 0.3f}}, -0.4f);
          SphereCollider c = make_collider(l);
          ASSERT_TRUE(c.set_direction_offsets(table, grid, slots).ok());
          const bool expected = direction_rule(l, table, grid, frames);
          EXPECT_EQ(run(c, l.spheres, {.frames = frames}).contacts.size(), expected ? 1u : 0u)
              << "grid " << grid << " direction " << u.x << " " << u.y << " " << u.z << " apart " << apart;
          contacts += expected;
        }
      }
    }
  }
  EXPECT_GT(contacts, 100u);  // the test decides something
}

TEST(SphereCollider, RejectsBadDirectionOffsets) {
  const SphereLayout l = two({{0, 0, 0}, 1.0f}, {{3, 0, 0}, 1.0f});
  SphereCollider c = make_collider(l);
  const std::vector<uint32_t> slots = {0, 2};
  const std::vector<float> table(2 * 16, 0.0f);
  EXPECT_FALSE(c.set_direction_offsets(table, 0, slots).ok());
  EXPECT_FALSE(c.set_direction_offsets(std::vector<float>(2 * 17 * 17, 0.0f), kMaxOffsetGrid + 1, slots).ok());
  EXPECT_FALSE(c.set_direction_offsets(table, 3, slots).ok());  // 9 bins, 16 offsets per sphere
  EXPECT_FALSE(c.set_direction_offsets(table, 4, std::vector<uint32_t>{0}).ok());
  std::vector<float> bad = table;
  bad[5] = INFINITY;
  const auto refused = c.set_direction_offsets(bad, 4, slots);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("offsets[5]"), std::string::npos) << refused.message();
  ASSERT_TRUE(c.set_direction_offsets(table, 4, slots).ok());
  std::vector<Contact> contacts(c.contact_bound());
  std::vector<RegionPairContact> summary(c.region_pair_bound());
  const std::vector<glm::mat4> two_frames(2, glm::mat4(1.0f)), three_frames(3, glm::mat4(1.0f));
  const auto short_frames = c.collide_self(l.spheres, {.frames = two_frames}, contacts, summary);  // slot 2 needs 3
  ASSERT_FALSE(short_frames.ok());
  EXPECT_NE(short_frames.error().message.find("frames"), std::string::npos);
  EXPECT_TRUE(c.collide_self(l.spheres, {.frames = three_frames}, contacts, summary).ok());
}

// Temporal coherence (set_coherence): the same results as queries from scratch, bit for bit.

// Everything a self query writes (or its error).
struct Written {
  std::string error;
  ContactCounts counts;
  std::vector<Contact> contacts;
  std::vector<RegionPairContact> summary;
};

Written query_all(SphereCollider& c, std::span<const Sphere> spheres, const ContactQuery& q, size_t contact_room,
                  size_t summary_room) {
  Written w;
  w.contacts.resize(contact_room);
  w.summary.resize(summary_room);
  auto counts = c.collide_self(spheres, q, w.contacts, w.summary);
  if (!counts) {
    w.error = counts.error().message;
    return w;
  }
  w.counts = counts.value();
  w.contacts.resize(w.counts.contacts);
  w.summary.resize(w.counts.region_pairs);
  return w;
}

void expect_same(const Written& x, const Written& y, const std::string& what) {
  ASSERT_EQ(x.error, y.error) << what;
  EXPECT_EQ(x.counts.contacts, y.counts.contacts) << what;
  EXPECT_EQ(x.counts.contacts_found, y.counts.contacts_found) << what;
  EXPECT_EQ(x.counts.region_pairs, y.counts.region_pairs) << what;
  EXPECT_EQ(x.counts.region_pairs_found, y.counts.region_pairs_found) << what;
  ASSERT_EQ(x.contacts.size(), y.contacts.size()) << what;
  for (size_t i = 0; i < x.contacts.size(); ++i) ASSERT_TRUE(same_bits(x.contacts[i], y.contacts[i])) << what << " #" << i;
  ASSERT_EQ(x.summary.size(), y.summary.size()) << what;
  static_assert(sizeof(RegionPairContact) == 6 * 4);  // no padding: memcmp compares the fields
  for (size_t i = 0; i < x.summary.size(); ++i)
    ASSERT_EQ(std::memcmp(&x.summary[i], &y.summary[i], sizeof(RegionPairContact)), 0) << what << " #" << i;
}

// Random motion of a body layout: small steps (the list holds), steps near and past the skin,
// shared translations of any size, radius changes, teleports far away, cuts, and now and then a
// frame with a non-finite value or a negative radius; scalar and direction offsets, margins
// that change, every mode and short spans. A coherent collider and one from scratch (and the
// all-pairs reference) answer every frame alike, and the list is both kept and rebuilt.
TEST(SphereCollider, CoherentQueriesEqualQueriesFromScratchOnRandomMotion) {
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    Random rng(seed);
    const auto u = [&rng](float lo, float hi) { return lo + (hi - lo) * float(rng.uniform()); };
    SphereLayout l = body_layout(seed <= 3 ? 100 : 250, 70 + seed);
    for (uint32_t i = 0; i < l.spheres.size(); ++i) {
      l.joints[i] = i % 28;
      l.spheres[i].center.x *= 0.3f;  // arms against the torso, thighs together: contacts
    }
    const float skin = 0.005f * float(seed);  // up to 0.03: about a sphere's radius
    const bool directional = seed % 2 == 0;
    const uint32_t grid = 6, bins = grid * grid;
    std::vector<float> offsets, table;
    for (size_t i = 0; i < l.spheres.size(); ++i) offsets.push_back(u(-0.3f, 0.2f) * l.spheres[i].radius);
    for (size_t i = 0; i < l.spheres.size() * bins; ++i) table.push_back(u(-0.3f, 0.2f) * 0.06f);
    std::vector<SphereCollider> colliders;  // scratch (boxes), all pairs, coherent boxes, coherent allowed
    for (auto [bp, s] : {std::pair{BroadPhase::kRegionBoxes, 0.0f}, std::pair{BroadPhase::kAllPairs, skin},
                         std::pair{BroadPhase::kRegionBoxes, skin}, std::pair{BroadPhase::kAllowedPairs, skin}}) {
      colliders.push_back(make_collider(l, bp));
      SphereCollider& c = colliders.back();
      ASSERT_TRUE(directional ? c.set_direction_offsets(table, grid, l.joints).ok() : c.set_offsets(offsets).ok());
      ASSERT_TRUE(c.set_coherence(s).ok());
    }
    std::vector<glm::mat4> frames(28);
    const std::vector<Sphere> rest = l.spheres;
    std::vector<Sphere> spheres = rest;
    uint32_t teleports = 0, errors = 0, contacts = 0;
    const uint32_t steps = 120;
    for (uint32_t step = 0; step < steps; ++step) {
      const uint32_t kind = rng.below(20);
      const glm::vec3 shift = kind >= 8 && kind < 12
                                  ? glm::vec3(u(-1, 1), u(-1, 1), u(-1, 1)) * (kind < 10 ? 0.05f : 3.0f)
                                  : glm::vec3(0.0f);
      const float jitter = kind < 14 ? 0.02f * skin : kind < 15 ? 0.4f * skin : kind < 17 ? 3.0f * skin : 0.0f;
      if (kind == 12 || kind == 13) {  // two regions' radii grow by up to 2 skins together
        const uint32_t a = rng.below(kHumanoidRegions), b = rng.below(kHumanoidRegions);
        const float grow = u(0.5f, 1.0f) * skin;
        for (size_t i = 0; i < spheres.size(); ++i)
          if (l.regions[i] == a || l.regions[i] == b) spheres[i].radius += grow;
      }
      if (kind < 8) {  // a region straight towards another by up to the 2 skins the list allows
        const uint32_t a = rng.below(kHumanoidRegions), b = rng.below(kHumanoidRegions);
        glm::vec3 ca(0.0f), cb(0.0f);
        for (size_t i = 0; i < spheres.size(); ++i) {
          if (l.regions[i] == a) ca += spheres[i].center;
          else if (l.regions[i] == b) cb += spheres[i].center;
        }
        const glm::vec3 to = cb - ca;
        const glm::vec3 step_a = glm::length(to) > 0.0f ? glm::normalize(to) * u(0.5f, 1.9f) * skin : glm::vec3(0.0f);
        for (size_t i = 0; i < spheres.size(); ++i)
          if (l.regions[i] == a) spheres[i].center += step_a;
      }
      for (Sphere& s : spheres) {
        s.center += shift + glm::vec3(u(-1, 1), u(-1, 1), u(-1, 1)) * jitter;
        s.radius = std::max(0.0f, s.radius + u(-0.2f, 0.1f) * jitter);
      }
      if (kind == 17) {  // teleport: the rest layout somewhere else
        const glm::vec3 to(u(-200, 200), u(-200, 200), u(-200, 200));
        for (size_t i = 0; i < spheres.size(); ++i) spheres[i] = {rest[i].center + to, rest[i].radius};
        ++teleports;
      }
      if (kind == 18) {  // a cut
        for (size_t k = 2; k < colliders.size(); ++k) colliders[k].forget_coherence();
        for (size_t i = 0; i < spheres.size(); ++i) spheres[i] = rest[i];
      }
      std::vector<Sphere> frame = spheres;
      if (kind == 19) {  // one bad value this frame: a NaN, an infinity, a radius below zero
        const uint32_t i = rng.below(uint32_t(frame.size())), lane = rng.below(4);
        const float bad[] = {nan, inf, -inf, lane == 3 ? -1e-30f : nan};
        (lane < 3 ? frame[i].center[int(lane)] : frame[i].radius) = bad[rng.below(4)];
        ++errors;
      }
      for (glm::mat4& m : frames)
        m = glm::rotate(glm::mat4(1.0f), u(0.0f, 6.3f), glm::normalize(glm::vec3(u(-1, 1), u(-1, 1), 1.0f)));
      const float margin = step % 40 < 20 ? 0.0f : 0.01f;
      for (ContactMode mode : {ContactMode::kAll, ContactMode::kDeepestPerRegionPair, ContactMode::kAny}) {
        for (size_t room : {size_t(colliders[0].contact_bound()), size_t(3)}) {
          const ContactQuery q{.mode = mode, .margin = margin, .frames = frames};
          const size_t summary_room = room == 3 ? 2 : colliders[0].region_pair_bound();
          const Written expected = query_all(colliders[0], frame, q, room, summary_room);
          if (mode == ContactMode::kAll && room > 3) contacts += expected.counts.contacts_found;
          for (size_t k = seed <= 3 ? 1 : 2; k < colliders.size(); ++k) {  // all pairs: the small sets
            const std::string what = "seed " + std::to_string(seed) + " step " + std::to_string(step) + " kind " +
                                     std::to_string(kind) + " mode " + std::to_string(int(mode)) + " room " +
                                     std::to_string(room) + " collider " + std::to_string(k);
            expect_same(query_all(colliders[k], frame, q, room, summary_room), expected, what);
            if (kind == 19) {
              EXPECT_NE(expected.error.find("spheres["), std::string::npos) << what;
            }
          }
        }
      }
    }
    EXPECT_GT(contacts, 100u) << "seed " << seed;  // the layouts touch
    EXPECT_GT(errors, 0u);
    for (size_t k = 2; k < colliders.size(); ++k) {
      const uint64_t builds = colliders[k].coherence_builds();
      EXPECT_GT(builds, teleports) << "seed " << seed;  // teleports and large steps rebuild
      EXPECT_LT(builds, steps * 3 / 4) << "seed " << seed;  // small steps keep the list
    }
    EXPECT_EQ(colliders[1].coherence_builds(), 0u);  // the all-pairs reference ignores coherence
  }
}

// Spheres that all overlap need more room than the list keeps: the query runs from scratch,
// with the same results; a skin is checked.
// Motion far beyond the skin breaks every list: the builds back off (1, 2, 4, 8 queries) even
// when each frame is queried twice, since a repeat of the build's frame serves nothing.
TEST(SphereCollider, CoherenceBacksOffWhenNoListSurvivesAFrameEvenWithTwoQueriesAFrame) {
  SphereLayout l = random_layout(60, Spread::kUniform, 17);
  SphereCollider scratch = make_collider(l), coherent = make_collider(l);
  ASSERT_TRUE(coherent.set_coherence(0.001f).ok());
  Random rng(23);
  const int frames = 20;
  for (int frame = 0; frame < frames; ++frame) {
    for (Sphere& s : l.spheres)
      s.center += glm::vec3(float(rng.uniform()) - 0.5f, float(rng.uniform()) - 0.5f, float(rng.uniform()) - 0.5f);
    for (const ContactQuery& q : {ContactQuery{}, ContactQuery{.mode = ContactMode::kDeepestPerRegionPair}})
      expect_same(query_all(coherent, l.spheres, q, coherent.contact_bound(), coherent.region_pair_bound()),
                  query_all(scratch, l.spheres, q, scratch.contact_bound(), scratch.region_pair_bound()),
                  "frame " + std::to_string(frame));
  }
  // Waits of 1, 2, 4, 8, 8 queries between builds: 6 builds in the 40 queries (on frames 0, 1, 3,
  // 6, 11 and 16); counting the repeat as a use would build on every frame.
  EXPECT_EQ(coherent.coherence_builds(), 6u);
}

TEST(SphereCollider, CoherenceFallsBackWhenTheListHasNoRoom) {
  SphereLayout l = random_layout(200, Spread::kCoincident, 9);
  SphereCollider scratch = make_collider(l), coherent = make_collider(l);
  ASSERT_TRUE(coherent.set_coherence(0.01f).ok());
  ASSERT_GT(coherent.contact_bound(), 64u + 32u * 200u);  // more candidate pairs than room
  for (int frame = 0; frame < 6; ++frame) {
    for (Sphere& s : l.spheres) s.center.x += 0.001f;
    expect_same(query_all(coherent, l.spheres, {}, coherent.contact_bound(), coherent.region_pair_bound()),
                query_all(scratch, l.spheres, {}, scratch.contact_bound(), scratch.region_pair_bound()),
                "frame " + std::to_string(frame));
  }
  EXPECT_EQ(coherent.coherence_builds(), 0u);  // tried on frames 0, 2 and 5 (backing off), never kept
  for (float bad : {-0.1f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()})
    EXPECT_FALSE(coherent.set_coherence(bad).ok()) << bad;
  EXPECT_FLOAT_EQ(coherent.coherence(), 0.01f);
}

}  // namespace
}  // namespace spherig
