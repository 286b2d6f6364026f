// Exact triangle–triangle intersection and minimum distance between two triangles, the narrow
// phase of the exact self-collision ground truth (METRICS.md "Self-collision against exact
// ground truth").
//
// Intersection is decided with orientation predicates only, evaluated exactly for float
// inputs: a double-precision determinant with Shewchuk's static error bound ("Adaptive
// Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997, §4.3), and
// an exact expansion sum of the determinant's monomials when the filter cannot decide. Every
// monomial is a product of at most three floats, hence exactly two doubles, so the fallback is
// exact for all finite float coordinates (no overflow or underflow can occur).
// Distance uses the closest-point formulas of Ericson, "Real-Time Collision Detection" (2005),
// §5.1.9 (segment–segment) and §5.1.5 (point–triangle), in double.
#pragma once

#include <glm/vec3.hpp>

namespace spherig {

// Sign of det[a-d, b-d, c-d] (+1, 0 or -1), exact: 0 iff the four points are coplanar.
// Positive when d lies below the plane through a, b, c, seen counter-clockwise from above.
int orient3d(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d);

// Sign of det[a-c, b-c] of the points (a[i], a[j]) etc. projected on coordinate axes i, j
// (0..2, i != j), exact: 0 iff the projections are collinear.
int orient2d(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, int i, int j);

// True when the closed triangles (p0, p1, p2) and (q0, q1, q2) have a common point, exact for
// every configuration: crossing, touching at a point or edge, coplanar overlap, and degenerate
// (zero-area, even single-point) triangles, which count as the segments or point they are.
bool triangles_intersect(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                         const glm::vec3& q0, const glm::vec3& q1, const glm::vec3& q2);

// Closest points of two segments (or points, when an end repeats): Ericson §5.1.9.
struct ClosestPoints {
  double distance = 0.0;  // |on_a - on_b|
  glm::dvec3 on_a{0.0};
  glm::dvec3 on_b{0.0};
};
ClosestPoints segment_segment_closest(const glm::dvec3& p0, const glm::dvec3& p1,
                                      const glm::dvec3& q0, const glm::dvec3& q1);

// Minimum distance between the closed triangles: 0 when triangles_intersect(), else the least
// of the vertex–face and edge–edge distances. Degenerate triangles are their edges. Accurate
// to double rounding at the inputs' magnitude, not exact.
double triangle_distance(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                         const glm::vec3& q0, const glm::vec3& q1, const glm::vec3& q2);

// triangle_distance() for triangles already known not to intersect (skips the test); for
// intersecting ones the result is meaningless.
double separated_triangle_distance(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                                   const glm::vec3& q0, const glm::vec3& q1, const glm::vec3& q2);

// A cheap lower bound on triangle_distance(): the largest gap between the triangles'
// projections on three separating-axis candidates, the two face normals and the line through
// the centroids (0 when all three projections overlap). Computed in double, it may exceed the
// distance by rounding (relative ~1e-12 for well-shaped triangles), so compare it against a
// threshold with a relative slack (1e-6 is ample). Faces whose angle at the first vertex has a
// sine below 1e-3 are not used as axes.
double triangle_distance_lower_bound(const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2,
                                     const glm::vec3& q0, const glm::vec3& q1, const glm::vec3& q2);

}  // namespace spherig
