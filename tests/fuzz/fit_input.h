// The fit fuzzer's input format, shared with the regression tests that replay its findings.
// Bytes (missing bytes read as 0):
//   [0] vertices 3 + b % 30   [1] triangles 1 + b % 48   [2] rays 3 + b % 30
//   [3] p: the largest divisor of rays <= 1 + b % rays   [4] PD (b % 100) / 100
//   [5] method b % 3   [6] regions 1 + b % 3   [7] δ: 0 = auto, else D · b / 255
//   [8] bit 0 gap fill, bit 1 trimming, bits 2-7 budget (0 = none, else regions + value - 1)
//   then 3 int16 per vertex (/ 1024, model units), 3 bytes per triangle (indices mod vertices),
//   1 byte per triangle (region mod regions).
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/geometric.hpp>

#include "spherig/body_fit.h"
#include "spherig/mesh.h"
#include "spherig/region_axis.h"

namespace spherig::fuzz {

struct FitInput {
  TriangleMesh mesh;
  std::vector<uint32_t> labels;
  std::vector<RegionFitSpec> specs;
  BodyFitOptions options;
};

inline FitInput decode_fit_input(std::span<const uint8_t> bytes) {
  size_t at = 0;
  auto next = [&]() -> uint32_t { return at < bytes.size() ? bytes[at++] : 0u; };
  const uint32_t vertices = 3 + next() % 30, triangles = 1 + next() % 48, rays = 3 + next() % 30;
  uint32_t p = 1 + next() % rays;
  while (rays % p != 0) --p;
  FitInput in;
  in.options.rays = rays;
  in.options.pd = float(next() % 100) / 100.0f;
  in.options.method = FitMethod(next() % 3);
  const uint32_t regions = 1 + next() % 3;
  const uint32_t delta_byte = next(), flags = next();
  in.options.gap_fill = (flags & 1u) != 0;
  in.options.max_overhang = (flags & 2u) ? 0.015f : 0.0f;
  in.options.max_spheres = (flags >> 2) ? regions + (flags >> 2) - 1 : 0;
  in.options.gap_samples = 300;  // small meshes: a few hundred samples cover them
  for (uint32_t v = 0; v < vertices; ++v) {
    glm::vec3 q;
    for (int c = 0; c < 3; ++c) {
      const uint32_t lo = next(), hi = next();
      q[c] = float(int16_t(uint16_t(lo | (hi << 8)))) / 1024.0f;
    }
    in.mesh.positions.push_back(q);
  }
  for (uint32_t t = 0; t < triangles; ++t) {
    const uint32_t a = next() % vertices, b = next() % vertices, c = next() % vertices;
    in.mesh.triangles.push_back({a, b, c});
  }
  for (uint32_t t = 0; t < triangles; ++t) in.labels.push_back(next() % regions);
  glm::vec3 low = in.mesh.positions[0], high = low;
  for (const glm::vec3& q : in.mesh.positions) {
    low = glm::min(low, q);
    high = glm::max(high, q);
  }
  if (delta_byte) in.options.delta = glm::length(high - low) * float(delta_byte) / 255.0f;
  for (uint32_t r = 0; r < regions; ++r) {
    std::vector<uint32_t> tris;
    for (uint32_t t = 0; t < triangles; ++t)
      if (in.labels[t] == r) tris.push_back(t);
    RegionFitSpec spec;
    spec.label = r;
    spec.per_level = p;
    spec.axis = principal_axis(in.mesh, tris, low);
    in.specs.push_back(spec);
  }
  return in;
}

}  // namespace spherig::fuzz
