#include "spherig/metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "lib/test_shapes.h"
#include "spherig/mesh_query.h"
#include "spherig/surface_sampling.h"

namespace spherig {
namespace {

constexpr double kPi = std::numbers::pi;

double ball_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

double box_volume(const VolumeMetrics& v) {
  const glm::dvec3 e = glm::dvec3(v.box_max) - glm::dvec3(v.box_min);
  return e.x * e.y * e.z;
}

// |count - n p| within k binomial standard deviations.
void expect_binomial(double count, double n, double p, double k = 3.0) {
  EXPECT_NEAR(count, n * p, k * std::sqrt(n * p * (1 - p))) << "n " << n << " p " << p;
}

MetricsOptions fast_options() {
  MetricsOptions o;
  o.surface_samples = 20000;
  o.volume_points = 200000;
  return o;
}

TEST(EvaluateSphereSet, CircumsphereOfIcosphereCoversAllAndOverhangsByTheChordGap) {
  const TriangleMesh mesh = test::icosphere(4);  // 5120 triangles
  ASSERT_EQ(mesh.triangles.size(), 5120u);
  float r = 0.0f;
  for (const glm::vec3& v : mesh.positions) r = std::max(r, glm::length(v));
  const Sphere ball{glm::vec3(0.0f), r};
  const float diagonal = bounding_box_diagonal(mesh);
  auto result = evaluate_sphere_set(mesh, std::span(&ball, 1), diagonal);  // METRICS.md defaults
  ASSERT_TRUE(result.ok()) << result.error().message;
  const SphereSetMetrics& m = result.value();
  EXPECT_EQ(m.surface_samples, 100000u);
  ASSERT_EQ(m.coverage.size(), 4u);
  for (double c : m.coverage) EXPECT_EQ(c, 1.0);
  EXPECT_EQ(m.uncovered_max, 0.0f);
  EXPECT_EQ(m.uncovered_mean, 0.0f);

  // Every Fibonacci point lies outside the inscribed polyhedron; its overhang is its
  // distance to the surface (brute force here), at most r minus the inradius.
  double inradius = INFINITY;
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
    inradius = std::min(inradius, std::abs(glm::dot(a, glm::normalize(glm::cross(b - a, c - a)))));
  }
  auto query = MeshQuery::build(mesh);
  ASSERT_TRUE(query.ok());
  std::vector<glm::vec3> unit(256);
  fibonacci_points(unit);
  double max_gap = 0.0, sum_gap = 0.0;
  for (uint32_t j = 0; j < 256; ++j) {
    const glm::vec3 q = r * unit[j];
    ASSERT_NEAR(glm::length(q), r, 1e-6);
    const double d = query.value().distance(q);
    max_gap = std::max(max_gap, d), sum_gap += d;
  }
  EXPECT_EQ(m.overhang_points, 256u);
  EXPECT_NEAR(m.overhang_max, max_gap, 1e-7);
  EXPECT_NEAR(m.overhang_mean, sum_gap / 256, 1e-7);
  EXPECT_LE(m.overhang_max, r - inradius + 1e-6);
  EXPECT_GE(m.overhang_max, 0.5 * (r - inradius));
  EXPECT_EQ(m.hausdorff, m.overhang_max);

