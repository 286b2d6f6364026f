// Internal: the float sphere about a double centre that encloses a point set exactly in float.
#pragma once

#include <span>

#include <glm/vec3.hpp>

#include "spherig/sphere.h"

namespace spherig::detail {

// Rounds `center` to float, then sets the radius to the distance (in double) of the farthest
// point from that rounded centre, rounded up to float: every point is inside, in any precision
// the caller measures it.
Sphere float_sphere(const glm::dvec3& center, std::span<const glm::vec3> points);

}  // namespace spherig::detail
