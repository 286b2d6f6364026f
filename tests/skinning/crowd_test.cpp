// CrowdUpdater: many characters updated in parallel give exactly the bits of updating them one
// by one, for 1 and 2 threads, also when the update's tasks write the matrices (prepare) and
// when the crowd mixes every refit mode, joint space and contact mode (whose contacts must
// equal an untruncated query's); a failing character is reported by its index while the
// others are still updated; a crowd frame allocates nothing.
#include "spherig/crowd.h"

#include <atomic>
#include <cmath>
#include <cstring>
#include <vector>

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

// The matrices pose_crowd writes, per frame and character, for prepare functions (which run
// concurrently, so cannot share one Pose); world matrices for kWorld instances.
using CrowdFrames = std::vector<std::vector<std::vector<glm::mat4>>>;
CrowdFrames crowd_frames(const test::RigFixture& f, std::span<const RigInstance> crowd, uint32_t frames) {
  Pose pose = make_pose(f.character);
  CrowdFrames out(frames, std::vector<std::vector<glm::mat4>>(crowd.size()));
  for (uint32_t frame = 0; frame < frames; ++frame)
    for (uint32_t i = 0; i < crowd.size(); ++i) {
      const Clip& clip = f.character.clips[i % f.character.clips.size()];
      const float t = clip.start + std::fmod(0.137f * float(i) + float(frame) / 30.0f, std::max(clip.duration, 1e-3f));
      sample_pose(f.character, &clip, t, TimeWrap::kLoop, pose);
      if (crowd[i].options().space == JointSpace::kSkinning) {
        out[frame][i] = pose.skinning;
      } else {
        for (const SkinSlot& slot : f.character.slots) out[frame][i].push_back(pose.world[slot.node]);
      }
    }
  return out;
}

std::vector<RigInstance> make_crowd(const SphereRig& rig, std::span<const RigOptions> options = {}) {
  std::vector<RigInstance> crowd;
  for (uint32_t i = 0; i < kCharacters; ++i) {
    auto one = RigInstance::create(rig, options.empty() ? RigOptions{} : options[i % options.size()]);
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

TEST(CrowdUpdater, MatricesWrittenByTheUpdatesTasksGiveTheSequentialBits) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<RigInstance> sequential = make_crowd(f.rig), one = make_crowd(f.rig), two = make_crowd(f.rig);
  const CrowdFrames frames = crowd_frames(f, sequential, 8);
  CrowdUpdater pool1(1), pool2(2);
  for (uint32_t frame = 0; frame < frames.size(); ++frame) {
    for (uint32_t i = 0; i < kCharacters; ++i) ASSERT_TRUE(sequential[i].update(frames[frame][i]));
    for (const auto& run : {std::pair{&pool1, &one}, std::pair{&pool2, &two}}) {
      std::vector<RigInstance>* crowd = run.second;
      std::vector<std::atomic<uint32_t>> calls(kCharacters);
      const Status s = run.first->update(*crowd, [&](size_t i, RigInstance& r) {
        EXPECT_EQ(&r, &(*crowd)[i]);
        ++calls[i];
        std::copy(frames[frame][i].begin(), frames[frame][i].end(), r.joint_matrices().begin());
      });
      ASSERT_TRUE(s.ok()) << s.message();
      for (uint32_t i = 0; i < kCharacters; ++i) EXPECT_EQ(calls[i].load(), 1u) << i;
      expect_same(sequential, *crowd);
    }
  }
}

// Each instance's contact buffer is sized for its mode (RigInstance::create): the mode's
// contacts must equal those of the same query on a copy of its collider with room for every
// contact, and nothing may be truncated.
TEST(CrowdUpdater, ACrowdOfEveryModeGivesTheSequentialBitsAndUntruncatedContacts) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<RigOptions> options;
  for (RigRefit refit : {RigRefit::kClosed, RigRefit::kRigid})
    for (JointSpace space : {JointSpace::kSkinning, JointSpace::kWorld})
      for (ContactMode mode : {ContactMode::kDeepestPerRegionPair, ContactMode::kAll, ContactMode::kAny}) {
        RigOptions o;
        o.refit = refit;
        o.space = space;
        o.contacts = mode;
        o.margin = mode == ContactMode::kAll ? 0.01f : 0.0f;
        o.keep_skinned = mode == ContactMode::kAny;
        options.push_back(o);
      }
  std::vector<RigInstance> sequential = make_crowd(f.rig, options), two = make_crowd(f.rig, options);
  const CrowdFrames frames = crowd_frames(f, sequential, 6);
  CrowdUpdater pool(2);
  std::vector<Contact> all;
  std::vector<RegionPairContact> summary;
  uint64_t contacts = 0;
  for (uint32_t frame = 0; frame < frames.size(); ++frame) {
    for (uint32_t i = 0; i < kCharacters; ++i) ASSERT_TRUE(sequential[i].update(frames[frame][i]));
    const Status s = pool.update(two, [&](size_t i, RigInstance& r) {
      std::copy(frames[frame][i].begin(), frames[frame][i].end(), r.joint_matrices().begin());
    });
    ASSERT_TRUE(s.ok()) << s.message();
    expect_same(sequential, two);
    for (size_t i = 0; i < two.size(); ++i) {
      const RigInstance& r = two[i];
      ASSERT_FALSE(r.counts().truncated());
      SphereCollider reference = r.collider();
      // The frames of the direction offsets: this frame's skinning matrices.
      std::vector<glm::mat4> skinning(frames[frame][i].begin(), frames[frame][i].end());
      if (r.options().space == JointSpace::kWorld)
        for (size_t j = 0; j < skinning.size(); ++j) skinning[j] = skinning[j] * f.rig.inverse_binds[j];
      all.resize(reference.contact_bound());
      summary.resize(reference.region_pair_bound());
      ContactQuery query;
      query.mode = r.options().contacts;
      query.margin = r.options().margin * f.rig.diagonal;
      query.frames = skinning;
      auto want = reference.collide_self(r.spheres(), query, all, summary);
      ASSERT_TRUE(want.ok()) << want.error().message;
      ASSERT_EQ(r.contacts().size(), want.value().contacts);
      for (size_t c = 0; c < r.contacts().size(); ++c) ASSERT_TRUE(test::same_geometry(r.contacts()[c], all[c])) << c;
      ASSERT_EQ(r.summary().size(), want.value().region_pairs);
      contacts += r.contacts().size();
    }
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
  const CrowdFrames frames = crowd_frames(f, crowd, 4);
  for (const auto& matrices : frames) {
    const uint64_t before = test::allocation_count();
    const Status s = pool.update(crowd, [&](size_t i, RigInstance& r) {
      std::copy(matrices[i].begin(), matrices[i].end(), r.joint_matrices().begin());
    });
    const uint64_t after = test::allocation_count();
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(after, before);
  }
}

}  // namespace
}  // namespace spherig
