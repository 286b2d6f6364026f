// Ceres refinement of refitted spheres (DESIGN.md §2, issue 5): per sphere a 4-parameter
// Levenberg-Marquardt problem (ceres::TinySolver) with an analytic Jacobian. The problem is
// solved in coordinates centred on the closed-form centre and scaled by D, so TinySolver's
// absolute tolerances mean the same on every character.
#include "spherig/ceres_refine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <ceres/tiny_solver.h>
#include <glm/geometric.hpp>

namespace spherig {
namespace {

using glm::dvec3;

// The containment band as a share of the containment bound.
constexpr double kBandShare = 0.5;

// Per-point residuals f_i and w_c max(0, tau - f_i), then 4 smoothness residuals. The band
// tau > 0 makes the points on the closed-form sphere (f = 0, its support) active from the first
// step, so Gauss-Newton slides along them instead of shrinking r into a rejected step.
struct SphereCost {
  using Scalar = double;
  enum { NUM_RESIDUALS = Eigen::Dynamic, NUM_PARAMETERS = 4 };

  std::span<const glm::vec3> points;
  std::span<const float> slack;  // per point, model units
  dvec3 origin{0.0};     // closed-form centre
  double inv_scale = 1;  // 1 / D
  double wc = 0.0, ws = 0.0, wa = 0.0;
  double tau = 0.0;  // containment band, solver units
  double prev[4] = {0, 0, 0, 0};  // previous sphere in solver coordinates

  int NumResiduals() const { return int(2 * points.size() + 7); }

