#include "spherig/body_fit.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <numeric>
#include <optional>

#include "lib/test_shapes.h"
#include "spherig/gap_fill.h"
#include "spherig/mesh_query.h"
#include "spherig/metrics.h"
#include "spherig/random.h"
#include "spherig/ray_caster.h"

namespace spherig {
namespace {

constexpr float kRadius = 0.1f, kHalf = 0.5f;

TriangleMesh capsule() { return test::capsule(kRadius, kHalf, 48, 12); }

std::vector<uint32_t> all_triangles(const TriangleMesh& m) {
  std::vector<uint32_t> t(m.triangles.size());
  std::iota(t.begin(), t.end(), 0u);
  return t;
}

// One region over the whole mesh, traversed along its principal axis from -x.
std::vector<RegionFitSpec> one_region(const TriangleMesh& m) {
  RegionFitSpec spec;
  spec.axis = principal_axis(m, all_triangles(m), {-10, 0, 0});
  return {spec};
}

glm::vec3 contact_point(const TriangleMesh& m, const SurfaceSample& c) {
  const glm::uvec3 t = m.triangles[c.triangle];
  return (1.0f - c.barycentric.x - c.barycentric.y) * m.positions[t.x] + c.barycentric.x * m.positions[t.y] +
         c.barycentric.y * m.positions[t.z];
}

BodyFit fit(const TriangleMesh& m, const std::vector<uint32_t>& labels, const std::vector<RegionFitSpec>& specs,
            const BodyFitOptions& options) {
  auto r = fit_body(m, labels, specs, options);
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
  return r.ok() ? std::move(r).value() : BodyFit{};
}

TEST(BodyFit, LevelSpheresContainTheirDefiningPoints) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  for (FitMethod method : {FitMethod::kM1, FitMethod::kM2, FitMethod::kM1A}) {
    BodyFitOptions o;
    o.method = method;
    o.gap_fill = false;
    const BodyFit f = fit(m, labels, one_region(m), o);
    ASSERT_GT(f.set.spheres.size(), 2u);
    for (size_t s = 0; s < f.set.spheres.size(); ++s) {
      EXPECT_GE(f.set.spheres[s].level, 0);
      EXPECT_GE(f.set.spheres[s].contact_count, 3u);
      for (const SurfaceSample& c : f.set.contacts_of(s))
        EXPECT_TRUE(contains(f.set.spheres[s].sphere, contact_point(m, c), 1e-5f));
    }
  }
}

TEST(BodyFit, TubeLevelsGiveSpheresOfTheTubeRadiusOnItsAxis) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  o.gap_fill = false;
  const BodyFit f = fit(m, labels, one_region(m), o);
  int on_cylinder = 0;
  for (const FittedSphere& s : f.set.spheres) {
    if (std::fabs(s.sphere.center.x) > kHalf - kRadius) continue;  // cap levels are smaller
    ++on_cylinder;
    EXPECT_NEAR(s.sphere.radius, kRadius, 0.01f * kRadius);
    EXPECT_NEAR(std::hypot(s.sphere.center.y, s.sphere.center.z), 0.0f, 0.01f * kRadius);
  }
  EXPECT_GE(on_cylinder, 3);
}

TEST(BodyFit, KeptLevelsOverlapByAtMostPd) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  for (float pd : {0.0f, 0.3f, 0.6f}) {
    BodyFitOptions o;
    o.pd = pd;
    o.gap_fill = false;
    const BodyFit f = fit(m, labels, one_region(m), o);
    for (size_t i = 1; i < f.set.spheres.size(); ++i) {
      const Sphere& a = f.set.spheres[i - 1].sphere;
      const Sphere& b = f.set.spheres[i].sphere;
      const float penetration = a.radius + b.radius - glm::distance(a.center, b.center);
      EXPECT_LE(penetration / (2.0f * std::min(a.radius, b.radius)), pd + 1e-5f);
    }
  }
}

TEST(BodyFit, LargerPenetrationDepthKeepsMoreLevels) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  size_t previous = 0;
  for (float pd : {0.0f, 0.2f, 0.4f, 0.6f, 0.8f}) {
    BodyFitOptions o;
    o.pd = pd;
    o.gap_fill = false;
    const size_t count = fit(m, labels, one_region(m), o).set.spheres.size();
    EXPECT_GE(count, previous) << "pd " << pd;
    previous = count;
  }
}

TEST(BodyFit, GapFillReachesTheCoverageTargetOnTheMetricsProtocol) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  o.pd = 0.0f;  // wide gaps between levels for the pass to close
  const BodyFit without = [&] { BodyFitOptions n = o; n.gap_fill = false; return fit(m, labels, one_region(m), n); }();
  const BodyFit with = fit(m, labels, one_region(m), o);
  EXPECT_LT(without.sample_coverage_final, 0.995);
  EXPECT_GE(with.sample_coverage_final, 0.995);
  EXPECT_GT(with.gap_spheres, 0u);
  // Independent check on METRICS.md's own samples (seed 1, not the gap pass's seed 3).
  std::vector<Sphere> spheres;
  for (const FittedSphere& s : with.set.spheres) spheres.push_back(s.sphere);
  MetricsOptions mo;
  mo.volume_points = 0;
  auto metrics = evaluate_sphere_set(m, spheres, with.diagonal, mo);
  ASSERT_TRUE(metrics.ok());
  EXPECT_GE(metrics.value().coverage[1], 0.99);  // ε = 0.5 % D; the other sample set may differ a little
}

