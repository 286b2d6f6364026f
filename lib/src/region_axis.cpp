// Principal axis by PCA of the surface (area-weighted second moments of the triangles), the
// traversal direction of DESIGN.md §2; eigenvectors by cyclic Jacobi (Golub & Van Loan,
// "Matrix Computations", §8.5).
#include "spherig/region_axis.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

namespace spherig {

void symmetric_eigen(const double m[3][3], double values[3], double vectors[3][3]) {
  double a[3][3], v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] = m[i][j];
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (off <= 1e-30 * (a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2]) || off == 0.0) break;
    for (int p = 0; p < 2; ++p)
      for (int q = p + 1; q < 3; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        for (int k = 0; k < 3; ++k) {  // A := A J
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 3; ++k) {  // A := J^T A
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
        for (int k = 0; k < 3; ++k) {
          const double vkp = v[k][p], vkq = v[k][q];
          v[k][p] = c * vkp - s * vkq;
          v[k][q] = s * vkp + c * vkq;
        }
      }
  }
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int x, int y) { return a[x][x] > a[y][y] || (a[x][x] == a[y][y] && x < y); });
  for (int i = 0; i < 3; ++i) {
    values[i] = a[order[i]][order[i]];
    for (int k = 0; k < 3; ++k) vectors[k][i] = v[k][order[i]];
  }
}

RegionAxis principal_axis(const TriangleMesh& mesh, std::span<const uint32_t> region_triangles,
                          const glm::vec3& toward_start) {
  RegionAxis axis;
  // Exact second moments of uniform area density over each triangle:
  // ∫ x xᵀ dA = A/12 · (Σ p_i p_iᵀ + (Σ p_i)(Σ p_i)ᵀ).
  double area = 0.0, first[3] = {0, 0, 0}, second[3][3] = {};
  for (uint32_t t : region_triangles) {
    const glm::uvec3 tri = mesh.triangles[t];
    const glm::dvec3 p[3] = {glm::dvec3(mesh.positions[tri.x]), glm::dvec3(mesh.positions[tri.y]),
                             glm::dvec3(mesh.positions[tri.z])};
    const double a = 0.5 * glm::length(glm::cross(p[1] - p[0], p[2] - p[0]));
    if (!(a > 0.0)) continue;
    const glm::dvec3 sum = p[0] + p[1] + p[2];
    area += a;
    for (int i = 0; i < 3; ++i) {
      first[i] += a * sum[i] / 3.0;
      for (int j = 0; j < 3; ++j)
        second[i][j] += a / 12.0 * (p[0][i] * p[0][j] + p[1][i] * p[1][j] + p[2][i] * p[2][j] + sum[i] * sum[j]);
    }
  }
  if (!(area > 0.0)) return axis;
  const glm::dvec3 centroid(first[0] / area, first[1] / area, first[2] / area);
  double cov[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cov[i][j] = second[i][j] / area - centroid[i] * centroid[j];
  double values[3], vectors[3][3];
  symmetric_eigen(cov, values, vectors);
  glm::dvec3 dir(vectors[0][0], vectors[1][0], vectors[2][0]);
  if (glm::dot(dir, centroid - glm::dvec3(toward_start)) < 0.0) dir = -dir;
  axis.origin = glm::vec3(centroid);
  axis.direction = glm::vec3(glm::normalize(dir));
  axis.minor = glm::vec3(glm::normalize(glm::dvec3(vectors[0][2], vectors[1][2], vectors[2][2])));
  for (int i = 0; i < 3; ++i) axis.spread[i] = float(std::max(values[i], 0.0));
  axis.low = std::numeric_limits<float>::max();
  axis.high = -std::numeric_limits<float>::max();
  for (uint32_t t : region_triangles)
    for (uint32_t v : {mesh.triangles[t].x, mesh.triangles[t].y, mesh.triangles[t].z}) {
      const float s = glm::dot(mesh.positions[v] - axis.origin, axis.direction);
      axis.low = std::min(axis.low, s);
      axis.high = std::max(axis.high, s);
    }
  return axis;
}

}  // namespace spherig
