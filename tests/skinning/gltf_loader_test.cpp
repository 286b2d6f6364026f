// Loader tests: the shared characters load with the counts their README states, the test rig
// round-trips every accessor feature, and every kind of bad input gives an error naming the
// file and the glTF object, never a crash (this file also runs under ASan in CI).
#include "spherig/gltf_loader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/scratch_dir.h"

#include "skinning/gltf_builder.h"
#include "spherig/character_fit.h"
#include "spherig/pose_sampler.h"
#include "spherig/random.h"
#include "spherig/skinning.h"

namespace spherig {
namespace {

namespace fs = std::filesystem;
using test::GltfBuilder;
using test::kF32;
using test::kU16;
using test::kU8;
using test::two_joint_rig;

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = test::scratch_dir("gltf_loader") / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Writes `b` as .gltf + .bin and loads it.
Result<Character> load_built(const GltfBuilder& b, const std::string& name) {
  return load_character(b.write_gltf(scratch_dir(name) / (name + ".gltf")));
}

// Expects failure with a message that names the file and contains every fragment.
void expect_error(const Result<Character>& r, const std::string& file_fragment,
                  std::initializer_list<const char*> fragments) {
  ASSERT_FALSE(r.ok()) << "expected an error mentioning " << *fragments.begin();
  const std::string& m = r.error().message;
  EXPECT_NE(m.find(file_fragment), std::string::npos) << m;
  for (const char* f : fragments) EXPECT_NE(m.find(f), std::string::npos) << "missing '" << f << "' in: " << m;
}

TEST(GltfLoader, LoadsTheTwoJointRig) {
  auto r = load_built(two_joint_rig(), "rig");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Character& c = r.value();
  EXPECT_EQ(c.vertex_count(), 4u);
  EXPECT_EQ(c.bind_mesh.triangles.size(), 2u);
  EXPECT_EQ(c.slots.size(), 2u);
  EXPECT_EQ(c.influences_per_vertex, 4u);
  ASSERT_EQ(c.skeleton.nodes.size(), 2u);
  EXPECT_EQ(c.skeleton.nodes[0].name, "root");
  EXPECT_EQ(c.skeleton.nodes[1].parent, 0);
  ASSERT_EQ(c.clips.size(), 1u);
  EXPECT_EQ(c.clips[0].name, "clip0");
  EXPECT_FLOAT_EQ(c.clips[0].duration, 1.0f);
  EXPECT_EQ(c.joints[2 * 4], 1);
  EXPECT_EQ(c.vertex_sources[3].vertex, 3u);
  EXPECT_TRUE(c.warnings.empty());
}

TEST(GltfLoader, IgnoresTheSkinnedMeshNodeTransform) {
  auto r = load_built(two_joint_rig(), "ignore_node");
  ASSERT_TRUE(r.ok()) << r.error().message;
  Pose pose = make_pose(r.value());
  std::vector<glm::vec3> out(4);
  skin_positions(r.value(), pose.skinning, out);
  // The mesh node is translated by x = 5; glTF says skinned vertices ignore it.
  for (uint32_t v = 0; v < 4; ++v) EXPECT_LT(glm::length(out[v] - r.value().bind_mesh.positions[v]), 1e-6f);
}

TEST(GltfLoader, ReadsSparseStridedNormalizedAndStripAccessors) {
  GltfBuilder b = two_joint_rig();
  // Positions interleaved with padding (stride 16) and a sparse override of vertex 3.
  const int view = b.add_view(std::vector<float>{0, 0, 0, 9, 1, 0, 0, 9, 0, 1, 0, 9, 7, 7, 7, 9}, 16);
  const int pos = b.add_accessor(view, kF32, "VEC3", 4);
  const int sparse_idx = b.add_view(std::vector<uint8_t>{3, 0, 0, 0});
  const int sparse_val = b.add_view(std::vector<float>{1, 1, 0});
  b.j["accessors"][size_t(pos)]["sparse"] = {{"count", 1},
                                            {"indices", {{"bufferView", sparse_idx}, {"componentType", kU8}}},
                                            {"values", {{"bufferView", sparse_val}}}};
  // Weights as normalised unsigned bytes, joints as unsigned bytes.
  const int w = b.add(std::vector<uint8_t>{255, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 0, 255, 0, 0}, kU8, "VEC4", 4, true);
  const int jn = b.add(std::vector<uint8_t>{0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0}, kU8, "VEC4", 4);
  // A strip 0 1 2 3 gives triangles (0 1 2) and (1 3 2).
  auto& prim = b.j["meshes"][0]["primitives"][0];
  prim["attributes"] = {{"POSITION", pos}, {"JOINTS_0", jn}, {"WEIGHTS_0", w}};
  prim.erase("indices");
  prim["mode"] = 5;
  auto r = load_built(b, "sparse");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Character& c = r.value();
  EXPECT_EQ(c.bind_mesh.positions[1], glm::vec3(1, 0, 0));
  EXPECT_EQ(c.bind_mesh.positions[3], glm::vec3(1, 1, 0));
  ASSERT_EQ(c.bind_mesh.triangles.size(), 2u);
  EXPECT_EQ(c.bind_mesh.triangles[0], glm::uvec3(0, 1, 2));
  EXPECT_EQ(c.bind_mesh.triangles[1], glm::uvec3(1, 3, 2));
  EXPECT_EQ(c.joints[2 * 4], 1);
  EXPECT_FLOAT_EQ(c.weights[2 * 4], 1.0f);
}

TEST(GltfLoader, KeepsTheLargestOfEightInfluencesSortedAndRenormalised) {
  GltfBuilder b = two_joint_rig();
  // Vertex 0: set 0 gives joint 0 weight 0.2, set 1 gives joint 1 weight 0.6 and joint 0 0.2.
  const int w0 = b.add(std::vector<float>{0.2f, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, kF32, "VEC4", 4);
  const int j1b = b.add(std::vector<uint16_t>{1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, kU16, "VEC4", 4);
  const int w1 = b.add(std::vector<float>{0.6f, 0.2f, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, kF32, "VEC4", 4);
  auto& attributes = b.j["meshes"][0]["primitives"][0]["attributes"];
  attributes["WEIGHTS_0"] = w0;
  attributes["JOINTS_1"] = j1b;
  attributes["WEIGHTS_1"] = w1;
  auto r = load_built(b, "eight");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const Character& c = r.value();
  ASSERT_EQ(c.influences_per_vertex, 8u);
  EXPECT_EQ(c.joints[0], 1);
  EXPECT_NEAR(c.weights[0], 0.6f, 1e-6f);
  EXPECT_EQ(c.joints[1], 0);  // 0.2 + 0.2 merged
  EXPECT_NEAR(c.weights[1], 0.4f, 1e-6f);
  EXPECT_EQ(c.weights[2], 0.0f);
}

TEST(GltfLoader, ConvertsMatrixNodes) {
  GltfBuilder b = two_joint_rig();
  b.j["nodes"][2].erase("translation");
  b.j["nodes"][2]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1};
  auto r = load_built(b, "matrix");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value().skeleton.nodes[1].rest.translation, glm::vec3(0, 1, 0));
  EXPECT_EQ(r.value().skeleton.nodes[1].rest_matrix[3], glm::vec4(0, 1, 0, 1));
}

TEST(GltfLoader, WarnsOnPointsMorphTargetsAndWeightsChannels) {
  GltfBuilder b = two_joint_rig();
  auto prim = b.j["meshes"][0]["primitives"][0];
  prim["mode"] = 0;
  b.j["meshes"][0]["primitives"].push_back(prim);
  b.j["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", 0}}};
  b.j["animations"][0]["channels"].push_back({{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}});
  auto r = load_built(b, "warnings");
  ASSERT_TRUE(r.ok()) << r.error().message;
  std::string all;
  for (const std::string& w : r.value().warnings) all += w + "\n";
  EXPECT_NE(all.find("meshes[0].primitives[1]: points/lines"), std::string::npos) << all;
  EXPECT_NE(all.find("morph targets"), std::string::npos) << all;
  EXPECT_NE(all.find("weights channels"), std::string::npos) << all;
  EXPECT_EQ(r.value().primitives.size(), 1u);
}

// ---- Bad input: generated cases -------------------------------------------------------------

TEST(GltfLoaderBadInput, MissingFile) {
  expect_error(load_character("/nonexistent/dir/x.glb"), "/nonexistent/dir/x.glb", {"no such file"});
}

TEST(GltfLoaderBadInput, TruncatedGlbAtManyLengths) {
  const fs::path dir = scratch_dir("truncated");
  const std::vector<unsigned char> glb = two_joint_rig().glb();
  const fs::path whole = dir / "whole.glb";
  test::write_bytes(whole, glb);
  ASSERT_TRUE(load_character(whole.string()).ok());
  for (size_t length = 0; length < glb.size(); length += (length < 64 ? 1 : 7)) {
    const fs::path path = dir / "cut.glb";
    test::write_bytes(path, std::vector<unsigned char>(glb.begin(), glb.begin() + long(length)));
    auto r = load_character(path.string());
    ASSERT_FALSE(r.ok()) << "length " << length;
    EXPECT_EQ(r.error().message.rfind(path.string() + ": ", 0), 0u) << r.error().message;
  }
}

TEST(GltfLoaderBadInput, FlippedBytesNeverCrash) {
  const fs::path dir = scratch_dir("flipped");
  const std::vector<unsigned char> glb = two_joint_rig().glb();
  Random random(7);
  int errors = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<unsigned char> bytes = glb;
    const int flips = 1 + int(random.below(4));
    for (int f = 0; f < flips; ++f) bytes[random.below(uint32_t(bytes.size()))] ^= uint8_t(1u << random.below(8));
    const fs::path path = dir / "flipped.glb";
    test::write_bytes(path, bytes);
    auto r = load_character(path.string());
    if (!r.ok()) {
      ++errors;
      EXPECT_EQ(r.error().message.rfind(path.string() + ": ", 0), 0u) << r.error().message;
      EXPECT_GT(r.error().message.size(), path.string().size() + 4);
    } else {
      // A surviving file must still be a consistent character.
      const Character& c = r.value();
      for (const glm::uvec3& t : c.bind_mesh.triangles) EXPECT_LT(std::max({t.x, t.y, t.z}), c.vertex_count());
      for (uint16_t j : c.joints) EXPECT_LT(j, c.slots.size());
    }
  }
  EXPECT_GT(errors, 0);
}

