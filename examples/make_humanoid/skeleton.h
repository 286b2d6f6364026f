// The default character's skeleton: 19 joints with conventional names, rest pose = T-pose.
// Every joint's rest frame is axis-aligned (rest local rotation identity), so a joint's rest
// transform is a pure translation and its inverse bind matrix is translate(-rest_position).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace spherig::humanoid {

// Joint indices; parents come before children.
enum Joint : uint32_t {
  kHips, kSpine, kChest, kNeck, kHead,
  kLeftShoulder, kLeftUpperArm, kLeftLowerArm, kLeftHand,
  kRightShoulder, kRightUpperArm, kRightLowerArm, kRightHand,
  kLeftUpperLeg, kLeftLowerLeg, kLeftFoot,
  kRightUpperLeg, kRightLowerLeg, kRightFoot,
  kJointCount
};

// Names, parents (-1 for the root) and rest positions in metres (Y up, facing +Z, the
// character's left is +X).
struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<glm::dvec3> rest_positions;
  uint32_t size() const { return uint32_t(names.size()); }
};

// The default character's skeleton (kJointCount joints, in Joint order).
Skeleton make_skeleton();

// The arm chain of one side: {Shoulder, UpperArm, LowerArm, Hand}; side +1 = left, -1 = right.
std::array<Joint, 4> arm_chain(int side);

}  // namespace spherig::humanoid