  // Volumes: the mesh lies in the ball, so every mesh point is a union point; the union
  // points outside the mesh estimate the ball minus the polyhedron.
  ASSERT_TRUE(m.volume.has_value());
  const VolumeMetrics& v = *m.volume;
  EXPECT_EQ(v.points, 1000000u);
  EXPECT_EQ(v.in_both, v.in_mesh);
  EXPECT_EQ(v.covered, 1.0);
  const double v_mesh = test::volume(mesh), v_box = box_volume(v);
  expect_binomial(v.in_mesh, v.points, v_mesh / v_box);
  expect_binomial(v.in_union - v.in_both, v.points, (ball_volume(r) - v_mesh) / v_box);
  const double expected_outside = (ball_volume(r) - v_mesh) / v_mesh;
  EXPECT_NEAR(v.outside, expected_outside, 0.25 * expected_outside);  // ~300 points: ±3σ ≈ ±17 %
  EXPECT_NEAR(v.iou, v_mesh / ball_volume(r), 1e-3);
}

TEST(EvaluateSphereSet, SphereInsideBoxHasNoOutsideVolume) {
  const TriangleMesh mesh = test::box({0, 0, 0}, {2, 1.5f, 1});
  const Sphere s{{1, 0.75f, 0.5f}, 0.4f};
  const MetricsOptions options = fast_options();
  auto result = evaluate_sphere_set(mesh, std::span(&s, 1), bounding_box_diagonal(mesh), options);
  ASSERT_TRUE(result.ok()) << result.error().message;
  const SphereSetMetrics& m = result.value();
  // The ball is 0.1 from the nearest face: no sample within 2 % D (0.054).
  for (double c : m.coverage) EXPECT_EQ(c, 0.0);
  const double farthest = std::sqrt(1.0 + 0.75 * 0.75 + 0.5 * 0.5) - 0.4;  // to a corner
  EXPECT_LE(m.uncovered_max, farthest + 1e-6);
  EXPECT_GE(m.uncovered_max, 0.97 * farthest);
  EXPECT_EQ(m.overhang_points, 0u);
  EXPECT_EQ(m.overhang_max, 0.0f);
  EXPECT_EQ(m.hausdorff, m.uncovered_max);

  ASSERT_TRUE(m.volume.has_value());
  const VolumeMetrics& v = *m.volume;
  EXPECT_EQ(v.in_union, v.in_both);
  EXPECT_EQ(v.outside, 0.0);
  // Given the points in the box, those in the ball are binomial with p = V_ball / V_box.
  const double q = ball_volume(0.4) / 3.0;
  expect_binomial(v.in_both, v.in_mesh, q);
  EXPECT_NEAR(v.covered, q, 3 * std::sqrt(q * (1 - q) / v.in_mesh));
  EXPECT_NEAR(v.iou, v.covered, 1e-12);
}

TEST(EvaluateSphereSet, BallAroundBoxHasIouOfVolumeRatio) {
  const TriangleMesh mesh = test::box({0, 0, 0}, {2, 1.5f, 1});
  const Sphere s{{1, 0.75f, 0.5f}, 1.5f};  // corners at 1.35 from the centre
  auto result = evaluate_sphere_set(mesh, std::span(&s, 1), bounding_box_diagonal(mesh), fast_options());
  ASSERT_TRUE(result.ok()) << result.error().message;
  const SphereSetMetrics& m = result.value();
  for (double c : m.coverage) EXPECT_EQ(c, 1.0);
  EXPECT_EQ(m.uncovered_max, 0.0f);
  EXPECT_EQ(m.overhang_points, 256u);
  // Overhang reference: distance from the Fibonacci points to the box, in closed form.
  std::vector<glm::vec3> unit(256);
  fibonacci_points(unit);
  double max_d = 0.0, sum_d = 0.0;
  for (uint32_t j = 0; j < 256; ++j) {
    const glm::dvec3 p = glm::dvec3(s.center + s.radius * unit[j]);
    const glm::dvec3 outside = glm::max(glm::dvec3(0.0), glm::max(-p, p - glm::dvec3(2, 1.5, 1)));
    max_d = std::max(max_d, glm::length(outside)), sum_d += glm::length(outside);
  }
  EXPECT_NEAR(m.overhang_max, max_d, 1e-5);
  EXPECT_NEAR(m.overhang_mean, sum_d / 256, 1e-5);

  ASSERT_TRUE(m.volume.has_value());
  const VolumeMetrics& v = *m.volume;
  EXPECT_EQ(v.in_both, v.in_mesh);
  const double p = 3.0 / ball_volume(1.5);  // V_box / V_ball
  expect_binomial(v.in_mesh, v.in_union, p);
  EXPECT_NEAR(v.iou, p, 3 * std::sqrt(p * (1 - p) / v.in_union));
}

// Area of the capsule's cylinder triangles that the two cap balls cover, by quadrature. A
// cylinder triangle has its vertices on the two rings x = ±half at two (y, z) positions P, Q
// of one flat face; at chord parameter s its points share (y, z) = (1 − s) P + s Q, at
// distance ρ(s) from the axis, and span an x-interval interpolated from the vertices. Of that
// interval, the parts within √(R² − ρ²) of either ring lie in a cap ball.
double covered_cylinder_area(const TriangleMesh& mesh, double radius, double half) {
  double area = 0.0;
  for (const glm::uvec3& t : mesh.triangles) {
    glm::dvec3 v[3];
    bool cylinder = true;
    for (int k = 0; k < 3; ++k) {
      v[k] = glm::dvec3(mesh.positions[t[k]]);
      cylinder = cylinder && std::abs(v[k].x) == half;
    }
    if (!cylinder) continue;
    const glm::dvec2 p(v[0].y, v[0].z);
    glm::dvec2 q = p;
    double p_lo = INFINITY, p_hi = -INFINITY, q_lo = INFINITY, q_hi = -INFINITY;
    for (const glm::dvec3& w : v) {
      if (glm::dvec2(w.y, w.z) == p) {
        p_lo = std::min(p_lo, w.x), p_hi = std::max(p_hi, w.x);
      } else {
        q = glm::dvec2(w.y, w.z), q_lo = std::min(q_lo, w.x), q_hi = std::max(q_hi, w.x);
      }
    }
    const int n = 4000;
    const double chord = glm::length(q - p);
    for (int i = 0; i < n; ++i) {
      const double s = (i + 0.5) / n;
      const glm::dvec2 yz = p * (1 - s) + q * s;
      const double w = std::sqrt(std::max(0.0, radius * radius - glm::dot(yz, yz)));
      const double lo = (1 - s) * p_lo + s * q_lo, hi = (1 - s) * p_hi + s * q_hi;
      const double near_minus = std::max(0.0, std::min(hi, -half + w) - std::max(lo, -half));
      const double near_plus = std::max(0.0, std::min(hi, half) - std::max(lo, half - w));
      area += (near_minus + near_plus) * chord / n;
    }
  }
  return area;
}

TEST(EvaluateSphereSet, CapsuleEndsLeaveTheLateralAreaUncovered) {
  const float radius = 0.5f, half = 1.0f;
  const TriangleMesh mesh = test::capsule(radius, half, 64, 16);
  const Sphere ends[2] = {{{-half, 0, 0}, radius}, {{half, 0, 0}, radius}};
  MetricsOptions options;
  options.volume_points = 0;
  auto result = evaluate_sphere_set(mesh, ends, bounding_box_diagonal(mesh), options);
  ASSERT_TRUE(result.ok()) << result.error().message;
  const SphereSetMetrics& m = result.value();
  EXPECT_FALSE(m.volume.has_value());

  double total = 0.0, caps = 0.0;
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    total += test::area(mesh, t);
    bool cylinder = true;
    for (int k = 0; k < 3; ++k) cylinder = cylinder && std::abs(mesh.positions[mesh.triangles[t][k]].x) == half;
    if (!cylinder) caps += test::area(mesh, t);
  }
  const double expected = (caps + covered_cylinder_area(mesh, radius, half)) / total;
  const double n = m.surface_samples;
  EXPECT_NEAR(m.coverage[0], expected, 4 * std::sqrt(expected * (1 - expected) / n));
  // The smooth capsule: the caps' share 2R / (2R + L) = 1/3. The flat cylinder faces dip
  // inside the cap balls by up to R sin(π/64) next to each ring, adding about 1 % here.
  EXPECT_GT(m.coverage[0], 1.0 / 3.0);
  EXPECT_NEAR(m.coverage[0], 1.0 / 3.0, 0.02);
  EXPECT_LT(m.coverage[0], m.coverage[3]);
  const double worst = std::sqrt(half * half + radius * radius) - radius;  // mid-cylinder
  EXPECT_LE(m.uncovered_max, worst + 1e-6);
  EXPECT_GE(m.uncovered_max, 0.98 * worst);
}