TEST(GltfLoaderBadInput, MissingBin) {
  const fs::path dir = scratch_dir("missing_bin");
  const std::string path = two_joint_rig().write_gltf(dir / "m.gltf");
  fs::remove(dir / "m.bin");
  expect_error(load_character(path), path, {"buffers[0]", "m.bin"});
}

TEST(GltfLoaderBadInput, AccessorIndexOutOfRange) {
  GltfBuilder b = two_joint_rig();
  b.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 99;
  expect_error(load_built(b, "acc_range"), "acc_range.gltf", {"accessors[99]"});
}

TEST(GltfLoaderBadInput, BufferViewOutOfBounds) {
  GltfBuilder b = two_joint_rig();
  b.j["bufferViews"][0]["byteLength"] = 4000;
  expect_error(load_built(b, "view_bounds"), "view_bounds.gltf", {"bufferViews[0]"});
}

TEST(GltfLoaderBadInput, AccessorPastItsBufferView) {
  GltfBuilder b = two_joint_rig();
  b.j["accessors"][0]["count"] = 5;
  expect_error(load_built(b, "acc_bounds"), "acc_bounds.gltf", {"accessors[0]", "bufferViews[0]"});
}

TEST(GltfLoaderBadInput, IndexPastVertexCount) {
  GltfBuilder b = two_joint_rig();
  b.j["accessors"][3]["bufferView"] = b.add_view(std::vector<uint16_t>{0, 1, 3, 0, 3, 4});
  expect_error(load_built(b, "index"), "index.gltf", {"indices", "accessors[3]", "index 4", "vertex count 4"});
}