  bool operator()(const double* x, double* res, double* jac) const {
    const int n = int(points.size()), m = NumResiduals();
    for (int i = 0; i < n; ++i) {
      const dvec3 d = (dvec3(points[i]) - origin) * inv_scale;
      const double dx = x[0] - d.x, dy = x[1] - d.y, dz = x[2] - d.z;
      const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
      const double f = x[3] + double(slack[i]) * inv_scale - dist;
      res[i] = f;
      const bool outside = f < tau;
      res[n + i] = outside ? wc * (tau - f) : 0.0;
      if (jac) {
        const double inv = dist > 0.0 ? 1.0 / dist : 0.0;
        const double g[3] = {dx * inv, dy * inv, dz * inv};
        for (int p = 0; p < 3; ++p) {
          jac[i + p * m] = -g[p];
          jac[n + i + p * m] = outside ? wc * g[p] : 0.0;
        }
        jac[i + 3 * m] = 1.0;
        jac[n + i + 3 * m] = outside ? -wc : 0.0;
      }
    }
    for (int p = 0; p < 4; ++p) {
      res[2 * n + p] = ws * (x[p] - prev[p]);
      if (jac)
        for (int q = 0; q < 4; ++q) jac[2 * n + p + q * m] = p == q ? ws : 0.0;
    }
    for (int p = 0; p < 3; ++p) {
      res[2 * n + 4 + p] = wa * x[p];  // the origin is the closed-form centre
      if (jac)
        for (int q = 0; q < 4; ++q) jac[2 * n + 4 + p + q * m] = p == q ? wa : 0.0;
    }
    return true;
  }
};

using Solver = ceres::TinySolver<SphereCost>;

float round_up(double v) {
  float f = float(v);
  if (double(f) < v) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

}  // namespace

struct SphereRefiner::Impl {
  std::vector<Solver> solvers;  // one per sphere: its matrices keep their size across frames
};

SphereRefiner::SphereRefiner(const SphereBinding& binding) : impl_(std::make_unique<Impl>()) {
  impl_->solvers.resize(binding.sphere_count());
}
SphereRefiner::~SphereRefiner() = default;
SphereRefiner::SphereRefiner(SphereRefiner&&) noexcept = default;
SphereRefiner& SphereRefiner::operator=(SphereRefiner&&) noexcept = default;

Status SphereRefiner::refine(const SphereBinding& binding, std::span<const glm::vec3> points,
                             std::span<const Sphere> closed, std::span<const Sphere> previous,
                             const RefineOptions& options, std::span<Sphere> out,
                             std::span<RefineStatus> status) {
  const uint32_t spheres = binding.sphere_count();
  if (impl_->solvers.size() != spheres)
    return Error{"refine: refiner built for " + std::to_string(impl_->solvers.size()) + " spheres, binding has " +
                 std::to_string(spheres)};
  if (points.size() < binding.point_count()) return Error{"refine: points holds fewer than the binding's points"};
  if (closed.size() != spheres || out.size() != spheres || status.size() != spheres ||
      (!previous.empty() && previous.size() != spheres))
    return Error{"refine: closed, out, status (and previous, if given) must hold " + std::to_string(spheres) +
                 " spheres"};
  if (!(options.diagonal > 0.0f) || !std::isfinite(options.diagonal))
    return Error{"refine: diagonal " + std::to_string(options.diagonal) + " must be > 0"};
  const double diag = options.diagonal, inv_scale = 1.0 / diag;
  const double bound = options.containment_bound * diag;
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  bool capped = false;
  for (uint32_t k = 0; k < spheres; ++k) {
    const Sphere start_sphere = closed[k];
    out[k] = start_sphere;
    status[k] = RefineStatus::kClosedFormKept;
    if (options.max_iterations == 0 || binding.rules[k] == CentreRule::kTangent) continue;
    if (options.time_cap_ms > 0.0 && !capped)
      capped = std::chrono::duration<double, std::milli>(Clock::now() - start).count() >= options.time_cap_ms;
    if (capped) continue;

    SphereCost cost;
    cost.points = points.subspan(binding.first_point(k), binding.point_count(k));
    cost.slack = std::span<const float>(binding.point_slack).subspan(binding.first_point(k), binding.point_count(k));
    cost.wa = options.anchor;
    cost.origin = dvec3(start_sphere.center);
    cost.inv_scale = inv_scale;
    cost.wc = options.containment_weight;
    cost.tau = kBandShare * options.containment_bound;
    if (!previous.empty()) {
      cost.ws = options.smoothness;
      const dvec3 p = (dvec3(previous[k].center) - cost.origin) * inv_scale;
      cost.prev[0] = p.x, cost.prev[1] = p.y, cost.prev[2] = p.z;
      cost.prev[3] = double(previous[k].radius) * inv_scale;
    }
    Solver& solver = impl_->solvers[k];
    solver.options.max_num_iterations = int(options.max_iterations) + 1;  // its loop counts from 1
    solver.options.gradient_tolerance = 1e-12;
    solver.options.parameter_tolerance = 1e-9;
    solver.options.function_tolerance = 1e-14;
    Solver::Parameters x(0.0, 0.0, 0.0, double(start_sphere.radius) * inv_scale);
    // One stage at the full weight: the closed form already contains every point (f_i >= 0).
    const auto& summary = solver.Solve(cost, &x);
    if (!x.allFinite()) continue;

    Sphere s;
    s.center = glm::vec3(cost.origin + dvec3(x[0], x[1], x[2]) * diag);
    const dvec3 c(s.center);
    double far = 0.0;
    for (size_t i = 0; i < cost.points.size(); ++i)
      far = std::max(far, glm::distance(c, dvec3(cost.points[i])) - double(cost.slack[i]));
    const double r = std::max(0.0, x[3] * diag);
    if (far - r > bound || !std::isfinite(far)) continue;  // the penalty did not hold the points
    s.radius = round_up(std::max(r, far));
    if (s.radius > start_sphere.radius) continue;  // never inflate: the closed form stands
    out[k] = s;
    status[k] = summary.status == Solver::HIT_MAX_ITERATIONS ? RefineStatus::kCapped : RefineStatus::kConverged;
  }
  return {};
}

}  // namespace spherig
