// Exact triangle–triangle tests. Predicates: Shewchuk 1997 (§2 expansion arithmetic, §4.3
// orient2d/orient3d with the static error bounds ccwerrboundA and o3derrboundA). Intersection:
// two closed convex sets in space meet iff an edge of one meets the other (the ends of their
// common segment or polygon lie on edges), so the test is six exact segment–triangle tests
// after the plane-side rejection of Möller 1997 / Guigue–Devillers 2003. Coplanar pieces are
// tested in all three coordinate projections: one of them is injective on the common plane
// (or line), so meeting in all three is meeting in space, with no axis to choose. Distance:
// Ericson 2005, §5.1.9 and the interior case of §5.1.5 (the other cases are edge–edge ones).
#include "spherig/triangle_tests.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace spherig {
namespace {

constexpr double kEpsilon = 0x1p-53;
constexpr double kO3dErrBound = (7.0 + 56.0 * kEpsilon) * kEpsilon;
constexpr double kCcwErrBound = (3.0 + 16.0 * kEpsilon) * kEpsilon;
// Below this permanent the filter's products may have underflowed, voiding its bound.
constexpr double kFilterFloor = 1e-250;

// Shewchuk's Two-Sum: x + y == a + b exactly, |y| <= ulp(x)/2.
inline void two_sum(double a, double b, double& x, double& y) {
  x = a + b;
  const double bv = x - a, av = x - bv;
  y = (a - av) + (b - bv);
}

// A nonoverlapping expansion (components increasing in magnitude, no zeros) whose exact sum is
// the value; grown one double at a time (Shewchuk's Grow-Expansion with zero elimination).
template <int kCapacity>
struct Expansion {
  double c[kCapacity];
  int n = 0;
  void add(double b) {
    double q = b;
    int m = 0;
    for (int i = 0; i < n; ++i) {
      double h;
      two_sum(q, c[i], q, h);
      if (h != 0.0) c[m++] = h;
    }
    if (q != 0.0) c[m++] = q;
    n = m;
  }
  // Adds the product x·y·z of three floats exactly (x·y is exact in double; FMA splits the rest).
  void add_product(double x, double y, double z) {
    const double xy = x * y, hi = xy * z;
    add(std::fma(xy, z, -hi));
    add(hi);
  }
  // The largest component carries the sign of the sum.
  int sign() const { return n == 0 ? 0 : (c[n - 1] > 0.0 ? 1 : -1); }
};

// Adds s·det[a; b; c] (rows) monomial by monomial.
void add_det3(Expansion<48>& e, const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, double s) {
  e.add_product(s * a.x, b.y, c.z);
  e.add_product(-s * a.x, b.z, c.y);
  e.add_product(s * a.y, b.z, c.x);
  e.add_product(-s * a.y, b.x, c.z);
  e.add_product(s * a.z, b.x, c.y);
  e.add_product(-s * a.z, b.y, c.x);
}

int orient3d_exact(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d) {
  // det[a-d, b-d, c-d] = det[a;b;c] - det[a;b;d] + det[a;c;d] - det[b;c;d].
  Expansion<48> e;
  add_det3(e, a, b, c, 1.0);
  add_det3(e, a, b, d, -1.0);
  add_det3(e, a, c, d, 1.0);
  add_det3(e, b, c, d, -1.0);
  return e.sign();
}

int orient2d_exact(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, int i, int j) {
  Expansion<48> e;  // each product of two floats is exact in double
  e.add(double(a[i]) * b[j]);
  e.add(-double(a[j]) * b[i]);
  e.add(-double(a[i]) * c[j]);
  e.add(double(a[j]) * c[i]);
  e.add(double(b[i]) * c[j]);
  e.add(-double(b[j]) * c[i]);
  return e.sign();
}

// p within the bounding box of a and b in the projection (i, j); with collinearity: on ab.
bool in_box(const glm::vec3& p, const glm::vec3& a, const glm::vec3& b, int i, int j) {
  return std::min(a[i], b[i]) <= p[i] && p[i] <= std::max(a[i], b[i]) &&
         std::min(a[j], b[j]) <= p[j] && p[j] <= std::max(a[j], b[j]);
}

// Closed segments ab and cd meet in the projection (i, j); either may be a point.
bool segments_meet_2d(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d,
                      int i, int j) {
  const int o1 = orient2d(a, b, c, i, j), o2 = orient2d(a, b, d, i, j);
  const int o3 = orient2d(c, d, a, i, j), o4 = orient2d(c, d, b, i, j);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && in_box(c, a, b, i, j)) || (o2 == 0 && in_box(d, a, b, i, j)) ||
         (o3 == 0 && in_box(a, c, d, i, j)) || (o4 == 0 && in_box(b, c, d, i, j));
}

