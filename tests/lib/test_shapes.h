// Closed-form test meshes shared by the lib/ tests and benchmarks: boxes and (elliptic) tubes.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>

#include "spherig/mesh.h"

namespace spherig::test {

// Axis-aligned box [lo, hi], 12 triangles wound outwards.
inline TriangleMesh box(glm::vec3 lo, glm::vec3 hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
  const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

// Appends `b` to `a` (indices shifted).
inline void append(TriangleMesh& a, const TriangleMesh& b) {
  const uint32_t base = uint32_t(a.positions.size());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (const auto& t : b.triangles) a.triangles.push_back(t + glm::uvec3(base));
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
