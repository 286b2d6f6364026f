// A synthetic bound character for the binding / refit / refinement tests and benchmarks:
// `blobs` ellipsoids (UV spheres), one fitted sphere each, methods cycling M1, M2, M1-A, gap,
// with known rest spheres, plus deformations of its vertices (rigid, bend, noise).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>

#include "spherig/mesh.h"
#include "spherig/min_ball.h"
#include "spherig/random.h"
#include "spherig/sphere_fit.h"
#include "spherig/sphere_set.h"
#include "spherig/surface_sampling.h"

namespace spherig::test {

struct BoundCharacter {
  TriangleMesh mesh;
  SphereSet set;
  std::vector<glm::vec3> blob_centres;  // one per blob (= per sphere)
};

inline constexpr int kStacks = 8;   // even: stack kStacks/2 is the equator
inline constexpr int kSlices = 12;

inline glm::vec3 random_unit(Random& rng) {
  const double z = 2.0 * rng.uniform() - 1.0, a = 2.0 * std::numbers::pi * rng.uniform();
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  return glm::vec3(float(s * std::cos(a)), float(s * std::sin(a)), float(z));
}

// `methods` cycles over the blobs: 0 M1, 1 M2, 2 M1-A, 3 gap. Each sphere gets `points` contacts.
inline BoundCharacter bound_character(uint32_t blobs, uint32_t points, uint64_t seed,
                                      std::vector<int> methods = {0, 1, 2, 3}) {
  Random rng(seed);
  BoundCharacter ch;
  for (uint32_t b = 0; b < blobs; ++b) {
    const glm::vec3 centre(float(b % 10) * 0.3f, float(b / 10) * 0.3f, float(0.1 * rng.uniform()));
    const glm::vec3 scale(float(0.05 + 0.05 * rng.uniform()), float(0.05 + 0.05 * rng.uniform()),
                          float(0.1 + 0.05 * rng.uniform()));
    const uint32_t base = uint32_t(ch.mesh.positions.size());
    auto vid = [&](int i, int j) { return base + uint32_t(i * kSlices + (j % kSlices)); };
    for (int i = 0; i <= kStacks; ++i) {
      const double th = std::numbers::pi * i / kStacks;
      for (int j = 0; j < kSlices; ++j) {
        const double ph = 2.0 * std::numbers::pi * j / kSlices;
        ch.mesh.positions.push_back(centre + scale * glm::vec3(float(std::sin(th) * std::cos(ph)),
                                                               float(std::sin(th) * std::sin(ph)),
                                                               float(std::cos(th))));
      }
    }
    const uint32_t first_tri = uint32_t(ch.mesh.triangles.size());
    // Quads between stacks i and i+1 as (a, c, d) and (a, d, b'); wound outwards (checked below).
    for (int i = 0; i < kStacks; ++i)
      for (int j = 0; j < kSlices; ++j) {
        ch.mesh.triangles.push_back({vid(i, j), vid(i + 1, j), vid(i + 1, j + 1)});
        ch.mesh.triangles.push_back({vid(i, j), vid(i + 1, j + 1), vid(i, j + 1)});
      }
    const uint32_t tri_count = uint32_t(ch.mesh.triangles.size()) - first_tri;
    auto point_of = [&](const SurfaceSample& s) {
      glm::vec3 p;
      evaluate_samples(ch.mesh.positions, ch.mesh.triangles, std::span(&s, 1), std::span(&p, 1));
      return p;
    };
    auto random_sample = [&]() {
      SurfaceSample s;
      // Skip the pole rows' degenerate triangles (the pole is one point, up to rounding).
      auto area2 = [&](uint32_t t) {
        const glm::uvec3 v = ch.mesh.triangles[t];
        const auto& P = ch.mesh.positions;
        return glm::length(glm::cross(P[v.y] - P[v.x], P[v.z] - P[v.x]));
      };
      do s.triangle = first_tri + rng.below(tri_count);
      while (area2(s.triangle) < 1e-6f);
      float u = float(rng.uniform()), v = float(rng.uniform());
      if (u + v > 1.0f) u = 1.0f - u, v = 1.0f - v;
      s.barycentric = {u, v};
      return s;
    };

    FittedSphere fs;
    fs.region = b;
    fs.first_contact = uint32_t(ch.set.contacts.size());
    std::vector<glm::vec3> pts;
    const int method = methods[b % methods.size()];
    if (method == 2) {
      // Ring points on the equator edges: coplanar, as a disk level's ray hits are.
      const int eq = kStacks / 2;
      for (uint32_t q = 0; q < points; ++q) {
        const int j = int(rng.below(kSlices));
        SurfaceSample s;
        s.triangle = first_tri + uint32_t(2 * (eq * kSlices + j) + 1);  // (v(eq,j), v(eq+1,j+1), v(eq,j+1))
        s.barycentric = {0.0f, float(rng.uniform())};
        ch.set.contacts.push_back(s);
        pts.push_back(point_of(s));
      }
      fs.method = FitMethod::kM1A;
      fs.level = 0;
      const DiskFrame disk{centre + glm::vec3(0.3f * scale.x, -0.2f * scale.y, 0.0f), {1, 0, 0}, {0, 1, 0}};
      fs.sphere = adjust_m1(fit_m1(pts), pts, disk);
    } else if (method == 3) {
      const SurfaceSample p = random_sample();
      const glm::uvec3 t = ch.mesh.triangles[p.triangle];
      const auto& P = ch.mesh.positions;
      glm::vec3 n = glm::normalize(glm::cross(P[t.y] - P[t.x], P[t.z] - P[t.x]));
      const glm::vec3 pp = point_of(p);
      if (glm::dot(n, pp - centre) < 0.0f) n = -n;  // the fixture's winding must be outward
      const float r0 = 0.5f * std::min({scale.x, scale.y, scale.z});
      fs.sphere = {pp - n * r0, r0};
      fs.level = kGapLevel;
      fs.method = FitMethod::kM1;
      ch.set.contacts.push_back(p);
      // Covered samples: within 30 % of r0 of the ball (most lie outside it, as in gap_fill).
      for (int tries = 0; tries < 20000 && ch.set.contacts.size() - fs.first_contact < points; ++tries) {
        const SurfaceSample s = random_sample();
        if (glm::distance(point_of(s), fs.sphere.center) <= 1.3f * r0) ch.set.contacts.push_back(s);
      }
    } else {
      for (uint32_t q = 0; q < points; ++q) {
        ch.set.contacts.push_back(random_sample());
        pts.push_back(point_of(ch.set.contacts.back()));
      }
      fs.method = method == 0 ? FitMethod::kM1 : FitMethod::kM2;
      fs.sphere = method == 0 ? fit_m1(pts) : min_ball(pts).value().sphere;
    }
    fs.contact_count = uint32_t(ch.set.contacts.size()) - fs.first_contact;
    ch.set.spheres.push_back(fs);
    ch.blob_centres.push_back(centre);
  }
  return ch;
}

// A rigid motion: rotation by `angle` about `axis`, then translation.
inline glm::mat4 rigid(const glm::vec3& axis, float angle, const glm::vec3& t) {
  glm::mat4 m = glm::mat4_cast(glm::angleAxis(angle, glm::normalize(axis)));
  m[3] = glm::vec4(t, 1.0f);
  return m;
}

// Non-rigid frame: each blob bent about its own centre (rotation growing with height z, up to
// `bend` radians), stretched along z by `stretch`, plus per-vertex noise of `noise` (model
// units), then the whole body moved rigidly by `body`.
inline std::vector<glm::vec3> deform(const BoundCharacter& ch, float bend, float stretch, float noise,
                                     const glm::mat4& body, Random& rng) {
  std::vector<glm::vec3> out(ch.mesh.positions.size());
  const uint32_t per_blob = uint32_t((kStacks + 1) * kSlices);
  for (size_t v = 0; v < out.size(); ++v) {
    const glm::vec3 c = ch.blob_centres[v / per_blob];
    glm::vec3 d = ch.mesh.positions[v] - c;
    const float a = bend * d.z / 0.15f;
    d = glm::vec3(d.x * std::cos(a) - d.z * std::sin(a), d.y, d.x * std::sin(a) + d.z * std::cos(a) * stretch);
    d += noise * glm::vec3(float(2 * rng.uniform() - 1), float(2 * rng.uniform() - 1), float(2 * rng.uniform() - 1));
    out[v] = glm::vec3(body * glm::vec4(c + d, 1.0f));
  }
  return out;
}

// The bound vertices' positions of a full-mesh frame (what subset LBS will produce).
template <typename Binding>
std::vector<glm::vec3> gather(const Binding& b, const std::vector<glm::vec3>& full) {
  std::vector<glm::vec3> out;
  for (uint32_t v : b.vertices) out.push_back(full[v]);
  return out;
}

}  // namespace spherig::test
