// Approximation quality of a sphere set against a mesh, exactly as METRICS.md defines it
// (coverage, uncovered distance, overhang, two-sided Hausdorff, volumes, count).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/mesh.h"
#include "spherig/result.h"
#include "spherig/sphere.h"

namespace spherig {

// Defaults are METRICS.md; change them only for quick runs (tests, every-k-th-frame volumes).
struct MetricsOptions {
  uint32_t surface_samples = 100000;                 // ignored when sample positions are given
  uint64_t surface_seed = 1;
  std::vector<float> coverage_epsilons = {0.0f, 0.005f, 0.01f, 0.02f};  // fractions of D
  uint32_t fibonacci_points = 256;                   // overhang probes per sphere
  uint32_t volume_points = 1000000;                  // 0 skips the volume figures
  uint64_t volume_seed = 2;
  float volume_padding = 0.05f;                      // fraction of D added on every side
  // Classify whole grid cells that no triangle touches with one inside test at the cell
  // centre. Used only on closed, consistently oriented meshes, where the signed crossing
  // number is the winding number and constant in such a cell, so per-point results stay
  // the same; elsewhere every point is tested.
  bool voxel_preclassification = true;
};

// Monte Carlo volume figures. Counts are of the volume points, uniform in the joint bounding
// box of mesh and spheres grown by volume_padding·D on every side (x, y, z drawn in that
// order from Random(volume_seed)); a point is "in mesh" by MeshQuery::inside and "in union"
// when some sphere holds it (‖p − c‖ ≤ r).
struct VolumeMetrics {
  double outside = 0.0;  // vol(union ∖ mesh) / vol(mesh)
  double covered = 0.0;  // vol(union ∩ mesh) / vol(mesh)
  double iou = 0.0;      // vol(union ∩ mesh) / vol(union ∪ mesh)
  uint32_t points = 0, in_mesh = 0, in_union = 0, in_both = 0;
  glm::vec3 box_min{0.0f}, box_max{0.0f};  // the sampled box
};

// All lengths are in model units; divide by `diagonal` (D) for METRICS.md's "% of D"
// (percent_of_diagonal does it).
struct SphereSetMetrics {
  float diagonal = 0.0f;  // D: the rest-pose bounding-box diagonal given by the caller
  uint32_t sphere_count = 0;
  uint32_t surface_samples = 0;
  std::vector<float> coverage_epsilons;  // as in the options, fractions of D
  std::vector<double> coverage;          // share in [0, 1] of samples within ε·D of the union
  float uncovered_max = 0.0f;   // mesh → spheres: max over samples of max(0, min_k(‖p−c_k‖−r_k))
  float uncovered_mean = 0.0f;  // the mean of the same
  // Fibonacci points outside the mesh and inside no other sphere (strictly: a point on
  // another sphere's surface is still on the union's boundary).
  uint32_t overhang_points = 0;
  float overhang_max = 0.0f;     // spheres → mesh: their distance to the surface (0 if none)
  float overhang_mean = 0.0f;
  // Per sphere (input order): the largest overhang of its own Fibonacci points (0 if none),
  // so a bad frame can be blamed on the spheres that make it (spherig play --blame).
  std::vector<float> sphere_overhang_max;
  float hausdorff = 0.0f;  // max(uncovered_max, overhang_max)
  std::optional<VolumeMetrics> volume;  // empty when volume_points = 0 or no point is in the mesh

  double percent_of_diagonal(double length) const { return 100.0 * length / diagonal; }
};

// Diagonal of the axis-aligned bounding box of the positions that triangles use (D when
// given the rest pose); 0 for a mesh without triangles.
float bounding_box_diagonal(const TriangleMesh& mesh);

// The Fibonacci points on the unit sphere, out.size() of them: point i has
// z = 1 − (2i + 1)/n and azimuth i·π(3 − √5), the azimuth advanced by a fixed rotation
// (no libm trigonometry, so the bits are the same everywhere).
void fibonacci_points(std::span<glm::vec3> out);

// METRICS.md figures of `spheres` against `mesh` (any pose) with `diagonal` = D of the rest
// pose, drawing options.surface_samples samples on `mesh`. Errors: bad mesh (indices,
// non-finite positions, zero area), no spheres, a non-finite centre or a radius < 0 or not
// finite, diagonal ≤ 0 or not finite, an Embree failure.
Result<SphereSetMetrics> evaluate_sphere_set(const TriangleMesh& mesh, std::span<const Sphere> spheres,
                                             float diagonal, const MetricsOptions& options = {});

// The same with caller-given surface sample positions (under animation: the rest-pose
// samples re-skinned with evaluate_samples, so frames compare point for point).
// options.surface_samples and surface_seed are ignored; `surface_points` must not be empty.
Result<SphereSetMetrics> evaluate_sphere_set(const TriangleMesh& mesh, std::span<const Sphere> spheres,
                                             float diagonal, std::span<const glm::vec3> surface_points,
                                             const MetricsOptions& options = {});

}  // namespace spherig
