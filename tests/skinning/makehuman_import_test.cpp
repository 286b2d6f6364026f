// MakeHuman import: the hm08 body group as a closed 2-manifold skin, weights pruned to 4 and
// renormalised (checked against the raw files read here with nlohmann directly), joints at the
// mean of their vertices, the bind pose reproducing base.obj, the same for the MPFB2 rigs, and
// bad input rejected with the file and line or key named.
#include "spherig/makehuman_import.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "skinning/makehuman_data.h"
#include "spherig/character_gltf_writer.h"
#include "spherig/gltf_loader.h"
#include "spherig/mesh_topology.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"
#include "support/scratch_dir.h"

namespace spherig {
namespace {

using test::have_makehuman;
using test::makehuman_dir;

#define REQUIRE_MAKEHUMAN()                                                 \
  do {                                                                      \
    if (!have_makehuman()) {                                                \
      GTEST_SKIP() << "MakeHuman files absent in " << makehuman_dir();      \
    }                                                                       \
  } while (false)

Character import_classic() {
  const std::string d = makehuman_dir();
  auto c = import_makehuman(d + "/base.obj", d + "/default.mhskel", d + "/default_weights.mhw");
  EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().message);
  return c.ok() ? std::move(c).value() : Character{};
}

// An independent OBJ read: every "v" line, and the vertex ids used by the faces of group body.
struct RawObj {
  std::vector<glm::vec3> v;
  std::set<uint32_t> body;
};
RawObj raw_obj() {
  RawObj r;
  std::ifstream f(makehuman_dir() + "/base.obj");
  std::string line, group;
  while (std::getline(f, line)) {
    std::istringstream s(line);
    std::string tag;
    s >> tag;
    if (tag == "v") {
      glm::vec3 p;
      s >> p.x >> p.y >> p.z;
      r.v.push_back(p);
    } else if (tag == "g") {
      s >> group;
    } else if (tag == "f" && group == "body") {
      std::string ref;
      while (s >> ref) r.body.insert(uint32_t(std::stoul(ref.substr(0, ref.find('/'))) - 1));
    }
  }
  return r;
}

float diagonal(const TriangleMesh& m) {
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : m.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  return glm::distance(lo, hi);
}

double signed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (const glm::uvec3& t : m.triangles)
    v += glm::dot(glm::dvec3(m.positions[t.x]), glm::cross(glm::dvec3(m.positions[t.y]), glm::dvec3(m.positions[t.z]))) / 6.0;
  return v;
}

// Largest |rest-pose skinned - bind| over the vertices.
float rest_pose_error(const Character& c) {
  Pose pose = make_pose(c);
  sample_pose(c, nullptr, 0.0f, TimeWrap::kClamp, pose);
  std::vector<glm::vec3> out(c.vertex_count());
  skin_positions(c, pose.skinning, out);
  float worst = 0.0f;
  for (size_t v = 0; v < out.size(); ++v) worst = std::max(worst, glm::distance(out[v], c.bind_mesh.positions[v]));
  return worst;
}

void expect_normalised_weights(const Character& c) {
  ASSERT_EQ(c.influences_per_vertex, 4u);
  for (uint32_t v = 0; v < c.vertex_count(); ++v) {
    double sum = 0.0;
    for (uint32_t k = 0; k < 4; ++k) {
      const float w = c.weights[v * 4 + k];
      ASSERT_GE(w, 0.0f);
      if (k > 0) {
        ASSERT_LE(w, c.weights[v * 4 + k - 1]) << "vertex " << v << ": weights not sorted";
      }
      ASSERT_LT(c.joints[v * 4 + k], c.slots.size());
      sum += w;
    }
    ASSERT_NEAR(sum, 1.0, 1e-6) << "vertex " << v;
  }
}

TEST(MakeHumanImport, KeepsTheBodyGroupOnlyWithQuadsSplit) {
  REQUIRE_MAKEHUMAN();
  const Character c = import_classic();
  EXPECT_EQ(c.vertex_count(), 13380u);
  EXPECT_EQ(c.bind_mesh.triangles.size(), 26756u);
  EXPECT_EQ(c.skeleton.nodes.size(), 163u);
  EXPECT_EQ(c.slots.size(), 163u);
  EXPECT_EQ(c.normals.size(), c.vertex_count());
}