TEST(EvaluateSphereSet, VoxelPreclassificationKeepsEveryCount) {
  const TriangleMesh mesh =
      test::merged(test::merged(test::box({0, 0, 0}, {2, 2, 2}), test::box({1, 0.5f, 0.5f}, {3, 2.5f, 2.5f})),
                   test::icosphere(3));
  const Sphere spheres[2] = {{{1.5f, 1.2f, 1.3f}, 1.0f}, {{0, 0, 0}, 0.8f}};
  MetricsOptions with = fast_options(), without = fast_options();
  without.voxel_preclassification = false;
  auto a = evaluate_sphere_set(mesh, spheres, bounding_box_diagonal(mesh), with);
  auto b = evaluate_sphere_set(mesh, spheres, bounding_box_diagonal(mesh), without);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_TRUE(a.value().volume && b.value().volume);
  EXPECT_EQ(a.value().volume->in_mesh, b.value().volume->in_mesh);
  EXPECT_EQ(a.value().volume->in_both, b.value().volume->in_both);
  EXPECT_EQ(a.value().volume->in_union, b.value().volume->in_union);
  // The per-point run agrees with the overlap counted once: 8 + 8 − 1 · 1.5 · 1.5 for the
  // boxes, plus the icosphere outside box A (7/8 of it; the octant x, y, z ≥ 0 is inside A).
  const VolumeMetrics& v = *b.value().volume;
  const double expected = 16.0 - 2.25 + 7.0 / 8.0 * test::volume(test::icosphere(3));
  const double p = expected / box_volume(v);
  expect_binomial(v.in_mesh, v.points, p);
}

