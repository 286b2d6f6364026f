#include "spherig/sphere_refit.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "support/allocation_counter.h"
#include "lib/refit_fixture.h"

namespace spherig {
namespace {

// Every point i of sphere k within slack_i of it; returns the worst excess (model units).
double worst_excess(const SphereBinding& b, std::span<const glm::vec3> points, std::span<const Sphere> spheres) {
  double worst = -1e30;
  for (uint32_t k = 0; k < b.sphere_count(); ++k)
    for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i)
      worst = std::max(worst, glm::distance(glm::dvec3(spheres[k].center), glm::dvec3(points[i])) -
                                  double(spheres[k].radius) - double(b.point_slack[i]));
  return worst;
}

// Independent rebuild of the points from the mesh (evaluate_samples on the full frame).
std::vector<glm::vec3> mesh_points(const test::BoundCharacter& ch, const std::vector<glm::vec3>& full) {
  std::vector<glm::vec3> out(ch.set.contacts.size());
  evaluate_samples(full, ch.mesh.triangles, ch.set.contacts, out);
  return out;
}

struct Deformation {
  const char* name;
  float bend, stretch, noise;
};
constexpr Deformation kDeformations[] = {
    {"rigid", 0.0f, 1.0f, 0.0f},
    {"bend", 1.2f, 1.0f, 0.0f},
    {"stretch", 0.4f, 1.6f, 0.002f},
    {"strong noise", 0.8f, 0.7f, 0.03f},  // noise ~ 40 % of a blob's radius
};

TEST(SphereRefit, EveryPointInsideUnderRigidAndNonRigidDeformations) {
  const auto ch = test::bound_character(40, 20, 21);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  Random rng(4);
  for (const Deformation& d : kDeformations) {
    for (int frame = 0; frame < 30; ++frame) {
      const float t = float(frame) / 29.0f;
      const glm::mat4 body = test::rigid(test::random_unit(rng), float(6.0 * rng.uniform()),
                                         glm::vec3(float(rng.uniform()), 2.0f, -1.0f));
      const auto full = test::deform(ch, d.bend * t, 1.0f + (d.stretch - 1.0f) * t, d.noise, body, rng);
      ASSERT_TRUE(refit_spheres(b, test::gather(b, full), buffers.state(), out).ok());
      const auto points = mesh_points(ch, full);
      EXPECT_EQ(0, std::memcmp(points.data(), buffers.points.data(), points.size() * sizeof(glm::vec3)));
      // Exact (<= 0): radii are rounded up about the float centres.
      EXPECT_LE(worst_excess(b, points, out), 0.0) << d.name << " frame " << frame;
    }
  }
}

TEST(SphereRefit, ReducedBindingKeepsEveryBoundPointInsideUnderDeformations) {
  // The default binding keeps a few points per sphere; each of them (rebuilt here from the full
  // deformed mesh: the corners it names, by its weights) stays within its slack of its sphere.
  const auto ch = test::bound_character(40, 20, 21);
  const auto b = bind_spheres(ch.mesh, ch.set).value();
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  Random rng(4);
  for (const Deformation& d : kDeformations) {
    for (int frame = 0; frame < 30; ++frame) {
      const float t = float(frame) / 29.0f;
      const glm::mat4 body = test::rigid(test::random_unit(rng), float(6.0 * rng.uniform()),
                                         glm::vec3(float(rng.uniform()), 2.0f, -1.0f));
      const auto full = test::deform(ch, d.bend * t, 1.0f + (d.stretch - 1.0f) * t, d.noise, body, rng);
      ASSERT_TRUE(refit_spheres(b, test::gather(b, full), buffers.state(), out).ok());
      std::vector<glm::vec3> points(b.point_count());
      for (uint32_t i = 0; i < b.point_count(); ++i) {
        const glm::uvec3 s = b.point_slots[i];
        const glm::vec3 w = b.point_weights[i];
        points[i] = w.x * full[b.vertices[s.x]] + w.y * full[b.vertices[s.y]] + w.z * full[b.vertices[s.z]];
      }
      EXPECT_LE(worst_excess(b, points, out), 0.0) << d.name << " frame " << frame;
    }
  }
}

TEST(SphereRefit, RigidMotionMovesEverySphereWithTheBody) {
  // Every rule, incl. the gap spheres' tangent rule, follows a rigid motion of the surface.
  const auto ch = test::bound_character(24, 16, 22);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  Random rng(5);
  for (int frame = 0; frame < 10; ++frame) {
    const glm::mat4 m = test::rigid(test::random_unit(rng), float(6.0 * rng.uniform()), glm::vec3(1.0f, -2.0f, 0.5f));
    const auto full = test::deform(ch, 0.0f, 1.0f, 0.0f, m, rng);
    ASSERT_TRUE(refit_spheres(b, test::gather(b, full), buffers.state(), out).ok());
    for (uint32_t k = 0; k < b.sphere_count(); ++k) {
      const glm::vec3 want = glm::vec3(m * glm::vec4(b.rest[k].center, 1.0f));
      EXPECT_LT(glm::distance(out[k].center, want), 2e-5f) << k;
      EXPECT_NEAR(out[k].radius, b.rest[k].radius, 2e-5f) << k;
    }
  }
}

TEST(SphereRefit, DisplacedSpheresTurnWithTheBody) {
  // A trimmed sphere is not its rule's sphere of its points: its centre offset must turn with
  // the surface, not stay fixed in bind space.
  auto ch = test::bound_character(24, 16, 25);
  for (FittedSphere& s : ch.set.spheres)
    if (s.level != kGapLevel) {
      s.sphere.center += glm::vec3(0.03f, -0.02f, 0.05f);
      s.sphere.radius += 0.08f;  // still holds every point
    }
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  Random rng(8);
  for (int frame = 0; frame < 10; ++frame) {
    const glm::mat4 m = test::rigid(test::random_unit(rng), float(6.0 * rng.uniform()), glm::vec3(-1.0f, 0.5f, 2.0f));
    const auto full = test::deform(ch, 0.0f, 1.0f, 0.0f, m, rng);
    ASSERT_TRUE(refit_spheres(b, test::gather(b, full), buffers.state(), out).ok());
    for (uint32_t k = 0; k < b.sphere_count(); ++k) {
      const glm::vec3 want = glm::vec3(m * glm::vec4(b.rest[k].center, 1.0f));
      EXPECT_LT(glm::distance(out[k].center, want), 3e-5f) << k;
      EXPECT_NEAR(out[k].radius, b.rest[k].radius, 3e-5f) << k;
    }
  }
}

TEST(SphereRefit, WarmStartedMinBallEqualsColdMinBall) {
  const auto ch = test::bound_character(40, 30, 23, {1});  // all M2
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers warm(b);
  std::vector<Sphere> a(b.sphere_count()), c(b.sphere_count());
  Random rng(6);
  for (int frame = 0; frame < 20; ++frame) {
    const auto full = test::deform(ch, 0.05f * frame, 1.0f, 0.004f, glm::mat4(1.0f), rng);
    const auto skinned = test::gather(b, full);
    ASSERT_TRUE(refit_spheres(b, skinned, warm.state(), a).ok());
    RefitBuffers cold(b);
    ASSERT_TRUE(refit_spheres(b, skinned, cold.state(), c).ok());
    EXPECT_EQ(0, std::memcmp(a.data(), c.data(), a.size() * sizeof(Sphere))) << "frame " << frame;
    // And both equal min_ball of the frame's points (plus the bind offset, a rounding residue).
    for (uint32_t k = 0; k < b.sphere_count(); ++k) {
      const auto ball = min_ball(std::span(warm.points).subspan(b.first_point(k), b.point_count(k))).value();
      EXPECT_LT(glm::distance(ball.sphere.center, a[k].center), 1e-6f);
      EXPECT_NEAR(ball.sphere.radius, a[k].radius, 1e-6f);
    }
  }
}

TEST(SphereRefit, MeanRuleIsM1OfTheFramePoints) {
  const auto ch = test::bound_character(20, 12, 24, {0});
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  Random rng(7);
  const auto full = test::deform(ch, 0.9f, 1.3f, 0.01f, glm::mat4(1.0f), rng);
  ASSERT_TRUE(refit_spheres(b, test::gather(b, full), buffers.state(), out).ok());
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    const Sphere m1 = fit_m1(std::span(buffers.points).subspan(b.first_point(k), b.point_count(k)));
    EXPECT_LT(glm::distance(m1.center, out[k].center), 1e-6f);
    EXPECT_NEAR(m1.radius, out[k].radius, 1e-6f);
  }
}

