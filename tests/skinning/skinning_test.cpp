// LBS against hand math on a 2-joint chain, and subset skinning against full skinning.
#include "spherig/skinning.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>

#include "support/scratch_dir.h"

#include "skinning/gltf_builder.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/random.h"

namespace spherig {
namespace {

namespace fs = std::filesystem;

Character load_rig() {
  const fs::path dir = test::scratch_dir("skinning");
  auto r = load_character(test::two_joint_rig().write_gltf(dir / "rig.gltf"));
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? std::move(r.value()) : Character{};
}

void expect_near(const glm::vec3& a, const glm::vec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-6f);
  EXPECT_NEAR(a.y, b.y, 1e-6f);
  EXPECT_NEAR(a.z, b.z, 1e-6f);
}

TEST(LinearBlendSkinning, RootRotatedNinetyDegreesMovesVerticesWhereHandMathSays) {
  const Character c = load_rig();
  ASSERT_EQ(c.vertex_count(), 4u);
  Pose pose = make_pose(c);
  // The rig's clip rotates the root 90 degrees about +Z at t = 1: (x, y) -> (-y, x).
  sample_pose(c, &c.clips[0], 1.0f, TimeWrap::kClamp, pose);
  std::vector<glm::vec3> out(4);
  skin_positions(c, pose.skinning, out);
  expect_near(out[0], glm::vec3(0, 0, 0));
  expect_near(out[1], glm::vec3(0, 1, 0));
  expect_near(out[2], glm::vec3(-1, 0, 0));
  expect_near(out[3], glm::vec3(-1, 1, 0));
}

TEST(LinearBlendSkinning, ChildRotationPivotsAboutTheChildJoint) {
  const Character c = load_rig();
  Pose pose = make_pose(c);
  // Rotate the tip joint (at y = 1) 90 degrees about +Z: (1, 1, 0) -> (0, 2, 0).
  const float s = std::sqrt(0.5f);
  pose.local[1].rotation = glm::quat(s, 0, 0, s);
  pose.animated[1] = 1;
  update_pose_matrices(c, pose);
  std::vector<glm::vec3> out(4);
  skin_positions(c, pose.skinning, out);
  expect_near(out[3], glm::vec3(0, 2, 0));
  expect_near(out[2], glm::vec3(0, 1, 0));
  expect_near(out[1], glm::vec3(1, 0, 0));
}

TEST(LinearBlendSkinning, HalfWeightsAverageTheTwoTransforms) {
  Character c = load_rig();
  // Vertex 3 (1, 1, 0): half root, half tip; rotate the root by 90 degrees.
  c.weights[3 * 4] = 0.5f;
  c.weights[3 * 4 + 1] = 0.5f;
  c.joints[3 * 4] = 0;
  c.joints[3 * 4 + 1] = 1;
  Pose pose = make_pose(c);
  sample_pose(c, &c.clips[0], 1.0f, TimeWrap::kClamp, pose);
  std::vector<glm::vec3> out(4);
  skin_positions(c, pose.skinning, out);
  // Both joints carry the vertex to (-1, 1, 0) (the tip is rigidly attached here).
  expect_near(out[3], glm::vec3(-1, 1, 0));
  // Now bend only the tip: 0.5 * (1, 1, 0) + 0.5 * (0, 2, 0) = (0.5, 1.5, 0).
  Pose bent = make_pose(c);
  const float s = std::sqrt(0.5f);
  bent.local[1].rotation = glm::quat(s, 0, 0, s);
  bent.animated[1] = 1;
  update_pose_matrices(c, bent);
  skin_positions(c, bent.skinning, out);
  expect_near(out[3], glm::vec3(0.5f, 1.5f, 0));
}

TEST(LinearBlendSkinning, NormalsRotateWithTheirJoint) {
  Character c = load_rig();
  c.normals.assign(4, glm::vec3(1, 0, 0));
  Pose pose = make_pose(c);
  sample_pose(c, &c.clips[0], 1.0f, TimeWrap::kClamp, pose);
  std::vector<glm::vec3> out(4);
  skin_normals(c, pose.skinning, out);
  for (const glm::vec3& n : out) expect_near(n, glm::vec3(0, 1, 0));
}

// CesiumMan (vertices with 1, 2, 3 and 4 influences) from the shared data, else the two-joint rig.
Character cesium_man_or_rig() {
  const fs::path cesium = fs::path(SPHERIG_SHARED_DATA_DIR) / "CesiumMan/CesiumMan.glb";
  if (!fs::exists(cesium)) return load_rig();
  auto r = load_character(cesium.string());
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? std::move(r.value()) : load_rig();
}

// The pose at `fraction` of the first clip and every vertex skinned in it: the reference the
// subset skins are compared with.
struct FullSkin {
  Pose pose;
  std::vector<glm::vec3> positions;
};
FullSkin full_skin_at(const Character& c, float fraction) {
  FullSkin out{make_pose(c), std::vector<glm::vec3>(c.vertex_count())};
  sample_pose(c, &c.clips[0], c.clips[0].start + fraction * c.clips[0].duration, TimeWrap::kClamp, out.pose);
  skin_positions(c, out.pose.skinning, out.positions);
  return out;
}

TEST(LinearBlendSkinning, SubsetEqualsFullOnTheSubset) {
  const Character c = cesium_man_or_rig();
  const auto [pose, full] = full_skin_at(c, 0.37f);
  Random random(3);
  for (uint32_t size : {1u, 7u, 100u, 1000u}) {
    std::vector<uint32_t> ids(size);
    for (uint32_t& id : ids) id = random.below(c.vertex_count());  // any order, repeats allowed
    std::vector<glm::vec3> out(size);
    skin_positions(c, pose.skinning, ids, out);
    for (uint32_t i = 0; i < size; ++i) ASSERT_EQ(out[i], full[ids[i]]) << "vertex " << ids[i];
  }
}

TEST(LinearBlendSkinning, PackedSubsetHasTheBitsOfTheUnpackedSkin) {
  // CesiumMan's 1 to 4 influences fill every group of the pack.
  const Character c = cesium_man_or_rig();
  const auto [pose, full] = full_skin_at(c, 0.61f);
  Random random(5);
  for (uint32_t size : {0u, 1u, 7u, 100u, 1000u, c.vertex_count()}) {
    std::vector<uint32_t> ids(size);
    for (uint32_t& id : ids) id = random.below(c.vertex_count());  // any order, repeats allowed
    const PackedSkin pack = pack_skin(c, ids);
    ASSERT_EQ(pack.size(), size);
    std::vector<glm::vec3> out(size, glm::vec3(NAN));
    skin_packed(pack, pose.skinning, out);
    for (uint32_t i = 0; i < size; ++i)
      ASSERT_EQ(0, std::memcmp(&out[i], &full[ids[i]], sizeof(glm::vec3))) << "vertex " << ids[i];
    // The points' own influences (skin_points' input, as a SphereRig keeps them) pack the same.
    std::vector<glm::vec3> bind(size);
    std::vector<uint16_t> joints(size * c.influences_per_vertex);
    std::vector<float> weights(joints.size());
    for (uint32_t i = 0; i < size; ++i) {
      bind[i] = c.bind_mesh.positions[ids[i]];
      for (uint32_t k = 0; k < c.influences_per_vertex; ++k) {
        joints[i * c.influences_per_vertex + k] = c.joints[ids[i] * c.influences_per_vertex + k];
        weights[i * c.influences_per_vertex + k] = c.weights[ids[i] * c.influences_per_vertex + k];
      }
    }
    std::vector<glm::vec3> points(size), packed_points(size);
    skin_points(bind, c.influences_per_vertex, joints, weights, pose.skinning, points);
    skin_packed(pack_skin(bind, c.influences_per_vertex, joints, weights), pose.skinning, packed_points);
    for (uint32_t i = 0; i < size; ++i)  // per element: memcmp of an empty vector's null data is UB
      ASSERT_EQ(0, std::memcmp(&points[i], &packed_points[i], sizeof(glm::vec3))) << "point " << i;
  }
}

TEST(LinearBlendSkinning, PackGroupsVerticesByTheInfluencesTheyUse) {
  Character c = load_rig();
  ASSERT_EQ(c.influences_per_vertex, 4u);
  // Vertex 1: two influences; vertex 2: a zero weight before a non-zero one (skin_point stops at
  // the first weight <= 0, so it uses one).
  c.weights[1 * 4] = 0.75f, c.weights[1 * 4 + 1] = 0.25f;
  c.weights[2 * 4] = 1.0f, c.weights[2 * 4 + 1] = 0.0f, c.weights[2 * 4 + 2] = 0.5f;
  const std::vector<uint32_t> ids = {1, 2, 1};
  const PackedSkin pack = pack_skin(c, ids);
  ASSERT_EQ(pack.group_first.size(), 5u);
  EXPECT_EQ(pack.group_first[1] - pack.group_first[0], 1u);  // vertex 2
  EXPECT_EQ(pack.group_first[2] - pack.group_first[1], 2u);  // vertex 1, twice
  EXPECT_EQ(pack.group_first[4], 3u);
  EXPECT_EQ(pack.target[0], 1u);
  EXPECT_EQ(pack.target[1], 0u);
  EXPECT_EQ(pack.target[2], 2u);
  EXPECT_EQ(pack.joints.size(), 5u);
}

}  // namespace
}  // namespace spherig
