// The outside shell (outside_shell.h): the volume estimate polish_spheres introduced (session 5),
// out of gap_fill.cpp so that other passes can price outside volume on the same points.
#include "spherig/outside_shell.h"

#include <algorithm>
#include <numbers>

#include <glm/geometric.hpp>

#include "sample_grid.h"
#include "spherig/random.h"

namespace spherig {

OutsideShell outside_shell(const CoverageSamples& samples, float h, uint64_t seed) {
  OutsideShell out;
  // Any cell size gives the same shell: a sample's count and nearest sample (ties by index) do
  // not depend on the order the grid visits them in.
  const SampleGrid grid(samples.points, h);
  Random rng(seed);
  const double ball = 4.0 / 3.0 * std::numbers::pi * double(h) * h * h;
  for (size_t i = 0; i < samples.points.size(); ++i) {
    glm::vec3 u;
    do u = glm::vec3(float(rng.uniform()), float(rng.uniform()), float(rng.uniform())) * 2.0f - 1.0f;
    while (glm::dot(u, u) > 1.0f);
    const glm::vec3 q = samples.points[i] + h * u;
    uint32_t count = 0, nearest = uint32_t(i);
    float best = glm::distance(q, samples.points[i]);
    // A squared distance above this (1e-5 beyond rounding's few ulps) is a distance above
    // both h and best: such samples need no square root.
    auto limit = [&] { return std::max(h, best) * std::max(h, best) * 1.00001f; };
    float far = limit();
    grid.visit(q, h, [&](uint32_t j, const glm::vec3& pj) {
      const glm::vec3 e = pj - q;
      if (glm::dot(e, e) > far) return;
      const float d = glm::distance(q, pj);
      if (d <= h) ++count;
      if (d < best || (d == best && j < nearest)) { best = d; nearest = j; far = limit(); }
    });
    if (glm::dot(q - samples.points[nearest], samples.normals[nearest]) <= 0.0f) continue;
    out.points.push_back(q);
    out.weights.push_back(float(ball / double(std::max<uint32_t>(count, 1))));
  }
  return out;
}

}  // namespace spherig