TEST(MakeHumanImport, BodyIsClosedTwoManifoldAndFacesOutwards) {
  REQUIRE_MAKEHUMAN();
  const Character c = import_classic();
  const MeshTopology t = analyze_topology(c.bind_mesh);
  EXPECT_TRUE(t.closed());
  EXPECT_TRUE(t.two_manifold());
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.degenerate_triangles, 0u);
  EXPECT_GT(signed_volume(c.bind_mesh), 0.0);  // counter-clockwise seen from outside
}

TEST(MakeHumanImport, BindMeshIsTheObjBodyBitForBit) {
  REQUIRE_MAKEHUMAN();
  const Character c = import_classic();
  const RawObj raw = raw_obj();
  ASSERT_EQ(raw.body.size(), c.vertex_count());
  uint32_t k = 0;
  for (uint32_t v : raw.body) {
    ASSERT_EQ(c.bind_mesh.positions[k], raw.v[v]) << "vertex " << v;
    ++k;
  }
}

TEST(MakeHumanImport, RestPoseReproducesTheBindMesh) {
  REQUIRE_MAKEHUMAN();
  const Character c = import_classic();
  EXPECT_LT(rest_pose_error(c), 1e-6f * diagonal(c.bind_mesh));
}

TEST(MakeHumanImport, WeightsAreTheFourLargestRenormalised) {
  REQUIRE_MAKEHUMAN();
  const Character c = import_classic();
  expect_normalised_weights(c);
  // Reference: the raw .mhw, per body vertex, sorted and cut to 4 here.
  std::ifstream f(makehuman_dir() + "/default_weights.mhw");
  const nlohmann::json j = nlohmann::json::parse(f);
  std::map<uint32_t, std::vector<std::pair<float, std::string>>> raw;
  for (const auto& [bone, list] : j["weights"].items())
    for (const auto& e : list) raw[e[0].get<uint32_t>()].emplace_back(e[1].get<float>(), bone);
  uint32_t more_than_four = 0;
  for (uint32_t v = 0; v < c.vertex_count(); ++v) {
    auto list = raw[v];
    ASSERT_FALSE(list.empty()) << "vertex " << v << " has no weights in the file";
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    if (list.size() > 4) ++more_than_four;
    const auto full = list;
    list.resize(std::min<size_t>(list.size(), 4));
    double sum = 0.0;
    for (const auto& e : list) sum += e.first;
    for (size_t k = 0; k < list.size(); ++k) {
      EXPECT_NEAR(c.weights[v * 4 + k], list[k].first / sum, 1e-6) << "vertex " << v;
      // Equal weights may come in either order; check the bone when the weight is unique.
      if ((k == 0 || full[k - 1].first != full[k].first) && (k + 1 == full.size() || full[k + 1].first != full[k].first)) {
        EXPECT_EQ(c.skeleton.nodes[c.slots[c.joints[v * 4 + k]].node].name, list[k].second) << "vertex " << v;
      }
    }
  }
  EXPECT_EQ(more_than_four, 2460u);  // as counted in ../shared/data/README.md
}

TEST(MakeHumanImport, JointsSitAtTheMeanOfTheirVertices) {
  REQUIRE_MAKEHUMAN();
  const Character c = import_classic();
  std::ifstream f(makehuman_dir() + "/default.mhskel");
  const nlohmann::json j = nlohmann::json::parse(f);
  const RawObj raw = raw_obj();
  Pose pose = make_pose(c);
  sample_pose(c, nullptr, 0.0f, TimeWrap::kClamp, pose);
  for (size_t n = 0; n < c.skeleton.nodes.size(); ++n) {
    const std::string& name = c.skeleton.nodes[n].name;
    const std::string head = j["bones"][name]["head"].get<std::string>();
    glm::dvec3 mean(0.0);
    for (const auto& id : j["joints"][head]) mean += glm::dvec3(raw.v[id.get<uint32_t>()]);
    mean /= double(j["joints"][head].size());
    const glm::dvec3 at(pose.world[n][3]);
    EXPECT_LT(glm::distance(at, mean), 1e-5) << name;
  }
}

