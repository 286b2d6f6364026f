// RigInstance, the tinygltf-free runtime path: driven by the pose sampler's matrices it gives
// the same spheres as CharacterRefit and the same contacts as SelfCollision, bit for bit, on
// every frame of every clip of the default character (skinning and world matrices, closed form
// and rigid); at the bind pose it gives the rest spheres; a frame allocates nothing; bad
// matrices and options are refused with a message; the skinned vertices are kept only when asked.
#include "spherig/rig_instance.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "rig_fixture.h"
#include "spherig/character_refit.h"
#include "spherig/pose_sampler.h"
#include "spherig/self_collision.h"
#include "spherig/skinning.h"
#include "support/allocation_counter.h"

namespace spherig {
namespace {

using test::frame_times;
using test::humanoid_rig;
using test::same_bits;

RigInstance make_instance(const SphereRig& rig, const RigOptions& options = {}) {
  auto r = RigInstance::create(rig, options);
  EXPECT_TRUE(r.ok()) << r.error().message;
  return std::move(r).value();
}

// The world matrix of each rig joint (skin slot) in `pose`.
void slot_worlds(const Character& c, const Pose& pose, std::vector<glm::mat4>& out) {
  out.resize(c.slots.size());
  for (size_t s = 0; s < c.slots.size(); ++s) out[s] = pose.world[c.slots[s].node];
}

void expect_same_refit(RefitMode refit_mode, RigRefit rig_mode, JointSpace space) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  CharacterRefitOptions ro;
  ro.mode = refit_mode;
  auto reference = CharacterRefit::create(f.character, f.fit, ro);
  ASSERT_TRUE(reference.ok()) << reference.error().message;
  RigOptions options;
  options.refit = rig_mode;
  options.space = space;
  RigInstance instance = make_instance(f.rig, options);
  Pose pose = make_pose(f.character);
  std::vector<glm::mat4> worlds;
  uint32_t frames = 0;
  for (const Clip& clip : f.character.clips) {
    reference.value().reset();
    instance.reset();
    for (float t : frame_times(clip, 30.0)) {
      sample_pose(f.character, &clip, t, TimeWrap::kClamp, pose);
      ASSERT_TRUE(reference.value().update(pose.skinning));
      slot_worlds(f.character, pose, worlds);
      const Status s = instance.update(space == JointSpace::kWorld ? std::span<const glm::mat4>(worlds)
                                                                   : std::span<const glm::mat4>(pose.skinning));
      ASSERT_TRUE(s.ok()) << s.message();
      const auto want = reference.value().spheres();
      ASSERT_EQ(instance.spheres().size(), want.size());
      for (size_t k = 0; k < want.size(); ++k)
        ASSERT_TRUE(same_bits(instance.spheres()[k], want[k])) << clip.name << " t=" << t << " sphere " << k;
      ++frames;
    }
  }
  EXPECT_GT(frames, 30u);
}

TEST(RigInstance, SkinningMatricesGiveCharacterRefitsSpheresBitForBit) {
  expect_same_refit(RefitMode::kClosed, RigRefit::kClosed, JointSpace::kSkinning);
}

TEST(RigInstance, WorldMatricesGiveCharacterRefitsSpheresBitForBit) {
  expect_same_refit(RefitMode::kClosed, RigRefit::kClosed, JointSpace::kWorld);
}

TEST(RigInstance, RigidModeGivesCharacterRefitsRigidSpheresBitForBit) {
  expect_same_refit(RefitMode::kRigid, RigRefit::kRigid, JointSpace::kSkinning);
}

// The rig's contact offsets applied (the default) against a SelfCollision calibrated on the
// rest spheres (direction offsets, as make_sphere_rig), and none against an uncalibrated one.
void expect_same_contacts(bool offsets) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<uint32_t> sphere_region;
  for (const FittedSphere& s : f.fit.body.set.spheres) sphere_region.push_back(s.region);
  auto reference = SelfCollision::create(f.character, f.fit.regions, f.fit.triangle_region, sphere_region,
                                         f.fit.sphere_joint);
  ASSERT_TRUE(reference.ok()) << reference.error().message;
  RigOptions options;
  options.offsets = offsets;
  RigInstance instance = make_instance(f.rig, options);
  if (offsets) {
    auto refit = CharacterRefit::create(f.character, f.fit, CharacterRefitOptions{});
    ASSERT_TRUE(refit.ok()) << refit.error().message;
    ASSERT_TRUE(refit.value().update(nullptr, 0.0f));
    auto calibrated = reference.value().calibrate(refit.value().spheres(), SurfaceOffset::kDirection,
                                                  refit.value().pose().skinning, refit.value().sphere_slots());
    ASSERT_TRUE(calibrated.ok()) << calibrated.error().message;
    ASSERT_EQ(calibrated.value(), f.rig.contact_offsets);
    EXPECT_EQ(f.rig.contact_offset_grid, kContactOffsetGrid);
    EXPECT_EQ(instance.collider().offset_grid(), kContactOffsetGrid);
    // The rig's joints are the refit's skin slots: the frames of both sides are the same matrices.
    EXPECT_TRUE(std::equal(f.rig.sphere_joints.begin(), f.rig.sphere_joints.end(),
                           refit.value().sphere_slots().begin(), refit.value().sphere_slots().end()));
    bool any = false;
    for (float o : f.rig.contact_offsets) any = any || o != 0.0f;
    EXPECT_TRUE(any) << "every offset is 0: the offsets tested nothing";
  }
  EXPECT_EQ(std::vector<float>(instance.collider().offsets().begin(), instance.collider().offsets().end()),
            std::vector<float>(reference.value().offsets().begin(), reference.value().offsets().end()));
  Pose pose = make_pose(f.character);
  uint64_t contacts = 0;
  for (const Clip& clip : f.character.clips)
    for (float t : frame_times(clip, 30.0)) {
      sample_pose(f.character, &clip, t, TimeWrap::kClamp, pose);
      ASSERT_TRUE(instance.update(pose.skinning));
      ASSERT_TRUE(reference.value().query_spheres(instance.spheres(), ContactMode::kDeepestPerRegionPair, pose.skinning));
      const auto want = reference.value().contacts();
      ASSERT_EQ(instance.contacts().size(), want.size()) << clip.name << " t=" << t;
      for (size_t i = 0; i < want.size(); ++i) {
        ASSERT_TRUE(test::same_geometry(instance.contacts()[i], want[i])) << clip.name << " t=" << t << " contact " << i;
        // Joint ids: the rig's joint (skin slot) of the sphere's skeleton node.
        EXPECT_EQ(f.character.slots[instance.contacts()[i].joint_a].node, want[i].joint_a);
      }
      ASSERT_EQ(instance.summary().size(), reference.value().summary().size());
      contacts += want.size();
    }
  EXPECT_GT(contacts, 0u) << "no clip frame has a contact: the comparison tested nothing";
}