TEST(GltfLoaderBadInput, NanPosition) {
  GltfBuilder b = two_joint_rig();
  b.j["accessors"][0]["bufferView"] = b.add_view(std::vector<float>{0, 0, 0, 1, 0, 0, 0, NAN, 0, 1, 1, 0});
  expect_error(load_built(b, "nan_pos"), "nan_pos.gltf", {"POSITION", "accessors[0]", "element 2", "not finite"});
}

TEST(GltfLoaderBadInput, NanInverseBindMatrix) {
  GltfBuilder b = two_joint_rig();
  std::vector<float> m(32, 0.0f);
  m[5] = INFINITY;
  b.j["accessors"][4]["bufferView"] = b.add_view(m);
  expect_error(load_built(b, "nan_ibm"), "nan_ibm.gltf", {"skins[0].inverseBindMatrices", "not finite"});
}

TEST(GltfLoaderBadInput, AllZeroWeights) {
  GltfBuilder b = two_joint_rig();
  b.j["accessors"][2]["bufferView"] = b.add_view(std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0});
  expect_error(load_built(b, "zero_w"), "zero_w.gltf", {"meshes[0].primitives[0]", "vertex 2", "zero"});
}

TEST(GltfLoaderBadInput, JointPastSkin) {
  GltfBuilder b = two_joint_rig();
  b.j["accessors"][1]["bufferView"] = b.add_view(std::vector<uint16_t>{0, 0, 0, 0, 0, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0});
  expect_error(load_built(b, "joint"), "joint.gltf", {"JOINTS_0", "vertex 2", "joint 2", "skins[0]"});
}

