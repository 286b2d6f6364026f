// Implicit body: smooth union (polynomial smooth-min, Quilez, "Smooth minimum", 2013) of
// ellipsoids (Quilez's bound k0 (k0 - 1) / k1) and exact round-cone distances (Quilez, "distance
// functions": sdRoundCone). A half-space cut flattens the soles onto y = 0.
#include "make_humanoid/body_shape.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

namespace spherig::humanoid {
namespace {

double smooth_min(double a, double b, double k) {
  if (k <= 0.0) return std::min(a, b);
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k * 0.25;
}

double ellipsoid_distance(const glm::dvec3& p, const glm::dvec3& r) {
  const double k0 = glm::length(p / r);
  const double k1 = glm::length(p / (r * r));
  if (k1 < 1e-12) return -std::min({r.x, r.y, r.z});
  return k0 * (k0 - 1.0) / k1;
}

double round_cone_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, double r1, double r2) {
  const glm::dvec3 ba = b - a;
  const double l2 = glm::dot(ba, ba);
  const double rr = r1 - r2;
  const double a2 = l2 - rr * rr;
  const double il2 = 1.0 / l2;
  const glm::dvec3 pa = p - a;
  const double y = glm::dot(pa, ba);
  const double z = y - l2;
  const glm::dvec3 xv = pa * l2 - ba * y;
  const double x2 = glm::dot(xv, xv);
  const double y2 = y * y * l2;
  const double z2 = z * z * l2;
  const double k = (rr > 0 ? 1.0 : rr < 0 ? -1.0 : 0.0) * rr * rr * x2;
  const double sz = z > 0 ? 1.0 : z < 0 ? -1.0 : 0.0;
  const double sy = y > 0 ? 1.0 : y < 0 ? -1.0 : 0.0;
  if (sz * a2 * z2 > k) return std::sqrt(x2 + z2) * il2 - r2;
  if (sy * a2 * y2 < k) return std::sqrt(x2 + y2) * il2 - r1;
  return (std::sqrt(x2 * a2 * il2) + y * rr) * il2 - r1;
}

constexpr double kSoleHeight = 0.0;
constexpr double kSoleBlend = 0.012;

}  // namespace

BodyShape::BodyShape(const Skeleton& s) {
  const auto& j = s.rest_positions;
  auto ellipsoid = [this](Joint joint, glm::dvec3 c, glm::dvec3 r, double blend) {
    BodyPrimitive p;
    p.kind = BodyPrimitive::Kind::kEllipsoid;
    p.a = c;
    p.radii = r;
    p.blend = blend;
    p.joint = joint;
    primitives_.push_back(p);
  };
  auto cone = [this](Joint joint, glm::dvec3 a, glm::dvec3 b, double r1, double r2, double blend) {
    BodyPrimitive p;
    p.kind = BodyPrimitive::Kind::kRoundCone;
    p.a = a;
    p.b = b;
    p.r1 = r1;
    p.r2 = r2;
    p.blend = blend;
    p.joint = joint;
    primitives_.push_back(p);
  };
  // Torso, neck, head.
  ellipsoid(kHips, {0.0, 0.95, -0.005}, {0.165, 0.11, 0.11}, 0.0);
  ellipsoid(kSpine, {0.0, 1.10, 0.0}, {0.14, 0.12, 0.10}, 0.06);
  ellipsoid(kChest, {0.0, 1.29, 0.0}, {0.17, 0.15, 0.105}, 0.06);
  cone(kNeck, {0.0, 1.40, 0.0}, {0.0, 1.56, 0.005}, 0.05, 0.045, 0.03);
  ellipsoid(kHead, {0.0, 1.645, 0.012}, {0.08, 0.105, 0.095}, 0.03);
  for (int side : {1, -1}) {
    const double x = side;
    const auto arm = arm_chain(side);
    cone(arm[0], {0.04 * x, 1.41, 0.0}, {0.19 * x, 1.43, 0.0}, 0.055, 0.05, 0.04);
    cone(arm[1], j[arm[1]], j[arm[2]], 0.048, 0.04, 0.02);
    cone(arm[2], j[arm[2]], j[arm[3]], 0.04, 0.03, 0.015);
    // Mitten hand: a flat palm (palm side -Y in the rest pose) and a thumb towards +Z.
    ellipsoid(arm[3], j[arm[3]] + glm::dvec3(0.085 * x, 0.0, 0.0), {0.085, 0.022, 0.047}, 0.02);
    cone(arm[3], j[arm[3]] + glm::dvec3(0.035 * x, -0.008, 0.03), j[arm[3]] + glm::dvec3(0.08 * x, -0.018, 0.072),
         0.016, 0.014, 0.012);
  }
  for (int side : {1, -1}) {
    const double x = side;
    const Joint upper = side > 0 ? kLeftUpperLeg : kRightUpperLeg;
    const Joint lower = side > 0 ? kLeftLowerLeg : kRightLowerLeg;
    const Joint foot = side > 0 ? kLeftFoot : kRightFoot;
    cone(upper, j[upper], j[lower], 0.075, 0.05, 0.03);
    cone(lower, j[lower], j[foot], 0.05, 0.035, 0.02);
    ellipsoid(lower, {0.123 * x, 0.36, -0.018}, {0.048, 0.10, 0.048}, 0.03);
    ellipsoid(foot, {0.13 * x, 0.04, 0.05}, {0.045, 0.05, 0.125}, 0.025);
  }
}

double BodyShape::primitive_distance(uint32_t i, const glm::dvec3& p) const {
  const BodyPrimitive& q = primitives_[i];
  if (q.kind == BodyPrimitive::Kind::kEllipsoid) return ellipsoid_distance(p - q.a, q.radii);
  return round_cone_distance(p, q.a, q.b, q.r1, q.r2);
}

double BodyShape::value(const glm::dvec3& p) const {
  double f = primitive_distance(0, p);
  for (uint32_t i = 1; i < primitives_.size(); ++i) f = smooth_min(f, primitive_distance(i, p), primitives_[i].blend);
  // Flat soles: intersect with the half-space y >= kSoleHeight (smooth max).
  return -smooth_min(-f, p.y - kSoleHeight, kSoleBlend);
}

glm::dvec3 BodyShape::normal(const glm::dvec3& p) const {
  const double e = 1e-5;
  const glm::dvec3 g{value(p + glm::dvec3(e, 0, 0)) - value(p - glm::dvec3(e, 0, 0)),
                     value(p + glm::dvec3(0, e, 0)) - value(p - glm::dvec3(0, e, 0)),
                     value(p + glm::dvec3(0, 0, e)) - value(p - glm::dvec3(0, 0, e))};
  return glm::normalize(g);
}

glm::dvec3 BodyShape::surface_along(const glm::dvec3& origin, const glm::dvec3& direction, double max_length) const {
  double lo = 0.0, hi = max_length;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (value(origin + direction * mid) < 0.0 ? lo : hi) = mid;
  }
  return origin + direction * (0.5 * (lo + hi));
}

}  // namespace spherig::humanoid