TEST(BodyFit, GapSpheresStickOutByAtMostTheirInflation) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  for (const std::vector<float>& inflation : {std::vector<float>{0.0f}, std::vector<float>{0.0f, 0.005f, 0.01f}}) {
    BodyFitOptions o;
    o.pd = 0.0f;
    o.gap_inflation = inflation;
    const BodyFit f = fit(m, labels, one_region(m), o);
    auto query = MeshQuery::build(m);
    ASSERT_TRUE(query.ok());
    const float widest = *std::max_element(inflation.begin(), inflation.end()) * f.diagonal;
    for (const FittedSphere& s : f.set.spheres) {
      if (s.level != kGapLevel) continue;
      EXPECT_TRUE(query.value().inside(s.sphere.center));
      // Inscribed, inflated, then grown only to hold the nearest samples: by less than ε.
      EXPECT_LE(s.sphere.radius, query.value().distance(s.sphere.center) + widest + o.coverage_epsilon * f.diagonal);
      EXPECT_GE(s.contact_count, 1u);
    }
  }
}

// On a box, inscribed balls touch a flat face in a point and cover little of it; balls allowed
// to stick out by 0.5-1 % D cover much more, and their outside volume is priced.
TEST(BodyFit, InflatedGapCandidatesCoverABoxWithFewerSpheres) {
  const TriangleMesh m = test::box({-0.5f, -0.1f, -0.1f}, {0.5f, 0.1f, 0.1f});
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  o.max_spheres = 0;  // no budget: the counts compare what each needs
  o.gap_inflation = {0.0f};
  const BodyFit tight = fit(m, labels, one_region(m), o);
  o.gap_inflation = {0.0f, 0.005f, 0.01f};
  const BodyFit loose = fit(m, labels, one_region(m), o);
  EXPECT_GE(loose.sample_coverage_final, o.coverage_target);
  EXPECT_GE(tight.sample_coverage_final, o.coverage_target);
  EXPECT_LT(loose.set.spheres.size(), tight.set.spheres.size());
  // Priced out: a weight so high that no inflated ball pays for itself adds none of them.
  o.outside_weight = 1e6f;
  const BodyFit priced = fit(m, labels, one_region(m), o);
  auto query = MeshQuery::build(m);
  ASSERT_TRUE(query.ok());
  for (const FittedSphere& s : priced.set.spheres) {
    if (s.level != kGapLevel) continue;
    EXPECT_LE(s.sphere.radius,  // the medial bisection stops within 0.1 %
              query.value().distance(s.sphere.center) * 1.001f + o.coverage_epsilon * priced.diagonal);
  }
}

// Within a budget, the refill rounds keep a round only when it covers more.
TEST(BodyFit, RefillRoundsNeverLowerCoverageWithinABudget) {
  const TriangleMesh m = test::box({-0.5f, -0.1f, -0.1f}, {0.5f, 0.1f, 0.1f});
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  o.max_spheres = 12;
  o.refill_rounds = 0;
  const BodyFit once = fit(m, labels, one_region(m), o);
  o.refill_rounds = 8;
  const BodyFit refilled = fit(m, labels, one_region(m), o);
  EXPECT_EQ(refilled.set.spheres.size(), 12u);
  EXPECT_GE(refilled.sample_coverage_final, once.sample_coverage_final);
  EXPECT_EQ(refilled.sample_coverage_final > once.sample_coverage_final, refilled.refill_rounds > 0);
}

// The medial cache only saves work: two gap passes in a row (as the refill rounds run them,
// the second on fewer spheres, so many seeds come back) give the same spheres bit for bit with
// and without it, and the cache holds the medial radius and the costs of every seed it was
// asked for.
TEST(BodyFit, MedialCacheLeavesGapSpheresUnchanged) {
  const TriangleMesh m = test::box({-0.5f, -0.1f, -0.1f}, {0.5f, 0.1f, 0.1f});
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  o.gap_fill = false;
  const BodyFit levels = fit(m, labels, one_region(m), o);
  auto caster = RayCaster::create(m, labels);
  ASSERT_TRUE(caster.ok()) << caster.error().message;
  auto query = MeshQuery::build(m);
  ASSERT_TRUE(query.ok());
  auto samples = coverage_samples(m, labels, 20000, 5);
  ASSERT_TRUE(samples.ok());
  GapFillOptions g;
  g.epsilon = 0.005f * levels.diagonal;
  g.max_spheres = 16;
  g.inflation = {0.0f, 0.005f * levels.diagonal};
  g.shifts = 1;
  g.outside_price = 2.0f / levels.diagonal;  // so that the cached costs count
  const SphereSet spares;
  auto two_passes = [&](MedialCache* cache) {
    SphereSet first = levels.set;
    EXPECT_TRUE(close_gaps(caster.value(), query.value(), samples.value(), g, spares, first, cache).ok());
    SphereSet second = first;
    EXPECT_GT(enforce_budget(samples.value(), g.epsilon, 8, {}, second), 0u);
    EXPECT_TRUE(close_gaps(caster.value(), query.value(), samples.value(), g, spares, second, cache).ok());
    return std::pair(first, second);
  };
  MedialCache cache;
  const auto [plain_first, plain_second] = two_passes(nullptr);
  const auto [cached_first, cached_second] = two_passes(&cache);
  for (const auto& [a, b] : {std::pair(&plain_first, &cached_first), std::pair(&plain_second, &cached_second)}) {
    ASSERT_EQ(a->spheres.size(), b->spheres.size());
    EXPECT_GT(a->spheres.size(), 8u);  // both passes added gap spheres
    EXPECT_EQ(std::memcmp(a->spheres.data(), b->spheres.data(), a->spheres.size() * sizeof(FittedSphere)), 0);
    ASSERT_EQ(a->contacts.size(), b->contacts.size());
    EXPECT_EQ(std::memcmp(a->contacts.data(), b->contacts.data(), a->contacts.size() * sizeof(SurfaceSample)), 0);
  }
  ASSERT_EQ(cache.radius.size(), samples.value().points.size());
  size_t known = 0;
  for (size_t i = 0; i < cache.radius.size(); ++i) {
    if (std::isnan(cache.radius[i])) continue;
    ++known;
    // A cached medial ball stays inside: its centre is (almost) its radius from the surface.
    const glm::vec3 centre = samples.value().points[i] - samples.value().normals[i] * cache.radius[i];
    EXPECT_GE(query.value().distance(centre), 0.998f * cache.radius[i]) << i;
  }
  EXPECT_GT(known, 0u);
  // A cached cost is the one a fresh pass computes: the spheres above would differ otherwise;
  // and some candidates cost something.
  ASSERT_EQ(cache.cost.size(), samples.value().points.size() * g.inflation.size());
  EXPECT_GT(std::count_if(cache.cost.begin(), cache.cost.end(), [](float c) { return c > 0.0f; }), 0);
}

