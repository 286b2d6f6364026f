// Region trees and sphere layouts shared by the collision tests and benchmark.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/geometric.hpp>

#include "spherig/random.h"
#include "spherig/sphere.h"

namespace spherig::test {

// A humanoid region tree, as skinning/regions.h produces it.
enum HumanoidRegion : uint32_t {
  kTorso, kHead, kLeftUpperArm, kLeftForearm, kLeftHand, kRightUpperArm, kRightForearm, kRightHand,
  kLeftThigh, kLeftShin, kLeftFoot, kRightThigh, kRightShin, kRightFoot, kHumanoidRegions
};
inline const std::array<int32_t, kHumanoidRegions> kHumanoidParents = {
    -1, kTorso, kTorso, kLeftUpperArm, kLeftForearm, kTorso, kRightUpperArm, kRightForearm,
    kTorso, kLeftThigh, kLeftShin, kTorso, kRightThigh, kRightShin};

// Spheres with their region and joint ids.
struct SphereLayout {
  std::vector<Sphere> spheres;
  std::vector<uint32_t> regions, joints;
};

// `n` spheres along the 14 limb segments of a 1.8-unit T-posed humanoid (one segment per
// humanoid region, round robin), jittered, radii 0.03–0.09; joint = 2 × region + (far half).
inline SphereLayout body_layout(uint32_t n, uint64_t seed) {
  struct Segment { glm::vec3 p0, p1; float radius; };
  const std::array<Segment, kHumanoidRegions> seg = {{
      {{0, 0.95f, 0}, {0, 1.45f, 0}, 0.09f},      {{0, 1.5f, 0}, {0, 1.75f, 0}, 0.08f},
      {{0.2f, 1.42f, 0}, {0.5f, 1.42f, 0}, 0.05f}, {{0.5f, 1.42f, 0}, {0.75f, 1.42f, 0}, 0.04f},
      {{0.75f, 1.42f, 0}, {0.9f, 1.42f, 0}, 0.03f}, {{-0.2f, 1.42f, 0}, {-0.5f, 1.42f, 0}, 0.05f},
      {{-0.5f, 1.42f, 0}, {-0.75f, 1.42f, 0}, 0.04f}, {{-0.75f, 1.42f, 0}, {-0.9f, 1.42f, 0}, 0.03f},
      {{0.1f, 0.95f, 0}, {0.12f, 0.5f, 0}, 0.07f}, {{0.12f, 0.5f, 0}, {0.13f, 0.08f, 0}, 0.05f},
      {{0.13f, 0.05f, 0}, {0.13f, 0.03f, 0.2f}, 0.04f}, {{-0.1f, 0.95f, 0}, {-0.12f, 0.5f, 0}, 0.07f},
      {{-0.12f, 0.5f, 0}, {-0.13f, 0.08f, 0}, 0.05f}, {{-0.13f, 0.05f, 0}, {-0.13f, 0.03f, 0.2f}, 0.04f},
  }};
  Random rng(seed);
  SphereLayout l;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t r = i % kHumanoidRegions;
    const float t = float(rng.uniform());
    const glm::vec3 jitter{rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5};
    l.spheres.push_back({seg[r].p0 + t * (seg[r].p1 - seg[r].p0) + 0.3f * seg[r].radius * jitter,
                         seg[r].radius * float(0.6 + 0.6 * rng.uniform())});
    l.regions.push_back(r);
    l.joints.push_back(2 * r + (t > 0.5f ? 1 : 0));
  }
  return l;
}

}  // namespace spherig::test
