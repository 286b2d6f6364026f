// Mesh simplification that keeps a closed 2-manifold closed and 2-manifold.
#pragma once

#include <cstddef>

#include "spherig/mesh.h"

namespace spherig::humanoid {

// Edge collapses, shortest edge first, until `target_vertices` remain (or no legal collapse is
// left). Collapses that would move the surface by more than about a millimetre (quadric error)
// or turn a face normal by more than 30 degrees are refused. Vertices keep input positions.
// Input: a closed, 2-manifold mesh. Deterministic.
TriangleMesh decimate(const TriangleMesh& mesh, size_t target_vertices);

}  // namespace spherig::humanoid
