// Joint placement of the default character: 1.75 m tall, T-pose, legs slightly apart.
#include "make_humanoid/skeleton.h"

namespace spherig::humanoid {

Skeleton make_skeleton() {
  Skeleton s;
  auto add = [&s](const char* name, int parent, glm::dvec3 p) {
    s.names.emplace_back(name);
    s.parents.push_back(parent);
    s.rest_positions.push_back(p);
  };
  add("Hips", -1, {0.0, 0.95, 0.0});
  add("Spine", kHips, {0.0, 1.05, 0.0});
  add("Chest", kSpine, {0.0, 1.22, 0.0});
  add("Neck", kChest, {0.0, 1.46, 0.0});
  add("Head", kNeck, {0.0, 1.57, 0.0});
  for (int side : {1, -1}) {
    const double x = side;
    const bool left = side > 0;
    add(left ? "LeftShoulder" : "RightShoulder", kChest, {0.035 * x, 1.42, 0.0});
    add(left ? "LeftUpperArm" : "RightUpperArm", left ? kLeftShoulder : kRightShoulder, {0.19 * x, 1.43, 0.0});
    add(left ? "LeftLowerArm" : "RightLowerArm", left ? kLeftUpperArm : kRightUpperArm, {0.47 * x, 1.43, 0.0});
    add(left ? "LeftHand" : "RightHand", left ? kLeftLowerArm : kRightLowerArm, {0.72 * x, 1.43, 0.0});
  }
  for (int side : {1, -1}) {
    const double x = side;
    const bool left = side > 0;
    add(left ? "LeftUpperLeg" : "RightUpperLeg", kHips, {0.10 * x, 0.92, 0.0});
    add(left ? "LeftLowerLeg" : "RightLowerLeg", left ? kLeftUpperLeg : kRightUpperLeg, {0.12 * x, 0.50, 0.0});
    add(left ? "LeftFoot" : "RightFoot", left ? kLeftLowerLeg : kRightLowerLeg, {0.13 * x, 0.085, -0.01});
  }
  return s;
}

std::array<Joint, 4> arm_chain(int side) {
  if (side > 0) return {kLeftShoulder, kLeftUpperArm, kLeftLowerArm, kLeftHand};
  return {kRightShoulder, kRightUpperArm, kRightLowerArm, kRightHand};
}

}  // namespace spherig::humanoid
