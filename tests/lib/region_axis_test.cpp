#include "spherig/region_axis.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include <glm/gtc/matrix_transform.hpp>

namespace spherig {
namespace {

// A closed box with half extents `h`, rotated by `rot`, centred at `c`.
TriangleMesh box(glm::vec3 h, const glm::mat4& rot, glm::vec3 c) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 p((i & 1 ? 1 : -1) * h.x, (i & 2 ? 1 : -1) * h.y, (i & 4 ? 1 : -1) * h.z);
    m.positions.push_back(glm::vec3(rot * glm::vec4(p, 1.0f)) + c);
  }
  const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

std::vector<uint32_t> all(const TriangleMesh& m) {
  std::vector<uint32_t> t(m.triangles.size());
  std::iota(t.begin(), t.end(), 0u);
  return t;
}

TEST(SymmetricEigen, RecoversARotatedDiagonalMatrix) {
  const glm::dmat3 r = glm::dmat3(glm::rotate(glm::dmat4(1.0), 0.7, glm::normalize(glm::dvec3(1, 2, 3))));
  const glm::dmat3 d(glm::dvec3(5, 0, 0), glm::dvec3(0, 2, 0), glm::dvec3(0, 0, 0.5));
  const glm::dmat3 a = r * d * glm::transpose(r);
  double m[3][3], values[3], vectors[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m[i][j] = a[j][i];
  symmetric_eigen(m, values, vectors);
  EXPECT_NEAR(values[0], 5.0, 1e-12);
  EXPECT_NEAR(values[1], 2.0, 1e-12);
  EXPECT_NEAR(values[2], 0.5, 1e-12);
  // Each column is an eigenvector: A v = λ v.
  for (int k = 0; k < 3; ++k) {
    const glm::dvec3 v(vectors[0][k], vectors[1][k], vectors[2][k]);
    const glm::dvec3 av = a * v;
    EXPECT_NEAR(glm::length(av - values[k] * v), 0.0, 1e-12);
  }
}

TEST(PrincipalAxis, LongBoxAxisIsItsLongEdgeWithExactExtent) {
  const glm::mat4 rot = glm::rotate(glm::mat4(1.0f), 0.5f, glm::normalize(glm::vec3(0, 0, 1)));
  const glm::vec3 centre(1, 2, 3);
  const TriangleMesh m = box({0.2f, 1.5f, 0.3f}, rot, centre);
  const RegionAxis a = principal_axis(m, all(m), centre - glm::vec3(rot[1]) * 10.0f);
  const glm::vec3 expected = glm::vec3(rot[1]);  // the box's y axis, pointing away from the hint
  EXPECT_NEAR(glm::dot(a.direction, expected), 1.0f, 1e-5f);
  EXPECT_NEAR(glm::distance(a.origin, centre), 0.0f, 1e-5f);
  EXPECT_NEAR(std::fabs(glm::dot(a.minor, glm::vec3(rot[0]))), 1.0f, 1e-5f);  // the 0.2 edge
  EXPECT_NEAR(a.low, -1.5f, 1e-5f);
  EXPECT_NEAR(a.high, 1.5f, 1e-5f);
}

TEST(PrincipalAxis, HintFlipsTheDirection) {
  const TriangleMesh m = box({0.2f, 1.0f, 0.3f}, glm::mat4(1.0f), glm::vec3(0));
  EXPECT_GT(principal_axis(m, all(m), {0, -5, 0}).direction.y, 0.99f);
  EXPECT_LT(principal_axis(m, all(m), {0, 5, 0}).direction.y, -0.99f);
}

TEST(PrincipalAxis, EmptyRegionIsAnOrdinaryResult) {
  const TriangleMesh m = box({1, 1, 1}, glm::mat4(1.0f), glm::vec3(0));
  const RegionAxis a = principal_axis(m, {}, glm::vec3(0));
  EXPECT_EQ(a.high - a.low, 0.0f);
  EXPECT_EQ(a.direction, glm::vec3(0, 1, 0));
}

}  // namespace
}  // namespace spherig
