#include "spherig/triangle_tests.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "spherig/random.h"

namespace spherig {
namespace {

using Tri = std::array<glm::vec3, 3>;

bool intersect(const Tri& p, const Tri& q) { return triangles_intersect(p[0], p[1], p[2], q[0], q[1], q[2]); }
double distance(const Tri& p, const Tri& q) { return triangle_distance(p[0], p[1], p[2], q[0], q[1], q[2]); }

// The six vertex orders of t.
std::array<Tri, 6> orders(const Tri& t) {
  return {{{t[0], t[1], t[2]}, {t[1], t[2], t[0]}, {t[2], t[0], t[1]},
           {t[0], t[2], t[1]}, {t[2], t[1], t[0]}, {t[1], t[0], t[2]}}};
}

// Checks triangles_intersect on (p, q) equals `expected` in all 72 argument orders.
void expect_intersect(const Tri& p, const Tri& q, bool expected) {
  for (const Tri& a : orders(p))
    for (const Tri& b : orders(q)) {
      EXPECT_EQ(intersect(a, b), expected);
      EXPECT_EQ(intersect(b, a), expected);
    }
}

glm::vec3 random_point(Random& rng, float scale) {
  return {float(scale * (2 * rng.uniform() - 1)), float(scale * (2 * rng.uniform() - 1)),
          float(scale * (2 * rng.uniform() - 1))};
}

// Dense barycentric samples of t (n+1)(n+2)/2 points, corners and edges included.
std::vector<glm::dvec3> samples(const Tri& t, int n) {
  std::vector<glm::dvec3> out;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = double(i) / n, v = double(j) / n;
      out.push_back(glm::dvec3(t[0]) * (1 - u - v) + glm::dvec3(t[1]) * u + glm::dvec3(t[2]) * v);
    }
  return out;
}

TEST(Orient3d, SignFollowsSideOfPlane) {
  const glm::vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(orient3d(a, b, c, {0.3f, 0.2f, -1.0f}), 1);
  EXPECT_EQ(orient3d(a, b, c, {0.3f, 0.2f, 1.0f}), -1);
  EXPECT_EQ(orient3d(a, b, c, {5.0f, -7.0f, 0.0f}), 0);
}

TEST(Orient3d, ExactOnNearlyCoplanarPointsFarFromTheOrigin) {
  // a, b, c, d on an integer plane far out (the filter cannot decide), then d nudged one ulp
  // off it: the exact sign is -sign(n · δ) with n = (b-a) × (c-a).
  Random rng(7);
  for (int k = 0; k < 2000; ++k) {
    const float base = float(1 << 20);
    auto ip = [&] { return glm::vec3(base + float(rng.below(64)), base + float(rng.below(64)), base + float(rng.below(64))); };
    const glm::vec3 a = ip(), b = ip(), c = ip();
    const glm::vec3 e1 = b - a, e2 = c - a;  // integers, exact
    const glm::vec3 n = glm::cross(e1, e2);  // small integers, exact
    const int u = int(rng.below(5)) - 2, v = int(rng.below(5)) - 2;
    const glm::vec3 d = a + float(u) * e1 + float(v) * e2;  // exact: integers below 2^24
    EXPECT_EQ(orient3d(a, b, c, d), 0);
    const int axis = int(rng.below(3));
    glm::vec3 dd = d;
    dd[axis] = std::nextafter(d[axis], std::numeric_limits<float>::infinity());
    const int expected = n[axis] > 0 ? -1 : (n[axis] < 0 ? 1 : 0);
    EXPECT_EQ(orient3d(a, b, c, dd), expected);
    // Antisymmetry: an odd permutation flips the sign.
    EXPECT_EQ(orient3d(b, a, c, dd), -expected);
  }
}

TEST(Orient2d, ExactOnNearlyCollinearPoints) {
  const float base = float(1 << 22);
  const glm::vec3 a(base, base, 0), b(base + 3, base + 6, 0), c(base + 1, base + 2, 0);
  EXPECT_EQ(orient2d(a, b, c, 0, 1), 0);
  const glm::vec3 up(c.x, std::nextafter(c.y, 1e30f), 0);
  EXPECT_EQ(orient2d(a, b, up, 0, 1), 1);
  EXPECT_EQ(orient2d(b, a, up, 0, 1), -1);
}

TEST(TrianglesIntersect, KnownConfigurations) {
  const Tri t{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}}};
  // Crossing through the interior.
  expect_intersect(t, {{{0.5f, 0.5f, -1}, {0.5f, 0.5f, 1}, {1.5f, 0.5f, 1}}}, true);
  // Parallel planes.
  expect_intersect(t, {{{0, 0, 1}, {2, 0, 1}, {0, 2, 1}}}, false);
  // Touching at one vertex from above; a vertex on an edge; edge crossing edge.
  expect_intersect(t, {{{0.5f, 0.5f, 0}, {1, 1, 1}, {0, 1, 1}}}, true);
  expect_intersect(t, {{{1, 0, 0}, {1, -1, 1}, {2, -1, 1}}}, true);
  expect_intersect(t, {{{1, -1, 0}, {1, 1, 0}, {1, 0, 1}}}, true);
  // Shared vertex and shared edge with the other triangle below / folded.
  expect_intersect(t, {{{0, 0, 0}, {-1, 0, -1}, {0, -1, -1}}}, true);
  expect_intersect(t, {{{0, 0, 0}, {2, 0, 0}, {1, -1, 1}}}, true);
  // Plane crossed but outside the triangle.
  expect_intersect(t, {{{3, 3, -1}, {3, 3, 1}, {4, 3, 1}}}, false);
  // Coplanar: overlapping, one inside the other, touching at a vertex, disjoint.
  expect_intersect(t, {{{1, 1, 0}, {3, 1, 0}, {1, 3, 0}}}, true);
  expect_intersect(t, {{{0.2f, 0.2f, 0}, {0.6f, 0.2f, 0}, {0.2f, 0.6f, 0}}}, true);
  expect_intersect(t, {{{2, 0, 0}, {3, 0, 0}, {3, 1, 0}}}, true);
  expect_intersect(t, {{{1.5f, 1.5f, 0}, {3, 1.5f, 0}, {1.5f, 3, 0}}}, false);
  // Degenerate: a segment piercing t, a segment beside it, a point inside, a point outside.
  expect_intersect(t, {{{0.5f, 0.5f, -1}, {0.5f, 0.5f, 1}, {0.5f, 0.5f, 0.5f}}}, true);
  expect_intersect(t, {{{3, 3, -1}, {3, 3, 1}, {3, 3, 0.5f}}}, false);
  expect_intersect(t, {{{0.5f, 0.5f, 0}, {0.5f, 0.5f, 0}, {0.5f, 0.5f, 0}}}, true);
  expect_intersect(t, {{{0.5f, 0.5f, 1e-7f}, {0.5f, 0.5f, 1e-7f}, {0.5f, 0.5f, 1e-7f}}}, false);
  // Two collinear segments overlapping, two collinear disjoint, two skew.
  const Tri s{{{0, 0, 0}, {2, 2, 2}, {1, 1, 1}}};
  expect_intersect(s, {{{1.5f, 1.5f, 1.5f}, {3, 3, 3}, {2.5f, 2.5f, 2.5f}}}, true);
  expect_intersect(s, {{{2.5f, 2.5f, 2.5f}, {3, 3, 3}, {2.75f, 2.75f, 2.75f}}}, false);
  expect_intersect(s, {{{0, 1, 0}, {1, 1, 0}, {0.5f, 1, 0}}}, false);
}

