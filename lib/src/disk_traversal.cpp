// Disk traversal, paper §4.1 ("Disk Translation") as restated in DESIGN.md §1.1–1.4: disk
// construction in an orthonormal basis, translation by δ, nearest-hit ray casting per level,
// re-centring on the mean contact point, centreline. Geometry in double, stored as float.
#include "spherig/disk_traversal.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace spherig {
namespace {

constexpr uint32_t kMaxRays = 65536;
constexpr uint64_t kMaxTotalRays = uint64_t(1) << 22;

bool finite(const glm::dvec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

}  // namespace

Result<DiskBasis> disk_basis(glm::vec3 axis, glm::vec3 hint) {
  const glm::dvec3 a(axis);
  const double len = glm::length(a);
  if (!finite(a) || !(len > 0.0) || !std::isfinite(len))
    return Error{"disk: traversal axis must be finite and non-zero"};
  const glm::dvec3 v = a / len;
  glm::dvec3 u0;
  if (hint == glm::vec3(0.0f)) {
    int least = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(v[i]) < std::abs(v[least])) least = i;
    glm::dvec3 e(0.0);
    e[least] = 1.0;
    u0 = glm::normalize(glm::cross(v, e));
  } else {
    const glm::dvec3 h(hint);
    const glm::dvec3 in_plane = h - glm::dot(h, v) * v;
    const double n = glm::length(in_plane);
    if (!finite(h) || !(n > 1e-6 * glm::length(h)) || !std::isfinite(n))
      return Error{"disk: first ray direction must be finite and not parallel to the traversal axis"};
    u0 = in_plane / n;
  }
  const glm::dvec3 u1 = glm::cross(v, u0);
  return DiskBasis{glm::vec3(u0), glm::vec3(u1), glm::vec3(v)};
}

glm::vec3 disk_ray_direction(const DiskBasis& basis, uint32_t i, uint32_t n) {
  const double angle = 2.0 * std::numbers::pi * double(i) / double(n);
  return glm::vec3(std::cos(angle) * glm::dvec3(basis.u0) + std::sin(angle) * glm::dvec3(basis.u1));
}

Result<DiskTraversal> traverse_disk(const RayCaster& caster, uint32_t region, const DiskTraversalParams& params) {
  if (params.rays < 3 || params.rays > kMaxRays)
    return Error{"disk: rays per level must be in [3, " + std::to_string(kMaxRays) + "], got " +
                 std::to_string(params.rays)};
  if (!(params.delta > 0.0f) || !std::isfinite(params.delta))
    return Error{"disk: step delta must be finite and > 0, got " + std::to_string(params.delta)};
  if (!(params.length > 0.0f) || !std::isfinite(params.length))
    return Error{"disk: traversal length must be finite and > 0, got " + std::to_string(params.length)};
  if (!finite(glm::dvec3(params.start))) return Error{"disk: start point must be finite"};
  if (!caster.has_region(region)) return Error{"disk: region " + std::to_string(region) + " has no triangles"};
  const auto basis = disk_basis(params.axis, params.first_ray);
  if (!basis.ok()) return basis.error();

  const double delta = params.delta;
  const double steps = std::floor(double(params.length) / delta * (1.0 + 1e-5));
  const uint64_t level_count = uint64_t(steps) + 1;
  if (!(steps < double(kMaxTotalRays)) || level_count * params.rays > kMaxTotalRays)
    return Error{"disk: " + std::to_string(steps + 1) + " levels of " + std::to_string(params.rays) +
                 " rays exceed the limit of " + std::to_string(kMaxTotalRays) + " rays; raise delta"};

  const uint32_t n = params.rays;
  DiskTraversal out;
  out.basis = basis.value();
  out.rays_per_level = n;
  out.delta = params.delta;
  out.levels.reserve(level_count);
  out.hits.reserve(level_count * n);

  std::vector<Ray> rays(n);
  std::vector<RayHit> hits(n);
  for (uint32_t i = 0; i < n; ++i) rays[i].direction = disk_ray_direction(out.basis, i, n);

  const glm::dvec3 start(params.start), v(out.basis.v);
  glm::dvec3 origin = start;
  for (uint32_t h = 0; h < level_count; ++h) {
    for (Ray& r : rays) r.origin = glm::vec3(origin);
    caster.cast(region, rays, hits, params.batching);

    DiskLevel level;
    level.index = h;
    level.position = float(h * delta);
    level.origin = glm::vec3(origin);
    glm::dvec3 sum(0.0);
    for (uint32_t i = 0; i < n; ++i) {
      DiskHit d;
      if (hits[i].hit()) {
        d.point = rays[i].origin + hits[i].distance * rays[i].direction;
        d.triangle = hits[i].triangle;
        d.u = hits[i].u;
        d.v = hits[i].v;
        d.distance = hits[i].distance;
        sum += glm::dvec3(d.point);
        ++level.hits;
      }
      out.hits.push_back(d);
    }
    out.misses += n - level.hits;
    if (level.hits == 0) {
      level.centre = level.origin;
      out.levels.push_back(level);
      out.fell_off_region = true;
      break;
    }
    // Mean contact point, moved along v onto this level's plane and then onto the next one.
    const glm::dvec3 mean = sum / double(level.hits);
    const double along = glm::dot(mean - start, v);
    level.centre = glm::vec3(mean + (double(h) * delta - along) * v);
    origin = mean + (double(h + 1) * delta - along) * v;
    out.levels.push_back(level);
    out.centreline.push_back(level.centre);
  }
  return out;
}

Result<float> default_delta(const TriangleMesh& mesh, std::span<const uint32_t> region_triangles, float extent) {
  if (!(extent > 0.0f) || !std::isfinite(extent))
    return Error{"default delta: region extent must be finite and > 0, got " + std::to_string(extent)};
  if (region_triangles.empty()) return Error{"default delta: region has no triangles"};
  double sum = 0.0;
  for (uint32_t t : region_triangles) {
    if (t >= mesh.triangles.size())
      return Error{"default delta: triangle " + std::to_string(t) + " out of range"};
    const glm::uvec3 tri = mesh.triangles[t];
    if (tri.x >= mesh.positions.size() || tri.y >= mesh.positions.size() || tri.z >= mesh.positions.size())
      return Error{"default delta: triangles[" + std::to_string(t) + "] indexes a missing vertex"};
    const glm::dvec3 a(mesh.positions[tri.x]), b(mesh.positions[tri.y]), c(mesh.positions[tri.z]);
    sum += glm::distance(a, b) + glm::distance(b, c) + glm::distance(c, a);
  }
  const double mean_edge = sum / (3.0 * double(region_triangles.size()));
  if (!std::isfinite(mean_edge)) return Error{"default delta: non-finite vertex positions"};
  return float(std::clamp(mean_edge, double(extent) / 64.0, double(extent) / 8.0));
}

}  // namespace spherig