TEST(RigInstance, ContactsEqualSelfCollisionsBitForBit) { expect_same_contacts(true); }

TEST(RigInstance, WithoutOffsetsContactsEqualUncalibratedSelfCollisionsBitForBit) { expect_same_contacts(false); }

TEST(RigInstance, BindPoseGivesTheRestSpheresToRounding) {
  // Identity matrices: LBS blends K copies of each bind position with weights that sum to 1
  // only to rounding, so the points (and spheres) move by a few ulps, never more.
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  RigInstance instance = make_instance(f.rig);
  ASSERT_TRUE(instance.update());
  const float tolerance = 1e-5f * f.rig.diagonal;
  for (uint32_t k = 0; k < f.rig.sphere_count(); ++k) {
    const Sphere& got = instance.spheres()[k];
    const Sphere& rest = f.rig.binding.rest[k];
    EXPECT_LE(glm::distance(got.center, rest.center), tolerance) << k;
    EXPECT_NEAR(got.radius, rest.radius, tolerance) << k;
  }
}

TEST(RigInstance, AFrameAllocatesNothing) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  for (RigRefit mode : {RigRefit::kClosed, RigRefit::kRigid}) {
    RigOptions options;
    options.refit = mode;
    options.space = JointSpace::kWorld;
    RigInstance instance = make_instance(f.rig, options);
    Pose pose = make_pose(f.character);
    std::vector<glm::mat4> worlds;
    const Clip& clip = f.character.clips.front();
    const std::vector<float> times = frame_times(clip, 30.0);
    for (float t : times) {
      sample_pose(f.character, &clip, t, TimeWrap::kLoop, pose);
      slot_worlds(f.character, pose, worlds);
      const uint64_t before = test::allocation_count();
      std::copy(worlds.begin(), worlds.end(), instance.joint_matrices().begin());
      const Status s = instance.update();
      const uint64_t after = test::allocation_count();
      ASSERT_TRUE(s.ok()) << s.message();
      ASSERT_EQ(after, before) << "t=" << t;
    }
  }
}