TEST(SphereRefit, RigidBaselineIsTheTransformedRestSphere) {
  const auto ch = test::bound_character(8, 10, 25);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  Random rng(8);
  std::vector<glm::mat4> m(b.sphere_count());
  for (auto& t : m) t = test::rigid(test::random_unit(rng), float(6.0 * rng.uniform()), test::random_unit(rng));
  m[3] = m[3] * glm::mat4(glm::vec4(2, 0, 0, 0), glm::vec4(0, 0.5f, 0, 0), glm::vec4(0, 0, 1, 0), glm::vec4(0, 0, 0, 1));
  std::vector<Sphere> out(b.sphere_count());
  rigid_spheres(b, m, out);
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    const glm::vec4 c = m[k] * glm::vec4(b.rest[k].center, 1.0f);
    EXPECT_LT(glm::distance(out[k].center, glm::vec3(c)), 1e-6f);
    EXPECT_NEAR(out[k].radius, b.rest[k].radius * (k == 3 ? 2.0f : 1.0f), 1e-6f) << k;
  }
}

TEST(SphereRefit, PerFrameRefitAllocatesNothing) {
  const auto ch = test::bound_character(40, 20, 26);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  Random rng(9);
  std::vector<std::vector<glm::vec3>> frames;
  for (int f = 0; f < 5; ++f) frames.push_back(test::gather(b, test::deform(ch, 0.2f * f, 1.1f, 0.01f, glm::mat4(1.0f), rng)));
  std::vector<Sphere> rigid_out(b.sphere_count());
  std::vector<glm::mat4> transforms(b.sphere_count(), glm::mat4(1.0f));
  const uint64_t before = test::allocation_count();
  bool ok = true;
  for (const auto& skinned : frames) ok = ok && refit_spheres(b, skinned, buffers.state(), out).ok();
  const uint64_t mid = test::allocation_count();
  rigid_spheres(b, transforms, rigid_out);
  EXPECT_EQ(test::allocation_count(), mid);
  EXPECT_TRUE(ok);
  EXPECT_EQ(mid, before);
}

