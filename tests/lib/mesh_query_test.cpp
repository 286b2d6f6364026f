#include "spherig/mesh_query.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "lib/test_shapes.h"
#include "spherig/random.h"

namespace spherig {
namespace {

// Brute-force distance from p to a triangle, independent of the library: the plane foot if it
// falls inside, else the nearest point on the three edges.
double brute_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 n = glm::cross(b - a, c - a);
  const double nn = glm::dot(n, n);
  if (nn > 0) {
    const glm::dvec3 f = p - glm::dot(p - a, n) / nn * n;
    const bool in = glm::dot(glm::cross(b - a, f - a), n) >= 0 && glm::dot(glm::cross(c - b, f - b), n) >= 0 &&
                    glm::dot(glm::cross(a - c, f - c), n) >= 0;
    if (in) return glm::length(p - f);
  }
  auto segment = [&](const glm::dvec3& u, const glm::dvec3& v) {
    const glm::dvec3 e = v - u;
    const double t = glm::dot(e, e) > 0 ? std::clamp(glm::dot(p - u, e) / glm::dot(e, e), 0.0, 1.0) : 0.0;
    return glm::length(p - (u + t * e));
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

double brute_distance(const TriangleMesh& m, const glm::vec3& p) {
  double best = INFINITY;
  for (const glm::uvec3& t : m.triangles)
    best = std::min(best, brute_distance(glm::dvec3(p), glm::dvec3(m.positions[t.x]), glm::dvec3(m.positions[t.y]),
                                         glm::dvec3(m.positions[t.z])));
  return best;
}

TEST(MeshQuery, FixtureMeshesAreWoundOutwards) {
  EXPECT_GT(test::volume(test::icosphere(2)), 0.0);
  EXPECT_NEAR(test::volume(test::box({0, 0, 0}, {2, 3, 4})), 24.0, 1e-9);
  EXPECT_GT(test::volume(test::capsule(0.5f, 1.0f, 32, 8)), 0.0);
  EXPECT_GT(test::volume(test::torus(1.0f, 0.3f, 48, 24)), 0.0);
}

TEST(MeshQuery, DistanceMatchesBruteForce) {
  const TriangleMesh m = test::merged(test::icosphere(2), test::box({0.5f, -2, -0.3f}, {3, -1, 0.4f}));
  auto q = MeshQuery::build(m);
  ASSERT_TRUE(q.ok()) << q.error().message;
  Random random(11);
  std::vector<glm::vec3> points;
  for (int i = 0; i < 500; ++i)
    points.push_back(glm::vec3(float(random.uniform() * 8 - 4), float(random.uniform() * 8 - 4),
                               float(random.uniform() * 8 - 4)));
  std::vector<float> d(points.size());
  q.value().distances(points, d);
  for (size_t i = 0; i < points.size(); ++i) EXPECT_NEAR(d[i], brute_distance(m, points[i]), 1e-5) << i;
}

// A bounded search answers min(distance, within) bit for bit, also when the nearest
// triangle is just inside or just outside the bound.
TEST(MeshQuery, BoundedDistanceIsTheMinimumOfDistanceAndBound) {
  const TriangleMesh m = test::merged(test::icosphere(2), test::box({0.5f, -2, -0.3f}, {3, -1, 0.4f}));
  auto q = MeshQuery::build(m);
  ASSERT_TRUE(q.ok()) << q.error().message;
  Random random(12);
  int below = 0, above = 0;
  for (int i = 0; i < 500; ++i) {
    const glm::vec3 p(float(random.uniform() * 8 - 4), float(random.uniform() * 8 - 4), float(random.uniform() * 8 - 4));
    const float d = q.value().distance(p);
    for (const float within : {float(random.uniform() * 3.0), std::nextafter(d, 0.0f), d, std::nextafter(d, 10.0f)}) {
      const float bounded = q.value().distance(p, within);
      EXPECT_EQ(bounded, std::min(d, within)) << i << " within " << within;
      (d < within ? below : above) += 1;
    }
  }
  EXPECT_GT(below, 400);  // both sides of the bound were tried
  EXPECT_GT(above, 400);
}

// nearest() is the bounded distance with the triangle it comes from, and that triangle's own
// distance is the same number.
TEST(MeshQuery, NearestNamesTheTriangleOfTheBoundedDistance) {
  const TriangleMesh m = test::merged(test::icosphere(2), test::box({0.5f, -2, -0.3f}, {3, -1, 0.4f}));
  auto q = MeshQuery::build(m);
  ASSERT_TRUE(q.ok()) << q.error().message;
  Random random(13);
  int found = 0, none = 0;
  for (int i = 0; i < 500; ++i) {
    const glm::vec3 p(float(random.uniform() * 8 - 4), float(random.uniform() * 8 - 4), float(random.uniform() * 8 - 4));
    const float within = float(random.uniform() * 3.0);
    const MeshQuery::Nearest n = q.value().nearest(p, within);
    EXPECT_EQ(n.distance, q.value().distance(p, within)) << i;
    if (n.distance < within) {
      ++found;
      ASSERT_LT(n.triangle, m.triangles.size()) << i;
      EXPECT_EQ(q.value().triangle_distance(p, n.triangle), n.distance) << i;
      EXPECT_NEAR(n.distance, brute_distance(m, p), 1e-5) << i;
    } else {
      ++none;
      EXPECT_EQ(n.triangle, MeshQuery::kNoTriangle) << i;
    }
  }
  EXPECT_GT(found, 100);
  EXPECT_GT(none, 100);
}

// The band's answer is the bounded search's, point for point: on random points, and on points
// whose distance is the width give or take an ulp (where rounding decides).
TEST(MeshQuery, SurfaceBandAnswersAsTheBoundedDistance) {
  const TriangleMesh m = test::merged(test::icosphere(3), test::box({0.5f, -2, -0.3f}, {3, -1, 0.4f}));
  auto q = MeshQuery::build(m);
  ASSERT_TRUE(q.ok()) << q.error().message;
  const MeshQuery& query = q.value();
  Random random(14);
  for (const float width : {0.01f, 0.05f, 0.3f, 2.0f}) {
    const SurfaceBand band(query, width);
    int near = 0, far = 0, edge = 0;
    auto check = [&](const glm::vec3& p) {
      const bool expected = query.distance(p, width) < width;
      EXPECT_EQ(band.near(p), expected) << width << " at " << p.x << " " << p.y << " " << p.z;
      (expected ? near : far) += 1;
    };
    for (int i = 0; i < 3000; ++i) {
      const glm::vec3 p(float(random.uniform() * 9 - 4.5), float(random.uniform() * 9 - 4.5),
                        float(random.uniform() * 9 - 4.5));
      check(p);
      // Along the line from the centre of p's nearest triangle through p, points at about
      // the width from it, a millionth of the width apart.
      const MeshQuery::Nearest n = query.nearest(p, INFINITY);
      if (!(n.distance > 0.0f)) continue;
      const glm::uvec3 t = m.triangles[n.triangle];
      const glm::vec3 c = (m.positions[t.x] + m.positions[t.y] + m.positions[t.z]) / 3.0f;
      const glm::vec3 dir = glm::normalize(p - c);
      for (int j = -50; j <= 50; ++j) {
        const glm::vec3 e = c + dir * (width * (1.0f + 1e-6f * float(j)));
        check(e);
        edge += std::abs(query.distance(e) - width) <= 1e-5f * width ? 1 : 0;
      }
    }
    EXPECT_GT(near, 300) << width;  // both answers were asked for
    EXPECT_GT(far, 300) << width;
    EXPECT_GT(edge, 500) << width;
  }
  // Far away and non-finite points are not near; an empty mesh has no band.
  const SurfaceBand band(query, 0.1f);
  EXPECT_FALSE(band.near({100.0f, 0.0f, 0.0f}));
  EXPECT_FALSE(band.near({NAN, 0.0f, 0.0f}));
  auto empty = MeshQuery::build(TriangleMesh{});
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(SurfaceBand(empty.value(), 0.1f).near({0.0f, 0.0f, 0.0f}));
}

TEST(MeshQuery, DistanceToBoxFaceEdgeAndCorner) {
  auto q = MeshQuery::build(test::box({0, 0, 0}, {1, 1, 1}));
  ASSERT_TRUE(q.ok());
  EXPECT_NEAR(q.value().distance({0.5f, 0.5f, 3.0f}), 2.0f, 1e-6);
  EXPECT_NEAR(q.value().distance({0.5f, 0.4f, 0.45f}), 0.4f, 1e-6);  // inside: nearest face y = 0
  EXPECT_NEAR(q.value().distance({2.0f, 2.0f, 0.5f}), std::sqrt(2.0f), 1e-6);
  EXPECT_NEAR(q.value().distance({-1.0f, -1.0f, -1.0f}), std::sqrt(3.0f), 1e-6);
}

TEST(MeshQuery, InsideBoxAtKnownPoints) {
  auto q = MeshQuery::build(test::box({0, 0, 0}, {2, 1, 1}));
  ASSERT_TRUE(q.ok());
  const MeshQuery& query = q.value();
  for (const glm::vec3 p : {glm::vec3(1, 0.5f, 0.5f), glm::vec3(0.01f, 0.01f, 0.99f), glm::vec3(1.99f, 0.5f, 0.02f)}) {
    EXPECT_TRUE(query.inside(p)) << p.x << " " << p.y << " " << p.z;
    for (int r = 0; r < 3; ++r) EXPECT_EQ(query.crossing_number(p, r), 1);
  }
  for (const glm::vec3 p : {glm::vec3(-0.01f, 0.5f, 0.5f), glm::vec3(1, 1.5f, 0.5f), glm::vec3(3, 2, 1)}) {
    EXPECT_FALSE(query.inside(p));
    for (int r = 0; r < 3; ++r) EXPECT_EQ(query.crossing_number(p, r), 0);
  }
}

TEST(MeshQuery, InsideTorusAtKnownPoints) {
  auto q = MeshQuery::build(test::torus(1.0f, 0.3f, 64, 32));
  ASSERT_TRUE(q.ok());
  EXPECT_TRUE(q.value().inside({1, 0, 0}));
  EXPECT_TRUE(q.value().inside({0, -1.2f, 0.1f}));
  EXPECT_TRUE(q.value().inside({-0.72f, -0.72f, 0}));
  EXPECT_FALSE(q.value().inside({0, 0, 0}));  // the hole
  EXPECT_FALSE(q.value().inside({1, 0, 0.5f}));
  EXPECT_FALSE(q.value().inside({2, 0, 0}));
  EXPECT_FALSE(q.value().inside({0.5f, 0, 0}));
}

TEST(MeshQuery, OverlapOfTwoBodiesCountsTwiceAndIsInside) {
  // One mesh, two closed boxes overlapping in [1, 2] x [0.5, 2] x [0.5, 2]. Ray parity
  // would call the overlap outside; the signed count is 2 there.
  const TriangleMesh m = test::merged(test::box({0, 0, 0}, {2, 2, 2}), test::box({1, 0.5f, 0.5f}, {3, 2.5f, 2.5f}));
  auto q = MeshQuery::build(m);
  ASSERT_TRUE(q.ok());
  const glm::vec3 overlap(1.5f, 1.2f, 1.3f), only_a(0.5f, 0.2f, 1.0f), only_b(2.5f, 2.2f, 1.5f), out(2.5f, 0.2f, 1.0f);
  std::vector<glm::vec3> points = {overlap, only_a, only_b, out};
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(q.value().crossing_number(overlap, r), 2);
    EXPECT_EQ(q.value().crossing_number(only_a, r), 1);
    EXPECT_EQ(q.value().crossing_number(only_b, r), 1);
    EXPECT_EQ(q.value().crossing_number(out, r), 0);
  }
  std::vector<uint8_t> inside(points.size());
  q.value().inside(points, inside);
  EXPECT_EQ(inside, (std::vector<uint8_t>{1, 1, 1, 0}));
}

TEST(MeshQuery, RayThroughAnEdgeCountsOneCrossing) {
  // From the box centre along ray 0, aim at the midpoint of the diagonal edge of the top face:
  // place the box so that the ray leaves exactly through that shared edge.
  const glm::vec3 d = glm::normalize(kInsideRayDirections[0]);
  // Top face z = 1 of [0,1]^3 is split along the diagonal (0,0,1)-(1,1,1); pick the exit point
  // (0.5, 0.5, 1) and start the ray back along -d from it.
  const glm::vec3 start = glm::vec3(0.5f, 0.5f, 1.0f) - 0.4f * d;
  auto q = MeshQuery::build(test::box({0, 0, 0}, {1, 1, 1}));
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q.value().crossing_number(start, 0), 1);
}

TEST(MeshQuery, EmptyMeshHasNoInsideAndInfiniteDistance) {
  auto q = MeshQuery::build(TriangleMesh{});
  ASSERT_TRUE(q.ok()) << q.error().message;
  EXPECT_FALSE(q.value().inside({0, 0, 0}));
  EXPECT_TRUE(std::isinf(q.value().distance({0, 0, 0})));
}

TEST(MeshQuery, RejectsBadIndexAndNonFinitePosition) {
  TriangleMesh m = test::box({0, 0, 0}, {1, 1, 1});
  m.triangles[5].y = 8;
  auto a = MeshQuery::build(m);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().message.find("triangles[5]"), std::string::npos);
  m = test::box({0, 0, 0}, {1, 1, 1});
  m.positions[3].z = INFINITY;
  auto b = MeshQuery::build(m);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("positions[3]"), std::string::npos);
}

}  // namespace
}  // namespace spherig
