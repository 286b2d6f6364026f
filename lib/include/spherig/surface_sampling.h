// Surface samples uniform by area (METRICS.md "Surface samples"), stored as (triangle,
// barycentric) so that the same samples can be re-evaluated on every skinned frame.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "spherig/mesh.h"
#include "spherig/result.h"

namespace spherig {

// A point on triangle `triangle` = (1 - u - v) a + u b + v c with (u, v) = barycentric.
struct SurfaceSample {
  uint32_t triangle = 0;
  glm::vec2 barycentric{0.0f};
};

// METRICS.md: 100,000 samples, seed 1.
inline constexpr uint32_t kMetricsSurfaceSamples = 100000;
inline constexpr uint64_t kMetricsSurfaceSeed = 1;

// `count` points uniform by area over `mesh`'s triangles, drawn with spherig::Random(seed):
// per sample one uniform() picks the triangle in a cumulative area table (double, binary
// search), two more give the barycentric by the square-root method. Zero-area triangles get
// no sample. Bit-identical for the same input. Errors: an index out of range, a non-finite
// position, or count > 0 on a mesh of zero total area.
Result<std::vector<SurfaceSample>> sample_surface(const TriangleMesh& mesh, uint32_t count,
                                                  uint64_t seed);

// The position of sample `c` on `mesh` (its triangle must index mesh.triangles).
inline glm::vec3 sample_point(const TriangleMesh& mesh, const SurfaceSample& c) {
  const glm::uvec3 t = mesh.triangles[c.triangle];
  return (1.0f - c.barycentric.x - c.barycentric.y) * mesh.positions[t.x] + c.barycentric.x * mesh.positions[t.y] +
         c.barycentric.y * mesh.positions[t.z];
}

// Positions of `samples` on the mesh (`positions`, `triangles`), e.g. a skinned frame of the
// mesh the samples were drawn on. `out` must have samples.size() entries; allocates nothing.
// Sample triangles must index `triangles`, whose indices must be < positions.size().
void evaluate_samples(std::span<const glm::vec3> positions, std::span<const glm::uvec3> triangles,
                      std::span<const SurfaceSample> samples, std::span<glm::vec3> out);

}  // namespace spherig
