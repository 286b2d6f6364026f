// METRICS.md "Approximation quality of a sphere set against a mesh": every figure is the
// protocol's definition; the grids below only prune work and never change a per-point result.
#include "spherig/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <glm/geometric.hpp>

#include "spherig/mesh_query.h"
#include "spherig/mesh_topology.h"
#include "spherig/random.h"
#include "spherig/surface_sampling.h"

namespace spherig {
namespace {

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Axis-aligned cells over a box; coordinates outside the box clamp to the border cells,
// which keeps "p in box B => cell(p) in cells(B)" true for every p.
struct CellGrid {
  glm::dvec3 lo{0.0}, cell{1.0};
  glm::ivec3 n{1};

  CellGrid(const glm::vec3& box_lo, const glm::vec3& box_hi, double edge) : lo(box_lo) {
    const glm::dvec3 extent = glm::dvec3(box_hi) - glm::dvec3(box_lo);
    for (int a = 0; a < 3; ++a) {
      n[a] = std::clamp(int(std::ceil(extent[a] / edge)), 1, 256);
      cell[a] = extent[a] > 0.0 ? extent[a] / n[a] : 1.0;
    }
  }
  int axis_index(double x, int a) const {
    const double f = std::floor((x - lo[a]) / cell[a]);
    return f < 0.0 ? 0 : (f >= n[a] ? n[a] - 1 : int(f));
  }
  glm::ivec3 index(const glm::dvec3& p) const { return {axis_index(p.x, 0), axis_index(p.y, 1), axis_index(p.z, 2)}; }
  size_t flat(const glm::ivec3& i) const { return (size_t(i.z) * size_t(n.y) + size_t(i.y)) * size_t(n.x) + size_t(i.x); }
  size_t size() const { return size_t(n.x) * size_t(n.y) * size_t(n.z); }
  glm::dvec3 center(const glm::ivec3& i) const { return lo + (glm::dvec3(i) + 0.5) * cell; }
};

// Spheres listed in every cell their bounding box overlaps (in sphere order).
class SphereGrid {
 public:
  explicit SphereGrid(std::span<const Sphere> spheres) : spheres_(spheres), grid_(make_grid(spheres)) {
    std::vector<uint32_t> counts(grid_.size() + 1, 0);
    for_each_cell([&](size_t c, uint32_t) { ++counts[c + 1]; });
    for (size_t c = 1; c < counts.size(); ++c) counts[c] += counts[c - 1];
    offsets_ = counts;
    entries_.resize(counts.back());
    for_each_cell([&](size_t c, uint32_t k) { entries_[counts[c]++] = k; });
  }

  // Some sphere other than `skip` holds p: ‖p − c‖ ≤ r, or < r when `strict`.
  bool holds(const glm::vec3& p, uint32_t skip = UINT32_MAX, bool strict = false) const {
    const size_t c = grid_.flat(grid_.index(glm::dvec3(p)));
    for (uint32_t e = offsets_[c]; e < offsets_[c + 1]; ++e) {
      const uint32_t k = entries_[e];
      if (k == skip) continue;
      const glm::dvec3 d = glm::dvec3(p) - glm::dvec3(spheres_[k].center);
      const double d2 = glm::dot(d, d), r2 = double(spheres_[k].radius) * double(spheres_[k].radius);
      if (strict ? d2 < r2 : d2 <= r2) return true;
    }
    return false;
  }

  // max(0, min_k(‖p − c_k‖ − r_k)), exact: brute force over all spheres when none holds p.
  double uncovered_distance(const glm::vec3& p) const {
    if (holds(p)) return 0.0;
    double best = std::numeric_limits<double>::infinity();
    for (const Sphere& s : spheres_)
      best = std::min(best, glm::length(glm::dvec3(p) - glm::dvec3(s.center)) - double(s.radius));
    return std::max(0.0, best);
  }

 private:
  static CellGrid make_grid(std::span<const Sphere> spheres) {
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    double mean_radius = 0.0;
    for (const Sphere& s : spheres) {
      lo = glm::min(lo, s.center - s.radius), hi = glm::max(hi, s.center + s.radius);
      mean_radius += s.radius / double(spheres.size());
    }
    const double extent = std::max({double(hi.x - lo.x), double(hi.y - lo.y), double(hi.z - lo.z)});
    return CellGrid(lo, hi, std::max({mean_radius, extent / 64.0, 1e-30}));
  }
  template <typename F>
  void for_each_cell(F&& f) const {
    for (uint32_t k = 0; k < spheres_.size(); ++k) {
      const Sphere& s = spheres_[k];
      const glm::ivec3 a = grid_.index(glm::dvec3(s.center - s.radius));
      const glm::ivec3 b = grid_.index(glm::dvec3(s.center + s.radius));
      for (int z = a.z; z <= b.z; ++z)
        for (int y = a.y; y <= b.y; ++y)
          for (int x = a.x; x <= b.x; ++x) f(grid_.flat({x, y, z}), k);
    }
  }

