// Mesh topology checks on welded vertices: closedness, holes, non-manifold edges, degenerate
// triangles. Problems are reported, never fatal: an open or broken mesh is still a mesh.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "spherig/mesh.h"

namespace spherig {

// Maps each vertex to the first vertex with a bit-identical position (positions across
// primitive seams are split in glTF). Original vertex order is kept: weld[v] <= v.
std::vector<uint32_t> weld_identical_positions(std::span<const glm::vec3> positions);

// What the topology check found. Counts are over welded vertices.
struct MeshTopology {
  uint32_t welded_vertices = 0;
  uint32_t components = 0;            // edge-connected groups of triangles
  uint32_t boundary_edges = 0;        // edges used by exactly one triangle
  uint32_t boundary_loops = 0;        // holes: closed chains of boundary edges
  uint32_t non_manifold_edges = 0;    // edges used by more than two triangles
  uint32_t inconsistent_edges = 0;    // two triangles traverse the edge the same way
  uint32_t degenerate_triangles = 0;  // repeated welded vertex or zero area
  // Closed: no boundary and no non-manifold edge. Manifold: additionally oriented consistently.
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  bool two_manifold() const { return closed() && inconsistent_edges == 0; }
};

// Analyses `mesh` after welding bit-identical positions. Indices must be < positions.size().
MeshTopology analyze_topology(const TriangleMesh& mesh);

}  // namespace spherig