// The budget removes what a plain reference removes: each time, among the eligible spheres,
// the one that alone covers the fewest samples (counted afresh over every sample and sphere;
// ties: the last), per region first, then overall without taking a region's last sphere.
TEST(BodyFit, EnforceBudgetRemovesWhatABruteForceReferenceRemoves) {
  const TriangleMesh m = test::box({-0.5f, -0.1f, -0.1f}, {0.5f, 0.1f, 0.1f});
  std::vector<uint32_t> labels(m.triangles.size());
  for (size_t t = 0; t < labels.size(); ++t) labels[t] = uint32_t(t % 3);
  auto samples = coverage_samples(m, labels, 5000, 7);
  ASSERT_TRUE(samples.ok());
  const std::vector<glm::vec3>& points = samples.value().points;
  const float epsilon = 0.01f;
  Random random(21);
  SphereSet set;
  for (int k = 0; k < 60; ++k) {
    FittedSphere fs;
    fs.sphere = {points[size_t(random.uniform() * double(points.size()))], float(0.03 + 0.15 * random.uniform())};
    fs.region = uint32_t(random.uniform() * 3.0);
    set.spheres.push_back(fs);
  }
  auto reference = [&](uint32_t max_spheres, const std::vector<uint32_t>& region_budget) {
    std::vector<char> alive(set.spheres.size(), 1);
    auto sole = [&](size_t k) {
      long count = 0;
      for (const glm::vec3& p : points) {
        if (glm::distance(p, set.spheres[k].sphere.center) - set.spheres[k].sphere.radius > epsilon) continue;
        bool other = false;
        for (size_t j = 0; j < set.spheres.size() && !other; ++j)
          other = j != k && alive[j] &&
                  glm::distance(p, set.spheres[j].sphere.center) - set.spheres[j].sphere.radius <= epsilon;
        count += other ? 0 : 1;
      }
      return count;
    };
    auto in_region = [&](uint32_t r) {
      uint32_t c = 0;
      for (size_t k = 0; k < alive.size(); ++k) c += alive[k] && set.spheres[k].region == r ? 1 : 0;
      return c;
    };
    auto remove_weakest = [&](auto eligible) {
      size_t best = alive.size();
      long best_score = 0;
      for (size_t k = alive.size(); k-- > 0;) {
        if (!alive[k] || !eligible(k)) continue;
        const long score = sole(k);
        if (best == alive.size() || score < best_score) best = k, best_score = score;
      }
      if (best < alive.size()) alive[best] = 0;
      return best < alive.size();
    };
    for (uint32_t r = 0; r < region_budget.size(); ++r)
      while (region_budget[r] > 0 && in_region(r) > region_budget[r])
        if (!remove_weakest([&](size_t k) { return set.spheres[k].region == r; })) break;
    while (max_spheres > 0 && size_t(std::count(alive.begin(), alive.end(), 1)) > max_spheres)
      if (!remove_weakest([&](size_t k) { return in_region(set.spheres[k].region) > 1; })) break;
    std::vector<uint32_t> kept;
    for (uint32_t k = 0; k < alive.size(); ++k)
      if (alive[k]) kept.push_back(k);
    return kept;
  };
  for (const auto& [total, regions] : {std::pair(20u, std::vector<uint32_t>{}), std::pair(0u, std::vector<uint32_t>{4, 0, 9}),
                                       std::pair(12u, std::vector<uint32_t>{6, 6, 6}), std::pair(2u, std::vector<uint32_t>{})}) {
    SphereSet budgeted = set;
    const uint32_t removed = enforce_budget(samples.value(), epsilon, total, regions, budgeted);
    const std::vector<uint32_t> kept = reference(total, regions);
    EXPECT_GT(removed, 10u) << total;
    EXPECT_EQ(removed, set.spheres.size() - kept.size()) << total;
    ASSERT_EQ(budgeted.spheres.size(), kept.size()) << total;
    for (size_t k = 0; k < kept.size(); ++k)
      EXPECT_EQ(std::memcmp(&budgeted.spheres[k], &set.spheres[kept[k]], sizeof(FittedSphere)), 0) << total << " " << k;
  }
}