TEST(GltfLoaderBadInput, RecursiveNodes) {
  GltfBuilder b = two_joint_rig();
  b.j["nodes"][2]["children"] = {1};
  b.j["scenes"][0]["nodes"] = {0};
  expect_error(load_built(b, "cycle"), "cycle.gltf", {"nodes[", "recursive"});
  GltfBuilder self = two_joint_rig();
  self.j["nodes"][2]["children"] = {2};
  expect_error(load_built(self, "self_cycle"), "self_cycle.gltf", {"nodes[2]", "recursive"});
}

TEST(GltfLoaderBadInput, DecreasingKeyTimes) {
  GltfBuilder b = two_joint_rig();
  b.j["accessors"][5]["bufferView"] = b.add_view(std::vector<float>{1, 0});
  expect_error(load_built(b, "times"), "times.gltf", {"animations[0].samplers[0].input", "decrease"});
}

TEST(GltfLoaderBadInput, NoSkinnedMeshIsNotACharacterButStillAScene) {
  GltfBuilder b = two_joint_rig();
  b.j["nodes"][0].erase("skin");
  const fs::path dir = scratch_dir("static");
  const std::string path = b.write_gltf(dir / "static.gltf");
  expect_error(load_character(path), path, {"not a skinned character"});
  auto scene = load_scene_meshes(path);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(scene.value().mesh.positions.size(), 4u);
  EXPECT_EQ(scene.value().skinned_mesh_nodes, 0u);
  // Static meshes get their node transform (x + 5).
  EXPECT_EQ(scene.value().mesh.positions[0], glm::vec3(5, 0, 0));
}

TEST(GltfLoaderBadInput, NotJson) {
  const fs::path dir = scratch_dir("not_json");
  std::ofstream(dir / "x.gltf") << "{ this is not json";
  expect_error(load_character((dir / "x.gltf").string()), "x.gltf", {});
}

// ---- Edge cases: a clear error or a valid character that fits -------------------------------

// A loaded character is valid (indices in range, finite) and fit_character gives finite spheres
// or a clear error; a failed load names the file.
void expect_error_or_valid(const Result<Character>& r, const std::string& file) {
  if (!r.ok()) {
    EXPECT_NE(r.error().message.find(file), std::string::npos) << r.error().message;
    return;
  }
  const Character& c = r.value();
  for (const glm::uvec3& t : c.bind_mesh.triangles) ASSERT_LT(std::max({t.x, t.y, t.z}), c.vertex_count());
  for (const glm::vec3& p : c.bind_mesh.positions) ASSERT_TRUE(std::isfinite(p.x + p.y + p.z));
  auto fit = fit_character(c, CharacterFitOptions{});
  if (!fit.ok()) {
    EXPECT_FALSE(fit.error().message.empty());
    return;
  }
  for (const FittedSphere& s : fit.value().body.set.spheres) {
    EXPECT_TRUE(std::isfinite(s.sphere.radius) && s.sphere.radius >= 0.0f);
    EXPECT_TRUE(std::isfinite(s.sphere.center.x + s.sphere.center.y + s.sphere.center.z));
  }
}