// Through the .glb: the loaded file's bind mesh is still base.obj's body bit for bit, its rest
// pose reproduces it, and writing the same import twice gives the same bytes.
TEST(MakeHumanImport, GlbKeepsTheBindMeshAndIsDeterministic) {
  REQUIRE_MAKEHUMAN();
  const Character c = import_classic();
  const auto dir = test::scratch_dir("makehuman");
  const std::string a = (dir / "a.glb").string(), b = (dir / "b.glb").string();
  ASSERT_TRUE(write_character_glb(c, {}, a).ok());
  ASSERT_TRUE(write_character_glb(import_classic(), {}, b).ok());
  auto loaded = load_character(a);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded.value().bind_mesh.positions, c.bind_mesh.positions);
  EXPECT_EQ(loaded.value().bind_mesh.triangles, c.bind_mesh.triangles);
  EXPECT_LT(rest_pose_error(loaded.value()), 1e-6f * diagonal(c.bind_mesh));
  auto bytes = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  EXPECT_EQ(bytes(a), bytes(b));
}

TEST(MakeHumanImport, ScaleMultipliesEveryPosition) {
  REQUIRE_MAKEHUMAN();
  const std::string d = makehuman_dir();
  MakeHumanImportOptions o;
  o.scale = 0.1f;
  auto c = import_makehuman(d + "/base.obj", d + "/default.mhskel", d + "/default_weights.mhw", o);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_NEAR(diagonal(c.value().bind_mesh), 0.1f * diagonal(import_classic().bind_mesh), 1e-4);
  EXPECT_LT(rest_pose_error(c.value()), 1e-6f * diagonal(c.value().bind_mesh));
}

// MPFB2 rigs (game_engine, default) on the same base.obj.
class MakeHumanMpfb2 : public ::testing::TestWithParam<const char*> {};

TEST_P(MakeHumanMpfb2, ImportsClosedNormalisedAndReproducesTheBindPose) {
  const std::string name = GetParam();
  if (!test::have_mpfb2(name)) GTEST_SKIP() << "MPFB2 rig " << name << " absent in " << test::mpfb2_dir() << " (scripts/fetch_mpfb2.sh)";
  const std::string d = test::mpfb2_dir();
  // The wheel's own base.obj (byte-identical to ../shared/data's), else the shared one.
  const std::string obj = std::filesystem::exists(d + "/base.obj") ? d + "/base.obj" : makehuman_dir() + "/base.obj";
  if (!std::filesystem::exists(obj)) GTEST_SKIP() << "no base.obj";
  auto c = import_makehuman(obj, d + "/rig." + name + ".json", d + "/weights." + name + ".json");
  ASSERT_TRUE(c.ok()) << c.error().message;
  const Character& ch = c.value();
  EXPECT_EQ(ch.vertex_count(), 13380u);
  EXPECT_TRUE(analyze_topology(ch.bind_mesh).two_manifold());
  expect_normalised_weights(ch);
  EXPECT_LT(rest_pose_error(ch), 1e-6f * diagonal(ch.bind_mesh));
  // The rig's own default positions (Blender space, metres) agree with the vertex-defined heads.
  std::ifstream f(d + "/rig." + name + ".json");
  const nlohmann::json j = nlohmann::json::parse(f);
  Pose pose = make_pose(ch);
  sample_pose(ch, nullptr, 0.0f, TimeWrap::kClamp, pose);
  double worst = 0.0;
  for (size_t n = 0; n < ch.skeleton.nodes.size(); ++n) {
    const auto& p = j[ch.skeleton.nodes[n].name]["head"]["default_position"];
    const glm::dvec3 blender(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    const glm::dvec3 expected = 10.0 * glm::dvec3(blender.x, blender.z, -blender.y);
    worst = std::max(worst, glm::distance(glm::dvec3(pose.world[n][3]), expected));
  }
  EXPECT_LT(worst, 0.06 * diagonal(ch.bind_mesh)) << "default positions differ from the vertex-defined heads";
}

INSTANTIATE_TEST_SUITE_P(Rigs, MakeHumanMpfb2, ::testing::Values("game_engine", "default"),
                         [](const ::testing::TestParamInfo<const char*>& rig) { return std::string(rig.param); });

// Bad input: the message names the file and the line or key.
std::string write(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  return path;
}

TEST(MakeHumanImportErrors, BadObjNumberNamesFileAndLine) {
  const auto dir = test::scratch_dir("makehuman");
  const std::string p = write(dir, "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 x\nf 1 2 3\n");
  auto r = read_makehuman_obj(p);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find(p + ":3:"), std::string::npos) << r.error().message;
}

