// Two-bone inverse kinematics for the arms: shoulder-elbow-wrist in closed form, the elbow
// swung towards a pole direction, the hand given a model-space orientation.
#pragma once

#include <optional>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

#include "make_humanoid/pose.h"

namespace spherig::humanoid {

// Elbow position for shoulder `s`, wrist target `w`, bone lengths `l1` (upper) and `l2` (lower),
// bending towards `pole` (any direction not parallel to w - s). Unreachable targets are pulled
// into 99.9 % of the reach, so the elbow always bends a little.
glm::dvec3 two_bone_elbow(const glm::dvec3& s, const glm::dvec3& w, double l1, double l2, const glm::dvec3& pole);

// The rotation taking the orthonormal frame (a0, n0, a0 x n0) onto (a, n', a x n'), n' = the
// part of n orthogonal to a. a0, n0: unit and orthogonal; a: unit; n: not parallel to a.
glm::dquat frame_rotation(const glm::dvec3& a0, const glm::dvec3& n0, const glm::dvec3& a, const glm::dvec3& n);

// Model-space rotation of a hand (side +1 left, -1 right) whose fingers point along `fingers`
// and whose palm faces `palm_normal` (rest: fingers along side * X, palm facing -Y).
glm::dquat hand_rotation(int side, const glm::dvec3& fingers, const glm::dvec3& palm_normal);

// Sets the UpperArm, LowerArm and Hand local rotations of one arm of `pose` so the hand joint
// reaches `wrist` (model space) with the elbow towards `pole`, and the hand has model-space
// rotation `hand` (or follows the forearm when absent). Joints above the arm keep their rotation.
void solve_arm(const Skeleton& skeleton, int side, const glm::dvec3& wrist, const glm::dvec3& pole,
               const std::optional<glm::dquat>& hand, Pose& pose);

}  // namespace spherig::humanoid