TEST(GltfLoaderEdgeCases, HugeAccessorCountIsRefusedWithoutAllocatingIt) {
  GltfBuilder b = two_joint_rig();
  b.j["accessors"][0]["count"] = 2000000000;
  expect_error(load_built(b, "huge"), "huge.gltf", {"accessors[0]"});
}

TEST(GltfLoaderEdgeCases, EmptyIndexListSingleTriangleAndOneJointSkeleton) {
  GltfBuilder empty = two_joint_rig();
  empty.j["accessors"][3]["count"] = 0;
  expect_error_or_valid(load_built(empty, "empty_indices"), "empty_indices.gltf");

  GltfBuilder one = two_joint_rig();
  one.j["accessors"][3]["bufferView"] = one.add_view(std::vector<uint16_t>{0, 1, 3});
  one.j["accessors"][3]["count"] = 3;
  auto single = load_built(one, "single_triangle");
  ASSERT_TRUE(single.ok()) << single.error().message;
  EXPECT_EQ(single.value().bind_mesh.triangles.size(), 1u);
  expect_error_or_valid(single, "single_triangle.gltf");

  GltfBuilder joint = two_joint_rig();
  joint.j["skins"][0]["joints"] = {1};
  joint.j["accessors"][4]["count"] = 1;
  joint.j["accessors"][1]["bufferView"] = joint.add_view(std::vector<uint16_t>(16, 0));
  auto rigid = load_built(joint, "one_joint");
  ASSERT_TRUE(rigid.ok()) << rigid.error().message;
  EXPECT_EQ(rigid.value().slots.size(), 1u);
  expect_error_or_valid(rigid, "one_joint.gltf");
}

TEST(GltfLoaderEdgeCases, ZeroLengthAndMillionKeyClipsSampleToUnitRotations) {
  GltfBuilder zero = two_joint_rig();
  zero.j["accessors"][5]["count"] = 1;
  zero.j["accessors"][6]["count"] = 1;
  auto z = load_built(zero, "zero_clip");
  ASSERT_TRUE(z.ok()) << z.error().message;
  ASSERT_EQ(z.value().clips.size(), 1u);
  EXPECT_EQ(z.value().clips[0].duration, 0.0f);

  GltfBuilder long_clip = two_joint_rig();
  constexpr int kKeys = 1000000;
  std::vector<float> times(kKeys), rotations(4 * size_t(kKeys));
  Random random(5);
  for (int k = 0; k < kKeys; ++k) {
    times[size_t(k)] = float(k) / 30.0f;
    const float a = float(random.uniform()) * 6.2831853f;
    rotations[4 * size_t(k) + 2] = std::sin(0.5f * a);
    rotations[4 * size_t(k) + 3] = std::cos(0.5f * a);
  }
  long_clip.j["accessors"][5] = {{"bufferView", long_clip.add_view(times)}, {"componentType", kF32},
                                 {"type", "SCALAR"}, {"count", kKeys}};
  long_clip.j["accessors"][6] = {{"bufferView", long_clip.add_view(rotations)}, {"componentType", kF32},
                                 {"type", "VEC4"}, {"count", kKeys}};
  auto l = load_built(long_clip, "million_keys");
  ASSERT_TRUE(l.ok()) << l.error().message;
  for (const Result<Character>* r : {&z, &l}) {
    const Character& c = r->value();
    Pose pose = make_pose(c);
    for (float t : {-1.0f, 0.0f, 1234.567f, 33333.3f, 1e9f}) {
      sample_pose(c, &c.clips[0], t, TimeWrap::kLoop, pose);
      for (const Transform& x : pose.local) EXPECT_NEAR(glm::length(x.rotation), 1.0f, 1e-5f) << t;
    }
  }
}

// ---- Loading from memory ----------------------------------------------------------------------

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