TEST(BodyFit, TightenedRadiiKeepCoverageAndDefiningPointsAndOnlyShrink) {
  const TriangleMesh m = test::box({-0.5f, -0.1f, -0.1f}, {0.5f, 0.1f, 0.1f});
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  o.tighten = false;
  const BodyFit loose = fit(m, labels, one_region(m), o);
  auto samples = coverage_samples(m, labels, 20000, 5);
  ASSERT_TRUE(samples.ok());
  const float epsilon = o.coverage_epsilon * loose.diagonal;
  SphereSet tight = loose.set;
  const uint32_t shrunk = tighten_radii(m, samples.value(), epsilon, 0.85f * epsilon, tight);
  EXPECT_GT(shrunk, 0u);
  EXPECT_EQ(sample_coverage(samples.value().points, tight.spheres, epsilon),
            sample_coverage(samples.value().points, loose.set.spheres, epsilon));
  ASSERT_EQ(tight.spheres.size(), loose.set.spheres.size());
  uint32_t smaller = 0;
  for (size_t k = 0; k < tight.spheres.size(); ++k) {
    EXPECT_LE(tight.spheres[k].sphere.radius, loose.set.spheres[k].sphere.radius);
    EXPECT_EQ(tight.spheres[k].sphere.center, loose.set.spheres[k].sphere.center);
    smaller += tight.spheres[k].sphere.radius < loose.set.spheres[k].sphere.radius ? 1 : 0;
    for (const SurfaceSample& c : tight.contacts_of(k))
      EXPECT_LE(glm::distance(contact_point(m, c), tight.spheres[k].sphere.center),
                tight.spheres[k].sphere.radius * 1.000001f);
  }
  EXPECT_EQ(smaller, shrunk);
}

// The shell estimate of the outside volume against the closed form: a ball of radius 1.05 in
// the cube [-1, 1]^3 puts six caps of height 0.05 outside.
TEST(PolishSpheres, OutsideShellEstimatesCapVolume) {
  const TriangleMesh m = test::box({-1, -1, -1}, {1, 1, 1});
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  auto samples = coverage_samples(m, labels, 50000, 5);
  ASSERT_TRUE(samples.ok());
  auto query = MeshQuery::build(m);
  ASSERT_TRUE(query.ok());
  SphereSet set;
  set.spheres.push_back({});
  set.spheres[0].sphere = {glm::vec3(0.0f), 1.05f};
  PolishOptions po;
  po.epsilon = 0.01f;
  po.max_overhang = 0.1f;
  po.steps = 0;
  auto r = polish_spheres(query.value(), samples.value(), po, set);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const double h = 0.05, caps = 6.0 * std::numbers::pi * h * h * (3.0 * 1.05 - h) / 3.0;
  EXPECT_NEAR(r.value().outside_before, caps, 0.1 * caps);
  EXPECT_EQ(r.value().outside_after, r.value().outside_before);
  EXPECT_EQ(r.value().moved, 0u);
}

// A ball at the centre of a round body grows to the body itself (the best single sphere), no
// further than the overhang bound allows, and stays put.
TEST(PolishSpheres, OneBallInASphereBecomesTheSphere) {
  const TriangleMesh m = test::icosphere(4);
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  auto samples = coverage_samples(m, labels, 20000, 5);
  ASSERT_TRUE(samples.ok());
  auto query = MeshQuery::build(m);
  ASSERT_TRUE(query.ok());
  SphereSet set;
  set.spheres.push_back({});
  set.spheres[0].sphere = {glm::vec3(0.0f), 0.9f};  // covers nothing yet
  PolishOptions po;
  po.epsilon = 0.01f;
  po.max_overhang = 0.02f;
  po.outside_price = 0.1f * 20000.0f / 4.19f;  // weight 0.1
  po.first_step = 0.1f;
  po.steps = 7;
  po.moves_per_step = 20;
  auto r = polish_spheres(query.value(), samples.value(), po, set);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().moved, 1u);
  EXPECT_GE(r.value().coverage_after, 0.99);
  EXPECT_LT(glm::length(set.spheres[0].sphere.center), 0.01f);
  // The overhang bound held: no further out than max_overhang beyond the (inscribed) surface.
  EXPECT_LE(set.spheres[0].sphere.radius, query.value().distance(set.spheres[0].sphere.center) + 0.02f);
}

// The polish tests' case: a budgeted, unpolished box fit, its coverage samples and mesh query,
// and polish options at the fit's own epsilon and overhang bound.
struct PolishCase {
  TriangleMesh mesh = test::box({-0.5f, -0.1f, -0.1f}, {0.5f, 0.1f, 0.1f});
  BodyFit fit;
  CoverageSamples samples;
  std::optional<MeshQuery> query;  // none when the build failed (the test then fails)
  PolishOptions options;
};

