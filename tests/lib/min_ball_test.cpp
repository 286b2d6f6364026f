#include "spherig/min_ball.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include <glm/geometric.hpp>

#include "spherig/random.h"

namespace spherig {
namespace {

using glm::dvec3;

glm::vec3 random_in_cube(Random& rng, float half) {
  return {float((rng.uniform() * 2 - 1) * half), float((rng.uniform() * 2 - 1) * half),
          float((rng.uniform() * 2 - 1) * half)};
}

std::vector<glm::vec3> random_cloud(Random& rng, uint32_t n, float half = 1.0f) {
  std::vector<glm::vec3> p(n);
  for (auto& q : p) q = random_in_cube(rng, half);
  return p;
}

MinBall ball(std::span<const glm::vec3> pts) {
  Result<MinBall> r = min_ball(pts);
  EXPECT_TRUE(r.ok());
  return r.ok() ? r.value() : MinBall{};
}

// Solves the k x k system m x = b (k <= 4) by Gaussian elimination with partial pivoting;
// false when singular relative to `tiny`.
bool solve(double m[4][4], double b[4], int k, double tiny) {
  for (int c = 0; c < k; ++c) {
    int piv = c;
    for (int r = c + 1; r < k; ++r)
      if (std::abs(m[r][c]) > std::abs(m[piv][c])) piv = r;
    if (std::abs(m[piv][c]) <= tiny) return false;
    std::swap(m[c], m[piv]);
    std::swap(b[c], b[piv]);
    for (int r = 0; r < k; ++r) {
      if (r == c) continue;
      const double f = m[r][c] / m[c][c];
      for (int q = c; q < k; ++q) m[r][q] -= f * m[c][q];
      b[r] -= f * b[c];
    }
  }
  for (int c = 0; c < k; ++c) b[c] /= m[c][c];
  return true;
}

// Independent reference: the sphere through s[0..k) with centre in their affine hull, from
// the Gram system G l = |a_j|^2 / 2 with a_j = s_j - s_0.
bool circumsphere(const std::vector<dvec3>& s, dvec3& c, double& r) {
  const int m = int(s.size()) - 1;
  double g[4][4] = {}, rhs[4] = {};
  double scale = 0;
  for (int j = 0; j < m; ++j) {
    for (int q = 0; q < m; ++q) g[j][q] = glm::dot(s[j + 1] - s[0], s[q + 1] - s[0]);
    rhs[j] = 0.5 * g[j][j];
    scale = std::max(scale, g[j][j]);
  }
  if (m > 0 && !solve(g, rhs, m, 1e-9 * scale)) return false;
  c = s[0];
  for (int j = 0; j < m; ++j) c += rhs[j] * (s[j + 1] - s[0]);
  r = glm::distance(c, s[0]);
  return true;
}

// Brute force: the smallest circumsphere of 1-4 points that contains all points.
double brute_force_radius(const std::vector<glm::vec3>& pts) {
  const int n = int(pts.size());
  double best = INFINITY;
  for (int mask = 1; mask < (1 << n); ++mask) {
    if (__builtin_popcount(unsigned(mask)) > 4) continue;
    std::vector<dvec3> s;
    for (int i = 0; i < n; ++i)
      if (mask & (1 << i)) s.push_back(dvec3(pts[i]));
    dvec3 c;
    double r;
    if (!circumsphere(s, c, r) || r >= best) continue;
    bool all = true;
    for (const auto& p : pts) all = all && glm::distance(c, dvec3(p)) <= r * (1 + 1e-9) + 1e-12;
    if (all) best = r;
  }
  return best;
}

void expect_contains_all(const MinBall& b, std::span<const glm::vec3> pts, double rel) {
  for (size_t i = 0; i < pts.size(); ++i)
    EXPECT_LE(glm::distance(dvec3(b.sphere.center), dvec3(pts[i])),
              double(b.sphere.radius) * (1 + rel))
        << "point " << i;
}

bool same_bits(const MinBall& a, const MinBall& b) {
  return std::memcmp(&a.sphere, &b.sphere, sizeof(Sphere)) == 0 && a.support == b.support &&
         a.support_size == b.support_size;
}

TEST(MinBall, MatchesBruteForceOnRandomSmallSets) {
  Random rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const uint32_t n = 1 + rng.below(12);
    const auto pts = random_cloud(rng, n);
    const MinBall b = ball(pts);
    const double ref = brute_force_radius(pts);
    EXPECT_NEAR(b.sphere.radius, ref, 1e-5 * (1 + ref)) << "trial " << trial << " n " << n;
    expect_contains_all(b, pts, 0.0);
    ASSERT_GE(b.support_size, 1u);
    ASSERT_LE(b.support_size, std::min(4u, n));
  }
}

TEST(MinBall, MatchesBruteForceOnRandomCoplanarSets) {
  Random rng(12);
  for (int trial = 0; trial < 200; ++trial) {
    const uint32_t n = 2 + rng.below(11);
    std::vector<glm::vec3> pts(n);
    // A tilted plane through (1, 2, 3), so coplanarity is not an axis coincidence.
    const dvec3 u = glm::normalize(dvec3(1, 1, 0)), v = glm::normalize(dvec3(-1, 1, 2));
    for (auto& p : pts)
      p = glm::vec3(dvec3(1, 2, 3) + (rng.uniform() * 2 - 1) * u + (rng.uniform() * 2 - 1) * v);
    const MinBall b = ball(pts);
    const double ref = brute_force_radius(pts);
    EXPECT_NEAR(b.sphere.radius, ref, 1e-5 * (1 + ref)) << "trial " << trial;
    expect_contains_all(b, pts, 0.0);
  }
}

TEST(MinBall, SupportPointsLieOnTheSphereAndHoldTheCentreInTheirHull) {
  Random rng(13);
  for (int trial = 0; trial < 50; ++trial) {
    const auto pts = random_cloud(rng, 200);
    const MinBall b = ball(pts);
    const dvec3 c(b.sphere.center);
    std::vector<dvec3> s;
    for (uint32_t q = 0; q < b.support_size; ++q) {
      s.push_back(dvec3(pts[b.support[q]]));
      EXPECT_NEAR(glm::distance(c, s.back()), b.sphere.radius, 1e-5);
      if (q > 0) {
        EXPECT_LT(b.support[q - 1], b.support[q]) << "support is ascending";
      }
    }
    // Barycentric coordinates of the centre in the support simplex: all >= 0 (optimality).
    const int m = int(s.size()) - 1;
    double g[4][4] = {}, rhs[4] = {};
    for (int j = 0; j < m; ++j) {
      for (int q = 0; q < m; ++q) g[j][q] = glm::dot(s[j + 1] - s[0], s[q + 1] - s[0]);
      rhs[j] = glm::dot(c - s[0], s[j + 1] - s[0]);
    }
    ASSERT_TRUE(solve(g, rhs, m, 1e-12));
    double sum = 0;
    for (int j = 0; j < m; ++j) {
      EXPECT_GE(rhs[j], -1e-5) << "trial " << trial;
      sum += rhs[j];
    }
    EXPECT_LE(sum, 1 + 1e-5);
  }
}

TEST(MinBall, ClosedFormsCubeCornersAndSphereSurface) {
  std::vector<glm::vec3> cube;
  for (int i = 0; i < 8; ++i) cube.push_back({float(i & 1) * 2, float((i >> 1) & 1) * 2, float((i >> 2) & 1) * 2});
  const MinBall b = ball(cube);
  EXPECT_NEAR(b.sphere.radius, std::sqrt(3.0), 1e-6);
  EXPECT_NEAR(glm::distance(b.sphere.center, glm::vec3(1)), 0.0f, 1e-6f);

  // Fibonacci points on a sphere of radius 3 about (5, -1, 2).
  std::vector<glm::vec3> fib;
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2 * i + 1.0) / n, rho = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
    fib.push_back(glm::vec3(dvec3(5, -1, 2) + 3.0 * dvec3(rho * std::cos(phi), rho * std::sin(phi), z)));
  }
  const MinBall f = ball(fib);
  EXPECT_NEAR(f.sphere.radius, 3.0, 1e-5);
  EXPECT_NEAR(glm::distance(f.sphere.center, glm::vec3(5, -1, 2)), 0.0f, 1e-4f);
}

