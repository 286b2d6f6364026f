// Point queries against a triangle mesh on Embree: exact distance to the surface and the
// METRICS.md inside test (signed crossing number along three rays, majority vote).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/mesh.h"
#include "spherig/result.h"

namespace spherig {

// The three fixed inside-test ray directions (before normalisation). None is axis-aligned,
// none lies in a coordinate plane or on a cube diagonal, and they are pairwise far apart, so
// grid-aligned meshes (boxes, voxel-like bodies) rarely put an edge or vertex on a ray.
inline constexpr std::array<glm::vec3, 3> kInsideRayDirections = {
    glm::vec3(0.6133f, 0.3217f, 0.7214f), glm::vec3(-0.4472f, 0.8090f, -0.3822f),
    glm::vec3(0.2897f, -0.6520f, -0.7008f)};

// Immutable query structure over one mesh (any pose: rebuild it for every posed frame).
// Movable, not copyable. Queries are const and may run concurrently from several threads.
class MeshQuery {
 public:
  // Copies `mesh` into an Embree scene (robust mode). Errors: an index out of range, a
  // non-finite position, or an Embree failure (its message). An empty mesh is valid.
  static Result<MeshQuery> build(const TriangleMesh& mesh);

  MeshQuery(MeshQuery&&) noexcept;
  MeshQuery& operator=(MeshQuery&&) noexcept;
  ~MeshQuery();

  // Unsigned distance from `p` to the closest surface point (exact closest point on the
  // triangles); +infinity for a mesh without triangles.
  float distance(const glm::vec3& p) const;
  // min(distance(p), within), bit for bit: a search bounded by `within` is much cheaper when
  // only "is the surface nearer than this?" matters.
  float distance(const glm::vec3& p, float within) const;
  // distance(p, within) and the triangle it comes from (kNoTriangle when none is nearer than
  // `within`).
  struct Nearest {
    float distance;
    uint32_t triangle;
  };
  static constexpr uint32_t kNoTriangle = UINT32_MAX;
  Nearest nearest(const glm::vec3& p, float within) const;
  // Distance from p to triangle t (< mesh().triangles.size()) as the searches compute it:
  // distance(p, within) is the least of these below `within`, so it is below x <= within
  // whenever this is.
  float triangle_distance(const glm::vec3& p, uint32_t t) const;
  // distance() for each point; `out` must have points.size() entries.
  void distances(std::span<const glm::vec3> points, std::span<float> out) const;

  // Signed crossing number of the ray from `p` along kInsideRayDirections[ray] (0..2): the
  // sum over all hits of sign(n · d), n the counter-clockwise triangle normal, so +1 per exit
  // and -1 per entry; for a closed, consistently oriented mesh this is the winding number
  // (2 inside two overlapping bodies). Zero-area triangles and hits with n · d = 0 count 0.
  // Hits of one crossing reported on several triangles sharing a vertex (ray through an edge
  // or vertex) count once.
  int crossing_number(const glm::vec3& p, int ray) const;
  // METRICS.md inside test: crossing_number > 0 for at least 2 of the 3 rays (the third ray
  // is skipped when the first two agree). Points on the surface may go either way.
  bool inside(const glm::vec3& p) const;
  // inside() for each point (1 inside, 0 outside); `out` must have points.size() entries.
  void inside(std::span<const glm::vec3> points, std::span<uint8_t> out) const;

  // The mesh the queries answer about.
  const TriangleMesh& mesh() const;

  struct Impl;  // opaque, defined in mesh_query.cpp (keeps Embree out of this header)

 private:
  friend class SurfaceBand;
  explicit MeshQuery(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// "Is the surface nearer than `width`?" for one fixed width, with the answer of
// query.distance(p, width) < width always, but no tree search: a uniform grid of cells about
// `width` wide lists in each cell every triangle whose bounding box comes within `width` (and
// a rounding slack) of the cell, and a point is near when one of its cell's triangles is
// nearer than `width`, that distance computed as the query computes it. For many points and
// one width (the overhang probes of trimming); 27 to 64 entries per triangle no larger than the
// width, at most 128 cells a side. Keeps a reference to `query`, which must outlive it.
class SurfaceBand {
 public:
  SurfaceBand(const MeshQuery& query, float width);
  // query.distance(p, width) < width, for a finite width > 0 (else never near) and a finite p
  // (else not near).
  bool near(const glm::vec3& p) const;

 private:
  glm::ivec3 cell_of(const glm::vec3& p) const;
  const MeshQuery::Impl* impl_;
  float width_ = 0.0f;
  float reach_ = 0.0f;  // width plus slack: a triangle nearer than width has its box within this
  float cell_ = 1.0f;
  glm::vec3 lo_{0.0f}, hi_{-1.0f};  // the grid's box (empty for an empty mesh)
  glm::ivec3 dims_{0};
  std::vector<uint32_t> start_, triangles_;  // triangles_[start_[c], start_[c + 1]): cell c's
};

}  // namespace spherig