PolishCase polish_case() {
  PolishCase c;
  const std::vector<uint32_t> labels(c.mesh.triangles.size(), 0);
  BodyFitOptions o;
  o.max_spheres = 10;
  o.polish_weight = 0.0f;
  o.tighten = false;
  c.fit = fit(c.mesh, labels, one_region(c.mesh), o);
  auto samples = coverage_samples(c.mesh, labels, 20000, 5);
  EXPECT_TRUE(samples.ok());
  if (samples) c.samples = std::move(samples).value();
  auto query = MeshQuery::build(c.mesh);
  EXPECT_TRUE(query.ok());
  if (query) c.query.emplace(std::move(query).value());
  c.options.epsilon = o.coverage_epsilon * c.fit.diagonal;
  c.options.max_overhang = o.max_overhang * c.fit.diagonal;
  c.options.outside_price = 0.6f * 20000.0f / 0.04f;
  c.options.first_step = c.options.epsilon;
  return c;
}

// On a budgeted box fit: polishing keeps defining points inside (at least one per sphere),
// moves only within the overhang bound, and raises coverage minus priced outside volume by its
// own estimate.
TEST(PolishSpheres, KeepsDefiningPointsAndRaisesTheScore) {
  const PolishCase pc = polish_case();
  ASSERT_TRUE(pc.query && !pc.samples.points.empty());
  const TriangleMesh& m = pc.mesh;
  const BodyFit& f = pc.fit;
  PolishOptions po = pc.options;
  SphereSet set = f.set;
  auto r = polish_spheres(*pc.query, pc.samples, po, set);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_GT(r.value().moved, 0u);
  const PolishStats& st = r.value();
  EXPECT_GT(st.coverage_after * 20000.0 - po.outside_price * st.outside_after,
            st.coverage_before * 20000.0 - po.outside_price * st.outside_before);
  EXPECT_EQ(sample_coverage(pc.samples.points, set.spheres, po.epsilon), st.coverage_after);
  SphereSet again = f.set;  // deterministic: the same input gives the same spheres bit for bit
  ASSERT_TRUE(polish_spheres(*pc.query, pc.samples, po, again).ok());
  ASSERT_EQ(again.spheres.size(), set.spheres.size());
  EXPECT_EQ(std::memcmp(again.spheres.data(), set.spheres.data(), set.spheres.size() * sizeof(FittedSphere)), 0);
  ASSERT_EQ(set.spheres.size(), f.set.spheres.size());
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    const Sphere& s = set.spheres[k].sphere;
    EXPECT_GE(set.spheres[k].contact_count, std::min(1u, f.set.spheres[k].contact_count));
    EXPECT_LE(set.spheres[k].contact_count, f.set.spheres[k].contact_count);
    for (const SurfaceSample& c : set.contacts_of(k))
      EXPECT_LE(glm::distance(contact_point(m, c), s.center), s.radius * 1.000001f);
    const Sphere& before = f.set.spheres[k].sphere;
    EXPECT_LE(s.radius - pc.query->distance(s.center),
              std::max(po.max_overhang, before.radius - pc.query->distance(before.center)) + 1e-6f);
  }
}

TEST(BodyFit, SphereBudgetIsHonouredExactly) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  o.max_spheres = 0;
  const size_t free_count = fit(m, labels, one_region(m), o).set.spheres.size();
  ASSERT_GT(free_count, 4u);
  for (uint32_t budget : {1u, 3u, uint32_t(free_count - 1)}) {
    o.max_spheres = budget;
    EXPECT_EQ(fit(m, labels, one_region(m), o).set.spheres.size(), budget);
  }
  auto specs = one_region(m);
  specs[0].max_spheres = 2;
  o.max_spheres = 0;
  EXPECT_EQ(fit(m, labels, specs, o).set.spheres.size(), 2u);
}

TEST(BodyFit, DefaultBudgetIsTheConstantOrOnePerRegion) {
  BodyFitOptions o;
  EXPECT_EQ(o.max_spheres, kDefaultBudget);
  EXPECT_EQ(total_budget(o, 14), kDefaultMaxSpheres);
  EXPECT_EQ(total_budget(o, kDefaultMaxSpheres + 7), kDefaultMaxSpheres + 7);
  o.max_spheres = 20;
  EXPECT_EQ(total_budget(o, 14), 20u);
  o.max_spheres = 0;
  EXPECT_EQ(total_budget(o, 500), 0u);
}

// More regions than the default budget: the default gives one sphere each instead of failing;
// the same number asked for explicitly is refused.
TEST(BodyFit, DefaultBudgetGrowsToOneSpherePerRegion) {
  const uint32_t regions = kDefaultMaxSpheres + 2;
  TriangleMesh m;
  std::vector<uint32_t> labels;
  std::vector<RegionFitSpec> specs;
  for (uint32_t r = 0; r < regions; ++r) {
    const glm::vec3 lo(0.3f * float(r % 16), 0.3f * float(r / 16), 0.0f);
    const TriangleMesh b = test::box(lo, lo + glm::vec3(0.2f, 0.1f, 0.1f));
    const uint32_t base = uint32_t(m.positions.size()), first = uint32_t(m.triangles.size());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    for (const glm::uvec3& t : b.triangles) m.triangles.push_back(t + glm::uvec3(base));
    labels.resize(m.triangles.size(), r);
    std::vector<uint32_t> tris(b.triangles.size());
    std::iota(tris.begin(), tris.end(), first);
    specs.push_back({r, principal_axis(m, tris, lo), 1, 0});
  }
  BodyFitOptions o;
  o.gap_samples = 20000;
  const BodyFit f = fit(m, labels, specs, o);
  EXPECT_EQ(f.max_spheres, regions);
  ASSERT_EQ(f.set.spheres.size(), regions);
  std::vector<uint32_t> per_region(regions, 0);
  for (const FittedSphere& s : f.set.spheres) ++per_region.at(s.region);
  EXPECT_EQ(std::count(per_region.begin(), per_region.end(), 1u), regions);
  o.max_spheres = kDefaultMaxSpheres;
  auto refused = fit_body(m, labels, specs, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("max-spheres"), std::string::npos);
}