// Random triangles on a 3×3×3 integer grid: coplanar, collinear, touching and shared-vertex
// configurations are common. Exact answers are invariant under vertex orders, swapping the
// triangles and translation by exactly representable offsets (triangle_tests_cgal_test.cpp
// checks the answers themselves against CGAL).
TEST(TrianglesIntersect, InvariantUnderOrderSwapAndExactTranslationOnGridTriangles) {
  Random rng(11);
  int hits = 0;
  for (int k = 0; k < 3000; ++k) {
    Tri p, q;
    for (auto* t : {&p, &q})
      for (glm::vec3& v : *t) v = {float(rng.below(3)), float(rng.below(3)), float(rng.below(3))};
    const bool r = intersect(p, q);
    hits += r;
    expect_intersect(p, q, r);
    const glm::vec3 shift(1024.0f, -2048.0f, 4096.0f);
    EXPECT_EQ(intersect({{p[0] + shift, p[1] + shift, p[2] + shift}}, {{q[0] + shift, q[1] + shift, q[2] + shift}}), r);
  }
  EXPECT_GT(hits, 300);
  EXPECT_LT(hits, 2700);
}

TEST(SegmentSegmentClosest, ClosedForms) {
  // Perpendicular skew segments, distance 1 between their midpoints.
  ClosestPoints c = segment_segment_closest({-1, 0, 0}, {1, 0, 0}, {0, -1, 1}, {0, 1, 1});
  EXPECT_DOUBLE_EQ(c.distance, 1.0);
  EXPECT_NEAR(glm::length(c.on_a - glm::dvec3(0, 0, 0)), 0.0, 1e-15);
  // Parallel overlapping segments at distance 0.5.
  EXPECT_DOUBLE_EQ(segment_segment_closest({0, 0, 0}, {2, 0, 0}, {1, 0.5, 0}, {3, 0.5, 0}).distance, 0.5);
  // Collinear, end gap 1.
  EXPECT_DOUBLE_EQ(segment_segment_closest({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}).distance, 1.0);
  // Point to segment interior and to point.
  EXPECT_DOUBLE_EQ(segment_segment_closest({1, 3, 0}, {1, 3, 0}, {0, 0, 0}, {2, 0, 0}).distance, 3.0);
  EXPECT_DOUBLE_EQ(segment_segment_closest({0, 3, 4}, {0, 3, 4}, {0, 0, 0}, {0, 0, 0}).distance, 5.0);
}

