#include "spherig/union_descent.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <numeric>

#include "lib/test_shapes.h"
#include "spherig/body_fit.h"
#include "spherig/gap_fill.h"
#include "spherig/mesh_query.h"
#include "spherig/outside_shell.h"

namespace spherig {
namespace {

std::vector<Sphere> plain(const SphereSet& set) {
  std::vector<Sphere> out;
  for (const FittedSphere& fs : set.spheres) out.push_back(fs.sphere);
  return out;
}

glm::vec3 contact_point(const TriangleMesh& m, const SurfaceSample& c) {
  const glm::uvec3 t = m.triangles[c.triangle];
  return (1.0f - c.barycentric.x - c.barycentric.y) * m.positions[t.x] + c.barycentric.x * m.positions[t.y] +
         c.barycentric.y * m.positions[t.z];
}

// A ball of radius 1.05 centred at (0.02, 0, 0) in the cube [-1, 1]^3 puts six caps outside, of
// heights 0.07 and 0.03 (±x) and 0.05: dV/dr = 2πr·Σh, dV/dc_x = π(a+² - a-²) (the caps' bases,
// a² = r² - (1 ∓ c_x)²), dV/dc_y = 0. The objective's volume gradient against these and against
// central differences of its own volume estimate.
TEST(UnionObjective, VolumeGradientMatchesClosedFormAndFiniteDifferences) {
  const TriangleMesh m = test::box({-1, -1, -1}, {1, 1, 1});
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  auto samples = coverage_samples(m, labels, 200000, 5);
  ASSERT_TRUE(samples.ok());
  UnionDescentOptions o;
  o.epsilon = 0.01f;
  o.target = 0.007f;
  o.ramp = 0.01f;
  o.band = 0.02f;
  o.max_overhang = 0.1f;
  o.outside_price = 1.0f;
  const UnionObjective objective(samples.value(), o);
  const double cx = 0.02, r = 1.05;
  std::vector<Sphere> spheres{{glm::vec3(float(cx), 0.0f, 0.0f), float(r)}};
  UnionObjective::State state;
  objective.measure(spheres, state);
  std::vector<glm::vec4> g, gv;
  objective.gradient(spheres, state, g, gv);
  ASSERT_EQ(gv.size(), 1u);
  const double dv_dr = 2.0 * std::numbers::pi * r * (0.07 + 0.03 + 4 * 0.05);
  const double dv_dcx = std::numbers::pi * ((r * r - (1 - cx) * (1 - cx)) - (r * r - (1 + cx) * (1 + cx)));
  EXPECT_NEAR(gv[0].w, dv_dr, 0.05 * dv_dr);
  EXPECT_NEAR(gv[0].x, dv_dcx, 0.2 * dv_dcx);
  EXPECT_NEAR(gv[0].y, 0.0, 0.2 * dv_dcx);
  EXPECT_NEAR(gv[0].z, 0.0, 0.2 * dv_dcx);
  auto volume = [&](glm::vec3 c, float radius) {
    UnionObjective::State s;
    const std::vector<Sphere> one{{c, radius}};
    objective.measure(one, s);
    return s.volume;
  };
  const float h = o.band;
  const glm::vec3 c = spheres[0].center;
  const double fd_r = (volume(c, float(r) + h) - volume(c, float(r) - h)) / (2.0 * h);
  const double fd_x = (volume(c + glm::vec3(h, 0, 0), float(r)) - volume(c - glm::vec3(h, 0, 0), float(r))) / (2.0 * h);
  EXPECT_NEAR(gv[0].w, fd_r, 0.03 * fd_r);
  EXPECT_NEAR(gv[0].x, fd_x, 0.2 * dv_dcx);
  // The objective's radius derivative: the price times the volume's, minus 1 / ramp per sample
  // in the ramp (the cube's edges and corners are beyond the ball), counted by a loop here.
  double in_ramp = 0.0;
  for (const glm::vec3& p : samples.value().points) {
    const float d = glm::distance(p, c) - float(r);
    in_ramp += d > o.target && d <= o.target + o.ramp ? 1.0 : 0.0;
  }
  ASSERT_GT(in_ramp, 0.0);
  const double expected = o.outside_price * gv[0].w - in_ramp / o.ramp;
  EXPECT_NEAR(g[0].w, expected, 1e-4 * std::abs(expected));
}

// A ball shrunk inside a round body (a notch all round) grows back to the body, the best single
// sphere, no further than the overhang bound, and stays centred.
TEST(DescendUnion, AShrunkBallGrowsBackToTheBody) {
  const TriangleMesh m = test::icosphere(4);
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  auto samples = coverage_samples(m, labels, 20000, 5);
  ASSERT_TRUE(samples.ok());
  auto query = MeshQuery::build(m);
  ASSERT_TRUE(query.ok());
  SphereSet set;
  set.spheres.push_back({});
  set.spheres[0].sphere = {glm::vec3(0.0f), 0.97f};  // 0.03 short of the surface: covers nothing
  UnionDescentOptions o;
  o.epsilon = 0.01f;
  o.target = 0.007f;
  o.ramp = 0.04f;
  o.band = 0.005f;
  o.max_overhang = 0.02f;
  o.outside_price = 0.1f * 20000.0f / 4.19f;  // weight 0.1
  o.first_step = 0.005f;
  o.iterations = 64;
  auto r = descend_union(query.value(), samples.value(), o, set);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const UnionDescentStats& st = r.value();
  EXPECT_EQ(st.coverage_before, 0.0);
  EXPECT_GE(st.coverage_after, 0.99);
  EXPECT_LT(st.objective_after, st.objective_before);
  EXPECT_EQ(st.moved, 1u);
  const Sphere& s = set.spheres[0].sphere;
  EXPECT_LT(glm::length(s.center), 0.01f);
  EXPECT_LE(s.radius, query.value().distance(s.center) + o.max_overhang);
  EXPECT_EQ(sample_coverage(samples.value().points, set.spheres, o.epsilon), st.coverage_after);
}

// A budgeted, polished box fit (what fit_body hands over) and descent options at its scale.
struct DescentCase {
  TriangleMesh mesh = test::box({-0.5f, -0.1f, -0.1f}, {0.5f, 0.1f, 0.1f});
  BodyFit fit;
  CoverageSamples samples;
  UnionDescentOptions options;
};

DescentCase descent_case(uint32_t descent_steps = 0) {
  DescentCase c;
  const std::vector<uint32_t> labels(c.mesh.triangles.size(), 0);
  RegionFitSpec spec;
  std::vector<uint32_t> all(c.mesh.triangles.size());
  std::iota(all.begin(), all.end(), 0u);
  spec.axis = principal_axis(c.mesh, all, {-10, 0, 0});
  BodyFitOptions o;
  o.max_spheres = 10;
  o.tighten = false;
  o.descent_steps = descent_steps;
  auto f = fit_body(c.mesh, labels, std::vector<RegionFitSpec>{spec}, o);
  EXPECT_TRUE(f.ok()) << (f.ok() ? "" : f.error().message);
  if (f) c.fit = std::move(f).value();
  auto samples = coverage_samples(c.mesh, labels, 20000, 5);
  EXPECT_TRUE(samples.ok());
  if (samples) c.samples = std::move(samples).value();
  const float eps = o.coverage_epsilon * c.fit.diagonal;
  c.options.epsilon = 0.85f * eps;
  c.options.target = 0.7f * eps;
  c.options.ramp = eps;
  c.options.band = 0.5f * eps;
  c.options.max_overhang = o.max_overhang * c.fit.diagonal;
  c.options.outside_price = 0.16f * 20000.0f / 0.04f;
  c.options.first_step = 0.25f * eps;
  return c;
}

// On the box fit: the objective falls (measured afresh, and its soft count against a brute-force
// loop over every sample and sphere), the reported coverage is the plain count, every sphere
// keeps a defining point inside (those kept are all inside), its overhang bound and its centre
// inside; the same input gives the same spheres bit for bit.
TEST(DescendUnion, LowersItsObjectiveAndKeepsEachSpheresInvariants) {
  const DescentCase dc = descent_case();
  ASSERT_FALSE(dc.fit.set.spheres.empty());
  ASSERT_FALSE(dc.samples.points.empty());
  auto query = MeshQuery::build(dc.mesh);
  ASSERT_TRUE(query.ok());
  const UnionDescentOptions& o = dc.options;
  SphereSet set = dc.fit.set;
  auto r = descend_union(query.value(), dc.samples, o, set);
  ASSERT_TRUE(r.ok()) << r.error().message;
  const UnionDescentStats& st = r.value();
  EXPECT_GT(st.steps, 0u);
  EXPECT_GT(st.moved, 0u);
  EXPECT_LT(st.objective_after, st.objective_before);
  const UnionObjective objective(dc.samples, o);
  UnionObjective::State state;
  objective.measure(plain(set), state);
  EXPECT_EQ(state.objective, st.objective_after);
  EXPECT_EQ(state.volume, st.outside_after);
  double costs = 0.0;
  for (const glm::vec3& p : dc.samples.points) {
    float d = std::numeric_limits<float>::infinity();
    for (const FittedSphere& fs : set.spheres) d = std::min(d, glm::distance(p, fs.sphere.center) - fs.sphere.radius);
    costs += std::clamp((double(d) - o.target) / o.ramp, 0.0, 1.0);
  }
  EXPECT_NEAR(state.objective - o.outside_price * state.volume, costs, 1e-6 * costs + 1e-3);
  EXPECT_EQ(sample_coverage(dc.samples.points, set.spheres, o.epsilon), st.coverage_after);
  ASSERT_EQ(set.spheres.size(), dc.fit.set.spheres.size());
  for (size_t k = 0; k < set.spheres.size(); ++k) {
    const Sphere& s = set.spheres[k].sphere;
    const Sphere& before = dc.fit.set.spheres[k].sphere;
    EXPECT_GE(set.spheres[k].contact_count, std::min(1u, dc.fit.set.spheres[k].contact_count));
    for (const SurfaceSample& c : set.contacts_of(k))
      EXPECT_LE(glm::distance(contact_point(dc.mesh, c), s.center), s.radius * 1.000001f);
    EXPECT_LE(s.radius - query.value().distance(s.center),
              std::max(o.max_overhang, before.radius - query.value().distance(before.center)) + 1e-6f);
    if (query.value().inside(before.center)) {
      EXPECT_TRUE(query.value().inside(s.center));
    }
  }
  SphereSet again = dc.fit.set;
  ASSERT_TRUE(descend_union(query.value(), dc.samples, o, again).ok());
  ASSERT_EQ(again.spheres.size(), set.spheres.size());
  EXPECT_EQ(std::memcmp(again.spheres.data(), set.spheres.data(), set.spheres.size() * sizeof(FittedSphere)), 0);
  ASSERT_EQ(again.contacts.size(), set.contacts.size());
  EXPECT_EQ(std::memcmp(again.contacts.data(), set.contacts.data(), set.contacts.size() * sizeof(SurfaceSample)), 0);
}

// In fit_body: on by default within a budget the gap pass cannot meet, off with 0 steps, and
// deterministic bit for bit.
TEST(DescendUnion, FitBodyRunsItByDefaultDeterministically) {
  const DescentCase on = descent_case(BodyFitOptions{}.descent_steps), again = descent_case(BodyFitOptions{}.descent_steps);
  const DescentCase off = descent_case(0);
  EXPECT_GT(on.fit.descended, 0u);
  EXPECT_EQ(off.fit.descended, 0u);
  ASSERT_EQ(on.fit.set.spheres.size(), again.fit.set.spheres.size());
  EXPECT_EQ(std::memcmp(on.fit.set.spheres.data(), again.fit.set.spheres.data(),
                        on.fit.set.spheres.size() * sizeof(FittedSphere)),
            0);
  ASSERT_EQ(on.fit.set.contacts.size(), again.fit.set.contacts.size());
  EXPECT_EQ(std::memcmp(on.fit.set.contacts.data(), again.fit.set.contacts.data(),
                        on.fit.set.contacts.size() * sizeof(SurfaceSample)),
            0);
}

// The shell fit_body builds once and hands to polish and descent gives them what they would build.
TEST(DescendUnion, AGivenShellGivesTheSameSpheresAsOneBuiltInside) {
  const DescentCase dc = descent_case();
  ASSERT_FALSE(dc.fit.set.spheres.empty());
  auto query = MeshQuery::build(dc.mesh);
  ASSERT_TRUE(query.ok());
  const OutsideShell shell = outside_shell(dc.samples, dc.options.max_overhang, dc.options.seed);
  ASSERT_FALSE(shell.points.empty());
  auto same = [](const SphereSet& a, const SphereSet& b) {
    return a.spheres.size() == b.spheres.size() && a.contacts.size() == b.contacts.size() &&
           std::memcmp(a.spheres.data(), b.spheres.data(), a.spheres.size() * sizeof(FittedSphere)) == 0 &&
           std::memcmp(a.contacts.data(), b.contacts.data(), a.contacts.size() * sizeof(SurfaceSample)) == 0;
  };
  SphereSet inside = dc.fit.set, given = dc.fit.set;
  ASSERT_TRUE(descend_union(query.value(), dc.samples, dc.options, inside).ok());
  ASSERT_TRUE(descend_union(query.value(), dc.samples, dc.options, given, &shell).ok());
  EXPECT_TRUE(same(inside, given));
  PolishOptions po;
  po.epsilon = dc.options.epsilon;
  po.max_overhang = dc.options.max_overhang;
  po.outside_price = 2.5f * dc.options.outside_price;
  po.first_step = dc.options.epsilon;
  po.seed = dc.options.seed;
  SphereSet polished = dc.fit.set, polished_given = dc.fit.set;
  auto a = polish_spheres(query.value(), dc.samples, po, polished);
  auto b = polish_spheres(query.value(), dc.samples, po, polished_given, &shell);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.value().outside_before, b.value().outside_before);
  EXPECT_TRUE(same(polished, polished_given));
  EXPECT_FALSE(same(polished, dc.fit.set));  // polish moved something: the shell mattered
}

TEST(DescendUnion, BadOptionsAndForeignSamplesAreRefusedWithTheirName) {
  const TriangleMesh m = test::box({-1, -1, -1}, {1, 1, 1});
  const std::vector<uint32_t> labels(m.triangles.size(), 0);
  auto samples = coverage_samples(m, labels, 100, 5);
  ASSERT_TRUE(samples.ok());
  auto query = MeshQuery::build(m);
  ASSERT_TRUE(query.ok());
  SphereSet set;
  set.spheres.push_back({});
  set.spheres[0].sphere = {glm::vec3(0.0f), 1.0f};
  UnionDescentOptions o;
  o.band = 0.01f;
  auto r = descend_union(query.value(), samples.value(), o, set);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("ramp"), std::string::npos);
  o.ramp = 0.01f;
  o.band = std::nanf("");
  r = descend_union(query.value(), samples.value(), o, set);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("band"), std::string::npos);
  // Samples drawn on another mesh: a triangle this query's mesh does not have, named by both passes.
  o.band = 0.01f;
  CoverageSamples foreign = samples.value();
  foreign.samples[7].triangle = uint32_t(m.triangles.size()) + 3;
  r = descend_union(query.value(), foreign, o, set);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("union descent: sample on triangle 15 of a mesh with 12"), std::string::npos)
      << r.error().message;
  auto p = polish_spheres(query.value(), foreign, PolishOptions{}, set);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("polish: sample on triangle 15 of a mesh with 12"), std::string::npos)
      << p.error().message;
  BodyFitOptions fo;
  for (float w : {-1.0f, std::nanf(""), std::numeric_limits<float>::infinity()}) {
    fo.descent_weight = w;
    const Status v = validate_body_fit({}, fo);
    ASSERT_FALSE(v.ok());
    EXPECT_NE(v.message().find("descent weight"), std::string::npos);
  }
}

}  // namespace
}  // namespace spherig