TEST(MakeHumanImportErrors, FaceIndexOutOfRangeIsAnError) {
  const auto dir = test::scratch_dir("makehuman");
  auto r = read_makehuman_obj(write(dir, "range.obj", "v 0 0 0\nv 1 0 0\ng body\nf 1 2 7\n"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("out of range"), std::string::npos) << r.error().message;
  auto neg = read_makehuman_obj(write(dir, "neg.obj", "v 0 0 0\nf -1 -2 -3\n"));
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.error().message.find(":2:"), std::string::npos) << neg.error().message;
}

const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng body\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

TEST(MakeHumanImportErrors, RigErrorsNameTheKey) {
  const auto dir = test::scratch_dir("makehuman");
  auto obj = read_makehuman_obj(write(dir, "tet.obj", kTriangleObj));
  ASSERT_TRUE(obj.ok()) << obj.error().message;
  const std::string unknown_parent = write(dir, "parent.mhskel",
      R"({"bones": {"a": {"head": "h", "tail": "t", "parent": "nope"}}, "joints": {"h": [0], "t": [1]}})");
  auto r1 = read_makehuman_rig(unknown_parent, obj.value());
  ASSERT_FALSE(r1.ok());
  EXPECT_NE(r1.error().message.find("bones.a.parent"), std::string::npos) << r1.error().message;
  const std::string bad_vertex = write(dir, "vertex.mhskel", R"({"bones": {"a": {"head": "h", "tail": "t"}}, "joints": {"h": [0], "t": [9]}})");
  auto r2 = read_makehuman_rig(bad_vertex, obj.value());
  ASSERT_FALSE(r2.ok());
  EXPECT_NE(r2.error().message.find("joints.t"), std::string::npos) << r2.error().message;
  const std::string not_json = write(dir, "broken.json", "{\"a\": [1, 2,\n");
  auto r3 = read_makehuman_rig(not_json, obj.value());
  ASSERT_FALSE(r3.ok());
  EXPECT_NE(r3.error().message.find("line 2"), std::string::npos) << r3.error().message;
  const std::string strategy = write(dir, "rig.json", R"({"a": {"head": {"strategy": "GUESS"}, "tail": {"strategy": "VERTEX", "vertex_index": 1}, "parent": ""}})");
  auto r4 = read_makehuman_rig(strategy, obj.value());
  ASSERT_FALSE(r4.ok());
  EXPECT_NE(r4.error().message.find("a.head.strategy"), std::string::npos) << r4.error().message;
}

TEST(MakeHumanImportErrors, WeightErrorsNameTheKey) {
  const auto dir = test::scratch_dir("makehuman");
  auto w1 = read_makehuman_weights(write(dir, "w1.mhw", R"({"weights": {"a": [[0, 0.5], [1, -2]]}})"));
  ASSERT_FALSE(w1.ok());
  EXPECT_NE(w1.error().message.find("weights.a[1]"), std::string::npos) << w1.error().message;
  auto obj = read_makehuman_obj(write(dir, "tet.obj", kTriangleObj));
  ASSERT_TRUE(obj.ok());
  auto rig = read_makehuman_rig(write(dir, "r.mhskel", R"({"bones": {"a": {"head": "h", "tail": "t"}}, "joints": {"h": [0], "t": [1]}})"),
                                obj.value());
  ASSERT_TRUE(rig.ok()) << rig.error().message;
  auto w2 = read_makehuman_weights(write(dir, "w2.mhw", R"({"weights": {"b": [[0, 1.0]]}})"));
  ASSERT_TRUE(w2.ok());
  auto c = build_makehuman_character(obj.value(), rig.value(), w2.value());
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().message.find("weights.b"), std::string::npos) << c.error().message;
}

