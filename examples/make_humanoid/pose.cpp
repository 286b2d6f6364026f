// Forward kinematics and linear blend skinning (Magnenat-Thalmann et al., "Joint-dependent local
// deformations for hand animation and object grasping", Graphics Interface 1988).
#include "make_humanoid/pose.h"

#include <cassert>

#include <glm/gtc/matrix_transform.hpp>

namespace spherig::humanoid {

Pose rest_pose(const Skeleton& skeleton) {
  Pose p;
  p.rotations.assign(skeleton.size(), glm::dquat(1.0, 0.0, 0.0, 0.0));
  p.root_translation = skeleton.rest_positions[0];
  return p;
}

glm::dvec3 local_translation(const Skeleton& skeleton, const Pose& pose, uint32_t j) {
  const int parent = skeleton.parents[j];
  if (parent < 0) return pose.root_translation;
  return skeleton.rest_positions[j] - skeleton.rest_positions[size_t(parent)];
}

std::vector<glm::dmat4> global_transforms(const Skeleton& skeleton, const Pose& pose) {
  std::vector<glm::dmat4> g(skeleton.size());
  for (uint32_t j = 0; j < skeleton.size(); ++j) {
    const glm::dmat4 local = glm::translate(glm::dmat4(1.0), local_translation(skeleton, pose, j)) * glm::mat4_cast(pose.rotations[j]);
    const int parent = skeleton.parents[j];
    g[j] = parent < 0 ? local : g[size_t(parent)] * local;
  }
  return g;
}

void skin_positions(const Skeleton& skeleton, const Pose& pose, std::span<const glm::vec3> positions,
                    const SkinWeights& weights, std::span<glm::vec3> out) {
  assert(out.size() == positions.size());
  std::vector<glm::dmat4> m = global_transforms(skeleton, pose);
  for (uint32_t j = 0; j < skeleton.size(); ++j) m[j] = m[j] * glm::translate(glm::dmat4(1.0), -skeleton.rest_positions[j]);
  for (size_t v = 0; v < positions.size(); ++v) {
    const glm::dvec4 p(glm::dvec3(positions[v]), 1.0);
    glm::dvec3 s(0.0);
    for (int k = 0; k < 4; ++k) s += double(weights.weights[v][k]) * glm::dvec3(m[weights.joints[v][k]] * p);
    out[v] = glm::vec3(s);
  }
}

}  // namespace spherig::humanoid
