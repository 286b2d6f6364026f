// Zero set of an implicit function as a closed, 2-manifold, self-intersection-free triangle mesh.
#pragma once

#include <functional>

#include <glm/vec3.hpp>

#include "spherig/mesh.h"

namespace spherig::humanoid {

// Marching tetrahedra of `f` (< 0 inside) on a grid of spacing `h` over the box [lo, hi].
// The surface must not reach the box faces. Triangles are wound counter-clockwise seen from
// outside (f > 0). Output is deterministic (vertices in the order the grid is swept).
TriangleMesh mesh_isosurface(const std::function<double(const glm::dvec3&)>& f, const glm::dvec3& lo,
                             const glm::dvec3& hi, double h);

}  // namespace spherig::humanoid
