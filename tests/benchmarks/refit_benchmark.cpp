// Per-frame sphere refit (issue 5): closed-form rules (M1 mean, M2 warm-started Welzl, M1-A
// affine) vs per-frame adjust_m1, and the refinement choices: ceres::TinySolver per sphere with
// analytic Jacobians (the library's SphereRefiner) vs one ceres::Problem per sphere reused
// across frames. Sizes: 50 spheres x 20 points and 200 x 50. Counters: mean f_i / D after the
// step and the worst containment excess / D (before the library's final radius repair for the
// Problem variant, which has none).
#include <algorithm>
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <ceres/ceres.h>

#include "lib/refit_fixture.h"
#include "spherig/ceres_refine.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_fit.h"
#include "spherig/sphere_refit.h"

namespace spherig {
namespace {

constexpr float kDiagonal = 3.0f;
constexpr int kFrames = 16;

struct Scene {
  test::BoundCharacter ch;
  SphereBinding binding;
  std::vector<std::vector<glm::vec3>> frames;  // skinned bound vertices
};

Scene make_scene(uint32_t spheres, uint32_t points, std::vector<int> methods) {
  Scene s{test::bound_character(spheres, points, 77, std::move(methods)), {}, {}};
  s.binding = bind_spheres(s.ch.mesh, s.ch.set, kEveryContact).value();  // N points per sphere, as named
  Random rng(78);
  for (int f = 0; f < kFrames; ++f) {
    const float t = float(f) / kFrames;
    s.frames.push_back(test::gather(s.binding, test::deform(s.ch, 0.8f * t, 1.0f + 0.2f * t, 0.01f,
                                                            test::rigid({0, 0, 1}, t, {0, 0, 0}), rng)));
  }
  return s;
}

std::vector<int> methods_of(int code) {
  switch (code) {
    case 0: return {0};
    case 1: return {1};
    case 2: return {2};
    default: return {0, 1, 2};
  }
}
const char* kMethodNames[] = {"M1", "M2warm", "M1A_affine", "mixed"};

void counters(benchmark::State& state, const SphereBinding& b, std::span<const glm::vec3> points,
              std::span<const Sphere> spheres) {
  double sum = 0.0, excess = 0.0;
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    const auto p = points.subspan(b.first_point(k), b.point_count(k));
    const SeedError e = seed_error(spheres[k], p, {});
    sum += e.mean;
    excess = std::max(excess, -e.min);
  }
  state.counters["mean_f_per_D"] = sum / b.sphere_count() / kDiagonal;
  state.counters["max_excess_per_D"] = excess / kDiagonal;
}

// Closed-form refit of all spheres; args: spheres, points, method code.
void BM_ClosedForm(benchmark::State& state) {
  Scene s = make_scene(uint32_t(state.range(0)), uint32_t(state.range(1)), methods_of(int(state.range(2))));
  RefitBuffers buffers(s.binding);
  std::vector<Sphere> out(s.binding.sphere_count());
  int f = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(refit_spheres(s.binding, s.frames[f], buffers.state(), out).ok());
    f = (f + 1) % kFrames;
  }
  state.SetLabel(kMethodNames[state.range(2)]);
  counters(state, s.binding, buffers.points, out);
}

// What re-running the paper's M1-A adjustment every frame would cost (disk = blob centre).
void BM_AdjustM1PerFrame(benchmark::State& state) {
  Scene s = make_scene(uint32_t(state.range(0)), uint32_t(state.range(1)), {2});
  RefitBuffers buffers(s.binding);
  std::vector<Sphere> out(s.binding.sphere_count());
  int f = 0;
  for (auto _ : state) {
    (void)refit_spheres(s.binding, s.frames[f], buffers.state(), out);
    for (uint32_t k = 0; k < s.binding.sphere_count(); ++k) {
      const auto p = std::span<const glm::vec3>(buffers.points).subspan(s.binding.first_point(k), s.binding.point_count(k));
      const DiskFrame disk{s.ch.blob_centres[k], {1, 0, 0}, {0, 1, 0}};
      out[k] = adjust_m1(fit_m1(p), p, disk);
    }
    f = (f + 1) % kFrames;
  }
  counters(state, s.binding, buffers.points, out);
}

// Closed form + the library's TinySolver refinement (mixed M1 / M2 / M1-A).
void BM_TinySolverPerSphere(benchmark::State& state) {
  Scene s = make_scene(uint32_t(state.range(0)), uint32_t(state.range(1)), {0, 1, 2});
  RefitBuffers buffers(s.binding);
  SphereRefiner refiner(s.binding);
  RefineOptions options;
  options.diagonal = kDiagonal;
  options.smoothness = 0.1;
  std::vector<Sphere> out(s.binding.sphere_count()), prev(s.binding.sphere_count());
  std::vector<RefineStatus> status(s.binding.sphere_count());
  int f = 0;
  bool first = true;
  for (auto _ : state) {
    (void)refit_spheres(s.binding, s.frames[f], buffers.state(), out);
    (void)refiner.refine(s.binding, buffers.points, out, first ? std::span<const Sphere>() : prev, options, out, status);
    prev = out;
    first = false;
    f = (f + 1) % kFrames;
  }
  counters(state, s.binding, buffers.points, out);
  state.counters["kept_closed"] = double(std::count(status.begin(), status.end(), RefineStatus::kClosedFormKept));
}