TEST(EvaluateSphereSet, SameInputSameBitsAndGivenSamplesMatchDrawnOnes) {
  const TriangleMesh mesh = test::capsule(0.5f, 1.0f, 32, 8);
  const Sphere spheres[3] = {{{-1, 0, 0}, 0.55f}, {{0, 0, 0}, 0.5f}, {{1, 0, 0}, 0.45f}};
  const MetricsOptions options = fast_options();
  const float d = bounding_box_diagonal(mesh);
  auto a = evaluate_sphere_set(mesh, spheres, d, options);
  auto b = evaluate_sphere_set(mesh, spheres, d, options);
  auto samples = sample_surface(mesh, options.surface_samples, options.surface_seed);
  ASSERT_TRUE(a.ok() && b.ok() && samples.ok());
  std::vector<glm::vec3> points(samples.value().size());
  evaluate_samples(mesh.positions, mesh.triangles, samples.value(), points);
  auto c = evaluate_sphere_set(mesh, spheres, d, points, options);
  ASSERT_TRUE(c.ok());
  for (const SphereSetMetrics* other : {&b.value(), &c.value()}) {
    const SphereSetMetrics& x = a.value();
    EXPECT_EQ(x.coverage, other->coverage);
    EXPECT_EQ(x.uncovered_max, other->uncovered_max);
    EXPECT_EQ(x.uncovered_mean, other->uncovered_mean);
    EXPECT_EQ(x.overhang_points, other->overhang_points);
    EXPECT_EQ(x.overhang_max, other->overhang_max);
    EXPECT_EQ(x.overhang_mean, other->overhang_mean);
    ASSERT_TRUE(x.volume && other->volume);
    EXPECT_EQ(x.volume->in_mesh, other->volume->in_mesh);
    EXPECT_EQ(x.volume->in_both, other->volume->in_both);
    EXPECT_EQ(x.volume->iou, other->volume->iou);
  }
  EXPECT_GT(a.value().overhang_points, 0u);
  EXPECT_LT(a.value().coverage[0], 1.0);
}

TEST(FibonacciPoints, MatchTheClosedFormAndSpreadEvenly) {
  std::vector<glm::vec3> p(256);
  fibonacci_points(p);
  glm::dvec3 mean(0.0);
  for (size_t i = 0; i < p.size(); ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / 256, phi = i * kPi * (3.0 - std::sqrt(5.0));
    const double rho = std::sqrt(1 - z * z);
    EXPECT_NEAR(p[i].x, rho * std::cos(phi), 1e-6);
    EXPECT_NEAR(p[i].y, rho * std::sin(phi), 1e-6);
    EXPECT_NEAR(p[i].z, z, 1e-7);
    mean += glm::dvec3(p[i]) / 256.0;
  }
  EXPECT_LT(glm::length(mean), 0.01);
}

TEST(EvaluateSphereSet, ReportsLengthsAsPercentOfTheGivenDiagonal) {
  const TriangleMesh mesh = test::box({0, 0, 0}, {1, 1, 1});
  const Sphere s{{0.5f, 0.5f, 0.5f}, 0.25f};
  MetricsOptions options = fast_options();
  options.volume_points = 0;
  auto m = evaluate_sphere_set(mesh, std::span(&s, 1), 10.0f, options);
  ASSERT_TRUE(m.ok());
  EXPECT_EQ(m.value().diagonal, 10.0f);
  EXPECT_DOUBLE_EQ(m.value().percent_of_diagonal(0.5), 5.0);
  EXPECT_NEAR(bounding_box_diagonal(mesh), std::sqrt(3.0f), 1e-6);
}

