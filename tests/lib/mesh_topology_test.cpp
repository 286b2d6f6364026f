#include "spherig/mesh_topology.h"

#include <gtest/gtest.h>

namespace spherig {
namespace {

// A unit cube as 12 triangles with outward winding, 8 shared vertices.
TriangleMesh cube() {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back({float(i & 1), float((i >> 1) & 1), float((i >> 2) & 1)});
  const uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

// The same cube with each face carrying its own four vertices, as glTF seams do.
TriangleMesh split_cube() {
  const TriangleMesh c = cube();
  TriangleMesh m;
  for (const auto& t : c.triangles) {
    const uint32_t base = uint32_t(m.positions.size());
    m.positions.insert(m.positions.end(), {c.positions[t.x], c.positions[t.y], c.positions[t.z]});
    m.triangles.push_back({base, base + 1, base + 2});
  }
  return m;
}

TEST(MeshTopology, CubeIsClosedTwoManifoldOneComponent) {
  const MeshTopology t = analyze_topology(cube());
  EXPECT_EQ(t.welded_vertices, 8u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.boundary_loops, 0u);
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.two_manifold());
}

TEST(MeshTopology, SeamSplitVerticesAreWeldedByExactPosition) {
  const TriangleMesh m = split_cube();
  const auto weld = weld_identical_positions(m.positions);
  for (uint32_t v = 0; v < weld.size(); ++v) {
    EXPECT_LE(weld[v], v);
    EXPECT_EQ(m.positions[weld[v]], m.positions[v]);
  }
  const MeshTopology t = analyze_topology(m);
  EXPECT_EQ(t.welded_vertices, 8u);
  EXPECT_TRUE(t.two_manifold());
}

TEST(MeshTopology, RemovedFaceLeavesOneHoleOfFourEdges) {
  TriangleMesh m = cube();
  m.triangles.erase(m.triangles.begin(), m.triangles.begin() + 2);
  const MeshTopology t = analyze_topology(m);
  EXPECT_FALSE(t.closed());
  EXPECT_EQ(t.boundary_edges, 4u);
  EXPECT_EQ(t.boundary_loops, 1u);
}

TEST(MeshTopology, FinEdgeIsNonManifold) {
  TriangleMesh m = cube();
  m.positions.push_back({0.5f, -1.0f, 0.0f});
  m.triangles.push_back({0, 1, 8});  // a third triangle on edge 0-1
  const MeshTopology t = analyze_topology(m);
  EXPECT_EQ(t.non_manifold_edges, 1u);
  EXPECT_FALSE(t.closed());
}

TEST(MeshTopology, FlippedTriangleIsInconsistentlyOriented) {
  TriangleMesh m = cube();
  std::swap(m.triangles[0].y, m.triangles[0].z);
  const MeshTopology t = analyze_topology(m);
  EXPECT_TRUE(t.closed());
  EXPECT_FALSE(t.two_manifold());
  EXPECT_EQ(t.inconsistent_edges, 3u);
}

TEST(MeshTopology, DegenerateTrianglesAreCountedNotFatal) {
  TriangleMesh m = cube();
  m.triangles.push_back({0, 0, 1});                          // repeated vertex
  m.positions.push_back({2.0f, 0.0f, 0.0f});
  m.triangles.push_back({0, 1, 8});                          // collinear: zero area
  EXPECT_EQ(analyze_topology(m).degenerate_triangles, 2u);
}

TEST(MeshTopology, EmptyMeshIsAnOrdinaryResult) {
  const MeshTopology t = analyze_topology(TriangleMesh{});
  EXPECT_EQ(t.components, 0u);
  EXPECT_TRUE(t.closed());
}

TEST(MeshTopology, TwoSeparateCubesAreTwoComponents) {
  TriangleMesh m = cube();
  const TriangleMesh c = cube();
  for (auto p : c.positions) m.positions.push_back(p + glm::vec3(3.0f));
  for (auto t : c.triangles) m.triangles.push_back(t + glm::uvec3(8));
  EXPECT_EQ(analyze_topology(m).components, 2u);
}

}  // namespace
}  // namespace spherig
