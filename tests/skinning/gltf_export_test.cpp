// export_gltf_with_spheres on data/humanoid.glb: the written file reads back (tinygltf and
// load_character) with the character unchanged, one node per sphere at its rest transform, and
// the tracks in the clip's animation replaying the given spheres and contact flags; bad input
// is an error naming the problem. (The Khronos validator runs on the CLI output: cli_export_*.)
#include "spherig/gltf_export.h"

#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "spherig/gltf_loader.h"
#include "spherig/renderer.h"

namespace spherig {
namespace {

const std::string kHumanoid = std::string(SPHERIG_DATA_DIR) + "/humanoid.glb";

SphereExport two_spheres() {
  SphereExport e;
  e.rest = {{{0.0f, 1.0f, 0.0f}, 0.1f}, {{0.2f, 0.5f, 0.0f}, 0.05f}};
  e.colour = {0, 3};
  e.names = {"torso", "left_thigh"};
  e.rest_contact = {0, 1};
  SphereClipTrack t;
  t.animation = 1;
  t.times = {0.0f, 0.5f, 1.0f};
  for (int f = 0; f < 3; ++f)
    for (int k = 0; k < 2; ++k) {
      t.spheres.push_back({{0.1f * f, 1.0f - 0.5f * k, 0.01f * f}, 0.1f + 0.01f * f});
      t.contact.push_back(uint8_t((f + k) % 2));
    }
  e.clips.push_back(t);
  return e;
}

std::vector<float> floats(const tinygltf::Model& m, int accessor) {
  const tinygltf::Accessor& a = m.accessors[size_t(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
  const size_t width = a.type == TINYGLTF_TYPE_VEC3 ? 3 : 1;
  std::vector<float> out(a.count * width);
  std::memcpy(out.data(), m.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset, out.size() * 4);
  return out;
}

TEST(GltfExport, WritesTheCharacterAndAnimatedSphereNodes) {
  const std::string out = std::string(SPHERIG_BINARY_DIR) + "/gltf_export_test.glb";
  const SphereExport e = two_spheres();
  ASSERT_TRUE(export_gltf_with_spheres(kHumanoid, e, out).ok());

  auto source = load_character(kHumanoid);
  auto back = load_character(out);
  ASSERT_TRUE(source.ok() && back.ok()) << (back.ok() ? "" : back.error().message);
  EXPECT_EQ(back.value().bind_mesh.positions, source.value().bind_mesh.positions);
  EXPECT_EQ(back.value().clips.size(), source.value().clips.size());

  tinygltf::TinyGLTF io;
  tinygltf::Model m;
  std::string err, warn;
  ASSERT_TRUE(io.LoadBinaryFromFile(&m, &err, &warn, out)) << err;
  int nodes[2] = {-1, -1};
  for (size_t i = 0; i < m.nodes.size(); ++i) {
    if (m.nodes[i].name == "sphere_0_torso") nodes[0] = int(i);
    if (m.nodes[i].name == "sphere_1_left_thigh") nodes[1] = int(i);
  }
  ASSERT_GE(nodes[0], 0);
  ASSERT_GE(nodes[1], 0);
  for (int k = 0; k < 2; ++k) {
    const tinygltf::Node& n = m.nodes[size_t(nodes[k])];
    EXPECT_FLOAT_EQ(float(n.translation[1]), e.rest[size_t(k)].center.y);
    EXPECT_FLOAT_EQ(float(n.scale[0]), e.rest[size_t(k)].radius);
    ASSERT_EQ(n.children.size(), 1u);
    EXPECT_FLOAT_EQ(float(m.nodes[size_t(n.children[0])].scale[0]), k == 1 ? 1.02f : 0.0f);  // rest contact
    // Region colour and contact material.
    const tinygltf::Material& mat = m.materials[size_t(m.meshes[size_t(n.mesh)].primitives[0].material)];
    EXPECT_NEAR(mat.pbrMetallicRoughness.baseColorFactor[0], double(palette_colour(e.colour[size_t(k)]).r), 1e-6);
  }
  // The tracks, in the clip's animation, replay the frames.
  const tinygltf::Animation& anim = m.animations[1];
  uint32_t found = 0;
  for (const tinygltf::AnimationChannel& ch : anim.channels) {
    for (int k = 0; k < 2; ++k) {
      const tinygltf::AnimationSampler& s = anim.samplers[size_t(ch.sampler)];
      const bool contact_child = ch.target_node == m.nodes[size_t(nodes[k])].children[0];
      if (ch.target_node != nodes[k] && !contact_child) continue;
      EXPECT_EQ(floats(m, s.input), e.clips[0].times);
      const std::vector<float> values = floats(m, s.output);
      ASSERT_EQ(values.size(), 9u);
      for (size_t f = 0; f < 3; ++f) {
        const Sphere& sp = e.clips[0].spheres[f * 2 + size_t(k)];
        if (contact_child) {
          EXPECT_EQ(s.interpolation, "STEP");
          EXPECT_FLOAT_EQ(values[3 * f], e.clips[0].contact[f * 2 + size_t(k)] ? 1.02f : 0.0f);
        } else if (ch.target_path == "translation") {
          EXPECT_FLOAT_EQ(values[3 * f + 1], sp.center.y);
        } else {
          EXPECT_EQ(ch.target_path, "scale");
          EXPECT_FLOAT_EQ(values[3 * f + 2], sp.radius);
        }
      }
      ++found;
    }
  }
  EXPECT_EQ(found, 6u);
}

TEST(GltfExport, BadInputIsAnErrorNamingTheProblem) {
  const std::string out = std::string(SPHERIG_BINARY_DIR) + "/gltf_export_never.glb";
  SphereExport e = two_spheres();
  e.clips[0].animation = 99;
  Status s = export_gltf_with_spheres(kHumanoid, e, out);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("animation 99 out of range"), std::string::npos) << s.message();
  e = two_spheres();
  e.clips[0].times[2] = 0.5f;
  s = export_gltf_with_spheres(kHumanoid, e, out);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("times[2]"), std::string::npos) << s.message();
  e = two_spheres();
  e.clips[0].spheres.pop_back();
  EXPECT_FALSE(export_gltf_with_spheres(kHumanoid, e, out).ok());
  e = two_spheres();
  e.colour.pop_back();
  EXPECT_FALSE(export_gltf_with_spheres(kHumanoid, e, out).ok());
  e = two_spheres();
  e.rest[0].radius = -1.0f;
  EXPECT_FALSE(export_gltf_with_spheres(kHumanoid, e, out).ok());
  s = export_gltf_with_spheres(std::string(SPHERIG_BINARY_DIR) + "/no_such.glb", two_spheres(), out);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no_such.glb"), std::string::npos);
  EXPECT_FALSE(export_gltf_with_spheres(kHumanoid, two_spheres(), "/no/such/dir/out.glb").ok());
}

}  // namespace
}  // namespace spherig