TEST(EvaluateSphereSet, RejectsBadSpheresDiagonalAndSamples) {
  const TriangleMesh mesh = test::box({0, 0, 0}, {1, 1, 1});
  MetricsOptions options = fast_options();
  EXPECT_FALSE(evaluate_sphere_set(mesh, std::span<const Sphere>(), 1.0f, options).ok());
  const Sphere negative[2] = {{{0, 0, 0}, 1.0f}, {{0, 0, 0}, -1.0f}};
  auto bad = evaluate_sphere_set(mesh, negative, 1.0f, options);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("spheres[1]"), std::string::npos);
  const Sphere nan_centre{{NAN, 0, 0}, 1.0f};
  EXPECT_FALSE(evaluate_sphere_set(mesh, std::span(&nan_centre, 1), 1.0f, options).ok());
  const Sphere good{{0.5f, 0.5f, 0.5f}, 0.5f};
  EXPECT_FALSE(evaluate_sphere_set(mesh, std::span(&good, 1), 0.0f, options).ok());
  EXPECT_FALSE(evaluate_sphere_set(mesh, std::span(&good, 1), NAN, options).ok());
  const glm::vec3 nan_point(NAN, 0, 0);
  EXPECT_FALSE(evaluate_sphere_set(mesh, std::span(&good, 1), 1.0f, std::span(&nan_point, 1), options).ok());
  options.coverage_epsilons = {-0.1f};
  EXPECT_FALSE(evaluate_sphere_set(mesh, std::span(&good, 1), 1.0f, options).ok());
  EXPECT_FALSE(evaluate_sphere_set(TriangleMesh{}, std::span(&good, 1), 1.0f, fast_options()).ok());
}

TEST(EvaluateSphereSet, PerSphereOverhangBlamesTheSphereThatLeavesTheMesh) {
  // Box [0,2]x[0,1.5]x[0,1]: sphere 0 well inside, sphere 1 0.35 out of the +x face, sphere 2
  // 0.3 out of the +y face (the three are disjoint).
  const TriangleMesh mesh = test::box({0, 0, 0}, {2, 1.5f, 1});
  const std::vector<Sphere> spheres = {{{0.5f, 0.75f, 0.5f}, 0.3f}, {{2.05f, 0.4f, 0.5f}, 0.3f}, {{1.0f, 1.6f, 0.5f}, 0.2f}};
  auto result = evaluate_sphere_set(mesh, spheres, bounding_box_diagonal(mesh), fast_options());
  ASSERT_TRUE(result.ok()) << result.error().message;
  const SphereSetMetrics& m = result.value();
  ASSERT_EQ(m.sphere_overhang_max.size(), spheres.size());
  // Reference: the probes of each sphere outside the box and inside no other sphere, their
  // distance to the box in closed form.
  std::vector<glm::vec3> unit(256);
  fibonacci_points(unit);
  const glm::dvec3 hi(2, 1.5, 1);
  double overall = 0.0;
  for (size_t k = 0; k < spheres.size(); ++k) {
    double want = 0.0;
    for (const glm::vec3& f : unit) {
      const glm::vec3 q = spheres[k].center + spheres[k].radius * f;
      bool held = false;
      for (size_t j = 0; j < spheres.size(); ++j)
        held = held || (j != k && glm::distance(q, spheres[j].center) < spheres[j].radius);
      const glm::dvec3 p(q);
      const glm::dvec3 outside = glm::max(glm::dvec3(0.0), glm::max(-p, p - hi));
      if (!held) want = std::max(want, glm::length(outside));
    }
    EXPECT_NEAR(m.sphere_overhang_max[k], want, 1e-5) << "sphere " << k;
    overall = std::max(overall, want);
  }
  EXPECT_EQ(m.sphere_overhang_max[0], 0.0f);
  EXPECT_GT(m.sphere_overhang_max[1], 0.3f);  // 0.35 out of the face, less the probe spacing
  EXPECT_GT(m.sphere_overhang_max[2], 0.2f);
  EXPECT_EQ(*std::max_element(m.sphere_overhang_max.begin(), m.sphere_overhang_max.end()), m.overhang_max);
  EXPECT_NEAR(m.overhang_max, overall, 1e-5);
}

}  // namespace
}  // namespace spherig