TEST(MinBall, DuplicatesSinglePointAndEmpty) {
  const std::vector<glm::vec3> same(50, glm::vec3(1, 2, 3));
  const MinBall one = ball(same);
  EXPECT_EQ(one.sphere.radius, 0.0f);
  EXPECT_EQ(one.sphere.center, glm::vec3(1, 2, 3));
  EXPECT_EQ(one.support_size, 1u);

  std::vector<glm::vec3> two;
  for (int i = 0; i < 30; ++i) two.push_back(i % 2 ? glm::vec3(0, 0, 0) : glm::vec3(0, 4, 0));
  const MinBall b2 = ball(two);
  EXPECT_FLOAT_EQ(b2.sphere.radius, 2.0f);
  EXPECT_EQ(b2.sphere.center, glm::vec3(0, 2, 0));
  EXPECT_EQ(b2.support_size, 2u);

  const MinBall empty = ball({});
  EXPECT_EQ(empty.support_size, 0u);
  EXPECT_EQ(empty.sphere.radius, 0.0f);
}

TEST(MinBall, CollinearPointsGiveTheDiametralBallOfTheExtremes) {
  Random rng(14);
  std::vector<glm::vec3> line;
  const glm::vec3 a(1, 1, 1), d = glm::normalize(glm::vec3(1, 2, -0.5f));
  for (int i = 0; i < 100; ++i) line.push_back(a + float(rng.uniform() * 8) * d);
  line.push_back(a);
  line.push_back(a + 8.0f * d);
  const MinBall b = ball(line);
  EXPECT_NEAR(b.sphere.radius, 4.0, 1e-5);
  EXPECT_NEAR(glm::distance(b.sphere.center, a + 4.0f * d), 0.0f, 1e-5f);
  expect_contains_all(b, line, 0.0);
}

