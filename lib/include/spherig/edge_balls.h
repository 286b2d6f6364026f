// Balls for sharp convex edges. A ball inside the body that reaches a right-angled edge within
// ε has radius at most ε/(√2 − 1) ≈ 2.4 ε, and the medial ball of a sample beside the edge is
// smaller still: low-poly bodies (boxes) keep their edges uncovered. The ball that covers the
// longest stretch of an edge within ε while sticking out of each face beside it by at most h
// has a closed form (edge_ball); the gap pass offers it as a candidate for uncovered samples
// near such an edge.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/mesh.h"
#include "spherig/sphere.h"

namespace spherig {

// An edge where the surface folds outwards: the segment a-b and the unit outward normals of
// its two triangles.
struct ConvexEdge {
  glm::vec3 a{0.0f}, b{0.0f};
  glm::vec3 n0{0.0f}, n1{0.0f};
};

// The edges (after welding bit-identical positions) shared by exactly two non-degenerate
// triangles whose normals differ by more than `min_angle` (radians, in (0, π)) and which fold
// outwards (each triangle's third vertex below the other's plane). In order of first use by
// the triangles.
std::vector<ConvexEdge> convex_edges(const TriangleMesh& mesh, float min_angle);

// The ball centred on the inner bisector of `edge` below `foot` (a point of the edge) whose
// caps over the two face planes are at most `overhang` (>= 0) high and which reaches the most
// of the edge line within `epsilon`: centre foot − d·m with n0·m = n1·m = 1 (depth d below
// both planes), radius d + overhang, d = (overhang + ε)/(|m|² − 1), the edge then covered for
// edge_ball_reach either side of the foot. For a right angle d = overhang + ε and the radius
// 2·overhang + ε.
Sphere edge_ball(const ConvexEdge& edge, const glm::vec3& foot, float overhang, float epsilon);

// Half the length of the edge line that `ball` (from edge_ball at `foot`) covers within
// `epsilon`: sqrt((r + ε)² − dist(centre, line)²), 0 when it does not reach the line.
float edge_ball_reach(const ConvexEdge& edge, const Sphere& ball, float epsilon);

// The nearest of a set of edges within a fixed reach, on a uniform grid (each cell lists the
// edges whose box comes within the reach of it). Keeps a reference to the edges.
class EdgeLocator {
 public:
  EdgeLocator(std::span<const ConvexEdge> edges, float reach);
  struct Foot {
    uint32_t edge;      // index in the edges
    glm::vec3 point;    // the nearest point of that edge (segment) to the query
    float distance;
  };
  // The edge nearest to p if one is within the reach (ties: the lower index).
  std::optional<Foot> nearest(const glm::vec3& p) const;
  std::span<const ConvexEdge> edges() const { return edges_; }

 private:
  std::span<const ConvexEdge> edges_;
  float reach_ = 0.0f;
  float cell_ = 1.0f;
  glm::vec3 lo_{0.0f};
  glm::ivec3 dims_{0};
  std::vector<uint32_t> start_, index_;  // index_[start_[c], start_[c + 1]): cell c's edges
};

}  // namespace spherig