// --- one ceres::Problem per sphere, built once, reused across frames ---

struct Weights {
  double wc = 1e3, tau = 0.5e-4;
};

// Point i's two residuals (tightness, banded containment) in solver units (centred, / D).
class PointCost : public ceres::SizedCostFunction<2, 3, 1> {
 public:
  PointCost(const glm::dvec3* point, const Weights* w) : point_(point), w_(w) {}
  bool Evaluate(double const* const* x, double* res, double** jac) const override {
    const double dx = x[0][0] - point_->x, dy = x[0][1] - point_->y, dz = x[0][2] - point_->z;
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz), inv = dist > 0 ? 1.0 / dist : 0.0;
    const double f = x[1][0] - dist;
    const bool active = f < w_->tau;
    res[0] = f;
    res[1] = active ? w_->wc * (w_->tau - f) : 0.0;
    if (jac && jac[0]) {
      const double g[3] = {dx * inv, dy * inv, dz * inv};
      for (int p = 0; p < 3; ++p) {
        jac[0][p] = -g[p];
        jac[0][3 + p] = active ? w_->wc * g[p] : 0.0;
      }
    }
    if (jac && jac[1]) {
      jac[1][0] = 1.0;
      jac[1][1] = active ? -w_->wc : 0.0;
    }
    return true;
  }

 private:
  const glm::dvec3* point_;
  const Weights* w_;
};

struct ProblemSphere {
  std::unique_ptr<ceres::Problem> problem;
  double c[3] = {0, 0, 0}, r = 0;
  std::vector<glm::dvec3> points;  // solver units, rewritten every frame
};

void BM_ProblemPerSphere(benchmark::State& state) {
  Scene s = make_scene(uint32_t(state.range(0)), uint32_t(state.range(1)), {0, 1, 2});
  RefitBuffers buffers(s.binding);
  const SphereBinding& b = s.binding;
  Weights w;
  std::vector<ProblemSphere> ps(b.sphere_count());
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    ps[k].points.resize(b.point_count(k));
    ceres::Problem::Options po;
    ps[k].problem = std::make_unique<ceres::Problem>(po);
    for (uint32_t i = 0; i < b.point_count(k); ++i)
      ps[k].problem->AddResidualBlock(new PointCost(&ps[k].points[i], &w), nullptr, ps[k].c, &ps[k].r);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = 10;
  so.logging_type = ceres::SILENT;
  so.num_threads = 1;
  std::vector<Sphere> out(b.sphere_count());
  int f = 0;
  for (auto _ : state) {
    (void)refit_spheres(b, s.frames[f], buffers.state(), out);
    for (uint32_t k = 0; k < b.sphere_count(); ++k) {
      const glm::dvec3 o(out[k].center);
      for (uint32_t i = 0; i < b.point_count(k); ++i)
        ps[k].points[i] = (glm::dvec3(buffers.points[b.first_point(k) + i]) - o) / double(kDiagonal);
      ps[k].c[0] = ps[k].c[1] = ps[k].c[2] = 0.0;
      ps[k].r = out[k].radius / kDiagonal;
      ceres::Solver::Summary summary;
      w.wc = 10.0;  // the same soft-then-full continuation as the library
      ceres::Solve(so, ps[k].problem.get(), &summary);
      w.wc = 1e3;
      ceres::Solve(so, ps[k].problem.get(), &summary);
      out[k] = {glm::vec3(o + glm::dvec3(ps[k].c[0], ps[k].c[1], ps[k].c[2]) * double(kDiagonal)),
                float(ps[k].r * kDiagonal)};
    }
    f = (f + 1) % kFrames;
  }
  counters(state, b, buffers.points, out);
}

void sizes(benchmark::internal::Benchmark* bm) {
  bm->Args({50, 20})->Args({200, 50})->Unit(benchmark::kMicrosecond);
}
void closed_sizes(benchmark::internal::Benchmark* bm) {
  for (int m = 0; m < 3; ++m) bm->Args({50, 20, m})->Args({200, 50, m});
  bm->Unit(benchmark::kMicrosecond);
}

BENCHMARK(BM_ClosedForm)->Apply(closed_sizes);
BENCHMARK(BM_AdjustM1PerFrame)->Apply(sizes);
BENCHMARK(BM_TinySolverPerSphere)->Apply(sizes);
BENCHMARK(BM_ProblemPerSphere)->Apply(sizes);

}  // namespace
}  // namespace spherig

BENCHMARK_MAIN();