TEST(MinBall, CocircularPointsGiveTheCircle) {
  // 80 points on a circle (every quadruple cocircular: the 4-point sphere is degenerate).
  std::vector<glm::vec3> circle;
  for (int i = 0; i < 80; ++i)
    circle.push_back({float(2 * std::cos(i * 0.0785398163)), float(2 * std::sin(i * 0.0785398163)), 1.0f});
  const MinBall b = ball(circle);
  EXPECT_NEAR(b.sphere.radius, 2.0, 1e-6);
  EXPECT_NEAR(glm::distance(b.sphere.center, glm::vec3(0, 0, 1)), 0.0f, 1e-6f);
  expect_contains_all(b, circle, 0.0);
}

TEST(MinBall, LargeSetsAreContainedAndNoLargerThanMeanCentredBall) {
  Random rng(15);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<glm::vec3> pts(20000);
    for (auto& p : pts) {
      p = random_in_cube(rng, 1.0f);
      p *= glm::vec3(3, 1, 0.5f);  // elongated, so the mean is a poor centre
      p.x += p.y * p.y * 2;
    }
    const MinBall b = ball(pts);
    expect_contains_all(b, pts, 0.0);
    dvec3 mean(0);
    for (const auto& p : pts) mean += dvec3(p);
    mean /= double(pts.size());
    double m1 = 0;
    for (const auto& p : pts) m1 = std::max(m1, glm::distance(mean, dvec3(p)));
    EXPECT_LE(b.sphere.radius, m1);
  }
}

TEST(MinBall, WarmStartGivesTheSameBitsAsColdStart) {
  Random rng(16);
  auto pts = random_cloud(rng, 400);
  MinBall prev = ball(pts);
  std::vector<uint32_t> scratch(pts.size());
  for (int frame = 0; frame < 20; ++frame) {
    for (auto& p : pts) p += 0.01f * random_in_cube(rng, 1.0f);  // the set moves a little
    const MinBall cold = ball(pts);
    Result<MinBall> warm = min_ball(pts, std::span(prev.support).first(prev.support_size), scratch);
    ASSERT_TRUE(warm.ok());
    EXPECT_TRUE(same_bits(cold, warm.value())) << "frame " << frame;
    prev = warm.value();
  }
}

TEST(MinBall, WarmSupportOutOfRangeOrRepeatedIsIgnored) {
  Random rng(17);
  const auto pts = random_cloud(rng, 50);
  const MinBall cold = ball(pts);
  std::vector<uint32_t> scratch(pts.size());
  const uint32_t junk[] = {999, 3, 3, 50, 7, 3};
  Result<MinBall> warm = min_ball(pts, junk, scratch);
  ASSERT_TRUE(warm.ok());
  EXPECT_TRUE(same_bits(cold, warm.value()));
}

TEST(MinBall, DeterministicBits) {
  Random rng(18);
  const auto pts = random_cloud(rng, 1000);
  EXPECT_TRUE(same_bits(ball(pts), ball(pts)));
}

TEST(MinBall, RejectsShortScratchAndNonFinitePoints) {
  std::vector<glm::vec3> pts(10, glm::vec3(1));
  std::vector<uint32_t> scratch(9);
  Result<MinBall> s = min_ball(pts, {}, scratch);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("scratch"), std::string::npos);

  pts[4].y = NAN;
  Result<MinBall> nan = min_ball(pts);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().message.find("points[4]"), std::string::npos);
}

}  // namespace
}  // namespace spherig
