// Random poses for stress tests and benchmarks: every skeleton node gets a uniformly random
// rotation (Shoemake's method; far outside natural joint limits), translations and scales
// stay at rest. Deterministic for a seed (spherig::Random).
#pragma once

#include <cmath>
#include <span>

#include <glm/gtc/constants.hpp>

#include "spherig/character.h"
#include "spherig/pose_sampler.h"
#include "spherig/random.h"

namespace spherig::test {

class StressPoses {
 public:
  StressPoses(const Character& character, uint64_t seed)
      : character_(&character), pose_(make_pose(character)), random_(seed) {}

  // The skinning matrices (one per character slot) of the next random pose.
  std::span<const glm::mat4> next() {
    for (size_t i = 0; i < pose_.local.size(); ++i) {
      const double u1 = random_.uniform(), u2 = random_.uniform(), u3 = random_.uniform();
      const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1), tau = 2.0 * glm::pi<double>();
      pose_.local[i].rotation = glm::quat(float(b * std::cos(tau * u3)), float(a * std::sin(tau * u2)),
                                          float(a * std::cos(tau * u2)), float(b * std::sin(tau * u3)));
      pose_.local[i].rotation = glm::normalize(pose_.local[i].rotation);
      pose_.animated[i] = 1;
    }
    update_pose_matrices(*character_, pose_);
    return pose_.skinning;
  }

 private:
  const Character* character_;
  Pose pose_;
  Random random_;
};

}  // namespace spherig::test