TEST(GltfLoaderMemory, GivesTheSameCharacterAsTheFile) {
  const std::string path = std::string(SPHERIG_DATA_DIR) + "/humanoid.glb";
  auto from_file = load_character(path);
  auto from_memory = load_character_from_memory(file_bytes(path), "humanoid.glb");
  ASSERT_TRUE(from_file.ok()) << from_file.error().message;
  ASSERT_TRUE(from_memory.ok()) << from_memory.error().message;
  const Character &a = from_file.value(), &b = from_memory.value();
  ASSERT_EQ(a.vertex_count(), b.vertex_count());
  EXPECT_EQ(0, std::memcmp(a.bind_mesh.positions.data(), b.bind_mesh.positions.data(),
                           a.vertex_count() * sizeof(glm::vec3)));
  EXPECT_EQ(a.bind_mesh.triangles, b.bind_mesh.triangles);
  EXPECT_EQ(a.joints, b.joints);
  EXPECT_EQ(a.skeleton.nodes.size(), b.skeleton.nodes.size());
  EXPECT_EQ(a.clips.size(), b.clips.size());
  auto scene = load_scene_meshes_from_memory(file_bytes(path), "humanoid.glb");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(scene.value().mesh.triangles.size(), a.bind_mesh.triangles.size());
}

TEST(GltfLoaderMemory, NeverReadsExternalFilesAndNamesTheInput) {
  // The .gltf of the rig points at rig.bin beside it: from memory that buffer must be missing.
  const fs::path dir = scratch_dir("memory_external");
  const std::string path = two_joint_rig().write_gltf(dir / "rig.gltf");
  ASSERT_TRUE(load_character(path).ok());
  auto r = load_character_from_memory(file_bytes(path), "in-memory.gltf");
  expect_error(r, "in-memory.gltf", {"rig.bin"});
  auto glb = load_character_from_memory(two_joint_rig().glb(), "rig.glb");
  EXPECT_TRUE(glb.ok()) << glb.error().message;
  expect_error(load_character_from_memory({}, "nothing.glb"), "nothing.glb", {"empty"});
}

// ---- Debian assimp-testmodels: real broken files --------------------------------------------

TEST(GltfLoaderCorpus, AssimpBrokenFilesGiveClearErrors) {
  const fs::path root = "/usr/share/assimp/models/glTF2";
  if (!fs::exists(root)) GTEST_SKIP() << root << " absent (Debian package assimp-testmodels)";
  struct Case {
    const char* file;
    const char* fragment;
  };
  const Case cases[] = {
      {"IndexOutOfRange/IndexOutOfRange.gltf", "past the vertex count"},
      {"IndexOutOfRange/AllIndicesOutOfRange.gltf", "past the vertex count"},
      {"MissingBin/BoxTextured.gltf", "buffers[0]"},
      {"RecursiveNodes/RecursiveNodes.gltf", "recursive node graph"},
      {"BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", "not finite"},
      {"IncorrectVertexArrays/Cube.gltf", "not a multiple of 3"},
      {"SchemaFailures/sceneWrongType.gltf", "BoxTextured0.bin"},
  };
  for (const Case& c : cases) {
    const std::string path = (root / c.file).string();
    auto scene = load_scene_meshes(path);
    ASSERT_FALSE(scene.ok()) << path;
    EXPECT_EQ(scene.error().message.rfind(path + ": ", 0), 0u) << scene.error().message;
    EXPECT_NE(scene.error().message.find(c.fragment), std::string::npos) << scene.error().message;
    EXPECT_FALSE(load_character(path).ok());
  }
}

TEST(GltfLoaderCorpus, EveryAssimpGltfFileLoadsOrFailsCleanly) {
  const fs::path root = "/usr/share/assimp/models/glTF2";
  if (!fs::exists(root)) GTEST_SKIP() << root << " absent (Debian package assimp-testmodels)";
  int files = 0, characters = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    const std::string ext = entry.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    ++files;
    const std::string path = entry.path().string();
    auto c = load_character(path);
    if (c.ok()) {
      ++characters;
      for (const glm::uvec3& t : c.value().bind_mesh.triangles)
        ASSERT_LT(std::max({t.x, t.y, t.z}), c.value().vertex_count()) << path;
    } else {
      EXPECT_EQ(c.error().message.rfind(path + ": ", 0), 0u) << c.error().message;
    }
    auto s = load_scene_meshes(path);
    if (!s.ok()) {
      EXPECT_EQ(s.error().message.rfind(path + ": ", 0), 0u) << s.error().message;
    }
  }
  EXPECT_GT(files, 20);
  EXPECT_GE(characters, 1);  // simple_skin
}

// ---- The shared characters --------------------------------------------------------------------

struct SharedFile {
  const char* path;
  uint32_t triangles, vertices, joints;
};

