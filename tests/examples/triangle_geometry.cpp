#include "examples/triangle_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>

#include <glm/geometric.hpp>

namespace spherig::test {
namespace {

using i128 = __int128;
struct P3 {
  int64_t x, y, z;
};

P3 snap(const glm::vec3& v) {
  auto s = [](float f) { return int64_t(std::llround(double(f) * 4294967296.0)); };
  return {s(v.x), s(v.y), s(v.z)};
}

int sign(i128 v) { return v > 0 ? 1 : v < 0 ? -1 : 0; }

// Sign of det(b - a, c - a, d - a).
int orient3d(const P3& a, const P3& b, const P3& c, const P3& d) {
  const i128 bx = b.x - a.x, by = b.y - a.y, bz = b.z - a.z;
  const i128 cx = c.x - a.x, cy = c.y - a.y, cz = c.z - a.z;
  const i128 dx = d.x - a.x, dy = d.y - a.y, dz = d.z - a.z;
  return sign(bx * (cy * dz - cz * dy) - by * (cx * dz - cz * dx) + bz * (cx * dy - cy * dx));
}

struct P2 {
  int64_t x, y;
};
int orient2d(const P2& a, const P2& b, const P2& c) {
  return sign(i128(b.x - a.x) * (c.y - a.y) - i128(b.y - a.y) * (c.x - a.x));
}
bool on_segment(const P2& a, const P2& b, const P2& p) {  // p collinear with ab
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y && p.y <= std::max(a.y, b.y);
}
bool segments_intersect_2d(const P2& a, const P2& b, const P2& c, const P2& d) {
  const int d1 = orient2d(c, d, a), d2 = orient2d(c, d, b), d3 = orient2d(a, b, c), d4 = orient2d(a, b, d);
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && on_segment(c, d, a)) || (d2 == 0 && on_segment(c, d, b)) || (d3 == 0 && on_segment(a, b, c)) ||
         (d4 == 0 && on_segment(a, b, d));
}
bool point_in_triangle_2d(const P2& p, const P2& a, const P2& b, const P2& c) {
  const int s1 = orient2d(a, b, p), s2 = orient2d(b, c, p), s3 = orient2d(c, a, p);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

// Closed segment pq against closed triangle abc.
bool segment_hits_triangle(const P3& p, const P3& q, const P3& a, const P3& b, const P3& c) {
  const int o1 = orient3d(a, b, c, p), o2 = orient3d(a, b, c, q);
  if (o1 * o2 > 0) return false;
  if (o1 == 0 && o2 == 0) {
    // Coplanar: drop the axis along which the triangle's normal is largest.
    const i128 ux = b.x - a.x, uy = b.y - a.y, uz = b.z - a.z, vx = c.x - a.x, vy = c.y - a.y, vz = c.z - a.z;
    const i128 nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const i128 ax = nx < 0 ? -nx : nx, ay = ny < 0 ? -ny : ny, az = nz < 0 ? -nz : nz;
    auto proj = [&](const P3& r) {
      if (ax >= ay && ax >= az) return P2{r.y, r.z};
      if (ay >= az) return P2{r.z, r.x};
      return P2{r.x, r.y};
    };
    const P2 p2 = proj(p), q2 = proj(q), a2 = proj(a), b2 = proj(b), c2 = proj(c);
    return point_in_triangle_2d(p2, a2, b2, c2) || point_in_triangle_2d(q2, a2, b2, c2) ||
           segments_intersect_2d(p2, q2, a2, b2) || segments_intersect_2d(p2, q2, b2, c2) ||
           segments_intersect_2d(p2, q2, c2, a2);
  }
  const int s1 = orient3d(p, q, a, b), s2 = orient3d(p, q, b, c), s3 = orient3d(p, q, c, a);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

glm::dvec3 closest_on_triangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double segment_distance(const glm::dvec3& p1, const glm::dvec3& q1, const glm::dvec3& p2, const glm::dvec3& q2) {
  const glm::dvec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = glm::dot(d1, d1), e = glm::dot(d2, d2), f = glm::dot(d2, r);
  const double c = glm::dot(d1, r), b = glm::dot(d1, d2);
  const double denom = a * e - b * b;
  double s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return glm::distance(p1 + d1 * s, p2 + d2 * t);
}

}  // namespace

bool triangles_intersect(const Triangle& a, const Triangle& b) {
  const P3 pa[3] = {snap(a[0]), snap(a[1]), snap(a[2])};
  const P3 pb[3] = {snap(b[0]), snap(b[1]), snap(b[2])};
  // Every vertex of the (convex) intersection lies on an edge of one of the two triangles.
  for (int i = 0; i < 3; ++i) {
    if (segment_hits_triangle(pa[i], pa[(i + 1) % 3], pb[0], pb[1], pb[2])) return true;
    if (segment_hits_triangle(pb[i], pb[(i + 1) % 3], pa[0], pa[1], pa[2])) return true;
  }
  return false;
}

double triangle_distance(const Triangle& a, const Triangle& b) {
  if (triangles_intersect(a, b)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  const glm::dvec3 da[3] = {glm::dvec3(a[0]), glm::dvec3(a[1]), glm::dvec3(a[2])};
  const glm::dvec3 db[3] = {glm::dvec3(b[0]), glm::dvec3(b[1]), glm::dvec3(b[2])};
  for (int i = 0; i < 3; ++i) {
    best = std::min(best, glm::distance(da[i], closest_on_triangle(da[i], db[0], db[1], db[2])));
    best = std::min(best, glm::distance(db[i], closest_on_triangle(db[i], da[0], da[1], da[2])));
    for (int j = 0; j < 3; ++j) best = std::min(best, segment_distance(da[i], da[(i + 1) % 3], db[j], db[(j + 1) % 3]));
  }
  return best;
}

}  // namespace spherig::test