TEST(TriangleDistance, ClosedForms) {
  const Tri t{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}}};
  // Parallel, overlapping in projection: the plane gap.
  EXPECT_NEAR(distance(t, {{{0.2f, 0.2f, 0.75f}, {1, 0.2f, 0.75f}, {0.2f, 1, 0.75f}}}), 0.75, 1e-7);
  // Vertex above the interior.
  EXPECT_NEAR(distance(t, {{{0.5f, 0.5f, 0.25f}, {0.5f, 1, 3}, {1, 0.5f, 3}}}), 0.25, 1e-7);
  // Coplanar, beside the vertex (2, 0, 0): vertex–vertex gap 1 (the hypotenuse is no closer
  // within its extent).
  EXPECT_NEAR(distance(t, {{{3, 0, 0}, {3, 1, 0}, {4, 0, 0}}}), 1.0, 1e-7);
  // Skew edges: distance from the edge x in [0, 2] (y = z = 0) to a segment along y at z = -2.
  EXPECT_NEAR(distance(t, {{{1, -1, -2}, {1, 1, -2}, {1, 0, -5}}}), 2.0, 1e-7);
  // Intersecting and touching: 0.
  EXPECT_EQ(distance(t, {{{0.5f, 0.5f, -1}, {0.5f, 0.5f, 1}, {1.5f, 0.5f, 1}}}), 0.0);
  EXPECT_EQ(distance(t, {{{0, 0, 0}, {-1, 0, -1}, {0, -1, -1}}}), 0.0);
}

// Against dense sampling: the sampled minimum is never below the computed distance, and
// exceeds it by at most the sample spacing on both triangles.
TEST(TriangleDistance, MatchesDenseSamplingOnRandomTriangles) {
  Random rng(5);
  constexpr int kN = 40;
  for (int k = 0; k < 150; ++k) {
    Tri p, q;
    for (glm::vec3& v : p) v = random_point(rng, 1.0f);
    const glm::vec3 offset = random_point(rng, 1.5f);
    for (glm::vec3& v : q) v = random_point(rng, 1.0f) + offset;
    if (k % 3 == 1)  // parallel planes
      for (glm::vec3& v : q) v.z = p[0].z + 0.3f * float(k % 7);
    if (k % 3 == 2)  // sharing an edge direction
      q[1] = q[0] + (p[1] - p[0]);
    const double d = distance(p, q);
    const std::vector<glm::dvec3> sp = samples(p, kN), sq = samples(q, kN);
    double best = std::numeric_limits<double>::infinity();
    for (const glm::dvec3& a : sp)
      for (const glm::dvec3& b : sq) best = std::min(best, glm::length(a - b));
    double spacing = 0.0;
    for (const Tri* t : {&p, &q})
      for (int e = 0; e < 3; ++e)
        spacing = std::max(spacing, glm::length(glm::dvec3((*t)[(e + 1) % 3] - (*t)[e])) / kN);
    EXPECT_GE(best, d - 1e-9);
    EXPECT_LE(best, d + 2.0 * spacing) << "case " << k;
    if (d == 0.0) {
      EXPECT_TRUE(intersect(p, q));
    }
  }
}

TEST(TriangleDistanceLowerBound, NeverAboveTheDistanceAndTightForParallelFaces) {
  Random rng(8);
  int useful = 0;
  for (int k = 0; k < 5000; ++k) {
    Tri p, q;
    for (glm::vec3& v : p) v = random_point(rng, 1.0f);
    const glm::vec3 o = random_point(rng, 2.0f);
    for (glm::vec3& v : q) v = random_point(rng, 1.0f) + o;
    const double d = distance(p, q), lb = triangle_distance_lower_bound(p[0], p[1], p[2], q[0], q[1], q[2]);
    EXPECT_LE(lb, d * (1 + 1e-9) + 1e-12) << k;
    EXPECT_GE(lb, 0.0);
    useful += lb > 0.5 * d;
  }
  EXPECT_GT(useful, 500);
  // Parallel faces overlapping in projection: the bound is the distance.
  const Tri t{{{0, 0, 0}, {2, 0, 0}, {0, 2, 0}}}, u{{{0.2f, 0.2f, 0.75f}, {1, 0.2f, 0.75f}, {0.2f, 1, 0.75f}}};
  EXPECT_NEAR(triangle_distance_lower_bound(t[0], t[1], t[2], u[0], u[1], u[2]), 0.75, 1e-7);
}

}  // namespace
}  // namespace spherig
