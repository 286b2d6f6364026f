// Sharp convex edges and the balls that cover them (edge_balls.h).
#include "spherig/edge_balls.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include <glm/geometric.hpp>

#include "spherig/mesh_topology.h"

namespace spherig {
namespace {

// The nearest point of segment a-b to p.
glm::vec3 nearest_on_segment(const glm::vec3& a, const glm::vec3& b, const glm::vec3& p) {
  const glm::vec3 e = b - a;
  const float ee = glm::dot(e, e);
  const float t = ee > 0.0f ? std::clamp(glm::dot(p - a, e) / ee, 0.0f, 1.0f) : 0.0f;
  return a + t * e;
}

}  // namespace

std::vector<ConvexEdge> convex_edges(const TriangleMesh& mesh, float min_angle) {
  const std::vector<uint32_t> weld = weld_identical_positions(mesh.positions);
  const auto& pos = mesh.positions;
  // Welded edge (lo, hi) -> its triangles, edges numbered in order of first use.
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> number;
  std::vector<std::vector<uint32_t>> users;
  std::vector<std::pair<uint32_t, uint32_t>> ends;
  std::vector<glm::vec3> normal(mesh.triangles.size(), glm::vec3(0.0f));
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    const glm::uvec3 v{weld[mesh.triangles[t].x], weld[mesh.triangles[t].y], weld[mesh.triangles[t].z]};
    const glm::vec3 n = glm::cross(pos[v.y] - pos[v.x], pos[v.z] - pos[v.x]);
    const float length = glm::length(n);
    if (v.x == v.y || v.y == v.z || v.x == v.z || !(length > 0.0f)) continue;
    normal[t] = n / length;
    for (auto [u, w] : {std::pair{v.x, v.y}, std::pair{v.y, v.z}, std::pair{v.z, v.x}}) {
      const auto key = std::pair{std::min(u, w), std::max(u, w)};
      const auto [it, fresh] = number.try_emplace(key, uint32_t(users.size()));
      if (fresh) users.emplace_back(), ends.push_back(key);
      users[it->second].push_back(t);
    }
  }
  // The vertex of triangle t that is not on the edge.
  auto third = [&](uint32_t t, const std::pair<uint32_t, uint32_t>& e) {
    for (int j = 0; j < 3; ++j) {
      const uint32_t v = weld[mesh.triangles[t][j]];
      if (v != e.first && v != e.second) return pos[v];
    }
    return pos[e.first];
  };
  const float cos_limit = std::cos(min_angle);
  std::vector<ConvexEdge> out;
  for (size_t e = 0; e < users.size(); ++e) {
    if (users[e].size() != 2) continue;
    const uint32_t t0 = users[e][0], t1 = users[e][1];
    const glm::vec3 n0 = normal[t0], n1 = normal[t1];
    if (!(glm::dot(n0, n1) < cos_limit)) continue;
    const glm::vec3 a = pos[ends[e].first], b = pos[ends[e].second];
    if (!(glm::dot(n0, third(t1, ends[e]) - a) < 0.0f && glm::dot(n1, third(t0, ends[e]) - a) < 0.0f)) continue;
    out.push_back({a, b, n0, n1});
  }
  return out;
}

Sphere edge_ball(const ConvexEdge& edge, const glm::vec3& foot, float overhang, float epsilon) {
  // m in the plane of the normals with n0·m = n1·m = 1: m = (n0 + n1) / (1 + n0·n1), and
  // |m|² = 2 / (1 + n0·n1). (d + h + ε)² − d²|m|², the squared reach, is largest at
  // d = (h + ε)/(|m|² − 1).
  const float c = glm::dot(edge.n0, edge.n1);
  const glm::vec3 m = (edge.n0 + edge.n1) / (1.0f + c);
  const float depth = (overhang + epsilon) * (1.0f + c) / (1.0f - c);
  return {foot - depth * m, depth + overhang};
}

float edge_ball_reach(const ConvexEdge& edge, const Sphere& ball, float epsilon) {
  const glm::vec3 e = glm::normalize(edge.b - edge.a);
  const glm::vec3 off = ball.center - edge.a;
  const glm::vec3 across = off - glm::dot(off, e) * e;
  const float r = ball.radius + epsilon;
  const float q = r * r - glm::dot(across, across);
  return q > 0.0f ? std::sqrt(q) : 0.0f;
}

EdgeLocator::EdgeLocator(std::span<const ConvexEdge> edges, float reach) : edges_(edges), reach_(reach) {
  if (edges.empty()) return;
  glm::vec3 lo = glm::min(edges[0].a, edges[0].b), hi = glm::max(edges[0].a, edges[0].b);
  for (const ConvexEdge& e : edges) {
    lo = glm::min(lo, glm::min(e.a, e.b));
    hi = glm::max(hi, glm::max(e.a, e.b));
  }
  lo_ = lo - glm::vec3(reach);
  hi += glm::vec3(reach);
  constexpr int kMaxCells = 64;
  const float extent = std::max({hi.x - lo_.x, hi.y - lo_.y, hi.z - lo_.z, 1e-30f});
  cell_ = std::max(reach, extent / float(kMaxCells));
  for (int a = 0; a < 3; ++a) dims_[a] = std::min(kMaxCells, int((hi[a] - lo_[a]) / cell_) + 1);
  auto coords = [&](const glm::vec3& p) {
    glm::ivec3 c;
    for (int a = 0; a < 3; ++a) c[a] = std::clamp(int(std::floor((p[a] - lo_[a]) / cell_)), 0, dims_[a] - 1);
    return c;
  };
  // Two passes over the cells each edge's grown box overlaps: count, then fill.
  start_.assign(size_t(dims_.x) * dims_.y * dims_.z + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<uint32_t> next;
    if (pass == 1) {
      for (size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
      index_.resize(start_.back());
      next.assign(start_.begin(), start_.end() - 1);
    }
    for (uint32_t k = 0; k < edges.size(); ++k) {
      const glm::ivec3 a = coords(glm::min(edges[k].a, edges[k].b) - glm::vec3(reach));
      const glm::ivec3 b = coords(glm::max(edges[k].a, edges[k].b) + glm::vec3(reach));
      for (int z = a.z; z <= b.z; ++z)
        for (int y = a.y; y <= b.y; ++y)
          for (int x = a.x; x <= b.x; ++x) {
            const size_t cell = (size_t(z) * dims_.y + y) * dims_.x + x;
            if (pass == 0) ++start_[cell + 1];
            else index_[next[cell]++] = k;
          }
    }
  }
}

std::optional<EdgeLocator::Foot> EdgeLocator::nearest(const glm::vec3& p) const {
  if (index_.empty()) return std::nullopt;
  glm::ivec3 c;
  for (int a = 0; a < 3; ++a) c[a] = std::clamp(int(std::floor((p[a] - lo_[a]) / cell_)), 0, dims_[a] - 1);
  const size_t cell = (size_t(c.z) * dims_.y + c.y) * dims_.x + c.x;
  std::optional<Foot> best;
  for (uint32_t k = start_[cell]; k < start_[cell + 1]; ++k) {
    const uint32_t e = index_[k];  // ascending within a cell: ties keep the lower index
    const glm::vec3 q = nearest_on_segment(edges_[e].a, edges_[e].b, p);
    const float d = glm::distance(p, q);
    if (d <= reach_ && (!best || d < best->distance)) best = Foot{e, q, d};
  }
  return best;
}

}  // namespace spherig
