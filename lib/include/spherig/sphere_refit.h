// Per-frame closed-form refit of bound spheres (DESIGN.md §2 "Per-frame refit"): rebuild the
// defining points from the skinned bound vertices, re-centre each sphere by its CentreRule and
// re-size it to its farthest point (sphere_binding.h gives the rule). Allocation-free; all
// buffers are the caller's. Also the rigid baseline (one transform per sphere, as engine
// physics assets do).
//
// M1-A is not re-run per frame: adjust_m1 costs ~500 distance evaluations per point (measured
// in tests/benchmarks/refit_benchmark.cpp) and needs a disk the skinned frame does not have;
// the affine centre that reproduces it at rest follows the points instead, with the same
// containment guarantee.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "spherig/result.h"
#include "spherig/sphere.h"
#include "spherig/sphere_binding.h"

namespace spherig {

// Last frame's minimum-ball support of one kMinBall sphere (indices within its points).
struct RefitSupport {
  std::array<uint32_t, 4> index{};
  uint32_t size = 0;  // 0 = none yet (cold start)
};

// Caller-owned buffers, kept across frames.
struct RefitState {
  std::span<glm::vec3> points;       // >= binding.point_count(): this frame's defining points
  std::span<uint32_t> scratch;       // >= binding.max_points
  std::span<RefitSupport> support;   // >= binding.sphere_count(); value-initialise before frame 0
};

// Owns buffers of the right sizes (allocate once, outside the frame loop).
struct RefitBuffers {
  std::vector<glm::vec3> points;
  std::vector<uint32_t> scratch;
  std::vector<RefitSupport> support;

  explicit RefitBuffers(const SphereBinding& binding)
      : points(binding.point_count()), scratch(binding.max_points), support(binding.sphere_count()) {}
  RefitState state() { return {points, scratch, support}; }
};

// The defining points of the frame: point i = sum_j weight_j * skinned[slot_j] (float, the
// formula of evaluate_samples). `skinned` holds one position per binding.vertices entry.
void evaluate_points(const SphereBinding& binding, std::span<const glm::vec3> skinned,
                     std::span<glm::vec3> points);

// Refits every sphere on the skinned vertices (`skinned[j]` = position of binding.vertices[j]).
// Writes state.points (this frame's points, for refine_spheres / metrics), updates the M2
// supports, and writes one sphere per binding sphere to `out`. Every point i of sphere k ends
// within point_slack[i] of out[k] (slack 0 except a gap sphere's covered samples).
// Allocation-free. Errors: short spans, non-finite positions (the message names the sphere).
Status refit_spheres(const SphereBinding& binding, std::span<const glm::vec3> skinned,
                     RefitState state, std::span<Sphere> out);

// Rigid baseline: sphere k = rest[k] moved by transforms[k] (e.g. its dominant joint's skinning
// matrix, bind space to posed space), radius times the largest axis scale of the matrix's
// 3x3 part (1 for rigid motions). transforms.size() and out.size() must be sphere_count().
void rigid_spheres(const SphereBinding& binding, std::span<const glm::mat4> transforms,
                   std::span<Sphere> out);

}  // namespace spherig
