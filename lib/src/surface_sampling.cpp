// Area-uniform surface sampling (METRICS.md "Surface samples"). Barycentrics by the
// square-root method: Osada, Funkhouser, Chazelle, Dobkin, "Shape distributions", ACM TOG
// 21(4), 2002, §4.2.
#include "spherig/surface_sampling.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <string>

#include "spherig/random.h"

namespace spherig {
namespace {

double triangle_area(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::dvec3 e1 = glm::dvec3(b) - glm::dvec3(a);
  const glm::dvec3 e2 = glm::dvec3(c) - glm::dvec3(a);
  const glm::dvec3 n{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
  return 0.5 * std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
}

}  // namespace

Result<std::vector<SurfaceSample>> sample_surface(const TriangleMesh& mesh, uint32_t count,
                                                  uint64_t seed) {
  const auto& p = mesh.positions;
  for (size_t i = 0; i < p.size(); ++i) {
    if (!std::isfinite(p[i].x) || !std::isfinite(p[i].y) || !std::isfinite(p[i].z))
      return Error{"positions[" + std::to_string(i) + "]: not finite"};
  }
  std::vector<double> cumulative(mesh.triangles.size());
  double total = 0.0;
  uint32_t last_positive = 0;
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3 tri = mesh.triangles[t];
    if (tri.x >= p.size() || tri.y >= p.size() || tri.z >= p.size())
      return Error{"triangles[" + std::to_string(t) + "]: index out of range (" +
                   std::to_string(p.size()) + " positions)"};
    const double area = triangle_area(p[tri.x], p[tri.y], p[tri.z]);
    if (area > 0.0) last_positive = uint32_t(t);
    total += area;
    cumulative[t] = total;
  }
  std::vector<SurfaceSample> samples;
  if (count == 0) return samples;
  if (!(total > 0.0) || !std::isfinite(total))
    return Error{"mesh: total triangle area is " + std::to_string(total) + ", cannot sample"};

  samples.resize(count);
  Random random(seed);
  for (SurfaceSample& s : samples) {
    const double target = random.uniform() * total;
    // First triangle whose cumulative area exceeds the target: zero-area triangles repeat the
    // previous entry and are never chosen. Rounding can put target at `total`: take the last.
    auto it = std::upper_bound(cumulative.begin(), cumulative.end(), target);
    s.triangle = it == cumulative.end() ? last_positive : uint32_t(it - cumulative.begin());
    const double root = std::sqrt(random.uniform());
    const double r2 = random.uniform();
    s.barycentric = glm::vec2(float(root * (1.0 - r2)), float(root * r2));
  }
  return samples;
}

void evaluate_samples(std::span<const glm::vec3> positions, std::span<const glm::uvec3> triangles,
                      std::span<const SurfaceSample> samples, std::span<glm::vec3> out) {
  assert(out.size() == samples.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const SurfaceSample& s = samples[i];
    assert(s.triangle < triangles.size());
    const glm::uvec3 t = triangles[s.triangle];
    const float u = s.barycentric.x, v = s.barycentric.y;
    out[i] = (1.0f - u - v) * positions[t.x] + u * positions[t.y] + v * positions[t.z];
  }
}

}  // namespace spherig
