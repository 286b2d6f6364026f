// Evens out a mesh of an implicit surface: tangential Laplacian relaxation with projection
// back onto the zero set after every sweep.
#pragma once

#include "make_humanoid/body_shape.h"
#include "spherig/mesh.h"

namespace spherig::humanoid {

// `iterations` sweeps; each moves every vertex half-way to its neighbours' centroid within the
// tangent plane, then onto `shape`'s surface (Newton steps). Connectivity is unchanged.
void relax_on_surface(TriangleMesh& mesh, const BodyShape& shape, int iterations);

}  // namespace spherig::humanoid
