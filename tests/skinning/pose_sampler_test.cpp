// Clip sampling against hand-evaluated closed forms, and proof that sampling + skinning
// allocate nothing (a counting global operator new, allocation_counter.cpp).
#include "spherig/pose_sampler.h"

#include <cmath>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "support/scratch_dir.h"

#include "support/allocation_counter.h"
#include "skinning/gltf_builder.h"
#include "spherig/gltf_loader.h"
#include "spherig/skinning.h"

namespace spherig {
namespace {

namespace fs = std::filesystem;

Channel channel(ChannelPath path, Interpolation interpolation, std::vector<float> times,
                std::vector<float> values) {
  Channel c;
  c.path = path;
  c.interpolation = interpolation;
  c.times = std::move(times);
  c.values = std::move(values);
  return c;
}

TEST(SampleChannel, LinearRotationMidpointIsTheHalfAngleSlerp) {
  const float s = std::sqrt(0.5f);
  const Channel c = channel(ChannelPath::kRotation, Interpolation::kLinear, {0, 1}, {0, 0, 0, 1, 0, 0, s, s});
  float q[4];
  sample_channel(c, 0.5f, q);
  EXPECT_NEAR(q[0], 0.0f, 1e-6f);
  EXPECT_NEAR(q[2], std::sin(float(M_PI) / 8), 1e-6f);
  EXPECT_NEAR(q[3], std::cos(float(M_PI) / 8), 1e-6f);
  // A quarter of the way: 22.5 degrees, i.e. half-angle 11.25 (slerp, not nlerp).
  sample_channel(c, 0.25f, q);
  EXPECT_NEAR(q[2], std::sin(float(M_PI) / 16), 1e-6f);
}

TEST(SampleChannel, LinearRotationTakesTheShortestPath) {
  const float s = std::sqrt(0.5f);
  // The second key is the same 90 degree rotation written as -q.
  const Channel c = channel(ChannelPath::kRotation, Interpolation::kLinear, {0, 1}, {0, 0, 0, 1, 0, 0, -s, -s});
  float q[4];
  sample_channel(c, 0.5f, q);
  EXPECT_NEAR(std::fabs(q[2]), std::sin(float(M_PI) / 8), 1e-6f);
  EXPECT_NEAR(std::fabs(q[3]), std::cos(float(M_PI) / 8), 1e-6f);
}

TEST(SampleChannel, StepHoldsTheEarlierKey) {
  const Channel c = channel(ChannelPath::kTranslation, Interpolation::kStep, {0, 1, 2},
                            {0, 0, 0, 10, 0, 0, 20, 0, 0});
  float v[3];
  sample_channel(c, 0.99f, v);
  EXPECT_EQ(v[0], 0.0f);
  sample_channel(c, 1.0f, v);
  EXPECT_EQ(v[0], 10.0f);
  sample_channel(c, 1.5f, v);
  EXPECT_EQ(v[0], 10.0f);
  sample_channel(c, 7.0f, v);
  EXPECT_EQ(v[0], 20.0f);
}

TEST(SampleChannel, LinearTranslationAndClampOutsideTheKeys) {
  const Channel c = channel(ChannelPath::kTranslation, Interpolation::kLinear, {1, 3}, {0, 0, 0, 4, 2, -2});
  float v[3];
  sample_channel(c, 2.5f, v);
  EXPECT_FLOAT_EQ(v[0], 3.0f);
  EXPECT_FLOAT_EQ(v[1], 1.5f);
  EXPECT_FLOAT_EQ(v[2], -1.5f);
  sample_channel(c, -5.0f, v);
  EXPECT_EQ(v[0], 0.0f);
  sample_channel(c, 9.0f, v);
  EXPECT_EQ(v[0], 4.0f);
}

TEST(SampleChannel, CubicSplineMatchesTheHandEvaluatedHermite) {
  // Keys at t = 1 and 3 (interval 2): value 1 with out-tangent 2, value 4 with in-tangent -1.
  // Layout per key: in-tangent, value, out-tangent.
  const Channel c = channel(ChannelPath::kTranslation, Interpolation::kCubicSpline, {1, 3},
                            {9, 9, 9, 1, 0, 0, 2, 0, 0, -1, 0, 0, 4, 0, 0, 9, 9, 9});
  float v[3];
  // u = 0.5: h00 = 0.5, h10 = 0.125, h01 = 0.5, h11 = -0.125;
  // p = 0.5*1 + 0.125*2*2 + 0.5*4 - 0.125*2*(-1) = 3.25.
  sample_channel(c, 2.0f, v);
  EXPECT_FLOAT_EQ(v[0], 3.25f);
  // u = 0.25: h00 = 27/32, h10 = 9/64, h01 = 5/32, h11 = -3/64;
  // p = 27/32 + 9/64*4 + 5/32*4 - 3/64*2*(-1) = 0.84375 + 0.5625 + 0.625 + 0.09375 = 2.125.
  sample_channel(c, 1.5f, v);
  EXPECT_FLOAT_EQ(v[0], 2.125f);
  sample_channel(c, 3.0f, v);
  EXPECT_EQ(v[0], 4.0f);
}

TEST(ClipTime, ClampsAndLoopsOnTheClipsOwnAxis) {
  Clip clip;
  clip.start = 1.0f;
  clip.duration = 2.0f;
  EXPECT_EQ(clip_time(clip, 0.0f, TimeWrap::kClamp), 1.0f);
  EXPECT_EQ(clip_time(clip, 10.0f, TimeWrap::kClamp), 3.0f);
  EXPECT_EQ(clip_time(clip, 2.5f, TimeWrap::kClamp), 2.5f);
  EXPECT_FLOAT_EQ(clip_time(clip, 4.0f, TimeWrap::kLoop), 2.0f);
  EXPECT_FLOAT_EQ(clip_time(clip, 0.0f, TimeWrap::kLoop), 2.0f);
  EXPECT_FLOAT_EQ(clip_time(clip, 2.5f, TimeWrap::kLoop), 2.5f);
  EXPECT_EQ(clip_time(clip, NAN, TimeWrap::kLoop), 1.0f);
}

// Two-node chain: node 0 at the origin, node 1 at y = 1 below it.
Character chain() {
  Character c;
  SkeletonNode a, b;
  a.name = "a";
  b.name = "b";
  b.parent = 0;
  b.rest.translation = glm::vec3(0, 1, 0);
  b.rest_matrix = compose(b.rest);
  c.skeleton.nodes = {a, b};
  SkinSlot s0, s1;
  s1.node = 1;
  s1.inverse_bind = compose(Transform{glm::vec3(0, -1, 0), glm::quat(1, 0, 0, 0), glm::vec3(1)});
  c.slots = {s0, s1};
  return c;
}

TEST(SamplePose, NodesWithoutChannelsKeepTheirRestTransform) {
  Character c = chain();
  Clip clip;
  const float s = std::sqrt(0.5f);
  Channel rot = channel(ChannelPath::kRotation, Interpolation::kLinear, {0, 1}, {0, 0, 0, 1, 0, 0, s, s});
  rot.node = 0;
  clip.channels = {rot};
  clip.duration = 1.0f;
  Pose pose = make_pose(c);
  EXPECT_EQ(pose.skinning[1], glm::mat4(1.0f));
  sample_pose(c, &clip, 1.0f, TimeWrap::kClamp, pose);
  // Node 1 keeps translation (0, 1, 0) in its parent's (rotated) frame: world origin (-1, 0, 0).
  EXPECT_NEAR(pose.world[1][3].x, -1.0f, 1e-6f);
  EXPECT_NEAR(pose.world[1][3].y, 0.0f, 1e-6f);
  EXPECT_EQ(pose.local[1].translation, glm::vec3(0, 1, 0));
}

TEST(Allocation, SamplingAndSkinningAllocateNothing) {
  Character c;
  const fs::path cesium = fs::path(SPHERIG_SHARED_DATA_DIR) / "CesiumMan/CesiumMan.glb";
  if (fs::exists(cesium)) {
    auto r = load_character(cesium.string());
    ASSERT_TRUE(r.ok()) << r.error().message;
    c = std::move(r.value());
  } else {
    const fs::path dir = test::scratch_dir("allocation");
    auto r = load_character(test::two_joint_rig().write_gltf(dir / "rig.gltf"));
    ASSERT_TRUE(r.ok()) << r.error().message;
    c = std::move(r.value());
  }
  ASSERT_FALSE(c.clips.empty());
  Pose pose = make_pose(c);
  std::vector<glm::vec3> out(c.vertex_count());
  std::vector<uint32_t> subset = {0, c.vertex_count() - 1, 0};
  std::vector<glm::vec3> subset_out(subset.size());
  const uint64_t before = test::allocation_count();
  for (int frame = 0; frame < 30; ++frame) {
    sample_pose(c, &c.clips[0], float(frame) / 30.0f, TimeWrap::kLoop, pose);
    skin_positions(c, pose.skinning, out);
    skin_positions(c, pose.skinning, subset, subset_out);
  }
  EXPECT_EQ(test::allocation_count() - before, 0u);
  // The counter works: a vector allocates.
  std::vector<int>* v = new std::vector<int>(3);
  delete v;
  EXPECT_GE(test::allocation_count() - before, 2u);
}

}  // namespace
}  // namespace spherig