TEST(SphereRefit, SameInputSameBits) {
  const auto ch = test::bound_character(30, 20, 27);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  auto run = [&]() {
    RefitBuffers buffers(b);
    std::vector<Sphere> all;
    std::vector<Sphere> out(b.sphere_count());
    Random rng(10);
    for (int f = 0; f < 8; ++f) {
      const auto full = test::deform(ch, 0.1f * f, 1.2f, 0.02f, glm::mat4(1.0f), rng);
      EXPECT_TRUE(refit_spheres(b, test::gather(b, full), buffers.state(), out).ok());
      all.insert(all.end(), out.begin(), out.end());
    }
    return all;
  };
  const auto x = run(), y = run();
  EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.size() * sizeof(Sphere)));
}

TEST(SphereRefit, RejectsShortSpansAndNonFinitePositions) {
  const auto ch = test::bound_character(4, 6, 28);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  auto skinned = test::gather(b, ch.mesh.positions);
  EXPECT_FALSE(refit_spheres(b, std::span(skinned).first(skinned.size() - 1), buffers.state(), out).ok());
  EXPECT_FALSE(refit_spheres(b, skinned, buffers.state(), std::span(out).first(3)).ok());
  RefitState short_state = buffers.state();
  short_state.scratch = short_state.scratch.first(2);
  EXPECT_FALSE(refit_spheres(b, skinned, short_state, out).ok());
  skinned[b.point_slots[b.first_point(2)].x] = glm::vec3(NAN);
  const Status s = refit_spheres(b, skinned, buffers.state(), out);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("spheres[2]"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace spherig