TEST(BodyFit, RaysOnlySeeTheirRegion) {
  const TriangleMesh m = capsule();
  std::vector<uint32_t> labels(m.triangles.size());
  std::vector<uint32_t> left, right;
  for (uint32_t t = 0; t < m.triangles.size(); ++t) {
    const glm::uvec3 tri = m.triangles[t];
    const float x = (m.positions[tri.x].x + m.positions[tri.y].x + m.positions[tri.z].x) / 3.0f;
    labels[t] = x < 0.0f ? 0 : 1;
    (x < 0.0f ? left : right).push_back(t);
  }
  std::vector<RegionFitSpec> specs(2);
  specs[0] = {0, principal_axis(m, left, {-10, 0, 0}), 1, 0};
  specs[1] = {1, principal_axis(m, right, {0, 0, 0}), 1, 0};
  BodyFitOptions o;
  const BodyFit f = fit(m, labels, specs, o);
  ASSERT_EQ(f.regions.size(), 2u);
  for (size_t s = 0; s < f.set.spheres.size(); ++s)
    for (const SurfaceSample& c : f.set.contacts_of(s)) EXPECT_EQ(labels[c.triangle], f.set.spheres[s].region);
  // Stable order: region 0's spheres first, levels ascending, gap spheres after.
  for (size_t s = 1; s < f.set.spheres.size(); ++s) {
    const FittedSphere &a = f.set.spheres[s - 1], &b = f.set.spheres[s];
    EXPECT_LE(a.region, b.region);
    if (a.region == b.region && b.level != kGapLevel) {
      EXPECT_LT(a.level, b.level);
    }
  }
}

TEST(BodyFit, SameInputSameSpheresBitForBit) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  o.method = FitMethod::kM1A;
  const BodyFit a = fit(m, labels, one_region(m), o), b = fit(m, labels, one_region(m), o);
  ASSERT_EQ(a.set.spheres.size(), b.set.spheres.size());
  EXPECT_EQ(std::memcmp(a.set.spheres.data(), b.set.spheres.data(), a.set.spheres.size() * sizeof(FittedSphere)), 0);
  ASSERT_EQ(a.set.contacts.size(), b.set.contacts.size());
  EXPECT_EQ(std::memcmp(a.set.contacts.data(), b.set.contacts.data(), a.set.contacts.size() * sizeof(SurfaceSample)), 0);
}

TEST(BodyFit, AbsurdParametersAreRefusedWithTheirName) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  auto message = [&](BodyFitOptions o, uint32_t per_level = 1) {
    auto specs = one_region(m);
    specs[0].per_level = per_level;
    auto r = fit_body(m, labels, specs, o);
    return r.ok() ? std::string() : r.error().message;
  };
  BodyFitOptions o;
  o.rays = 2;
  EXPECT_NE(message(o).find("rays"), std::string::npos);
  o = {};
  o.pd = 1.0f;
  EXPECT_NE(message(o).find("pd"), std::string::npos);
  o = {};
  EXPECT_NE(message(o, 3).find("3"), std::string::npos);  // 3 does not divide 80
  o.delta = -1.0f;
  EXPECT_NE(message(o).find("delta"), std::string::npos);
  o = {};
  o.delta = std::nanf("");
  EXPECT_NE(message(o).find("delta"), std::string::npos);
  EXPECT_FALSE(fit_body(m, std::vector<uint32_t>(3, 0), one_region(m), BodyFitOptions{}).ok());
}

// A second sweep starts where the first ended and takes only moves that raise the score, so on
// this box (where the first sweep leaves moves) it scores better by its own estimate, and the
// overhang bound stays that of the spheres on entry.
TEST(PolishSpheres, SecondSweepScoresAtLeastAsWell) {
  const PolishCase pc = polish_case();
  ASSERT_TRUE(pc.query && !pc.samples.points.empty());
  const BodyFit& f = pc.fit;
  PolishOptions po = pc.options;
  auto score = [&](const PolishStats& st) { return st.coverage_after * 20000.0 - po.outside_price * st.outside_after; };
  SphereSet one = f.set, two = f.set;
  auto r1 = polish_spheres(*pc.query, pc.samples, po, one);
  ASSERT_TRUE(r1.ok()) << r1.error().message;
  po.sweeps = 2;
  auto r2 = polish_spheres(*pc.query, pc.samples, po, two);
  ASSERT_TRUE(r2.ok()) << r2.error().message;
  EXPECT_EQ(r2.value().coverage_before, r1.value().coverage_before);
  EXPECT_GT(score(r2.value()), score(r1.value()));
  EXPECT_GE(r2.value().moved, r1.value().moved);
  ASSERT_EQ(two.spheres.size(), f.set.spheres.size());
  for (size_t k = 0; k < two.spheres.size(); ++k) {
    const Sphere& s = two.spheres[k].sphere;
    const Sphere& before = f.set.spheres[k].sphere;
    EXPECT_LE(s.radius - pc.query->distance(s.center),
              std::max(po.max_overhang, before.radius - pc.query->distance(before.center)) + 1e-6f);
    EXPECT_GE(two.spheres[k].contact_count, std::min(1u, f.set.spheres[k].contact_count));
  }
}


