// Mesh topology on OpenMesh (halfedge structure) after welding bit-identical positions.
#include "spherig/mesh_topology.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <map>
#include <unordered_map>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace spherig {
namespace {

using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

struct PositionBits {
  uint32_t x, y, z;
  bool operator==(const PositionBits&) const = default;
};
struct PositionBitsHash {
  size_t operator()(const PositionBits& p) const {
    uint64_t h = p.x * 0x9E3779B97F4A7C15ull;
    h ^= (h >> 29) + p.y * 0xBF58476D1CE4E5B9ull;
    h ^= (h >> 31) + p.z * 0x94D049BB133111EBull;
    return static_cast<size_t>(h);
  }
};

// -0.0 and +0.0 are the same point.
uint32_t bits_of(float f) { return std::bit_cast<uint32_t>(f == 0.0f ? 0.0f : f); }

bool is_degenerate(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  const glm::vec3 e0 = b - a, e1 = c - a;
  const glm::vec3 n{e0.y * e1.z - e0.z * e1.y, e0.z * e1.x - e0.x * e1.z, e0.x * e1.y - e0.y * e1.x};
  return n.x == 0.0f && n.y == 0.0f && n.z == 0.0f;
}

}  // namespace

std::vector<uint32_t> weld_identical_positions(std::span<const glm::vec3> positions) {
  std::vector<uint32_t> weld(positions.size());
  std::unordered_map<PositionBits, uint32_t, PositionBitsHash> first;
  first.reserve(positions.size());
  for (uint32_t v = 0; v < positions.size(); ++v) {
    const PositionBits key{bits_of(positions[v].x), bits_of(positions[v].y), bits_of(positions[v].z)};
    weld[v] = first.try_emplace(key, v).first->second;
  }
  return weld;
}

MeshTopology analyze_topology(const TriangleMesh& mesh) {
  MeshTopology topo;
  const std::vector<uint32_t> weld = weld_identical_positions(mesh.positions);

  // Dense ids for welded vertices, in original order.
  std::vector<uint32_t> dense(mesh.positions.size(), UINT32_MAX);
  uint32_t count = 0;
  for (uint32_t v = 0; v < weld.size(); ++v)
    if (weld[v] == v) dense[v] = count++;
  topo.welded_vertices = count;

  // Edge use counts from the triangles themselves: OpenMesh refuses non-manifold faces,
  // so they are counted here, before the halfedge structure sees them.
  std::map<std::pair<uint32_t, uint32_t>, std::pair<int, int>> edges;  // (lo,hi) -> (lo->hi, hi->lo)
  std::vector<glm::uvec3> kept;
  kept.reserve(mesh.triangles.size());
  for (const glm::uvec3& t : mesh.triangles) {
    assert(t.x < weld.size() && t.y < weld.size() && t.z < weld.size());
    const uint32_t a = dense[weld[t.x]], b = dense[weld[t.y]], c = dense[weld[t.z]];
    if (a == b || b == c || a == c ||
        is_degenerate(mesh.positions[t.x], mesh.positions[t.y], mesh.positions[t.z])) {
      ++topo.degenerate_triangles;
      if (a == b || b == c || a == c) continue;  // no edges to speak of
    }
    kept.push_back({a, b, c});
    for (auto [u, w] : {std::pair{a, b}, std::pair{b, c}, std::pair{c, a}}) {
      auto& e = edges[{std::min(u, w), std::max(u, w)}];
      (u < w ? e.first : e.second) += 1;
    }
  }
  for (const auto& [key, use] : edges) {
    const int total = use.first + use.second;
    if (total == 1) ++topo.boundary_edges;
    if (total > 2) ++topo.non_manifold_edges;
    if (total == 2 && (use.first == 2 || use.second == 2)) ++topo.inconsistent_edges;
  }

  // Halfedge structure for holes and components.
  OmMesh om;
  std::vector<OmMesh::VertexHandle> vh(count);
  for (uint32_t v = 0; v < weld.size(); ++v)
    if (dense[v] != UINT32_MAX)
      vh[dense[v]] = om.add_vertex({mesh.positions[v].x, mesh.positions[v].y, mesh.positions[v].z});
  {
    // OpenMesh logs every refused face to std::cerr; those faces are already counted above.
    omerr().disable();
    for (const glm::uvec3& t : kept) om.add_face(vh[t.x], vh[t.y], vh[t.z]);
    omerr().enable();
  }

  std::vector<char> seen(om.n_halfedges(), 0);
  for (auto he : om.halfedges()) {
    if (!om.is_boundary(he) || seen[he.idx()]) continue;
    ++topo.boundary_loops;
    auto h = he;
    do {
      seen[h.idx()] = 1;
      h = om.next_halfedge_handle(h);
    } while (h != he && !seen[h.idx()]);
  }

  std::vector<char> visited(om.n_faces(), 0);
  std::vector<OmMesh::FaceHandle> stack;
  for (auto f : om.faces()) {
    if (visited[f.idx()]) continue;
    ++topo.components;
    stack.push_back(f);
    visited[f.idx()] = 1;
    while (!stack.empty()) {
      auto g = stack.back();
      stack.pop_back();
      for (auto n : om.ff_range(g))
        if (!visited[n.idx()]) { visited[n.idx()] = 1; stack.push_back(n); }
    }
  }
  return topo;
}

}  // namespace spherig
