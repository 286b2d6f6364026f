// Marching tetrahedra (Doi & Koide, "An efficient method of triangulating equi-valued surfaces
// by using tetrahedral cells", IEICE Trans. 1991) on the Kuhn (Freudenthal) split of each grid
// cube into six tetrahedra around its main diagonal. The split is conforming across cubes and
// grid values are never zero (zero counts as outside), so every mesh edge is shared by exactly
// two triangles and every vertex has one fan: closed and 2-manifold by construction. Each mesh
// vertex lies strictly inside its grid edge (the root, clamped away from the edge's ends), so
// every triangle lies inside its own tetrahedron, and triangles of different tetrahedra meet only
// in shared vertices or edges: no self-intersection either.
#include "make_humanoid/iso_mesher.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>
#include <vector>

#include <glm/common.hpp>

namespace spherig::humanoid {
namespace {

// Keeps vertices away from grid points so no triangle degenerates.
constexpr double kEdgeMargin = 0.05;

struct Tet {
  std::array<int, 4> corner;  // cube corner bits: x = 1, y = 2, z = 4
};

glm::ivec3 corner_offset(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }

// The six Kuhn tetrahedra of a cube, each positively oriented.
std::array<Tet, 6> kuhn_tets() {
  std::array<Tet, 6> tets;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int t = 0; t < 6; ++t) {
    const int c1 = 1 << perms[t][0];
    const int c2 = c1 | (1 << perms[t][1]);
    tets[t].corner = {0, c1, c2, 7};
    const glm::ivec3 a = corner_offset(c1), b = corner_offset(c2), c = corner_offset(7);
    const int det = a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
    if (det < 0) std::swap(tets[t].corner[1], tets[t].corner[2]);
  }
  return tets;
}

// The 12 even permutations of (0, 1, 2, 3): reordering a positive tetrahedron by one keeps it positive.
std::vector<std::array<int, 4>> even_permutations() {
  std::vector<std::array<int, 4>> out;
  std::array<int, 4> p = {0, 1, 2, 3};
  do {
    int inversions = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) inversions += p[i] > p[j];
    if (inversions % 2 == 0) out.push_back(p);
  } while (std::next_permutation(p.begin(), p.end()));
  return out;
}

}  // namespace

TriangleMesh mesh_isosurface(const std::function<double(const glm::dvec3&)>& f, const glm::dvec3& lo,
                             const glm::dvec3& hi, double h) {
  const glm::ivec3 n = glm::ivec3(glm::ceil((hi - lo) / h)) + 1;
  auto index = [&n](int i, int j, int k) { return (int64_t(k) * n.y + j) * n.x + i; };
  auto point = [&lo, h](int i, int j, int k) { return lo + glm::dvec3(i, j, k) * h; };
  const int64_t count = int64_t(n.x) * n.y * n.z;
  std::vector<double> values(static_cast<size_t>(count));
  for (int k = 0; k < n.z; ++k)
    for (int j = 0; j < n.y; ++j)
      for (int i = 0; i < n.x; ++i) {
        const double v = f(point(i, j, k));
        values[size_t(index(i, j, k))] = v == 0.0 ? 1e-12 : v;
      }

  TriangleMesh mesh;
  std::unordered_map<uint64_t, uint32_t> edge_vertex;
  std::vector<glm::dvec3> grid_point(8);
  // The mesh vertex on the grid edge (ga, gb), ga < gb, whose ends have opposite signs.
  auto vertex_on = [&](int64_t ga, int64_t gb, const glm::dvec3& pa, const glm::dvec3& pb) {
    const uint64_t key = uint64_t(ga) * uint64_t(count) + uint64_t(gb);
    const auto it = edge_vertex.find(key);
    if (it != edge_vertex.end()) return it->second;
    // Bisection for the root, starting from the inside end.
    const bool a_inside = values[size_t(ga)] < 0.0;
    double t_in = a_inside ? 0.0 : 1.0, t_out = a_inside ? 1.0 : 0.0;
    for (int it2 = 0; it2 < 40; ++it2) {
      const double mid = 0.5 * (t_in + t_out);
      (f(pa + (pb - pa) * mid) < 0.0 ? t_in : t_out) = mid;
    }
    const double t = std::clamp(0.5 * (t_in + t_out), kEdgeMargin, 1.0 - kEdgeMargin);
    const uint32_t v = uint32_t(mesh.positions.size());
    mesh.positions.push_back(glm::vec3(pa + (pb - pa) * t));
    edge_vertex.emplace(key, v);
    return v;
  };

  const auto tets = kuhn_tets();
  const auto perms = even_permutations();
  for (int k = 0; k + 1 < n.z; ++k)
    for (int j = 0; j + 1 < n.y; ++j)
      for (int i = 0; i + 1 < n.x; ++i) {
        std::array<int64_t, 8> g;
        std::array<bool, 8> inside;
        int inside_count = 0;
        for (int c = 0; c < 8; ++c) {
          const glm::ivec3 o = corner_offset(c);
          g[c] = index(i + o.x, j + o.y, k + o.z);
          inside[c] = values[size_t(g[c])] < 0.0;
          inside_count += inside[c];
        }
        if (inside_count == 0 || inside_count == 8) continue;
        for (int c = 0; c < 8; ++c) {
          const glm::ivec3 o = corner_offset(c);
          grid_point[c] = point(i + o.x, j + o.y, k + o.z);
        }
        auto edge = [&](int ca, int cb) {
          return g[ca] < g[cb] ? vertex_on(g[ca], g[cb], grid_point[ca], grid_point[cb])
                               : vertex_on(g[cb], g[ca], grid_point[cb], grid_point[ca]);
        };
        for (const Tet& tet : tets) {
          int in = 0;
          for (int c : tet.corner) in += inside[c];
          if (in == 0 || in == 4) continue;
          // An even reordering (a, b, c, d) with: a alone inside (in = 1), a alone outside
          // (in = 3), or a and b inside (in = 2).
          for (const auto& p : perms) {
            const int a = tet.corner[p[0]], b = tet.corner[p[1]], c = tet.corner[p[2]], d = tet.corner[p[3]];
            if (in == 1 && inside[a]) {
              mesh.triangles.push_back({edge(a, b), edge(a, c), edge(a, d)});
            } else if (in == 3 && !inside[a]) {
              mesh.triangles.push_back({edge(a, b), edge(a, d), edge(a, c)});
            } else if (in == 2 && inside[a] && inside[b]) {
              const uint32_t ac = edge(a, c), ad = edge(a, d), bd = edge(b, d), bc = edge(b, c);
              mesh.triangles.push_back({ac, ad, bd});
              mesh.triangles.push_back({ac, bd, bc});
            } else {
              continue;
            }
            break;
          }
        }
      }
  return mesh;
}

}  // namespace spherig::humanoid
