// CrowdUpdater: many characters updated in parallel give exactly the bits of updating them one
// by one, for 1 and 2 threads; a failing character is reported by its index while the others
// are still updated; a crowd frame allocates nothing.
#include "spherig/crowd.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "rig_fixture.h"
#include "spherig/pose_sampler.h"
#include "support/allocation_counter.h"

namespace spherig {
namespace {

using test::humanoid_rig;

constexpr uint32_t kCharacters = 24;

// kCharacters instances, character i posed at its own phase of clip i % clips at frame `frame`.
void pose_crowd(const test::RigFixture& f, uint32_t frame, Pose& pose, std::span<RigInstance> crowd) {
  for (uint32_t i = 0; i < crowd.size(); ++i) {
    const Clip& clip = f.character.clips[i % f.character.clips.size()];
    const float t = clip.start + std::fmod(0.137f * float(i) + float(frame) / 30.0f, std::max(clip.duration, 1e-3f));
    sample_pose(f.character, &clip, t, TimeWrap::kLoop, pose);
    std::copy(pose.skinning.begin(), pose.skinning.end(), crowd[i].joint_matrices().begin());
  }
}

std::vector<RigInstance> make_crowd(const SphereRig& rig) {
  std::vector<RigInstance> crowd;
  for (uint32_t i = 0; i < kCharacters; ++i) {
    auto one = RigInstance::create(rig);
    EXPECT_TRUE(one.ok()) << one.error().message;
    crowd.push_back(std::move(one).value());
  }
  return crowd;
}

void expect_same(std::span<const RigInstance> a, std::span<const RigInstance> b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].spheres().size(), b[i].spheres().size());
    ASSERT_EQ(std::memcmp(a[i].spheres().data(), b[i].spheres().data(), a[i].spheres().size_bytes()), 0) << i;
    ASSERT_EQ(a[i].contacts().size(), b[i].contacts().size()) << i;
    for (size_t c = 0; c < a[i].contacts().size(); ++c)
      ASSERT_TRUE(test::same_geometry(a[i].contacts()[c], b[i].contacts()[c])) << i << " contact " << c;
  }
}

TEST(CrowdUpdater, OneAndTwoThreadsGiveTheSequentialBits) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<RigInstance> sequential = make_crowd(f.rig), one = make_crowd(f.rig), two = make_crowd(f.rig);
  CrowdUpdater pool1(1), pool2(2);
  EXPECT_EQ(pool1.threads(), 1u);
  EXPECT_EQ(pool2.threads(), 2u);
  Pose pose = make_pose(f.character);
  uint32_t contacts = 0;
  for (uint32_t frame = 0; frame < 12; ++frame) {
    pose_crowd(f, frame, pose, sequential);
    pose_crowd(f, frame, pose, one);
    pose_crowd(f, frame, pose, two);
    for (RigInstance& r : sequential) ASSERT_TRUE(r.update());
    ASSERT_TRUE(pool1.update(one));
    ASSERT_TRUE(pool2.update(two));
    expect_same(sequential, one);
    expect_same(sequential, two);
    for (const RigInstance& r : sequential) contacts += uint32_t(r.contacts().size());
  }
  EXPECT_GT(contacts, 0u);
}

TEST(CrowdUpdater, ReportsTheLowestFailingCharacterAndUpdatesTheRest) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<RigInstance> crowd = make_crowd(f.rig);
  Pose pose = make_pose(f.character);
  pose_crowd(f, 0, pose, crowd);
  crowd[17].joint_matrices()[0][3][0] = NAN;
  crowd[9].joint_matrices()[0][3][0] = INFINITY;
  CrowdUpdater pool(2);
  const Status s = pool.update(crowd);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().rfind("characters[9]: ", 0), 0u) << s.message();
  for (uint32_t i = 0; i < kCharacters; ++i) EXPECT_EQ(crowd[i].status().ok(), i != 9 && i != 17) << i;
}

TEST(CrowdUpdater, EmptyCrowdIsANoOp) {
  CrowdUpdater pool(2);
  EXPECT_TRUE(pool.update({}).ok());
}

TEST(CrowdUpdater, AFrameAllocatesNothing) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<RigInstance> crowd = make_crowd(f.rig);
  CrowdUpdater pool(2);
  Pose pose = make_pose(f.character);
  for (uint32_t frame = 0; frame < 8; ++frame) {
    pose_crowd(f, frame, pose, crowd);
    const uint64_t before = test::allocation_count();
    const Status s = pool.update(crowd);
    const uint64_t after = test::allocation_count();
    ASSERT_TRUE(s.ok()) << s.message();
    // The first frame may start the arena's worker threads.
    if (frame > 0) {
      EXPECT_EQ(after, before) << "frame " << frame;
    }
  }
}

}  // namespace
}  // namespace spherig
