// Tangential smoothing (as in Botsch & Kobbelt, "A remeshing approach to multiresolution
// modeling", SGP 2004, section 4) followed by projection onto the implicit surface.
#include "make_humanoid/surface_relax.h"

#include <algorithm>
#include <vector>

#include <glm/geometric.hpp>

namespace spherig::humanoid {

void relax_on_surface(TriangleMesh& mesh, const BodyShape& shape, int iterations) {
  std::vector<std::vector<uint32_t>> neighbours(mesh.positions.size());
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      neighbours[t[c]].push_back(t[(c + 1) % 3]);
      neighbours[t[c]].push_back(t[(c + 2) % 3]);
    }
  // Sorted, so the centroid sums add up in a fixed order.
  for (auto& n : neighbours) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  std::vector<glm::dvec3> p(mesh.positions.begin(), mesh.positions.end());
  std::vector<glm::dvec3> next(p.size());
  for (int it = 0; it < iterations; ++it) {
    for (size_t v = 0; v < p.size(); ++v) {
      glm::dvec3 centroid(0.0);
      for (uint32_t u : neighbours[v]) centroid += p[u];
      centroid /= double(neighbours[v].size());
      const glm::dvec3 n = shape.normal(p[v]);
      const glm::dvec3 move = 0.5 * (centroid - p[v]);
      glm::dvec3 q = p[v] + move - glm::dot(move, n) * n;
      for (int k = 0; k < 3; ++k) q -= shape.value(q) * shape.normal(q);
      next[v] = q;
    }
    std::swap(p, next);
  }
  for (size_t v = 0; v < p.size(); ++v) mesh.positions[v] = glm::vec3(p[v]);
}

}  // namespace spherig::humanoid