// A box 2 × 0.4 × 2 whose posed copy is squashed to 0.3 thick (the top face moved down 0.1): the
// "flank collapse" of a bent body, in closed form.
struct SquashedBox {
  TriangleMesh rest = test::box({-1.0f, -0.2f, -1.0f}, {1.0f, 0.2f, 1.0f});
  TriangleMesh posed = rest;
  SquashedBox() {
    for (glm::vec3& p : posed.positions)
      if (p.y > 0.0f) p.y = 0.1f;
  }
  // Distance from a point inside the posed box to its surface: the nearest face plane.
  static float posed_depth(const glm::vec3& c) {
    return std::min({c.x + 1.0f, 1.0f - c.x, c.y + 0.2f, 0.1f - c.y, c.z + 1.0f, 1.0f - c.z});
  }
};

// The squashed box with what the gap pass and polish need on it: samples, a caster, the rest
// query and a query of the posed copy.
struct SquashedBoxFit : SquashedBox {
  std::vector<uint32_t> labels = std::vector<uint32_t>(rest.triangles.size(), 0);
  CoverageSamples samples = coverage_samples(rest, labels, 4000, 5).value();
  RayCaster caster = RayCaster::create(rest, labels).value();
  MeshQuery query = MeshQuery::build(rest).value();
  std::vector<MeshQuery> posed_queries;
  SquashedBoxFit() { posed_queries.push_back(MeshQuery::build(posed).value()); }
  // The posed bound of sphere k of `set`, from the box's planes: its centre moves with its seed.
  float posed_bound(const SphereSet& set, size_t k) const {
    const SurfaceSample& seed = set.contacts_of(k)[0];
    const glm::vec3 c = set.spheres[k].sphere.center + contact_point(posed, seed) - contact_point(rest, seed);
    return set.spheres[k].sphere.radius - posed_depth(c);
  }
};

// Built on the mesh itself, the posed pricing is the rest pricing bit for bit (r - distance(c),
// what polish_spheres bounds); on a rigidly moved copy it is the same bound up to rounding.
TEST(PosedOverhang, OnTheRestMeshItIsTheRestBoundAndARigidMotionKeepsIt) {
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  const CoverageSamples samples = coverage_samples(m, labels, 300, 7).value();
  const MeshQuery query = MeshQuery::build(m).value();
  const MeshQuery same = MeshQuery::build(m).value();
  TriangleMesh moved = m;
  const glm::vec3 shift(0.3f, -0.2f, 0.7f);
  const float a = 0.9f;  // about z, then shifted
  for (glm::vec3& p : moved.positions)
    p = glm::vec3(std::cos(a) * p.x - std::sin(a) * p.y, std::sin(a) * p.x + std::cos(a) * p.y, p.z) + shift;
  const MeshQuery rigid = MeshQuery::build(moved).value();
  for (size_t i = 0; i < samples.points.size(); ++i)
    for (float r : {0.02f, 0.05f, 0.09f}) {
      const Sphere s{samples.points[i] - samples.normals[i] * r, r + 0.01f};  // an inflated ball
      ASSERT_TRUE(query.inside(s.center));
      const float rest = s.radius - query.distance(s.center);
      EXPECT_EQ(posed_overhang_bound(m, samples.samples[i], s, same), rest) << i;
      EXPECT_NEAR(posed_overhang_bound(m, samples.samples[i], s, rigid), rest, 2e-5f) << i;
    }
}

