// Nonlinear refinement of refitted spheres (DESIGN.md §2 "Ceres refinement"): from the
// closed-form sphere, per sphere a small least-squares problem over (centre, radius) with
//   tightness   f_i = r + slack_i - |c - s_i|        (METRICS.md seed error, one per point)
//   containment w_c * max(0, |c - s_i| - slack_i - r) (one-sided, one per point)
//   anchor      w_a * (c - closed-form centre) / D    (3 residuals)
//   smoothness  w_s * ((c, r) - previous frame's sphere)
// solved by ceres::TinySolver (Levenberg-Marquardt, analytic Jacobian, 4 parameters), one solver
// per sphere kept across frames. Tightness alone slides a ring's sphere along its axis (every point on the surface, larger
// radius: worse coverage, overhang and outside volume, docs/refit.md); the anchor keeps the
// centre near the closed form, and a refined sphere is kept only if its radius is not larger
// than the closed form's (refinement never inflates a sphere), else the closed form stands.
// TinySolver was chosen over one ceres::Problem per sphere (reused across
// frames) by tests/benchmarks/refit_benchmark.cpp, CPU time on a loaded 2-core machine:
// 50 spheres x 20 points 0.20 ms vs 4.1 ms per frame, 200 x 50 1.5 ms vs 29 ms.
// After the solve the radius is grown to contain every point exactly; if that growth exceeds
// the containment bound (1e-4 D) the penalty failed and the closed-form sphere stands.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "spherig/result.h"
#include "spherig/sphere.h"
#include "spherig/sphere_binding.h"

namespace spherig {

struct RefineOptions {
  uint32_t max_iterations = 5;       // Levenberg-Marquardt iterations per sphere; 0 = no refinement
  double time_cap_ms = 0.0;          // per frame; spheres not started by then keep the closed
                                     // form. 0 = no cap (only then is the result deterministic)
  float diagonal = 1.0f;             // D, the rest-pose bounding-box diagonal (model units), > 0
  double containment_bound = 1e-4;   // allowed penetration of a point before repair, share of D
  double containment_weight = 1e3;   // w_c (dimensionless)
  double smoothness = 0.0;           // w_s (dimensionless); used only when a previous frame is given
  double anchor = 3.0;               // w_a (dimensionless); 0 = tightness alone (session 1)
};

enum class RefineStatus : uint8_t {
  kConverged,       // the solver met a tolerance
  kCapped,          // hit max_iterations; its (improved) result is used
  kClosedFormKept,  // not refined: iterations 0, time cap hit, gap sphere, penalty too weak,
                    // a larger radius than the closed form or a non-finite result
};

// Reusable per-binding solvers (allocate once, outside the frame loop). Not thread-safe.
class SphereRefiner {
 public:
  explicit SphereRefiner(const SphereBinding& binding);
  ~SphereRefiner();
  SphereRefiner(SphereRefiner&&) noexcept;
  SphereRefiner& operator=(SphereRefiner&&) noexcept;

  // Refines every sphere of `binding` (the one given to the constructor). `points` are the
  // frame's defining points (RefitState::points after refit_spheres), `closed` its closed-form
  // spheres, `previous` last frame's output (empty: no smoothness term, e.g. frame 0). Writes
  // `out` and `status` (sphere_count() each; `out` may alias `closed`). Gap spheres (kTangent)
  // are copied: their radius is bounded by the surface, not by their points.
  // Every point i ends within slack_i of out[k] (slack 0: inside).
  // Errors: wrong span sizes, diagonal <= 0, a binding of another size.
  Status refine(const SphereBinding& binding, std::span<const glm::vec3> points,
                std::span<const Sphere> closed, std::span<const Sphere> previous,
                const RefineOptions& options, std::span<Sphere> out, std::span<RefineStatus> status);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spherig
