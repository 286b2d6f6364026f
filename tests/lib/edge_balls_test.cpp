#include "spherig/edge_balls.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <glm/geometric.hpp>

#include "lib/test_shapes.h"
#include "spherig/random.h"

namespace spherig {
namespace {

// The wedge edge along z through the origin whose faces have outward normals at ±half the
// angle between them from +x (dihedral angle between the normals: `angle`).
ConvexEdge wedge(float angle) {
  const float a = 0.5f * angle;
  return {{0.0f, 0.0f, -1.0f}, {0.0f, 0.0f, 1.0f}, {std::cos(a), std::sin(a), 0.0f}, {std::cos(a), -std::sin(a), 0.0f}};
}

TEST(EdgeBalls, BoxHasTwelveConvexEdgesAndItsInsideOutTwinNone) {
  TriangleMesh m = test::box({0.0f, 0.0f, 0.0f}, {1.0f, 2.0f, 3.0f});
  const auto edges = convex_edges(m, 1.0f);
  ASSERT_EQ(edges.size(), 12u);  // the six face diagonals are flat
  for (const ConvexEdge& e : edges) {
    EXPECT_NEAR(glm::dot(e.n0, e.n1), 0.0f, 1e-6f);
    // A box edge runs along one axis with both ends on the box.
    const glm::vec3 d = glm::abs(e.b - e.a);
    EXPECT_EQ(int(d.x > 0.0f) + int(d.y > 0.0f) + int(d.z > 0.0f), 1);
  }
  EXPECT_TRUE(convex_edges(m, 1.6f).empty());  // right angles are below 1.6 rad
  for (glm::uvec3& t : m.triangles) std::swap(t.y, t.z);  // a box-shaped hole: every edge concave
  EXPECT_TRUE(convex_edges(m, 1.0f).empty());
}

// Against brute force on the wedge: the ball sticks out of each face plane by exactly the
// overhang, covers the edge line within ε up to edge_ball_reach either side of the foot (and
// not beyond), and no centre depth on the bisector with the same overhang reaches further.
TEST(EdgeBalls, EdgeBallCoversTheEdgeWithinEpsilonAndNoDepthReachesFurther) {
  const float eps = 0.01f;
  for (float angle : {1.0f, 0.5f * std::numbers::pi_v<float>, 2.0f, 2.6f})
    for (float h : {0.0f, 0.01f, 0.02f}) {
      const ConvexEdge e = wedge(angle);
      const glm::vec3 foot(0.0f, 0.0f, 0.1f);
      const Sphere ball = edge_ball(e, foot, h, eps);
      for (const glm::vec3& n : {e.n0, e.n1})  // plane through the edge: n·x = 0
        EXPECT_NEAR(ball.radius + glm::dot(n, ball.center), h, 1e-5f) << angle << " " << h;
      const float reach = edge_ball_reach(e, ball, eps);
      ASSERT_GT(reach, 0.0f);
      for (int k = -100; k <= 100; ++k) {
        const glm::vec3 p = foot + glm::vec3(0.0f, 0.0f, reach * float(k) / 100.0f);
        EXPECT_LE(glm::distance(p, ball.center) - ball.radius, eps * (1.0f + 1e-4f)) << angle << " " << h << " " << k;
      }
      for (float side : {-1.0f, 1.0f}) {
        const glm::vec3 beyond = foot + glm::vec3(0.0f, 0.0f, side * reach * 1.01f);
        EXPECT_GT(glm::distance(beyond, ball.center) - ball.radius, eps);
      }
      // The bisector is -x; a centre at x = -s is at depth s·cos(angle/2) below both planes.
      const float cos_half = std::cos(0.5f * angle);
      float best = 0.0f;
      for (int k = 1; k <= 20000; ++k) {
        const float s = 1.0f * float(k) / 20000.0f;
        const float r = s * cos_half + h + eps;
        best = std::max(best, r * r - s * s);
      }
      EXPECT_LE(std::sqrt(best), reach * 1.001f) << angle << " " << h;
      EXPECT_GE(std::sqrt(best), reach * 0.999f) << angle << " " << h;
    }
  // The right-angle closed form of the header: depth h + ε, radius 2h + ε, reach √2 (h + ε).
  const Sphere right = edge_ball(wedge(0.5f * std::numbers::pi_v<float>), glm::vec3(0.0f), 0.02f, eps);
  EXPECT_NEAR(right.radius, 0.05f, 1e-6f);
  EXPECT_NEAR(edge_ball_reach(wedge(0.5f * std::numbers::pi_v<float>), right, eps), std::sqrt(2.0f) * 0.03f, 1e-5f);
}

// On a box: the edge ball at the middle of every edge covers the box's surface samples on
// that edge's stretch within ε and holds no point of the box farther than h outside it.
TEST(EdgeBalls, BoxEdgeBallCoversItsEdgeSamplesAndOverhangsByAtMostH) {
  const TriangleMesh m = test::box({0.0f, 0.0f, 0.0f}, {0.4f, 0.3f, 0.2f});
  const float eps = 0.005f, h = 0.01f;
  Random rng(9);
  for (const ConvexEdge& e : convex_edges(m, 1.0f)) {
    const glm::vec3 foot = 0.5f * (e.a + e.b), dir = glm::normalize(e.b - e.a);
    const Sphere ball = edge_ball(e, foot, h, eps);
    const float reach = edge_ball_reach(e, ball, eps);
    for (int k = 0; k < 200; ++k) {
      const float t = reach * (2.0f * float(rng.uniform()) - 1.0f);
      const glm::vec3 p = foot + t * dir;
      EXPECT_LE(glm::distance(p, ball.center) - ball.radius, eps * (1.0f + 1e-4f));
      // Points of the ball: outside the box by at most h along any axis.
      glm::vec3 u;
      do u = glm::vec3(float(rng.uniform()), float(rng.uniform()), float(rng.uniform())) * 2.0f - 1.0f;
      while (glm::dot(u, u) > 1.0f);
      const glm::vec3 q = ball.center + ball.radius * u;
      const glm::vec3 out = glm::max(glm::max(-q, q - glm::vec3(0.4f, 0.3f, 0.2f)), glm::vec3(0.0f));
      EXPECT_LE(std::max({out.x, out.y, out.z}), h * (1.0f + 1e-4f));
    }
  }
}

// EdgeLocator::nearest against a loop over every edge, on random points near a box pair.
TEST(EdgeBalls, LocatorFindsWhatABruteForceSearchFinds) {
  const TriangleMesh m = test::merged(test::box({0.0f, 0.0f, 0.0f}, {1.0f, 0.5f, 0.25f}),
                                      test::box({0.3f, 0.6f, 0.0f}, {0.7f, 1.4f, 0.3f}));
  const auto edges = convex_edges(m, 1.0f);
  ASSERT_EQ(edges.size(), 24u);
  const float reach = 0.08f;
  const EdgeLocator locator(edges, reach);
  Random rng(3);
  int found = 0;
  for (int k = 0; k < 5000; ++k) {
    const glm::vec3 p(1.2f * float(rng.uniform()) - 0.1f, 1.6f * float(rng.uniform()) - 0.1f,
                      0.5f * float(rng.uniform()) - 0.1f);
    float best = reach;
    int best_edge = -1;
    for (size_t e = 0; e < edges.size(); ++e) {
      const glm::vec3 d = edges[e].b - edges[e].a;
      const float t = std::clamp(glm::dot(p - edges[e].a, d) / glm::dot(d, d), 0.0f, 1.0f);
      const float dist = glm::distance(p, edges[e].a + t * d);
      if (dist < best || (dist == best && best_edge < 0)) best = dist, best_edge = int(e);
    }
    const auto foot = locator.nearest(p);
    ASSERT_EQ(foot.has_value(), best_edge >= 0) << k;
    if (!foot) continue;
    ++found;
    EXPECT_FLOAT_EQ(foot->distance, best) << k;
    EXPECT_NEAR(glm::distance(p, foot->point), foot->distance, 1e-6f);
  }
  EXPECT_GT(found, 500);  // the test saw both answers
}

}  // namespace
}  // namespace spherig
