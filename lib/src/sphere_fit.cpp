// Sphere construction for one disk level: partitions, M1, M2, M1-A and the seed error F.
// Paper: reference/000_80fc8036f0cb3815.txt §4.2 (partitions), §4.4 (adjustment), §5 (M1, M2),
// §6 (F); restated in DESIGN.md §1.5-1.9. The exact adjustment rule is in sphere_fit.h.
#include "spherig/sphere_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "float_sphere.h"
#include "spherig/min_ball.h"

namespace spherig {
namespace {

using glm::dvec3;

// Line search along one move direction.
constexpr int kBisectionSteps = 40;   // t_max to 1e-12 of the step
constexpr int kGridSteps = 32;        // coarse scan of F over [0, t_max]
constexpr int kGoldenSteps = 24;      // refinement of the best grid bracket
// Basis check for M1-A: |u|, |u0.u1| within this of orthonormal.
constexpr double kBasisTolerance = 1e-3;

struct Spread {
  double max = 0.0;  // farthest distance
  double sum = 0.0;  // sum of distances
  uint32_t argmax = 0;
};

Spread spread(const dvec3& c, std::span<const glm::vec3> points) {
  Spread s;
  for (uint32_t i = 0; i < points.size(); ++i) {
    const double d = glm::distance(c, dvec3(points[i]));
    s.sum += d;
    if (d > s.max) {
      s.max = d;
      s.argmax = i;
    }
  }
  return s;
}

// F of the sphere centred at c with radius shrunk to the farthest point.
double shrunk_f(const dvec3& c, std::span<const glm::vec3> points) {
  const Spread s = spread(c, points);
  return double(points.size()) * s.max - s.sum;
}

// One admissible move from c along dir with the radius held at r; returns the new centre.
dvec3 move(const dvec3& c, const dvec3& dir, double r, std::span<const glm::vec3> points) {
  if (glm::dot(dir, dir) == 0.0) return c;
  auto admissible = [&](double t) { return spread(c + t * dir, points).max <= r; };
  double t_max = 1.0;
  if (!admissible(1.0)) {
    double lo = 0.0, hi = 1.0;
    for (int i = 0; i < kBisectionSteps; ++i) {
      const double mid = 0.5 * (lo + hi);
      (admissible(mid) ? lo : hi) = mid;
    }
    t_max = lo;
  }
  if (t_max <= 0.0) return c;
  auto f_at = [&](double t) { return shrunk_f(c + t * dir, points); };
  double best_t = 0.0, best_f = f_at(0.0);
  int best_j = 0;
  for (int j = 1; j <= kGridSteps; ++j) {
    const double t = t_max * j / kGridSteps;
    const double f = f_at(t);
    if (f < best_f) {
      best_f = f;
      best_t = t;
      best_j = j;
    }
  }
  // Golden section inside the bracket around the best grid point (F is piecewise smooth).
  double a = t_max * std::max(0, best_j - 1) / kGridSteps;
  double b = t_max * std::min(kGridSteps, best_j + 1) / kGridSteps;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = f_at(x1), f2 = f_at(x2);
  for (int i = 0; i < kGoldenSteps; ++i) {
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = f_at(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = f_at(x2);
    }
  }
  if (f1 < best_f) {
    best_t = x1;
    best_f = f1;
  }
  if (f2 < best_f) best_t = x2;
  return c + best_t * dir;
}

enum class Step : uint8_t { kBoth, kU0, kU1 };

bool finite(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace

Status validate_fit_parameters(uint32_t rays, uint32_t per_level, double pd) {
  if (rays < 3) return Error{"rays: " + std::to_string(rays) + ", need at least 3"};
  if (per_level < 1) return Error{"per_level: 0, need at least 1 sphere per level"};
  if (rays % per_level != 0)
    return Error{"per_level: " + std::to_string(per_level) + " does not divide rays (" +
                 std::to_string(rays) + ")"};
  if (!(pd >= 0.0 && pd < 1.0)) return Error{"pd: " + std::to_string(pd) + " is outside [0, 1)"};
  return {};
}

ArcRange arc_range(uint32_t rays, uint32_t per_level, uint32_t arc) {
  const uint32_t count = rays / per_level;
  return {arc * count, count};
}

Sphere fit_m1(std::span<const glm::vec3> points) {
  if (points.empty()) return {};
  dvec3 mean(0.0);
  for (const glm::vec3& p : points) mean += dvec3(p);
  return detail::float_sphere(mean / double(points.size()), points);
}

Sphere adjust_m1(const Sphere& m1, std::span<const glm::vec3> points, const DiskFrame& disk) {
  if (points.empty()) return m1;
  const dvec3 c0(m1.center), d(disk.center), u0(disk.u0), u1(disk.u1);
  const double r0 = spread(c0, points).max;
  const Step sequences[3][2] = {{Step::kBoth, Step::kBoth}, {Step::kU0, Step::kU1}, {Step::kU1, Step::kU0}};
  const int lengths[3] = {1, 2, 2};
  dvec3 best_c = c0;
  double best_f = shrunk_f(c0, points);
  for (int q = 0; q < 3; ++q) {
    dvec3 c = c0;
    double r = r0;
    for (int k = 0; k < lengths[q]; ++k) {
      const dvec3 n = d - c;
      const dvec3 n0 = glm::dot(n, u0) * u0, n1 = glm::dot(n, u1) * u1;
      const Step step = sequences[q][k];
      c = move(c, step == Step::kBoth ? n0 + n1 : step == Step::kU0 ? n0 : n1, r, points);
      r = spread(c, points).max;  // shrink: the next move holds this smaller radius
    }
    const double f = shrunk_f(c, points);
    if (f < best_f) {
      best_f = f;
      best_c = c;
    }
  }
  const Sphere adjusted = detail::float_sphere(best_c, points);
  // Judge on the rounded spheres so the promise F <= F(m1) holds for what the caller sees.
  if (seed_error(adjusted, points, {}).sum <= seed_error(m1, points, {}).sum &&
      adjusted.radius <= m1.radius)
    return adjusted;
  return m1;
}

SeedError seed_error(const Sphere& s, std::span<const glm::vec3> points, std::span<float> per_point) {
  SeedError e;
  const dvec3 c(s.center);
  e.min = std::numeric_limits<double>::infinity();
  for (uint32_t i = 0; i < points.size(); ++i) {
    const double f = double(s.radius) - glm::distance(c, dvec3(points[i]));
    if (i < per_point.size()) per_point[i] = float(f);
    e.sum += f;
    e.min = std::min(e.min, f);
  }
  e.count = uint32_t(points.size());
  if (e.count == 0) e.min = 0.0;
  e.mean = e.count ? e.sum / e.count : 0.0;
  return e;
}

SeedError seed_error(const Sphere& s, std::span<const glm::vec3> slot_points,
                     std::span<const int32_t> slot_triangles, ArcRange arc,
                     std::span<float> per_slot) {
  SeedError e;
  const dvec3 c(s.center);
  e.min = std::numeric_limits<double>::infinity();
  const uint32_t end = std::min<uint32_t>(arc.first + arc.count,
                                          uint32_t(std::min(slot_points.size(), slot_triangles.size())));
  for (uint32_t i = arc.first; i < end; ++i) {
    if (slot_triangles[i] < 0) continue;
    const double f = double(s.radius) - glm::distance(c, dvec3(slot_points[i]));
    if (i < per_slot.size()) per_slot[i] = float(f);
    e.sum += f;
    e.min = std::min(e.min, f);
    ++e.count;
  }
  if (e.count == 0) e.min = 0.0;
  e.mean = e.count ? e.sum / e.count : 0.0;
  return e;
}

Result<uint32_t> fit_arcs(std::span<const glm::vec3> slot_points,
                          std::span<const int32_t> slot_triangles, uint32_t per_level,
                          FitMethod method, const DiskFrame& disk, FitScratch scratch,
                          std::span<ArcSphere> out) {
  const uint32_t rays = uint32_t(slot_points.size());
  if (slot_triangles.size() != slot_points.size())
    return Error{"fit_arcs: " + std::to_string(slot_points.size()) + " slot points but " +
                 std::to_string(slot_triangles.size()) + " slot triangles"};
  if (Status s = validate_fit_parameters(rays, per_level, 0.0); !s) return Error{"fit_arcs: " + s.message()};
  const uint32_t per_arc = rays / per_level;
  if (out.size() < per_level)
    return Error{"fit_arcs: out holds " + std::to_string(out.size()) + ", need " + std::to_string(per_level)};
  if (scratch.points.size() < per_arc || scratch.indices.size() < per_arc)
    return Error{"fit_arcs: scratch holds fewer than " + std::to_string(per_arc) + " entries"};
  if (method == FitMethod::kM1A) {
    const dvec3 u0(disk.u0), u1(disk.u1);
    if (std::abs(glm::length(u0) - 1.0) > kBasisTolerance || std::abs(glm::length(u1) - 1.0) > kBasisTolerance ||
        std::abs(glm::dot(u0, u1)) > kBasisTolerance)
      return Error{"fit_arcs: disk basis u0, u1 is not orthonormal"};
  }
  for (uint32_t i = 0; i < rays; ++i)
    if (slot_triangles[i] >= 0 && !finite(slot_points[i]))
      return Error{"fit_arcs: slot_points[" + std::to_string(i) + "] is not finite"};

  uint32_t written = 0;
  for (uint32_t k = 0; k < per_level; ++k) {
    const ArcRange arc = arc_range(rays, per_level, k);
    uint32_t n = 0;
    for (uint32_t i = arc.first; i < arc.first + arc.count; ++i)
      if (slot_triangles[i] >= 0) scratch.points[n++] = slot_points[i];
    if (n == 0) continue;
    const std::span<const glm::vec3> pts = scratch.points.first(n);
    ArcSphere& a = out[written++];
    a = ArcSphere{};
    a.arc = k;
    a.hits = n;
    std::array<uint32_t, 4> local{};  // indices into pts, mapped to slots below
    if (method == FitMethod::kM2) {
      Result<MinBall> mb = min_ball(pts, {}, scratch.indices);
      if (!mb) return Error{"fit_arcs: arc " + std::to_string(k) + ": " + mb.error().message};
      a.sphere = mb.value().sphere;
      local = mb.value().support;
      a.support_size = mb.value().support_size;
    } else {
      a.sphere = fit_m1(pts);
      if (method == FitMethod::kM1A) a.sphere = adjust_m1(a.sphere, pts, disk);
      local[0] = spread(dvec3(a.sphere.center), pts).argmax;
      a.support_size = 1;
    }
    // Local index j is the j-th hit of the arc; supports are ascending, so one walk maps them.
    uint32_t hit = 0, q = 0;
    for (uint32_t i = arc.first; i < arc.first + arc.count && q < a.support_size; ++i) {
      if (slot_triangles[i] < 0) continue;
      while (q < a.support_size && local[q] == hit) a.support[q++] = i;
      ++hit;
    }
  }
  return written;
}

}  // namespace spherig
