// Closed test meshes with known areas and volumes, shared by the lib tests and benchmarks:
// boxes, icospheres, capsules, tori and (elliptic, sheared, open or capped) tubes.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <utility>

#include <glm/geometric.hpp>

#include "spherig/mesh.h"

namespace spherig::test {

// Axis-aligned box [lo, hi], 12 triangles wound outwards.
inline TriangleMesh box(const glm::vec3& lo, const glm::vec3& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
  const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

// Appends `b` to `a` as a further component (bodies may overlap).
inline TriangleMesh merged(TriangleMesh a, const TriangleMesh& b) {
  const uint32_t base = uint32_t(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (const glm::uvec3& t : b.triangles) a.triangles.push_back(t + base);
  return a;
}

// Icosphere of radius 1 around the origin: 20 * 4^levels triangles, vertices on the sphere.
inline TriangleMesh icosphere(int levels) {
  const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
  TriangleMesh m;
  const glm::vec3 v[12] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                           {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  for (const auto& p : v) m.positions.push_back(glm::normalize(p));
  m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.positions.push_back(glm::normalize(m.positions[a] + m.positions[b]));
      return mid[key] = uint32_t(m.positions.size() - 1);
    };
    std::vector<glm::uvec3> next;
    for (const glm::uvec3& t : m.triangles) {
      const uint32_t ab = midpoint(t.x, t.y), bc = midpoint(t.y, t.z), ca = midpoint(t.z, t.x);
      next.insert(next.end(), {{t.x, ab, ca}, {t.y, bc, ab}, {t.z, ca, bc}, {ab, bc, ca}});
    }
    m.triangles = std::move(next);
  }
  return m;
}

// Closed capsule along x: cylinder of radius r between x = -half and x = +half, capped by
// hemispheres centred at (±half, 0, 0). `segments` around, `rings` per hemisphere; the
// hemisphere vertices lie exactly on the cap spheres (up to float rounding).
inline TriangleMesh capsule(float r, float half, int segments, int rings) {
  TriangleMesh m;
  // Ring rows from the -x pole to the +x pole; rows 0 and last are the poles.
  std::vector<std::pair<float, float>> rows;  // (x, radius)
  for (int i = 0; i <= rings; ++i) {
    const double a = std::numbers::pi / 2 * (1.0 - double(i) / rings);  // pi/2 at the pole
    rows.push_back({float(-half - r * std::sin(a)), float(r * std::cos(a))});
  }
  for (int i = rings; i >= 0; --i) {
    const double a = std::numbers::pi / 2 * (1.0 - double(i) / rings);
    rows.push_back({float(half + r * std::sin(a)), float(r * std::cos(a))});
  }
  const uint32_t first_pole = 0;
  m.positions.push_back({rows.front().first, 0, 0});
  for (size_t row = 1; row + 1 < rows.size(); ++row)
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * std::numbers::pi * s / segments;
      m.positions.push_back({rows[row].first, float(rows[row].second * std::cos(phi)),
                             float(rows[row].second * std::sin(phi))});
    }
  const uint32_t last_pole = uint32_t(m.positions.size());
  m.positions.push_back({rows.back().first, 0, 0});
  const uint32_t ring_count = uint32_t(rows.size() - 2);
  auto at = [&](uint32_t ring, int s) { return 1 + ring * segments + uint32_t((s + segments) % segments); };
  for (int s = 0; s < segments; ++s) {
    m.triangles.push_back({first_pole, at(0, s + 1), at(0, s)});
    for (uint32_t ring = 0; ring + 1 < ring_count; ++ring) {
      m.triangles.push_back({at(ring, s), at(ring, s + 1), at(ring + 1, s + 1)});
      m.triangles.push_back({at(ring, s), at(ring + 1, s + 1), at(ring + 1, s)});
    }
    m.triangles.push_back({last_pole, at(ring_count - 1, s), at(ring_count - 1, s + 1)});
  }
  return m;
}

// Torus around the z axis: tube radius r at distance big_r from the axis.
inline TriangleMesh torus(float big_r, float r, int around, int tube) {
  TriangleMesh m;
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      const double u = 2 * std::numbers::pi * i / around, v = 2 * std::numbers::pi * j / tube;
      const double rho = big_r + r * std::cos(v);
      m.positions.push_back({float(rho * std::cos(u)), float(rho * std::sin(u)), float(r * std::sin(v))});
    }
  auto at = [&](int i, int j) { return uint32_t(((i + around) % around) * tube + (j + tube) % tube); };
  for (int i = 0; i < around; ++i)
    for (int j = 0; j < tube; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

// Signed volume by the divergence theorem (positive for outward winding).
inline double volume(const TriangleMesh& m) {
  double v = 0.0;
  for (const glm::uvec3& t : m.triangles) {
    const glm::dvec3 a(m.positions[t.x]), b(m.positions[t.y]), c(m.positions[t.z]);
    v += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return v;
}

inline double area(const TriangleMesh& m, uint32_t t) {
  const glm::uvec3 f = m.triangles[t];
  const glm::dvec3 a(m.positions[f.x]), b(m.positions[f.y]), c(m.positions[f.z]);
  return 0.5 * glm::length(glm::cross(b - a, c - a));
}

struct TubeShape {
  float radius_x = 1.0f;  // semi-axis along x
  float radius_z = 1.0f;  // semi-axis along z
  float y0 = 0.0f, y1 = 2.0f;
  uint32_t segments = 64;  // around
  uint32_t rings = 16;     // along y
  bool cap_bottom = true, cap_top = true;
  float shear_x = 0.0f;    // x += shear_x * y: horizontal sections stay the same ellipse, shifted
};

// A tube along y with elliptic section x = rx cos(θ), z = rz sin(θ) at vertex angles
// θ_k = 2πk/segments, optionally capped by triangle fans, wound outwards.
inline TriangleMesh tube(const TubeShape& s) {
  TriangleMesh m;
  const uint32_t n = s.segments;
  for (uint32_t r = 0; r <= s.rings; ++r) {
    const float y = s.y0 + (s.y1 - s.y0) * float(r) / float(s.rings);
    for (uint32_t k = 0; k < n; ++k) {
      const double a = 2.0 * std::numbers::pi * k / n;
      m.positions.push_back({float(s.radius_x * std::cos(a)) + s.shear_x * y, y, float(s.radius_z * std::sin(a))});
    }
  }
  for (uint32_t r = 0; r < s.rings; ++r)
    for (uint32_t k = 0; k < n; ++k) {
      const uint32_t a = r * n + k, b = r * n + (k + 1) % n, c = a + n, d = b + n;
      m.triangles.push_back({a, c, b});
      m.triangles.push_back({b, c, d});
    }
  if (s.cap_bottom) {
    const uint32_t centre = uint32_t(m.positions.size());
    m.positions.push_back({s.shear_x * s.y0, s.y0, 0.0f});
    for (uint32_t k = 0; k < n; ++k) m.triangles.push_back({centre, k, (k + 1) % n});
  }
  if (s.cap_top) {
    const uint32_t centre = uint32_t(m.positions.size()), top = s.rings * n;
    m.positions.push_back({s.shear_x * s.y1, s.y1, 0.0f});
    for (uint32_t k = 0; k < n; ++k) m.triangles.push_back({centre, top + (k + 1) % n, top + k});
  }
  return m;
}

}  // namespace spherig::test