// On the squashed box a medial ball grown from the top or bottom (radius 0.2, the half thickness)
// sticks out of the posed box by 2r - 0.3 = 0.1; priced on the posed copy with a cap c, the gap
// pass grows every such ball only to the closed-form r* = (0.3 + c) / 2, and every gap sphere it
// adds stays within c (plus the < epsilon its defining points may grow it) of the posed box,
// by an independent reference (the seed's posed point, the box's face planes).
TEST(PosedOverhang, GapBallsWhosePosedOverhangIsLargerLoseToSmallerOnes) {
  const SquashedBoxFit box;
  constexpr float kCap = 0.02f, kEpsilon = 0.01f;
  GapFillOptions o;
  o.epsilon = kEpsilon;
  o.coverage_target = 0.9f;
  SphereSet plain;
  ASSERT_TRUE(close_gaps(box.caster, box.query, box.samples, o, SphereSet{}, plain).ok());
  float plain_worst = 0.0f;
  for (size_t k = 0; k < plain.spheres.size(); ++k) plain_worst = std::max(plain_worst, box.posed_bound(plain, k));
  EXPECT_GT(plain_worst, kCap + kEpsilon);  // unpriced, the half-thickness balls stick out by ~0.1

  o.posed = box.posed_queries;
  o.max_posed_overhang = kCap;
  SphereSet priced;
  auto stats = close_gaps(box.caster, box.query, box.samples, o, SphereSet{}, priced);
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  EXPECT_GE(stats.value().coverage_after, 0.9);
  uint32_t flat = 0;
  for (size_t k = 0; k < priced.spheres.size(); ++k) {
    const Sphere& s = priced.spheres[k].sphere;
    const float bound = box.posed_bound(priced, k);
    EXPECT_NEAR(posed_overhang_bound(box.rest, priced.contacts_of(k)[0], s, box.posed_queries[0]), bound, 1e-5f) << k;
    EXPECT_LE(bound, kCap + kEpsilon) << k;
    // Seeds on the top or bottom face away from the sides: the centre lies r* from that face.
    const glm::vec3 seed = contact_point(box.rest, priced.contacts_of(k)[0]);
    if (std::abs(seed.y) < 0.19f || std::abs(seed.x) > 0.7f || std::abs(seed.z) > 0.7f) continue;
    ++flat;
    EXPECT_NEAR(std::abs(seed.y - s.center.y), 0.5f * (0.3f + kCap), 1e-4f) << k;
  }
  EXPECT_GT(flat, 0u);

  SphereSet again;
  ASSERT_TRUE(close_gaps(box.caster, box.query, box.samples, o, SphereSet{}, again).ok());
  ASSERT_EQ(again.spheres.size(), priced.spheres.size());
  EXPECT_EQ(std::memcmp(again.spheres.data(), priced.spheres.data(), priced.spheres.size() * sizeof(FittedSphere)), 0);
}

// Polish given the posed copy moves gap spheres only where their touched sample stays inside and
// their posed bound (by the box's planes, as above) within max(limit, its bound on entry).
TEST(PosedOverhang, PolishKeepsGapSpheresWithinTheirPosedBound) {
  const SquashedBoxFit box;
  constexpr float kCap = 0.02f;
  GapFillOptions o;
  o.epsilon = 0.01f;
  o.coverage_target = 0.9f;
  o.posed = box.posed_queries;
  o.max_posed_overhang = kCap;
  SphereSet set;
  ASSERT_TRUE(close_gaps(box.caster, box.query, box.samples, o, SphereSet{}, set).ok());
  std::vector<float> entry;
  for (size_t k = 0; k < set.spheres.size(); ++k) entry.push_back(box.posed_bound(set, k));
  const SphereSet before = set;
  PolishOptions po;
  po.epsilon = 0.0085f;
  po.max_overhang = 0.03f;
  po.outside_price = 0.4f * float(box.samples.points.size()) / 1.6f;
  po.first_step = 0.01f;
  po.posed = box.posed_queries;
  po.max_posed_overhang = kCap;
  auto stats = polish_spheres(box.query, box.samples, po, set);
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  EXPECT_GT(stats.value().moved, 0u);
  ASSERT_EQ(set.spheres.size(), before.spheres.size());
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    // The touched sample stays the first defining point, inside the moved sphere.
    EXPECT_EQ(std::memcmp(&set.contacts_of(k)[0], &before.contacts_of(k)[0], sizeof(SurfaceSample)), 0) << k;
    EXPECT_LE(glm::distance(set.spheres[k].sphere.center, contact_point(box.rest, set.contacts_of(k)[0])),
              set.spheres[k].sphere.radius) << k;
    EXPECT_LE(box.posed_bound(set, k), std::max(kCap, entry[k]) + 1e-5f) << k;
  }
}

// fit_body with posed positions: the same spheres bit for bit on every run, the default fit's
// without them, and bad posed input refused by name.
TEST(PosedOverhang, BodyFitWithPosesIsDeterministicAndChecksItsInput) {
  const SquashedBox box;  // a posed copy of the wrong mesh (8 vertices)
  const TriangleMesh m = capsule();
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  BodyFitOptions o;
  TriangleMesh bent = m;
  for (glm::vec3& p : bent.positions)
    if (p.x > 0.0f)
      p = glm::vec3(p.x * std::cos(0.6f) - p.y * std::sin(0.6f), p.x * std::sin(0.6f) + p.y * std::cos(0.6f), p.z);
  o.posed_positions = {bent.positions};
  o.posed_overhang = 0.01f;
  const BodyFit a = fit(m, labels, one_region(m), o), b = fit(m, labels, one_region(m), o);
  ASSERT_EQ(a.set.spheres.size(), b.set.spheres.size());
  EXPECT_EQ(std::memcmp(a.set.spheres.data(), b.set.spheres.data(), a.set.spheres.size() * sizeof(FittedSphere)), 0);
  o.posed_overhang = 0.0f;  // off: the rest-pose fit
  const BodyFit off = fit(m, labels, one_region(m), o), plain = fit(m, labels, one_region(m), BodyFitOptions{});
  ASSERT_EQ(off.set.spheres.size(), plain.set.spheres.size());
  const size_t bytes = off.set.spheres.size() * sizeof(FittedSphere);
  EXPECT_EQ(std::memcmp(off.set.spheres.data(), plain.set.spheres.data(), bytes), 0);
  o.posed_overhang = 0.01f;
  o.posed_positions = {box.posed.positions};
  auto r = fit_body(m, labels, one_region(m), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("posed positions[0]"), std::string::npos) << r.error().message;
  o.posed_overhang = std::nanf("");
  r = fit_body(m, labels, one_region(m), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("posed overhang"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace spherig