  std::span<const Sphere> spheres_;
  CellGrid grid_;
  std::vector<uint32_t> offsets_, entries_;
};

Status validate(const TriangleMesh& mesh, std::span<const Sphere> spheres, float diagonal,
                const MetricsOptions& options) {
  if (!(diagonal > 0.0f) || !std::isfinite(diagonal))
    return Error{"diagonal: " + std::to_string(diagonal) + " is not a positive length"};
  if (spheres.empty()) return Error{"spheres: empty set, nothing to evaluate"};
  for (size_t k = 0; k < spheres.size(); ++k) {
    if (!finite(spheres[k].center) || !(spheres[k].radius >= 0.0f) || !std::isfinite(spheres[k].radius))
      return Error{"spheres[" + std::to_string(k) + "]: centre not finite or radius not in [0, inf)"};
  }
  for (size_t e = 0; e < options.coverage_epsilons.size(); ++e) {
    if (!(options.coverage_epsilons[e] >= 0.0f) || !std::isfinite(options.coverage_epsilons[e]))
      return Error{"coverage_epsilons[" + std::to_string(e) + "]: not a finite value >= 0"};
  }
  if (!(options.volume_padding >= 0.0f) || !std::isfinite(options.volume_padding))
    return Error{"volume_padding: not a finite value >= 0"};
  if (mesh.triangles.empty()) return Error{"mesh: no triangles"};
  return {};
}

struct Box {
  glm::vec3 lo{std::numeric_limits<float>::max()}, hi{-std::numeric_limits<float>::max()};
};

// Bounds of the positions the triangles use.
Box triangle_bounds(const TriangleMesh& mesh) {
  Box b;
  for (const glm::uvec3& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) b.lo = glm::min(b.lo, mesh.positions[t[k]]), b.hi = glm::max(b.hi, mesh.positions[t[k]]);
  return b;
}

// Inside classification of the volume points, per point or, where allowed, per empty cell.
class VolumeClassifier {
 public:
  VolumeClassifier(const MeshQuery& query, const glm::vec3& lo, const glm::vec3& hi, uint32_t points,
                   bool use_cells)
      : query_(query), grid_(lo, hi, cell_edge(lo, hi, points)), use_cells_(use_cells) {
    if (!use_cells_) return;
    state_.assign(grid_.size(), kUnknown);
    const TriangleMesh& mesh = query.mesh();
    // Conservative: mark every cell a triangle's slightly grown bounding box overlaps.
    const double margin = 1e-3 * std::min({grid_.cell.x, grid_.cell.y, grid_.cell.z});
    for (const glm::uvec3& t : mesh.triangles) {
      const glm::vec3 &a = mesh.positions[t.x], &b = mesh.positions[t.y], &c = mesh.positions[t.z];
      const glm::ivec3 i0 = grid_.index(glm::dvec3(glm::min(a, glm::min(b, c))) - margin);
      const glm::ivec3 i1 = grid_.index(glm::dvec3(glm::max(a, glm::max(b, c))) + margin);
      for (int z = i0.z; z <= i1.z; ++z)
        for (int y = i0.y; y <= i1.y; ++y)
          for (int x = i0.x; x <= i1.x; ++x) state_[grid_.flat({x, y, z})] = kTouched;
    }
  }

  bool inside(const glm::vec3& p) {
    if (!use_cells_) return query_.inside(p);
    const glm::ivec3 i = grid_.index(glm::dvec3(p));
    uint8_t& s = state_[grid_.flat(i)];
    if (s == kTouched) return query_.inside(p);
    if (s == kUnknown) s = query_.inside(glm::vec3(grid_.center(i))) ? kInside : kOutside;
    return s == kInside;
  }

 private:
  enum : uint8_t { kUnknown, kTouched, kInside, kOutside };
  // About 16 volume points per cell.
  static double cell_edge(const glm::vec3& lo, const glm::vec3& hi, uint32_t points) {
    const glm::dvec3 e = glm::dvec3(hi) - glm::dvec3(lo);
    const double volume = std::max(e.x * e.y * e.z, 1e-300);
    return std::max(std::cbrt(volume * 16.0 / std::max(points, 1u)), 1e-30);
  }