const SharedFile kShared[] = {
    {"CesiumMan/CesiumMan.glb", 4672, 3273, 19},
    {"RiggedFigure/RiggedFigure.glb", 256, 370, 19},
    {"BrainStem/BrainStem.glb", 61666, 34159, 18},
    {"Fox/Fox.glb", 576, 1728, 24},
    {"SimpleSkin/SimpleSkin.gltf", 8, 10, 2},
};

TEST(GltfLoaderShared, CountsMatchTheDataReadme) {
  const fs::path root = SPHERIG_SHARED_DATA_DIR;
  if (!fs::exists(root)) GTEST_SKIP() << "shared data absent: " << root;
  for (const SharedFile& f : kShared) {
    auto r = load_character((root / f.path).string());
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Character& c = r.value();
    EXPECT_EQ(c.bind_mesh.triangles.size(), f.triangles) << f.path;
    EXPECT_EQ(c.vertex_count(), f.vertices) << f.path;
    EXPECT_EQ(c.slots.size(), f.joints) << f.path;
    EXPECT_EQ(c.vertex_sources.size(), c.vertex_count());
    EXPECT_TRUE(c.warnings.empty()) << f.path << ": " << c.warnings.front();
    // Weights: sum 1, sorted descending, non-negative.
    const uint32_t K = c.influences_per_vertex;
    for (uint32_t v = 0; v < c.vertex_count(); ++v) {
      float sum = 0.0f;
      for (uint32_t k = 0; k < K; ++k) {
        sum += c.weights[v * K + k];
        if (k > 0) {
          ASSERT_LE(c.weights[v * K + k], c.weights[v * K + k - 1]) << f.path << " vertex " << v;
        }
      }
      ASSERT_NEAR(sum, 1.0f, 1e-5f) << f.path << " vertex " << v;
    }
  }
}

TEST(GltfLoaderShared, FoxHasThreeNamedClips) {
  const fs::path path = fs::path(SPHERIG_SHARED_DATA_DIR) / "Fox/Fox.glb";
  if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  auto r = load_character(path.string());
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r.value().clips.size(), 3u);
  const char* names[] = {"Survey", "Walk", "Run"};
  const float durations[] = {3.4167f, 0.7083f, 1.1583f};
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(r.value().clips[size_t(i)].name, names[i]);
    EXPECT_NEAR(r.value().clips[size_t(i)].duration, durations[i], 1e-4f);
    EXPECT_EQ(r.value().clips[size_t(i)].channels.size(), 21u);
  }
}

TEST(GltfLoaderShared, RestPoseReproducesStoredPositionsUpToTheCommonBindTransform) {
  const fs::path root = SPHERIG_SHARED_DATA_DIR;
  if (!fs::exists(root)) GTEST_SKIP() << "shared data absent: " << root;
  for (const SharedFile& f : kShared) {
    auto r = load_character((root / f.path).string());
    ASSERT_TRUE(r.ok()) << r.error().message;
    const Character& c = r.value();
    Pose pose = make_pose(c);
    std::vector<glm::vec3> rest(c.vertex_count());
    skin_positions(c, pose.skinning, rest);
    // Identity skinning matrices give back the stored positions exactly (weights sum to 1).
    std::vector<glm::mat4> identity(c.slots.size(), glm::mat4(1.0f));
    std::vector<glm::vec3> bind(c.vertex_count());
    skin_positions(c, identity, bind);
    // Every file here has world*inverse_bind equal for all joints (README): the rest pose is
    // the stored mesh under that one transform.
    const glm::mat4 common = pose.skinning[c.joints[0]];
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : rest) lo = glm::min(lo, p), hi = glm::max(hi, p);
    const float diagonal = glm::length(hi - lo);
    for (uint32_t v = 0; v < c.vertex_count(); ++v) {
      ASSERT_LT(glm::length(bind[v] - c.bind_mesh.positions[v]), 1e-5f * diagonal) << f.path;
      const glm::vec3 expected = glm::vec3(common * glm::vec4(c.bind_mesh.positions[v], 1.0f));
      ASSERT_LT(glm::length(rest[v] - expected), 1e-4f * diagonal) << f.path << " vertex " << v;
    }
  }
}

}  // namespace
}  // namespace spherig
