// The default character, fitted once per test process (humanoid_fixture.h), and its rig (shared
// by the runtime tests).
#pragma once

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/humanoid_fixture.h"
#include "spherig/character_fit.h"
#include "spherig/character_rig.h"
#include "spherig/contact.h"
#include "spherig/gltf_loader.h"
#include "spherig/sphere_rig.h"

namespace spherig::test {

struct RigFixture {
  Character character;
  CharacterFit fit;
  SphereRig rig;
  bool ok = false;
};

inline const RigFixture& humanoid_rig() {
  static const RigFixture f = [] {
    RigFixture out;
    FittedCharacter fitted = fit_file(humanoid_path());
    if (!fitted.ok) return out;
    out.character = std::move(fitted.character);
    out.fit = std::move(fitted.fit);
    auto binding = bind_spheres(out.character.bind_mesh, out.fit.body.set);
    EXPECT_TRUE(binding.ok()) << binding.error().message;
    if (!binding) return out;
    auto rig = make_sphere_rig(out.character, binding.value(), out.fit.sphere_joint, fitted.sphere_region,
                               out.fit.regions);
    EXPECT_TRUE(rig.ok()) << rig.error().message;
    if (!rig) return out;
    out.rig = std::move(rig).value();
    out.ok = true;
    return out;
  }();
  return f;
}

inline bool same_bits(const Sphere& a, const Sphere& b) { return std::memcmp(&a, &b, sizeof(Sphere)) == 0; }

// Contacts compared field by field, bit for bit (joint ids left out: callers' id spaces differ).
inline bool same_geometry(const Contact& a, const Contact& b) {
  return a.a == b.a && a.b == b.b && a.region_a == b.region_a && a.region_b == b.region_b && a.kind == b.kind &&
         std::memcmp(&a.depth, &b.depth, sizeof(float)) == 0 &&
         std::memcmp(&a.normal, &b.normal, sizeof(glm::vec3)) == 0 &&
         std::memcmp(&a.point, &b.point, sizeof(glm::vec3)) == 0;
}

}  // namespace spherig::test