  const MeshQuery& query_;
  CellGrid grid_;
  bool use_cells_;
  std::vector<uint8_t> state_;
};

}  // namespace

float bounding_box_diagonal(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return 0.0f;
  const Box b = triangle_bounds(mesh);
  return glm::distance(b.lo, b.hi);
}

void fibonacci_points(std::span<glm::vec3> out) {
  // cos and sin of the golden angle π(3 − √5), correctly rounded.
  constexpr double kCos = -0.7373688780783197, kSin = 0.6754902942615238;
  double c = 1.0, s = 0.0;
  const double n = double(out.size());
  for (size_t i = 0; i < out.size(); ++i) {
    const double z = 1.0 - (2.0 * double(i) + 1.0) / n;
    const double rho = std::sqrt(std::max(0.0, 1.0 - z * z));
    out[i] = glm::vec3(float(rho * c), float(rho * s), float(z));
    const double next_c = c * kCos - s * kSin;
    s = s * kCos + c * kSin;
    c = next_c;
  }
}

Result<SphereSetMetrics> evaluate_sphere_set(const TriangleMesh& mesh, std::span<const Sphere> spheres,
                                             float diagonal, const MetricsOptions& options) {
  if (Status s = validate(mesh, spheres, diagonal, options); !s) return Error{s.message()};
  Result<std::vector<SurfaceSample>> samples =
      sample_surface(mesh, options.surface_samples, options.surface_seed);
  if (!samples) return samples.error();
  std::vector<glm::vec3> points(samples.value().size());
  evaluate_samples(mesh.positions, mesh.triangles, samples.value(), points);
  return evaluate_sphere_set(mesh, spheres, diagonal, points, options);
}

Result<SphereSetMetrics> evaluate_sphere_set(const TriangleMesh& mesh, std::span<const Sphere> spheres,
                                             float diagonal, std::span<const glm::vec3> surface_points,
                                             const MetricsOptions& options) {
  if (Status s = validate(mesh, spheres, diagonal, options); !s) return Error{s.message()};
  if (surface_points.empty()) return Error{"surface_points: empty"};
  for (size_t i = 0; i < surface_points.size(); ++i)
    if (!finite(surface_points[i])) return Error{"surface_points[" + std::to_string(i) + "]: not finite"};
  Result<MeshQuery> built = MeshQuery::build(mesh);
  if (!built) return built.error();
  const MeshQuery& query = built.value();
  const SphereGrid sphere_grid(spheres);

  SphereSetMetrics m;
  m.diagonal = diagonal;
  m.sphere_count = uint32_t(spheres.size());
  m.surface_samples = uint32_t(surface_points.size());
  m.coverage_epsilons = options.coverage_epsilons;

  // Mesh -> spheres.
  std::vector<uint32_t> within(options.coverage_epsilons.size(), 0);
  double uncovered_max = 0.0, uncovered_sum = 0.0;
  for (const glm::vec3& p : surface_points) {
    const double u = sphere_grid.uncovered_distance(p);
    uncovered_max = std::max(uncovered_max, u);
    uncovered_sum += u;
    for (size_t e = 0; e < within.size(); ++e)
      if (u <= double(options.coverage_epsilons[e]) * double(diagonal)) ++within[e];
  }
  for (uint32_t w : within) m.coverage.push_back(double(w) / double(surface_points.size()));
  m.uncovered_max = float(uncovered_max);
  m.uncovered_mean = float(uncovered_sum / double(surface_points.size()));

  // Spheres -> mesh: Fibonacci points on the union's boundary outside the mesh.
  std::vector<glm::vec3> unit(options.fibonacci_points);
  fibonacci_points(unit);
  double overhang_max = 0.0, overhang_sum = 0.0;
  m.sphere_overhang_max.assign(spheres.size(), 0.0f);
  for (uint32_t k = 0; k < spheres.size(); ++k) {
    for (const glm::vec3& f : unit) {
      const glm::vec3 q = spheres[k].center + spheres[k].radius * f;
      if (sphere_grid.holds(q, k, /*strict=*/true) || query.inside(q)) continue;
      const double d = query.distance(q);
      overhang_max = std::max(overhang_max, d);
      m.sphere_overhang_max[k] = std::max(m.sphere_overhang_max[k], float(d));
      overhang_sum += d;
      ++m.overhang_points;
    }
  }
  m.overhang_max = float(overhang_max);
  m.overhang_mean = m.overhang_points ? float(overhang_sum / m.overhang_points) : 0.0f;
  m.hausdorff = std::max(m.uncovered_max, m.overhang_max);

  if (options.volume_points == 0) return m;
  VolumeMetrics v;
  Box box = triangle_bounds(mesh);
  for (const Sphere& s : spheres) box.lo = glm::min(box.lo, s.center - s.radius), box.hi = glm::max(box.hi, s.center + s.radius);
  const float pad = options.volume_padding * diagonal;
  v.box_min = box.lo - pad, v.box_max = box.hi + pad;
  const glm::dvec3 origin(v.box_min), extent = glm::dvec3(v.box_max) - glm::dvec3(v.box_min);
  VolumeClassifier classifier(query, v.box_min, v.box_max, options.volume_points,
                              options.voxel_preclassification && analyze_topology(mesh).two_manifold());
  Random random(options.volume_seed);
  v.points = options.volume_points;
  for (uint32_t i = 0; i < v.points; ++i) {
    const double x = random.uniform(), y = random.uniform(), z = random.uniform();
    const glm::vec3 p(origin + glm::dvec3(x, y, z) * extent);
    const bool in_union = sphere_grid.holds(p);
    const bool in_mesh = classifier.inside(p);
    v.in_union += in_union, v.in_mesh += in_mesh, v.in_both += in_union && in_mesh;
  }
  if (v.in_mesh == 0) return m;
  v.outside = double(v.in_union - v.in_both) / v.in_mesh;
  v.covered = double(v.in_both) / v.in_mesh;
  v.iou = double(v.in_both) / double(v.in_union + v.in_mesh - v.in_both);
  m.volume = v;
  return m;
}

}  // namespace spherig
