// Trimming level spheres that stick out of the body. A disk level's sphere bounds a whole
// cross-section, so where the body ends or narrows (shoulders, crotch, finger and toe tips) it
// reaches far outside the surface; the paper accepts this, the goals (Hausdorff, outside
// volume) do not. The gaps a trimmed sphere leaves are closed afterwards (gap_fill.h).
#pragma once

#include <cstdint>
#include <span>

#include "spherig/mesh.h"
#include "spherig/result.h"
#include "spherig/sphere_set.h"

namespace spherig {

class MeshQuery;

struct TrimStats {
  uint32_t trimmed = 0;  // spheres made smaller
  uint32_t dropped = 0;  // spheres left with no defining point inside, removed
};

// Shrinks every level sphere of `set` whose overhang (the largest distance to the surface of
// its 256 Fibonacci points that lie outside `mesh`) exceeds `max_overhang` (model units):
// the sphere retracts on the overhanging side, its far side held, until the overhang is within
// the limit (a few steps). Defining points left outside are dropped from its definition; a
// sphere left with none is removed. Gap spheres are untouched. Order is kept.
TrimStats trim_overhang(const TriangleMesh& mesh, const MeshQuery& query, float max_overhang, SphereSet& set);

// How far sphere s can stick out of the surface `query` holds: r - distance(c) for a centre
// inside, r + distance(c) for one outside (the bound the trims hold under their limit).
float overhang_bound(const MeshQuery& query, const Sphere& s);

// The same for posed copies of `mesh` (queries on the same triangles, e.g. skinned clip frames),
// as the runtime will see them: the set is bound (default BindOptions) and refitted closed-form
// on each copy, and every level sphere whose refitted sphere r' sticks out of some copy by more
// than max_overhang by the bound r' - distance(c') (r' + distance for a centre outside) shrinks
// about its rest centre by the largest excess; defining points left outside leave its
// definition (a sphere left with none is removed) and the set is bound again, at most `rounds`
// times. Gap spheres are untouched. Errors: whatever bind_spheres or refit_spheres reports.
Result<TrimStats> trim_posed_overhang(const TriangleMesh& mesh, std::span<const MeshQuery> posed, float max_overhang,
                                      uint32_t rounds, SphereSet& set);

}  // namespace spherig
