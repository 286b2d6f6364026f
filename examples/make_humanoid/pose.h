// Poses of the default character and linear blend skinning with them (the generator's own
// reference LBS, used to place contacts and by the tests).
#pragma once

#include <span>
#include <vector>

#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>

#include "make_humanoid/skeleton.h"
#include "make_humanoid/skin_weights.h"

namespace spherig::humanoid {

// Local joint rotations (identity = rest) and the root's translation (rest: Hips' position).
struct Pose {
  std::vector<glm::dquat> rotations;
  glm::dvec3 root_translation{0.0};
};

// The rest pose of `skeleton`.
Pose rest_pose(const Skeleton& skeleton);

// Local translation of joint `j`: offset from its parent at rest, or the root translation.
glm::dvec3 local_translation(const Skeleton& skeleton, const Pose& pose, uint32_t j);

// Joint-to-model transforms of `pose`, one per joint.
std::vector<glm::dmat4> global_transforms(const Skeleton& skeleton, const Pose& pose);

// Skins rest `positions` with `pose` into `out` (same size). Weights and joints per vertex.
void skin_positions(const Skeleton& skeleton, const Pose& pose, std::span<const glm::vec3> positions,
                    const SkinWeights& weights, std::span<glm::vec3> out);

}  // namespace spherig::humanoid
