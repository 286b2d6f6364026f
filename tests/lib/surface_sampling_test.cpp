#include "spherig/surface_sampling.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "lib/test_shapes.h"

namespace spherig {
namespace {

// Two separate triangles of area 0.5 and 1.5, plus a zero-area one between them.
TriangleMesh one_to_three() {
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {8, 0, 0}, {5, 1, 0}, {9, 0, 0}, {9, 0, 0}};
  m.triangles = {{0, 1, 2}, {3, 6, 7}, {3, 4, 5}};
  return m;
}

TEST(SampleSurface, CountsPerTriangleFollowAreaOneToThree) {
  const uint32_t n = 100000;
  auto samples = sample_surface(one_to_three(), n, 1);
  ASSERT_TRUE(samples.ok()) << samples.error().message;
  uint32_t counts[3] = {0, 0, 0};
  for (const SurfaceSample& s : samples.value()) ++counts[s.triangle];
  EXPECT_EQ(counts[1], 0u) << "zero-area triangle was sampled";
  const double sigma = std::sqrt(n * 0.25 * 0.75);
  EXPECT_NEAR(double(counts[0]), n * 0.25, 4 * sigma);
  EXPECT_NEAR(double(counts[2]), n * 0.75, 4 * sigma);
}

TEST(SampleSurface, PointsAreUniformInsideTheTriangle) {
  // Uniform on the triangle (0,0),(1,0),(0,1): mean (1/3, 1/3), and the share with x > 1/2
  // is the area of the corner triangle: 1/4.
  TriangleMesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.triangles = {{0, 1, 2}};
  const uint32_t n = 100000;
  auto samples = sample_surface(m, n, 7);
  ASSERT_TRUE(samples.ok());
  std::vector<glm::vec3> p(n);
  evaluate_samples(m.positions, m.triangles, samples.value(), p);
  double mx = 0, my = 0;
  uint32_t corner = 0;
  for (const glm::vec3& q : p) {
    ASSERT_GE(q.x, 0.0f);
    ASSERT_GE(q.y, 0.0f);
    ASSERT_LE(q.x + q.y, 1.0f + 1e-6f);
    mx += q.x / n, my += q.y / n;
    corner += q.x > 0.5f;
  }
  const double sigma_mean = std::sqrt(1.0 / 18.0 / n);  // variance of x is 1/18
  EXPECT_NEAR(mx, 1.0 / 3.0, 4 * sigma_mean);
  EXPECT_NEAR(my, 1.0 / 3.0, 4 * sigma_mean);
  EXPECT_NEAR(double(corner), n * 0.25, 4 * std::sqrt(n * 0.25 * 0.75));
}

TEST(SampleSurface, SameSeedSameBits) {
  const TriangleMesh m = test::icosphere(3);
  auto a = sample_surface(m, 5000, 1), b = sample_surface(m, 5000, 1), c = sample_surface(m, 5000, 2);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a.value().size(), b.value().size());
  EXPECT_EQ(std::memcmp(a.value().data(), b.value().data(), a.value().size() * sizeof(SurfaceSample)), 0);
  EXPECT_NE(std::memcmp(a.value().data(), c.value().data(), a.value().size() * sizeof(SurfaceSample)), 0);
}

TEST(SampleSurface, ReskinnedSamplesFollowTheMovedVertices) {
  TriangleMesh m = test::box({0, 0, 0}, {1, 1, 1});
  auto samples = sample_surface(m, 100, 3);
  ASSERT_TRUE(samples.ok());
  std::vector<glm::vec3> rest(100), moved(100);
  evaluate_samples(m.positions, m.triangles, samples.value(), rest);
  for (glm::vec3& v : m.positions) v = v * 2.0f + glm::vec3(1, 0, 0);
  evaluate_samples(m.positions, m.triangles, samples.value(), moved);
  for (size_t i = 0; i < rest.size(); ++i) {
    EXPECT_NEAR(moved[i].x, rest[i].x * 2 + 1, 1e-5);
    EXPECT_NEAR(moved[i].y, rest[i].y * 2, 1e-5);
    EXPECT_NEAR(moved[i].z, rest[i].z * 2, 1e-5);
  }
}

TEST(SampleSurface, RejectsBadIndexNonFiniteAndZeroArea) {
  TriangleMesh m = one_to_three();
  m.triangles.push_back({0, 1, 99});
  auto bad_index = sample_surface(m, 10, 1);
  ASSERT_FALSE(bad_index.ok());
  EXPECT_NE(bad_index.error().message.find("triangles[3]"), std::string::npos);

  m = one_to_three();
  m.positions[2].y = NAN;
  auto bad_position = sample_surface(m, 10, 1);
  ASSERT_FALSE(bad_position.ok());
  EXPECT_NE(bad_position.error().message.find("positions[2]"), std::string::npos);

  TriangleMesh flat;
  flat.positions = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_FALSE(sample_surface(flat, 10, 1).ok());
  EXPECT_TRUE(sample_surface(flat, 0, 1).ok());
}

}  // namespace
}  // namespace spherig
