// Stress (issue 8): every joint of data/humanoid.glb driven through uniformly random rotations,
// far outside any natural limit, frame after frame. The closed-form refit keeps every frame
// finite with every defining point inside its sphere; the Ceres refinement (every 10th frame)
// stays within 1e-4 D; sphere self-collision is symmetric (the same contacts with the spheres
// in reverse order) and two runs give the same bits. Frame count: SPHERIG_STRESS_FRAMES (4000;
// 400 under the sanitizers, tests/CMakeLists.txt). Time per frame: tests/benchmarks/stress_benchmark.cpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/humanoid_fixture.h"
#include "skinning/refit_invariants.h"
#include "skinning/stress_poses.h"
#include "spherig/character_fit.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "spherig/self_collision.h"

#ifndef SPHERIG_STRESS_FRAMES
#define SPHERIG_STRESS_FRAMES 4000
#endif

namespace spherig {
namespace {

using Fitted = test::FittedCharacter;

using test::make_refit;

const Fitted& humanoid() { return test::fitted_humanoid(); }

// Contacts as (smaller, larger sphere id of `order`, depth bits), sorted: comparable across sphere orders.
std::vector<std::tuple<uint32_t, uint32_t, uint32_t>> contact_set(std::span<const Contact> contacts,
                                                                 std::span<const uint32_t> original) {
  std::vector<std::tuple<uint32_t, uint32_t, uint32_t>> out;
  for (const Contact& c : contacts) {
    uint32_t bits;
    std::memcpy(&bits, &c.depth, 4);
    out.emplace_back(std::min(original[c.a], original[c.b]), std::max(original[c.a], original[c.b]), bits);
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Stress, RandomJointRotationsKeepRefitAndCollisionInvariants) {
  const Fitted& f = humanoid();
  ASSERT_FALSE(f.fit.body.set.spheres.empty());
  const uint32_t n = uint32_t(f.sphere_region.size());
  const float diagonal = f.fit.body.diagonal;

  // Run A and run B (same seed, own objects); R sees the spheres in reverse order.
  std::vector<uint32_t> reversed(n), rev_region(n), rev_joint(n);
  for (uint32_t k = 0; k < n; ++k) {
    reversed[k] = n - 1 - k;
    rev_region[k] = f.sphere_region[n - 1 - k];
    rev_joint[k] = f.fit.sphere_joint[n - 1 - k];
  }
  auto make_collision = [&](std::span<const uint32_t> region, std::span<const uint32_t> joint) {
    auto s = SelfCollision::create(f.character, f.fit.regions, f.fit.triangle_region, region, joint);
    EXPECT_TRUE(s.ok()) << s.error().message;
    return std::move(s).value();
  };
  SelfCollision ca = make_collision(f.sphere_region, f.fit.sphere_joint);
  SelfCollision cb = make_collision(f.sphere_region, f.fit.sphere_joint);
  SelfCollision cr = make_collision(rev_region, rev_joint);
  CharacterRefit ra = make_refit(f, RefitMode::kClosed), rb = make_refit(f, RefitMode::kClosed);
  CharacterRefit ceres = make_refit(f, RefitMode::kCeres);
  test::StressPoses pa(f.character, 8), pb(f.character, 8);
  std::vector<Sphere> rev_spheres(n);
  std::vector<uint32_t> identity(n);
  for (uint32_t k = 0; k < n; ++k) identity[k] = k;

  double worst_closed = -INFINITY, worst_ceres = -INFINITY;
  uint32_t invalid = 0, asymmetric = 0, differing = 0, contact_frames = 0, ceres_frames = 0;
  for (uint32_t frame = 0; frame < SPHERIG_STRESS_FRAMES; ++frame) {
    const std::span<const glm::mat4> skin_a = pa.next(), skin_b = pb.next();
    ASSERT_TRUE(ra.update(skin_a).ok()) << "frame " << frame;
    ASSERT_TRUE(rb.update(skin_b).ok()) << "frame " << frame;
    for (const Sphere& s : ra.spheres()) invalid += !test::valid_sphere(s);
    worst_closed = std::max(worst_closed, test::worst_penetration(ra));
    differing += std::memcmp(ra.spheres().data(), rb.spheres().data(), ra.spheres().size_bytes()) != 0;

    ASSERT_TRUE(ca.query_spheres(ra.spheres()).ok());
    ASSERT_TRUE(cb.query_spheres(rb.spheres()).ok());
    for (uint32_t k = 0; k < n; ++k) rev_spheres[k] = ra.spheres()[n - 1 - k];
    ASSERT_TRUE(cr.query_spheres(rev_spheres).ok());
    contact_frames += !ca.contacts().empty();
    differing += ca.contacts().size() != cb.contacts().size() ||
                 std::memcmp(ca.contacts().data(), cb.contacts().data(), ca.contacts().size_bytes()) != 0;
    bool same = std::equal(ca.sphere_contact().begin(), ca.sphere_contact().end(), cr.sphere_contact().begin(),
                           cr.sphere_contact().end()) &&
                contact_set(ca.contacts(), identity) == contact_set(cr.contacts(), reversed) &&
                ca.summary().size() == cr.summary().size();
    for (size_t i = 0; same && i < ca.summary().size(); ++i)
      same = ca.summary()[i].region_a == cr.summary()[i].region_a && ca.summary()[i].region_b == cr.summary()[i].region_b &&
             ca.summary()[i].count == cr.summary()[i].count && ca.summary()[i].max_depth == cr.summary()[i].max_depth;
    asymmetric += !same;

    if (frame % 10 == 0) {
      ASSERT_TRUE(ceres.update(skin_a).ok()) << "frame " << frame;
      for (const Sphere& s : ceres.spheres()) invalid += !test::valid_sphere(s);
      worst_ceres = std::max(worst_ceres, test::worst_penetration(ceres));
      ++ceres_frames;
    }
  }
  RecordProperty("frames", SPHERIG_STRESS_FRAMES);
  std::printf("stress: %u frames (%u with sphere contacts), %u Ceres frames; worst penetration closed %.3g D, "
              "Ceres %.3g D\n",
              unsigned(SPHERIG_STRESS_FRAMES), contact_frames, ceres_frames, worst_closed / diagonal,
              worst_ceres / diagonal);
  EXPECT_EQ(invalid, 0u) << "spheres with NaN/Inf or a negative radius";
  EXPECT_LE(worst_closed / diagonal, 1e-7);
  EXPECT_LE(worst_ceres / diagonal, 1e-4);
  EXPECT_EQ(asymmetric, 0u) << "frames whose contacts change with the sphere order";
  EXPECT_EQ(differing, 0u) << "frames where two runs differ";
  EXPECT_GT(contact_frames, SPHERIG_STRESS_FRAMES / 2) << "random poses should make regions touch";
}

}  // namespace
}  // namespace spherig
