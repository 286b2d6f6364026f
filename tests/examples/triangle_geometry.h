// Test-side triangle geometry, independent of the generator: exact intersection of triangles
// (orientation predicates in 128-bit integers on coordinates snapped to 2^-32 m) and
// triangle-triangle distance (closest points of edges and vertices, Ericson, "Real-Time
// Collision Detection", 2005, sections 5.1.5 and 5.1.9).
#pragma once

#include <array>

#include <glm/vec3.hpp>

namespace spherig::test {

using Triangle = std::array<glm::vec3, 3>;

// True when the closed triangles `a` and `b` share at least one point. Exact for coordinates
// that are multiples of 2^-32 (all floats of magnitude >= 2^-9); others are snapped first.
// Triangles must not be degenerate.
bool triangles_intersect(const Triangle& a, const Triangle& b);

// Euclidean distance between the closed triangles (0 when they intersect).
double triangle_distance(const Triangle& a, const Triangle& b);

}  // namespace spherig::test
