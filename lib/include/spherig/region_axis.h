// The traversal axis of a region (DESIGN.md §2 "per-region traversal"): the principal axis of
// its surface, found by PCA of the area-weighted triangle covariance.
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "spherig/mesh.h"

namespace spherig {

// A line through the region with the region's extent along it.
struct RegionAxis {
  glm::vec3 origin{0.0f};                 // area-weighted centroid of the region's surface
  glm::vec3 direction{0.0f, 1.0f, 0.0f};  // unit principal direction
  glm::vec3 minor{0.0f, 0.0f, 1.0f};      // unit direction of least spread, ⟂ direction
  float low = 0.0f;                       // min over the region's vertices of (p - origin)·direction
  float high = 0.0f;                      // max of the same; high - low is the extent
  float spread[3] = {0, 0, 0};            // covariance eigenvalues, descending (model units²)
};

// Principal axis of the triangles `region_triangles` of `mesh`. The direction's sign makes it
// point from `toward_start` to the centroid (so traversal starts near that point, e.g. the
// region's parent joint); degenerate input (no area) gives direction +Y and zero extent.
RegionAxis principal_axis(const TriangleMesh& mesh, std::span<const uint32_t> region_triangles,
                          const glm::vec3& toward_start);

// Eigen-decomposition of a symmetric 3×3 matrix by cyclic Jacobi rotations: eigenvalues
// descending, eigenvectors as the columns of `vectors`. Deterministic.
void symmetric_eigen(const double m[3][3], double values[3], double vectors[3][3]);

}  // namespace spherig
