// The default character's body as an implicit function: a smooth union of ellipsoids and round
// cones (sphere-capped tapered cylinders), each owned by one skeleton joint. Negative inside,
// positive outside, zero on the skin; close to a true distance near the surface (metres).
#pragma once

#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "make_humanoid/skeleton.h"

namespace spherig::humanoid {

// One building block of the body. Ellipsoid: centre `a`, semi-axes `radii`. Round cone: the
// convex hull of the balls (a, r1) and (b, r2).
struct BodyPrimitive {
  enum class Kind { kEllipsoid, kRoundCone } kind = Kind::kEllipsoid;
  glm::dvec3 a{0.0}, b{0.0}, radii{0.0};
  double r1 = 0.0, r2 = 0.0;
  double blend = 0.0;  // smooth-min width (metres) with which it joins the body built so far
  Joint joint = kHips;  // the joint this block moves with
};

class BodyShape {
 public:
  // The body around `skeleton`'s rest pose (make_skeleton()).
  explicit BodyShape(const Skeleton& skeleton);

  // Implicit value at `p`: < 0 inside, > 0 outside.
  double value(const glm::dvec3& p) const;
  // Unit outward normal at `p` (central differences of value()).
  glm::dvec3 normal(const glm::dvec3& p) const;
  // Signed distance (approximate for ellipsoids) from `p` to primitive `i` alone.
  double primitive_distance(uint32_t i, const glm::dvec3& p) const;
  const std::vector<BodyPrimitive>& primitives() const { return primitives_; }

  // Axis-aligned box that holds the whole body with a margin.
  glm::dvec3 bounds_min() const { return {-1.0, -0.03, -0.2}; }
  glm::dvec3 bounds_max() const { return {1.0, 1.8, 0.25}; }

  // The surface point on the ray from `origin` (inside the body) along unit `direction`
  // (bisection on value()); `max_length` bounds the search.
  glm::dvec3 surface_along(const glm::dvec3& origin, const glm::dvec3& direction, double max_length) const;

 private:
  std::vector<BodyPrimitive> primitives_;
};

}  // namespace spherig::humanoid