TEST(RigInstance, ACopyUpdatesLikeTheOriginalWithoutAllocating) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  RigInstance original = make_instance(f.rig);
  RigInstance copy(original);
  Pose pose = make_pose(f.character);
  uint64_t contacts = 0;
  for (const Clip& clip : f.character.clips)
    for (float t : frame_times(clip, 30.0)) {
      sample_pose(f.character, &clip, t, TimeWrap::kClamp, pose);
      ASSERT_TRUE(original.update(pose.skinning));
      const uint64_t before = test::allocation_count();
      const Status s = copy.update(pose.skinning);
      ASSERT_EQ(test::allocation_count(), before) << "t=" << t;
      ASSERT_TRUE(s.ok()) << s.message();
      for (size_t k = 0; k < original.spheres().size(); ++k)
        ASSERT_TRUE(same_bits(copy.spheres()[k], original.spheres()[k])) << "t=" << t << " sphere " << k;
      ASSERT_EQ(copy.contacts().size(), original.contacts().size()) << "t=" << t;
      for (size_t i = 0; i < original.contacts().size(); ++i)
        ASSERT_TRUE(test::same_geometry(copy.contacts()[i], original.contacts()[i])) << "t=" << t;
      contacts += copy.contacts().size();
    }
  EXPECT_GT(contacts, 0u);
}

TEST(RigInstance, ACandidateListKeptBetweenFramesGivesTheSameContactsWithoutAllocating) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  RigOptions options;
  options.coherence = 0.005f;
  RigInstance scratch = make_instance(f.rig), coherent = make_instance(f.rig, options);
  Pose pose = make_pose(f.character);
  uint64_t frames = 0, contacts = 0;
  for (const Clip& clip : f.character.clips) {
    scratch.reset();
    coherent.reset();
    for (float t : frame_times(clip, 30.0)) {
      sample_pose(f.character, &clip, t, TimeWrap::kClamp, pose);
      ASSERT_TRUE(scratch.update(pose.skinning));
      const uint64_t before = test::allocation_count();
      const Status s = coherent.update(pose.skinning);
      ASSERT_EQ(test::allocation_count(), before) << clip.name << " t=" << t;
      ASSERT_TRUE(s.ok()) << s.message();
      ASSERT_EQ(coherent.contacts().size(), scratch.contacts().size()) << clip.name << " t=" << t;
      for (size_t i = 0; i < scratch.contacts().size(); ++i)
        ASSERT_TRUE(test::same_geometry(coherent.contacts()[i], scratch.contacts()[i])) << clip.name << " t=" << t;
      ASSERT_EQ(coherent.summary().size(), scratch.summary().size()) << clip.name << " t=" << t;
      for (size_t i = 0; i < scratch.summary().size(); ++i)
        ASSERT_EQ(std::memcmp(&coherent.summary()[i], &scratch.summary()[i], sizeof(RegionPairContact)), 0);
      ++frames, contacts += scratch.contacts().size();
    }
  }
  EXPECT_GT(contacts, 0u) << "no contact: the comparison tested nothing";
  const uint64_t builds = coherent.collider().coherence_builds();
  EXPECT_GT(builds, 0u);
  EXPECT_LT(builds, frames / 2) << "the list was rebuilt on most frames: coherence kept nothing";
  EXPECT_EQ(scratch.collider().coherence_builds(), 0u);
}

