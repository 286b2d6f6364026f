// write_character_glb: data/humanoid.glb loaded, written and loaded again gives the same
// character (bind mesh bit for bit, influences, skeleton, inverse binds, clips and their keys);
// the contact notes land in the animation extras; bad characters are errors.
#include "spherig/character_gltf_writer.h"

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "spherig/gltf_loader.h"
#include "support/scratch_dir.h"

namespace spherig {
namespace {

const std::string kHumanoid = std::string(SPHERIG_DATA_DIR) + "/humanoid.glb";

TEST(CharacterGltfWriter, RoundTripKeepsTheCharacter) {
  auto a = load_character(kHumanoid);
  ASSERT_TRUE(a.ok()) << a.error().message;
  const Character& c = a.value();
  const std::string out = (test::scratch_dir("writer") / "humanoid.glb").string();
  const ClipContactNote note{"clap", 1.3f, {"left_hand"}, {"right_hand"}};
  ASSERT_TRUE(write_character_glb(c, {&note, 1}, out).ok());
  auto b = load_character(out);
  ASSERT_TRUE(b.ok()) << b.error().message;
  const Character& d = b.value();
  ASSERT_EQ(d.vertex_count(), c.vertex_count());
  EXPECT_EQ(d.bind_mesh.positions, c.bind_mesh.positions);
  EXPECT_EQ(d.bind_mesh.triangles, c.bind_mesh.triangles);
  // The loader renormalises normals and weights: equal up to float rounding.
  ASSERT_EQ(d.normals.size(), c.normals.size());
  for (size_t v = 0; v < c.normals.size(); ++v) ASSERT_LT(glm::distance(d.normals[v], c.normals[v]), 1e-6f);
  EXPECT_EQ(d.joints, c.joints);
  ASSERT_EQ(d.weights.size(), c.weights.size());
  for (size_t i = 0; i < c.weights.size(); ++i) ASSERT_NEAR(d.weights[i], c.weights[i], 1e-6f);
  ASSERT_EQ(d.slots.size(), c.slots.size());
  for (size_t s = 0; s < c.slots.size(); ++s) {
    EXPECT_EQ(d.skeleton.nodes[d.slots[s].node].name, c.skeleton.nodes[c.slots[s].node].name);
    EXPECT_EQ(d.slots[s].inverse_bind, c.slots[s].inverse_bind);
  }
  ASSERT_EQ(d.clips.size(), c.clips.size());
  for (size_t k = 0; k < c.clips.size(); ++k) {
    EXPECT_EQ(d.clips[k].name, c.clips[k].name);
    EXPECT_EQ(d.clips[k].duration, c.clips[k].duration);
    ASSERT_EQ(d.clips[k].channels.size(), c.clips[k].channels.size());
    for (size_t h = 0; h < c.clips[k].channels.size(); ++h) {
      EXPECT_EQ(d.clips[k].channels[h].times, c.clips[k].channels[h].times);
      const auto& dv = d.clips[k].channels[h].values;
      const auto& cv = c.clips[k].channels[h].values;
      ASSERT_EQ(dv.size(), cv.size());
      for (size_t i = 0; i < cv.size(); ++i) ASSERT_NEAR(dv[i], cv[i], 1e-6f);  // rotations renormalised at load
    }
  }
  tinygltf::Model m;
  tinygltf::TinyGLTF io;
  std::string err, warn;
  ASSERT_TRUE(io.LoadBinaryFromFile(&m, &err, &warn, out)) << err;
  bool found = false;
  for (const auto& anim : m.animations)
    if (anim.name == "clap") {
      found = true;
      EXPECT_NEAR(anim.extras.Get("contact_time").GetNumberAsDouble(), 1.3, 1e-6);
      EXPECT_EQ(anim.extras.Get("contact_regions").Get(1).Get(0).Get<std::string>(), "right_hand");
    }
  EXPECT_TRUE(found);
}

TEST(CharacterGltfWriter, RejectsBrokenCharacters) {
  const std::string out = (test::scratch_dir("writer") / "bad.glb").string();
  Character empty;
  EXPECT_FALSE(write_character_glb(empty, {}, out).ok());
  auto a = load_character(kHumanoid);
  ASSERT_TRUE(a.ok());
  Character c = a.value();
  c.joints[0] = uint16_t(c.slots.size());
  EXPECT_FALSE(write_character_glb(c, {}, out).ok());
  c = a.value();
  c.clips[0].channels[0].node = 100000;
  EXPECT_FALSE(write_character_glb(c, {}, out).ok());
}

}  // namespace
}  // namespace spherig
