// Analytic two-bone IK: the law of cosines gives the shoulder angle, the pole fixes the plane
// of the bend. The upper and lower arm share one bend axis, so the elbow rotation is a pure
// hinge about the rest bend axis (side * -Y: the forearm folds forwards from the T-pose).
#include "make_humanoid/two_bone_ik.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

namespace spherig::humanoid {

glm::dvec3 two_bone_elbow(const glm::dvec3& s, const glm::dvec3& w, double l1, double l2, const glm::dvec3& pole) {
  const glm::dvec3 sw = w - s;
  const double d = std::clamp(glm::length(sw), std::abs(l1 - l2) * 1.001 + 1e-9, (l1 + l2) * 0.999);
  const glm::dvec3 u = glm::normalize(sw);
  const glm::dvec3 v = glm::normalize(pole - glm::dot(pole, u) * u);
  const double cos_a = std::clamp((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d), -1.0, 1.0);
  return s + l1 * (cos_a * u + std::sqrt(1.0 - cos_a * cos_a) * v);
}

glm::dquat frame_rotation(const glm::dvec3& a0, const glm::dvec3& n0, const glm::dvec3& a, const glm::dvec3& n) {
  const glm::dvec3 np = glm::normalize(n - glm::dot(n, a) * a);
  const glm::dmat3 f0(a0, n0, glm::cross(a0, n0));
  const glm::dmat3 f(a, np, glm::cross(a, np));
  return glm::normalize(glm::quat_cast(f * glm::transpose(f0)));
}

glm::dquat hand_rotation(int side, const glm::dvec3& fingers, const glm::dvec3& palm_normal) {
  return frame_rotation({double(side), 0.0, 0.0}, {0.0, -1.0, 0.0}, glm::normalize(fingers), palm_normal);
}

void solve_arm(const Skeleton& skeleton, int side, const glm::dvec3& wrist, const glm::dvec3& pole,
               const std::optional<glm::dquat>& hand, Pose& pose) {
  const auto chain = arm_chain(side);
  const auto& rest = skeleton.rest_positions;
  const auto globals = global_transforms(skeleton, pose);
  const glm::dvec3 s(globals[chain[1]][3]);
  const glm::dquat parent = glm::normalize(glm::quat_cast(glm::dmat3(globals[chain[0]])));
  const double l1 = glm::distance(rest[chain[1]], rest[chain[2]]);
  const double l2 = glm::distance(rest[chain[2]], rest[chain[3]]);
  const glm::dvec3 e = two_bone_elbow(s, wrist, l1, l2, pole);
  // Where the wrist really ends up when the target is out of reach.
  const glm::dvec3 w = e + l2 * glm::normalize(wrist - e);
  const glm::dvec3 bend = glm::cross(e - s, w - e);
  const glm::dvec3 a0(double(side), 0.0, 0.0), n0(0.0, -double(side), 0.0);
  const glm::dquat upper = frame_rotation(a0, n0, glm::normalize(e - s), bend);
  const glm::dquat lower = frame_rotation(a0, n0, glm::normalize(w - e), bend);
  const glm::dquat h = hand ? *hand : lower;
  pose.rotations[chain[1]] = glm::normalize(glm::inverse(parent) * upper);
  pose.rotations[chain[2]] = glm::normalize(glm::inverse(upper) * lower);
  pose.rotations[chain[3]] = glm::normalize(glm::inverse(lower) * h);
}

}  // namespace spherig::humanoid