TEST(RigInstance, InstancesOfOneRigAreIndependent) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  RigInstance a = make_instance(f.rig), b = make_instance(f.rig), c = make_instance(f.rig);
  Pose pose = make_pose(f.character);
  const Clip& clip = f.character.clips.front();
  sample_pose(f.character, &clip, clip.start + 0.5f * clip.duration, TimeWrap::kClamp, pose);
  ASSERT_TRUE(a.update(pose.skinning));
  ASSERT_TRUE(b.update());  // the bind pose between a's and c's frames
  ASSERT_TRUE(c.update(pose.skinning));
  RigInstance moved = std::move(a);
  for (uint32_t k = 0; k < f.rig.sphere_count(); ++k)
    EXPECT_TRUE(same_bits(moved.spheres()[k], c.spheres()[k])) << k;
}

// The skinned bound vertices are update()'s scratch unless kept; kept, they are skin_points'
// output on the same matrices, and keeping them changes no sphere.
TEST(RigInstance, KeepsTheSkinnedVerticesOnlyWhenAsked) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  RigOptions keep;
  keep.keep_skinned = true;
  RigInstance plain = make_instance(f.rig), kept = make_instance(f.rig, keep);
  Pose pose = make_pose(f.character);
  const Clip& clip = f.character.clips.front();
  sample_pose(f.character, &clip, clip.start + 0.5f * clip.duration, TimeWrap::kClamp, pose);
  ASSERT_TRUE(plain.update(pose.skinning));
  ASSERT_TRUE(kept.update(pose.skinning));
  EXPECT_TRUE(plain.skinned_vertices().empty());
  std::vector<glm::vec3> want(f.rig.vertex_count());
  skin_points(f.rig.bind_positions, f.rig.influences, f.rig.joints, f.rig.weights, pose.skinning, want);
  ASSERT_EQ(kept.skinned_vertices().size(), want.size());
  EXPECT_EQ(std::memcmp(kept.skinned_vertices().data(), want.data(), want.size() * sizeof(glm::vec3)), 0);
  for (uint32_t k = 0; k < f.rig.sphere_count(); ++k)
    EXPECT_TRUE(same_bits(plain.spheres()[k], kept.spheres()[k])) << k;
}

TEST(RigInstance, RejectsNonFiniteMatricesNamingTheSphere) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  for (RigRefit mode : {RigRefit::kClosed, RigRefit::kRigid}) {
    RigOptions options;
    options.refit = mode;
    options.query = false;
    RigInstance instance = make_instance(f.rig, options);
    instance.joint_matrices()[f.rig.sphere_joints[0]][3][1] = NAN;
    const Status s = instance.update();
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("spheres["), std::string::npos) << s.message();
    EXPECT_EQ(instance.status().message(), s.message());
  }
}

TEST(RigInstance, RejectsAWrongMatrixCount) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  RigInstance instance = make_instance(f.rig);
  const Status s = instance.update(std::vector<glm::mat4>(2));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("2 joint matrices for"), std::string::npos) << s.message();
}

TEST(RigInstance, RejectsBadOptions) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  RigOptions options;
  options.margin = -1.0f;
  auto r = RigInstance::create(f.rig, options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("margin"), std::string::npos);
  for (float coherence : {-0.01f, 1.5f, std::nanf(""), INFINITY}) {
    options = {};
    options.coherence = coherence;
    r = RigInstance::create(f.rig, options);
    ASSERT_FALSE(r.ok()) << coherence;
    EXPECT_NE(r.error().message.find("coherence"), std::string::npos) << r.error().message;
  }
  options = {};
  options.include = {"torso:no_such_region"};
  r = RigInstance::create(f.rig, options);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("no_such_region"), std::string::npos) << r.error().message;
  SphereRig broken = f.rig;
  broken.sphere_joints.pop_back();
  r = RigInstance::create(broken);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("per-sphere"), std::string::npos) << r.error().message;
}

TEST(RigInstance, MarginIsAFractionOfTheDiagonal) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  RigOptions options;
  options.margin = 0.01f;
  RigInstance wide = make_instance(f.rig, options), tight = make_instance(f.rig);
  ASSERT_TRUE(wide.update());
  ASSERT_TRUE(tight.update());
  EXPECT_GE(wide.counts().contacts_found, tight.counts().contacts_found);
  for (const Contact& c : wide.contacts()) EXPECT_GE(c.depth, -0.01f * f.rig.diagonal * (1.0f + 1e-6f));
}

}  // namespace
}  // namespace spherig
