// triangle_tests against CGAL as an independent oracle: exact predicates (Epick) for
// orientation and intersection, exact constructions (Epeck) for distances. Degenerate
// triangles are handed to CGAL as the segment or point they are (CGAL requires proper ones).
#include "spherig/triangle_tests.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include <glm/geometric.hpp>

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <CGAL/squared_distance_3.h>

#include "spherig/random.h"

namespace spherig {
namespace {

using Tri = std::array<glm::vec3, 3>;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using KE = CGAL::Exact_predicates_exact_constructions_kernel;

template <typename Kernel>
typename Kernel::Point_3 point(const glm::vec3& p) {
  return {double(p.x), double(p.y), double(p.z)};
}

// CGAL's answer to "do the closed triangles meet", degenerate ones reduced to segment/point.
bool cgal_intersect(const Tri& p, const Tri& q) {
  using P3 = K::Point_3;
  using S3 = K::Segment_3;
  using T3 = K::Triangle_3;
  // A triangle as CGAL sees it: 0 proper, 1 segment (its longest edge), 2 point.
  struct Shape {
    int kind;
    T3 t;
    S3 s;
    P3 x;
  };
  auto shape = [](const Tri& t) {
    const P3 a = point<K>(t[0]), b = point<K>(t[1]), c = point<K>(t[2]);
    if (!CGAL::collinear(a, b, c)) return Shape{0, T3(a, b, c), {}, {}};
    if (a == b && b == c) return Shape{2, {}, {}, a};
    // The two farthest points span the collinear triple.
    const double ab = CGAL::squared_distance(a, b), bc = CGAL::squared_distance(b, c), ca = CGAL::squared_distance(c, a);
    const S3 s = ab >= bc && ab >= ca ? S3(a, b) : (bc >= ca ? S3(b, c) : S3(c, a));
    return Shape{1, {}, s, {}};
  };
  const Shape x = shape(p), y = shape(q);
  auto meet = [](const Shape& u, const Shape& v) -> bool {
    if (u.kind == 0 && v.kind == 0) return CGAL::do_intersect(u.t, v.t);
    if (u.kind == 0 && v.kind == 1) return CGAL::do_intersect(v.s, u.t);
    if (u.kind == 0 && v.kind == 2) return u.t.has_on(v.x);
    if (u.kind == 1 && v.kind == 1) return CGAL::do_intersect(u.s, v.s);
    if (u.kind == 1 && v.kind == 2) return u.s.has_on(v.x);
    if (u.kind == 2 && v.kind == 2) return u.x == v.x;
    return false;
  };
  return x.kind <= y.kind ? meet(x, y) : meet(y, x);
}

glm::vec3 random_point(Random& rng, float scale) {
  return {float(scale * (2 * rng.uniform() - 1)), float(scale * (2 * rng.uniform() - 1)),
          float(scale * (2 * rng.uniform() - 1))};
}

// p0 + u (p1 - p0) + v (p2 - p0), rounded to float: on the plane up to rounding.
glm::vec3 near_plane(const Tri& t, double u, double v) {
  const glm::dvec3 a(t[0]), b(t[1]), c(t[2]);
  return glm::vec3(a + u * (b - a) + v * (c - a));
}

// A point of the plane z = k - n1 x - n2 y with integer coordinates below 2^23: exact floats
// whose determinants need ~70 bits, so that double rounding decides wrongly.
glm::vec3 integer_plane_point(Random& rng, int n1, int n2, int k) {
  const int x = int(rng.below(1 << 20)), y = int(rng.below(1 << 20));
  return {float(x), float(y), float(k - n1 * x - n2 * y)};
}

// Hard cases: a plain double determinant gets many of these signs wrong; orient3d none.
TEST(Orient3dCgal, AgreesOnNearlyCoplanarRandomPoints) {
  Random rng(1);
  int naive_wrong = 0;
  for (int k = 0; k < 20000; ++k) {
    Tri t;
    glm::vec3 d;
    if (k % 2 == 0) {
      t = {random_point(rng, 1.0f) + glm::vec3(float(k % 5) * 100.0f), random_point(rng, 1.0f), random_point(rng, 1.0f)};
      d = near_plane(t, 2 * rng.uniform() - 0.5, 2 * rng.uniform() - 0.5);
    } else {
      const int n1 = int(rng.below(3)) + 1, n2 = int(rng.below(3)) + 1, k0 = int(rng.below(1000));
      t = {integer_plane_point(rng, n1, n2, k0), integer_plane_point(rng, n1, n2, k0), integer_plane_point(rng, n1, n2, k0)};
      d = integer_plane_point(rng, n1, n2, k0 + int(rng.below(3)) - 1);  // on, above or below
    }
    // CGAL's orientation is sign det[b-a, c-a, d-a] = -det[a-d, b-d, c-d].
    const int want = -int(CGAL::orientation(point<K>(t[0]), point<K>(t[1]), point<K>(t[2]), point<K>(d)));
    ASSERT_EQ(orient3d(t[0], t[1], t[2], d), want) << k;
    const glm::dvec3 a(t[0]), e1 = glm::dvec3(t[1]) - a, e2 = glm::dvec3(t[2]) - a, e3 = glm::dvec3(d) - a;
    const double naive = glm::dot(glm::cross(e1, e2), e3);
    naive_wrong += (naive > 0 ? 1 : (naive < 0 ? -1 : 0)) != -want;
    const int want2 = int(CGAL::orientation(K::Point_2(t[0].x, t[0].y), K::Point_2(t[1].x, t[1].y), K::Point_2(d.x, d.y)));
    ASSERT_EQ(orient2d(t[0], t[1], d, 0, 1), want2) << k;
  }
  EXPECT_GT(naive_wrong, 100);
}

void expect_agree(const Tri& p, const Tri& q, int& hits) {
  const bool want = cgal_intersect(p, q);
  hits += want;
  ASSERT_EQ(triangles_intersect(p[0], p[1], p[2], q[0], q[1], q[2]), want)
      << "p " << p[0].x << ' ' << p[0].y << ' ' << p[0].z << " / " << p[1].x << ' ' << p[1].y << ' ' << p[1].z << " / "
      << p[2].x << ' ' << p[2].y << ' ' << p[2].z << "  q " << q[0].x << ' ' << q[0].y << ' ' << q[0].z << " / "
      << q[1].x << ' ' << q[1].y << ' ' << q[1].z << " / " << q[2].x << ' ' << q[2].y << ' ' << q[2].z;
}

TEST(TrianglesIntersectCgal, AgreesOnGridTrianglesWithEveryDegeneracy) {
  Random rng(2);
  int hits = 0;
  for (int k = 0; k < 30000; ++k) {
    Tri p, q;
    for (auto* t : {&p, &q})
      for (glm::vec3& v : *t) v = {float(rng.below(3)), float(rng.below(3)), float(rng.below(3))};
    expect_agree(p, q, hits);
  }
  EXPECT_GT(hits, 3000);
}

TEST(TrianglesIntersectCgal, AgreesOnRandomTouchingAndCoplanarTriangles) {
  Random rng(3);
  int hits = 0;
  for (int k = 0; k < 30000; ++k) {
    Tri p{random_point(rng, 1.0f), random_point(rng, 1.0f), random_point(rng, 1.0f)}, q;
    switch (k % 5) {
      case 0:  // general position, overlapping boxes
        q = {random_point(rng, 1.0f), random_point(rng, 1.0f), random_point(rng, 1.0f)};
        break;
      case 1: {  // q has a vertex on p (up to rounding), the rest on one side or across
        q = {near_plane(p, 0.3 * rng.uniform(), 0.3 * rng.uniform()), random_point(rng, 1.0f), random_point(rng, 1.0f)};
        break;
      }
      case 2:  // nearly coplanar in p's tilted plane
        q = {near_plane(p, 2 * rng.uniform() - 0.5, 2 * rng.uniform() - 0.5),
             near_plane(p, 2 * rng.uniform() - 0.5, 2 * rng.uniform() - 0.5),
             near_plane(p, 2 * rng.uniform() - 0.5, 2 * rng.uniform() - 0.5)};
        break;
      case 3:  // exactly or nearly coplanar, large integer coordinates (double rounding fails)
        p = {integer_plane_point(rng, 1, 2, 0), integer_plane_point(rng, 1, 2, 0), integer_plane_point(rng, 1, 2, 0)};
        q = {integer_plane_point(rng, 1, 2, int(rng.below(3)) - 1), p[int(rng.below(3))] + glm::vec3(0, 0, float(rng.below(3)) - 1.0f),
             integer_plane_point(rng, 1, 2, int(rng.below(3)) - 1)};
        break;
      default:  // exactly coplanar in z = 0.25
        for (glm::vec3& v : p) v.z = 0.25f;
        q = {random_point(rng, 1.0f), random_point(rng, 1.0f), random_point(rng, 1.0f)};
        for (glm::vec3& v : q) v.z = 0.25f;
        break;
    }
    expect_agree(p, q, hits);
  }
  EXPECT_GT(hits, 3000);
}

TEST(TriangleDistanceCgal, AgreesWithExactConstructions) {
  Random rng(4);
  for (int k = 0; k < 3000; ++k) {
    const Tri p{random_point(rng, 1.0f), random_point(rng, 1.0f), random_point(rng, 1.0f)};
    const glm::vec3 o = random_point(rng, 2.0f);
    Tri q{random_point(rng, 1.0f) + o, random_point(rng, 1.0f) + o, random_point(rng, 1.0f) + o};
    if (k % 3 == 1)  // parallel planes
      for (glm::vec3& v : q) v.z = p[0].z + 0.1f * float(k % 9);
    if (k % 3 == 2)  // parallel edges
      q[1] = q[0] + (p[1] - p[0]);
    const KE::Triangle_3 tp(point<KE>(p[0]), point<KE>(p[1]), point<KE>(p[2]));
    const KE::Triangle_3 tq(point<KE>(q[0]), point<KE>(q[1]), point<KE>(q[2]));
    if (tp.is_degenerate() || tq.is_degenerate()) continue;
    const double want = std::sqrt(CGAL::to_double(CGAL::squared_distance(tp, tq)));
    EXPECT_NEAR(triangle_distance(p[0], p[1], p[2], q[0], q[1], q[2]), want, 1e-9) << k;
  }
}

}  // namespace
}  // namespace spherig