// p in the closed projected triangle t, which must have non-zero projected area to contain
// anything (a flat projection is covered by its edges).
bool point_in_triangle_2d(const glm::vec3& p, const glm::vec3* t, int i, int j) {
  const int o = orient2d(t[0], t[1], t[2], i, j);
  if (o == 0) return false;
  const int s0 = orient2d(t[0], t[1], p, i, j), s1 = orient2d(t[1], t[2], p, i, j),
            s2 = orient2d(t[2], t[0], p, i, j);
  return o > 0 ? (s0 >= 0 && s1 >= 0 && s2 >= 0) : (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

constexpr int kAxes[3][2] = {{1, 2}, {2, 0}, {0, 1}};

// Segment ab meets triangle t, all five points coplanar.
bool segment_triangle_coplanar(const glm::vec3& a, const glm::vec3& b, const glm::vec3* t) {
  for (const auto& ax : kAxes) {
    const int i = ax[0], j = ax[1];
    const bool meet = point_in_triangle_2d(a, t, i, j) || point_in_triangle_2d(b, t, i, j) ||
                      segments_meet_2d(a, b, t[0], t[1], i, j) ||
                      segments_meet_2d(a, b, t[1], t[2], i, j) || segments_meet_2d(a, b, t[2], t[0], i, j);
    if (!meet) return false;
  }
  return true;
}

// Closed segments ab and cd meet in space.
bool segments_meet_3d(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d) {
  if (orient3d(a, b, c, d) != 0) return false;
  for (const auto& ax : kAxes)
    if (!segments_meet_2d(a, b, c, d, ax[0], ax[1])) return false;
  return true;
}

bool degenerate(const glm::vec3* t) {
  for (const auto& ax : kAxes)
    if (orient2d(t[0], t[1], t[2], ax[0], ax[1]) != 0) return false;
  return true;
}

// Segment ab meets triangle t; oa, ob = orient3d(t, a), orient3d(t, b).
bool segment_triangle(const glm::vec3& a, const glm::vec3& b, int oa, int ob, const glm::vec3* t,
                      bool t_degenerate) {
  if (t_degenerate)
    return segments_meet_3d(a, b, t[0], t[1]) || segments_meet_3d(a, b, t[1], t[2]) ||
           segments_meet_3d(a, b, t[2], t[0]);
  if (oa * ob > 0) return false;
  if (oa == 0 && ob == 0) return segment_triangle_coplanar(a, b, t);
  // The line ab crosses t's plane once, inside the segment; it pierces the closed triangle iff
  // it passes each edge on the same side (Plücker sign test).
  const int s0 = orient3d(a, b, t[0], t[1]), s1 = orient3d(a, b, t[1], t[2]), s2 = orient3d(a, b, t[2], t[0]);
  return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

bool same_strict_sign(int x, int y, int z) { return (x > 0 && y > 0 && z > 0) || (x < 0 && y < 0 && z < 0); }

double squared(const glm::dvec3& v) { return glm::dot(v, v); }

// Squared distance from p to triangle t when p projects into t's interior, else infinity
// (then an edge of the other triangle ending at p gives the distance).
double point_face_squared(const glm::dvec3& p, const glm::dvec3* t) {
  const glm::dvec3 n = glm::cross(t[1] - t[0], t[2] - t[0]);
  const double nn = squared(n);
  if (!(nn > 0.0)) return std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k)
    if (glm::dot(glm::cross(t[(k + 1) % 3] - t[k], p - t[k]), n) < 0.0) return std::numeric_limits<double>::infinity();
  const double h = glm::dot(p - t[0], n);
  return h * h / nn;
}

// Gap by which triangle b lies wholly on one side of a's plane, 0 if it straddles it or a's
// normal is ill-conditioned (sine of the angle at a[0] <= 1e-3).
double plane_gap(const glm::dvec3* a, const glm::dvec3* b) {
  const glm::dvec3 e1 = a[1] - a[0], e2 = a[2] - a[0], n = glm::cross(e1, e2);
  const double nn = squared(n);
  if (!(nn > 1e-6 * squared(e1) * squared(e2))) return 0.0;
  const double s0 = glm::dot(b[0] - a[0], n), s1 = glm::dot(b[1] - a[0], n), s2 = glm::dot(b[2] - a[0], n);
  if (!((s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0))) return 0.0;
  return std::min({std::abs(s0), std::abs(s1), std::abs(s2)}) / std::sqrt(nn);
}

// Squared distance of the closest points of two segments (Ericson §5.1.9), written to on_a, on_b.
double segment_segment_squared(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& q0,
                               const glm::dvec3& q1, glm::dvec3& on_a, glm::dvec3& on_b) {
  const glm::dvec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  double s = 0.0, t = 0.0;
  if (a == 0.0 && e == 0.0) {
    // two points
  } else if (a == 0.0) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = glm::dot(d1, r);
    if (e == 0.0) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = glm::dot(d1, d2), denom = a * e - b * b;
      // Parallel segments (denom 0): any s works; s = 0 and the clamping below find the pair.
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  on_a = p0 + d1 * s;
  on_b = q0 + d2 * t;
  return squared(on_a - on_b);
}

}  // namespace

int orient3d(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d) {
  const double adx = double(a.x) - d.x, ady = double(a.y) - d.y, adz = double(a.z) - d.z;
  const double bdx = double(b.x) - d.x, bdy = double(b.y) - d.y, bdz = double(b.z) - d.z;
  const double cdx = double(c.x) - d.x, cdy = double(c.y) - d.y, cdz = double(c.z) - d.z;
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy, cdxady = cdx * ady;
  const double adxcdy = adx * cdy, adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
  const double permanent = (std::abs(bdxcdy) + std::abs(cdxbdy)) * std::abs(adz) +
                           (std::abs(cdxady) + std::abs(adxcdy)) * std::abs(bdz) +
                           (std::abs(adxbdy) + std::abs(bdxady)) * std::abs(cdz);
  const double bound = kO3dErrBound * permanent;
  if (permanent > kFilterFloor && std::abs(det) > bound) return det > 0.0 ? 1 : -1;
  return orient3d_exact(a, b, c, d);
}

int orient2d(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, int i, int j) {
  const double left = (double(a[i]) - c[i]) * (double(b[j]) - c[j]);
  const double right = (double(a[j]) - c[j]) * (double(b[i]) - c[i]);
  const double det = left - right, permanent = std::abs(left) + std::abs(right);
  if (permanent > kFilterFloor && std::abs(det) > kCcwErrBound * permanent) return det > 0.0 ? 1 : -1;
  return orient2d_exact(a, b, c, i, j);
}

bool triangles_intersect(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                         const glm::vec3& q0, const glm::vec3& q1, const glm::vec3& q2) {
  const glm::vec3 p[3] = {p0, p1, p2}, q[3] = {q0, q1, q2};
  // q's vertices on one side of p's plane (or the converse): apart. Degenerate planes give 0s.
  const int dq[3] = {orient3d(p0, p1, p2, q0), orient3d(p0, p1, p2, q1), orient3d(p0, p1, p2, q2)};
  if (same_strict_sign(dq[0], dq[1], dq[2])) return false;
  const int dp[3] = {orient3d(q0, q1, q2, p0), orient3d(q0, q1, q2, p1), orient3d(q0, q1, q2, p2)};
  if (same_strict_sign(dp[0], dp[1], dp[2])) return false;
  const bool p_degenerate = degenerate(p), q_degenerate = degenerate(q);
  for (int k = 0; k < 3; ++k) {
    const int l = (k + 1) % 3;
    if (segment_triangle(p[k], p[l], dp[k], dp[l], q, q_degenerate)) return true;
    if (segment_triangle(q[k], q[l], dq[k], dq[l], p, p_degenerate)) return true;
  }
  return false;
}

ClosestPoints segment_segment_closest(const glm::dvec3& p0, const glm::dvec3& p1,
                                      const glm::dvec3& q0, const glm::dvec3& q1) {
  ClosestPoints out;
  out.distance = std::sqrt(segment_segment_squared(p0, p1, q0, q1, out.on_a, out.on_b));
  return out;
}

double triangle_distance_lower_bound(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                                     const glm::vec3& q0, const glm::vec3& q1, const glm::vec3& q2) {
  const glm::dvec3 p[3] = {p0, p1, p2}, q[3] = {q0, q1, q2};
  // Separating axes: both face normals and the line through the centroids.
  const glm::dvec3 axis = (q[0] + q[1] + q[2]) - (p[0] + p[1] + p[2]);
  double axis_gap = 0.0;
  if (const double len = std::sqrt(squared(axis)); len > 0.0) {
    const double p_max = std::max({glm::dot(p[0], axis), glm::dot(p[1], axis), glm::dot(p[2], axis)});
    const double q_min = std::min({glm::dot(q[0], axis), glm::dot(q[1], axis), glm::dot(q[2], axis)});
    axis_gap = std::max(0.0, (q_min - p_max) / len);
  }
  return std::max({axis_gap, plane_gap(p, q), plane_gap(q, p)});
}

double separated_triangle_distance(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                                   const glm::vec3& q0, const glm::vec3& q1, const glm::vec3& q2) {
  const glm::dvec3 p[3] = {p0, p1, p2}, q[3] = {q0, q1, q2};
  double best = std::numeric_limits<double>::infinity();
  glm::dvec3 on_a, on_b;
  for (int k = 0; k < 3; ++k) {
    best = std::min({best, point_face_squared(p[k], q), point_face_squared(q[k], p)});
    for (int l = 0; l < 3; ++l)
      best = std::min(best, segment_segment_squared(p[k], p[(k + 1) % 3], q[l], q[(l + 1) % 3], on_a, on_b));
  }
  return std::sqrt(best);
}


double triangle_distance(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                         const glm::vec3& q0, const glm::vec3& q1, const glm::vec3& q2) {
  if (triangles_intersect(p0, p1, p2, q0, q1, q2)) return 0.0;
  return separated_triangle_distance(p0, p1, p2, q0, q1, q2);
}

}  // namespace spherig