// Every prefix of valid OBJ, rig and weights files is read or refused; none crashes.
TEST(MakeHumanImportErrors, EveryTruncationIsReadOrRefused) {
  const auto dir = test::scratch_dir("makehuman");
  const std::string obj_text = kTriangleObj;
  const std::string rig_text = R"({"bones": {"a": {"head": "h", "tail": "t"}, "b": {"head": "t", "tail": "u", "parent": "a",
      "rotation_plane": "p"}}, "joints": {"h": [0], "t": [1], "u": [2]}, "planes": {"p": ["h", "t", "u"]}})";
  const std::string mpfb_text = R"({"a": {"head": {"strategy": "MEAN", "vertex_indices": [0, 3]}, "tail": {"strategy": "VERTEX",
      "vertex_index": 1}, "parent": "", "roll": 0.5}})";
  const std::string weights_text = R"({"weights": {"b": [[1, 0.25], [2, 0.5]], "a": [[2, 0.5]]}})";
  auto obj = read_makehuman_obj(write(dir, "tet.obj", obj_text));
  ASSERT_TRUE(obj.ok());
  for (size_t n = 0; n < obj_text.size(); ++n) (void)read_makehuman_obj(write(dir, "cut.obj", obj_text.substr(0, n)));
  for (const std::string* text : {&rig_text, &mpfb_text})
    for (size_t n = 0; n <= text->size(); ++n) {
      auto rig = read_makehuman_rig(write(dir, "cut.json", text->substr(0, n)), obj.value());
      if (!rig.ok()) continue;
      auto w = read_makehuman_weights(write(dir, "w.json", weights_text));
      ASSERT_TRUE(w.ok());
      (void)build_makehuman_character(obj.value(), rig.value(), w.value());
    }
  for (size_t n = 0; n < weights_text.size(); ++n) (void)read_makehuman_weights(write(dir, "cut.mhw", weights_text.substr(0, n)));
}

TEST(MakeHumanImport, TinyRigBuildsAndUnweightedVerticesGoToTheRoot) {
  const auto dir = test::scratch_dir("makehuman");
  auto obj = read_makehuman_obj(write(dir, "tet.obj", kTriangleObj));
  ASSERT_TRUE(obj.ok());
  auto rig = read_makehuman_rig(write(dir, "r.mhskel", R"({"bones": {"a": {"head": "h", "tail": "t"}, "b": {"head": "t", "tail": "u", "parent": "a"}},
      "joints": {"h": [0], "t": [1], "u": [2]}})"), obj.value());
  ASSERT_TRUE(rig.ok()) << rig.error().message;
  auto w = read_makehuman_weights(write(dir, "w.mhw", R"({"weights": {"b": [[1, 0.25], [2, 0.5]], "a": [[2, 0.5]]}})"));
  ASSERT_TRUE(w.ok());
  auto c = build_makehuman_character(obj.value(), rig.value(), w.value());
  ASSERT_TRUE(c.ok()) << c.error().message;
  const Character& ch = c.value();
  EXPECT_EQ(ch.weights[0], 1.0f);  // vertex 0: no weights, root bone a
  EXPECT_EQ(ch.joints[0], 0u);
  EXPECT_EQ(ch.weights[4], 1.0f);  // vertex 1: 0.25 of b renormalised
  EXPECT_EQ(ch.joints[4], 1u);
  EXPECT_EQ(ch.weights[8], 0.5f);  // vertex 2: a and b at 0.5, lower bone first
  EXPECT_EQ(ch.joints[8], 0u);
  EXPECT_EQ(ch.joints[9], 1u);
  EXPECT_FALSE(ch.warnings.empty());
  EXPECT_LT(rest_pose_error(ch), 1e-6f);
}

}  // namespace
}  // namespace spherig
