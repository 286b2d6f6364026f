// BVH reading and retargeting: a hand-written file parses to the listed joints and values and
// its rotations land on a skeleton with non-axis-aligned rest frames as BVH means them (checked
// against world directions); MakeHuman's tpose.bvh and benchmark.bvh load as one-frame clips on
// the imported character, and tpose straightens the arms to horizontal. Bad files name the line.
#include "spherig/bvh_reader.h"

#include <cmath>
#include <fstream>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "skinning/makehuman_data.h"
#include "spherig/makehuman_import.h"
#include "spherig/pose_sampler.h"
#include "support/scratch_dir.h"

namespace spherig {
namespace {

std::string write(const std::string& name, const std::string& text) {
  const std::string path = (test::scratch_dir("bvh") / name).string();
  std::ofstream(path) << text;
  return path;
}

const char* kTwoJoints =
    "HIERARCHY\nROOT hips\n{\n  OFFSET 0 1 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT arm\n  {\n    OFFSET 1 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
    "    End Site\n    {\n      OFFSET 1 0 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.5\n"
    "0 1 0 0 0 0 0 0 0\n0 1 0 0 0 0 90 0 0\n";

TEST(BvhReader, ParsesJointsChannelsAndFrames) {
  auto b = read_bvh(write("two.bvh", kTwoJoints));
  ASSERT_TRUE(b.ok()) << b.error().message;
  const BvhFile& f = b.value();
  ASSERT_EQ(f.joints.size(), 3u);  // hips, arm, end site
  EXPECT_EQ(f.joints[1].name, "arm");
  EXPECT_EQ(f.joints[1].parent, 0);
  EXPECT_EQ(f.joints[2].name, "");
  EXPECT_EQ(f.joints[1].first_channel, 6u);
  EXPECT_EQ(f.channel_count, 9u);
  EXPECT_EQ(f.frame_count, 2u);
  EXPECT_FLOAT_EQ(f.frame_time, 0.5f);
  EXPECT_FLOAT_EQ(f.values[9 + 6], 90.0f);
}

// A character "hips" -> "arm" whose arm rest frame is rotated 90° about Y (its local +Z points
// along world +X): a BVH Zrotation of 90° (world axes) must still swing the arm's tip from +X
// to +Y in model space.
Character two_bone_character() {
  Character c;
  c.bind_mesh.positions = {{0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
  c.bind_mesh.triangles = {{0, 1, 2}};
  SkeletonNode hips;
  hips.name = "hips";
  hips.rest.translation = {0, 1, 0};
  SkeletonNode arm;
  arm.name = "arm";
  arm.parent = 0;
  arm.rest.translation = {1, 0, 0};
  arm.rest.rotation = glm::angleAxis(glm::radians(90.0f), glm::vec3(0, 1, 0));
  for (SkeletonNode* n : {&hips, &arm}) n->rest_matrix = compose(n->rest);
  c.skeleton.nodes = {hips, arm};
  return c;
}

TEST(BvhReader, RotationsActInTheFileAxesWhateverTheRestFrames) {
  auto b = read_bvh(write("two.bvh", kTwoJoints));
  ASSERT_TRUE(b.ok());
  const Character c = two_bone_character();
  uint32_t matched = 0;
  auto clip = bvh_clip(b.value(), c, "swing", &matched);
  ASSERT_TRUE(clip.ok()) << clip.error().message;
  EXPECT_EQ(matched, 2u);
  EXPECT_FLOAT_EQ(clip.value().duration, 0.5f);
  Pose pose = make_pose(c);
  sample_pose(c, &clip.value(), 0.5f, TimeWrap::kClamp, pose);
  // The arm's rest direction to its tip is world +X, i.e. local +Z under its 90° Y rotation.
  const glm::vec3 tip = glm::vec3(pose.world[1] * glm::vec4(0, 0, 1, 1));
  EXPECT_NEAR(tip.x, 1.0f, 1e-5f);
  EXPECT_NEAR(tip.y, 2.0f, 1e-5f);
  EXPECT_NEAR(tip.z, 0.0f, 1e-5f);
  sample_pose(c, &clip.value(), 0.0f, TimeWrap::kClamp, pose);
  const glm::vec3 rest_tip = glm::vec3(pose.world[1] * glm::vec4(0, 0, 1, 1));
  EXPECT_NEAR(rest_tip.x, 2.0f, 1e-5f);
  EXPECT_NEAR(rest_tip.y, 1.0f, 1e-5f);
}

TEST(BvhReader, BadFilesNameTheLine) {
  auto r1 = read_bvh(write("channel.bvh", "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Wrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\n0\n"));
  ASSERT_FALSE(r1.ok());
  EXPECT_NE(r1.error().message.find(":5:"), std::string::npos) << r1.error().message;
  auto r2 = read_bvh(write("count.bvh", "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 2\nFrame Time: 1\n0\n"));
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find("expected 2 frames"), std::string::npos) << r2.error().message;
  auto r3 = read_bvh(write("open.bvh", "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\nMOTION\n"));
  ASSERT_FALSE(r3.ok());
  auto r4 = read_bvh(write("nan.bvh", "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\nMOTION\nFrames: 1\nFrame Time: 1\nnan\n"));
  ASSERT_FALSE(r4.ok());
  EXPECT_NE(r4.error().message.find(":10:"), std::string::npos) << r4.error().message;
  EXPECT_FALSE(read_bvh(write("empty.bvh", "")).ok());
}

// Every prefix of a valid file is either read or refused; none crashes (run under ASan in CI).
TEST(BvhReader, EveryTruncationIsReadOrRefused) {
  const std::string text = kTwoJoints;
  const Character c = two_bone_character();
  for (size_t n = 0; n < text.size(); ++n) {
    auto b = read_bvh(write("cut.bvh", text.substr(0, n)));
    if (b.ok()) (void)bvh_clip(b.value(), c, "cut");
  }
}

TEST(BvhReader, MakeHumanPosesLoadAsOneFrameClips) {
  if (!test::have_makehuman()) GTEST_SKIP() << "MakeHuman files absent in " << test::makehuman_dir();
  const std::string d = test::makehuman_dir();
  auto c = import_makehuman(d + "/base.obj", d + "/default.mhskel", d + "/default_weights.mhw");
  ASSERT_TRUE(c.ok()) << c.error().message;
  const Character& ch = c.value();
  for (const char* name : {"tpose", "benchmark"}) {
    auto b = read_bvh(d + "/" + name + ".bvh");
    ASSERT_TRUE(b.ok()) << b.error().message;
    EXPECT_EQ(b.value().frame_count, 1u);
    uint32_t matched = 0;
    auto clip = bvh_clip(b.value(), ch, name, &matched);
    ASSERT_TRUE(clip.ok()) << clip.error().message;
    EXPECT_EQ(matched, 163u) << name;  // every default.mhskel bone (README: 163 named as there)
    EXPECT_EQ(clip.value().duration, 0.0f);
    EXPECT_FALSE(clip.value().channels.empty());
  }
  // tpose: both arms, upper and lower, horizontal (the rest pose has them ~50° down).
  auto b = read_bvh(d + "/tpose.bvh");
  ASSERT_TRUE(b.ok());
  auto clip = bvh_clip(b.value(), ch, "tpose");
  ASSERT_TRUE(clip.ok());
  auto node = [&](const std::string& n) {
    for (size_t k = 0; k < ch.skeleton.nodes.size(); ++k)
      if (ch.skeleton.nodes[k].name == n) return k;
    ADD_FAILURE() << n;
    return size_t(0);
  };
  Pose pose = make_pose(ch);
  for (const bool posed : {false, true}) {
    sample_pose(ch, posed ? &clip.value() : nullptr, 0.0f, TimeWrap::kClamp, pose);
    for (const char* side : {"L", "R"}) {
      const glm::vec3 shoulder(pose.world[node(std::string("upperarm01.") + side)][3]);
      const glm::vec3 elbow(pose.world[node(std::string("lowerarm01.") + side)][3]);
      const glm::vec3 wrist(pose.world[node(std::string("wrist.") + side)][3]);
      const float up_upper = std::abs(glm::normalize(elbow - shoulder).y);
      const float up_lower = std::abs(glm::normalize(wrist - elbow).y);
      if (posed) {
        EXPECT_LT(up_upper, 0.15f) << side;
        EXPECT_LT(up_lower, 0.15f) << side;
      } else {
        EXPECT_GT(up_upper, 0.5f) << side;
      }
    }
  }
}

}  // namespace
}  // namespace spherig
