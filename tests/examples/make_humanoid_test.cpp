// The default character: data/humanoid.glb is what the generator makes, its mesh is a closed
// self-intersection-free 2-manifold, its skin and clips are well formed, and the contact
// clips really bring the named parts into contact (the generator's own LBS; exact triangles).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "spherig/triangle_tests.h"
#include "make_humanoid/gltf_writer.h"
#include "make_humanoid/humanoid.h"
#include "make_humanoid/pose.h"
#include "spherig/mesh_topology.h"

namespace spherig::humanoid {
namespace {


const Humanoid& humanoid() {
  static const Humanoid h = make_humanoid();
  return h;
}

std::vector<uint8_t> read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Diagonal of the rest pose's bounding box.
double rest_diagonal() {
  glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
  for (const auto& p : humanoid().mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  return glm::distance(glm::dvec3(lo), glm::dvec3(hi));
}

// The joint with the largest weight summed over a triangle's vertices (ties: lowest index).
uint32_t dominant_joint(const Humanoid& h, const glm::uvec3& t) {
  std::array<double, kJointCount> sum{};
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 4; ++k) sum[h.weights.joints[t[c]][k]] += h.weights.weights[t[c]][k];
  return uint32_t(std::max_element(sum.begin(), sum.end()) - sum.begin());
}

std::vector<uint32_t> region(const std::set<uint32_t>& joints) {
  const Humanoid& h = humanoid();
  std::vector<uint32_t> out;
  for (uint32_t t = 0; t < h.mesh.triangles.size(); ++t)
    if (joints.count(dominant_joint(h, h.mesh.triangles[t]))) out.push_back(t);
  return out;
}

using Triangle = std::array<glm::vec3, 3>;
Triangle triangle(const std::vector<glm::vec3>& pos, const glm::uvec3& t) { return {pos[t.x], pos[t.y], pos[t.z]}; }
// The exact tests of lib/triangle_tests.h on triangle triples.
bool intersect(const Triangle& a, const Triangle& b) { return triangles_intersect(a[0], a[1], a[2], b[0], b[1], b[2]); }
double distance(const Triangle& a, const Triangle& b) { return triangle_distance(a[0], a[1], a[2], b[0], b[1], b[2]); }

// Uniform grid over triangle boxes: cell -> triangles whose box (grown by `margin`) overlaps it.
struct Grid {
  double cell;
  std::map<std::array<int, 3>, std::vector<uint32_t>> cells;
  std::array<int, 3> key(const glm::dvec3& p) const {
    return {int(std::floor(p.x / cell)), int(std::floor(p.y / cell)), int(std::floor(p.z / cell))};
  }
};
void box(const Triangle& t, double margin, glm::dvec3& lo, glm::dvec3& hi) {
  lo = glm::dvec3(glm::min(glm::min(t[0], t[1]), t[2])) - margin;
  hi = glm::dvec3(glm::max(glm::max(t[0], t[1]), t[2])) + margin;
}
template <typename F>
void for_cells(const Grid& g, const glm::dvec3& lo, const glm::dvec3& hi, F&& f) {
  const auto a = g.key(lo), b = g.key(hi);
  for (int x = a[0]; x <= b[0]; ++x)
    for (int y = a[1]; y <= b[1]; ++y)
      for (int z = a[2]; z <= b[2]; ++z) f(std::array<int, 3>{x, y, z});
}

// Smallest distance between triangles of regions `a` and `b` in pose `pos`, or `cap` when
// every pair is at least `cap` apart.
double region_distance(const std::vector<glm::vec3>& pos, const std::vector<uint32_t>& a, const std::vector<uint32_t>& b,
                       double cap) {
  const auto& tris = humanoid().mesh.triangles;
  Grid g{std::max(cap, 0.03), {}};
  for (uint32_t t : b) {
    glm::dvec3 lo, hi;
    box(triangle(pos, tris[t]), 0.0, lo, hi);
    for_cells(g, lo, hi, [&](const auto& k) { g.cells[k].push_back(t); });
  }
  double best = cap;
  for (uint32_t t : a) {
    const Triangle ta = triangle(pos, tris[t]);
    glm::dvec3 lo, hi;
    box(ta, cap, lo, hi);
    for_cells(g, lo, hi, [&](const auto& k) {
      const auto it = g.cells.find(k);
      if (it == g.cells.end()) return;
      for (uint32_t u : it->second) best = std::min(best, distance(ta, triangle(pos, tris[u])));
    });
  }
  return best;
}

const Clip& clip(const std::string& name) {
  for (const Clip& c : humanoid().clips)
    if (c.name == name) return c;
  ADD_FAILURE() << "no clip " << name;
  return humanoid().clips.front();
}

std::vector<glm::vec3> skinned(const Clip& c, size_t frame) {
  const Humanoid& h = humanoid();
  std::vector<glm::vec3> out(h.mesh.positions.size());
  skin_positions(h.skeleton, c.frames[frame], h.mesh.positions, h.weights, out);
  return out;
}

TEST(HumanoidGlb, RegeneratedBytesEqualCommittedFile) {
#ifndef SPHERIG_HUMANOID_REFERENCE_BUILD
  GTEST_SKIP() << "data/humanoid.glb is the output of the plain RelWithDebInfo build (what scripts/setup.sh "
                  "builds); other optimisation levels and sanitizers round some libm results differently";
#endif
  const std::vector<uint8_t> committed = read_file(std::string(SPHERIG_DATA_DIR) + "/humanoid.glb");
  ASSERT_FALSE(committed.empty()) << SPHERIG_DATA_DIR "/humanoid.glb is missing";
  const auto bytes = write_glb(humanoid());
  ASSERT_TRUE(bytes.ok()) << bytes.error().message;
  EXPECT_TRUE(bytes.value() == committed) << "regenerate with: make_humanoid -o data/humanoid.glb";
}

TEST(HumanoidGlb, ParsesAsSkinnedGltfWithLinearClips) {
  const std::vector<uint8_t> bytes = read_file(std::string(SPHERIG_DATA_DIR) + "/humanoid.glb");
  tinygltf::Model m;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&m, &err, &warn, bytes.data(), unsigned(bytes.size()))) << err;
  ASSERT_EQ(m.buffers.size(), 1u);
  ASSERT_EQ(m.meshes.size(), 1u);
  ASSERT_EQ(m.skins.size(), 1u);
  const auto& prim = m.meshes[0].primitives.at(0);
  const auto& position = m.accessors.at(size_t(prim.attributes.at("POSITION")));
  EXPECT_EQ(position.minValues.size(), 3u);
  EXPECT_EQ(position.maxValues.size(), 3u);
  EXPECT_EQ(m.accessors.at(size_t(prim.attributes.at("JOINTS_0"))).componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  EXPECT_EQ(m.accessors.at(size_t(prim.attributes.at("WEIGHTS_0"))).componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  EXPECT_TRUE(prim.attributes.count("NORMAL"));
  EXPECT_GE(m.skins[0].inverseBindMatrices, 0);
  EXPECT_EQ(m.skins[0].joints.size(), size_t(kJointCount));
  for (const auto& node : m.nodes)
    if (node.mesh >= 0) {
      EXPECT_EQ(std::count(m.skins[0].joints.begin(), m.skins[0].joints.end(), &node - m.nodes.data()), 0);
    }
  ASSERT_EQ(m.animations.size(), 4u);
  for (const auto& a : m.animations)
    for (const auto& s : a.samplers) {
      EXPECT_EQ(s.interpolation, "LINEAR") << a.name;
      EXPECT_EQ(m.accessors.at(size_t(s.input)).minValues.size(), 1u) << a.name;
    }
}

TEST(HumanoidMesh, IsOneClosedTwoManifoldOfTenToThirtyThousandTriangles) {
  const TriangleMesh& mesh = humanoid().mesh;
  const MeshTopology t = analyze_topology(mesh);
  EXPECT_TRUE(t.two_manifold());
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.degenerate_triangles, 0u);
  EXPECT_GE(mesh.triangles.size(), 10000u);
  EXPECT_LE(mesh.triangles.size(), 30000u);
  std::printf("humanoid: %zu vertices, %zu triangles\n", mesh.positions.size(), mesh.triangles.size());
}

TEST(HumanoidMesh, StandsOnTheFloorAboutOneSeventyFiveTall) {
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : humanoid().mesh.positions) {
    lo = std::min(lo, p.y);
    hi = std::max(hi, p.y);
  }
  EXPECT_NEAR(lo, 0.0f, 0.01f);
  EXPECT_NEAR(hi - lo, 1.75f, 0.03f);
}

TEST(HumanoidMesh, RestPoseHasNoSelfIntersection) {
  const TriangleMesh& mesh = humanoid().mesh;
  Grid g{0.04, {}};
  std::vector<glm::dvec3> lo(mesh.triangles.size()), hi(mesh.triangles.size());
  for (uint32_t t = 0; t < mesh.triangles.size(); ++t) {
    box(triangle(mesh.positions, mesh.triangles[t]), 0.0, lo[t], hi[t]);
    for_cells(g, lo[t], hi[t], [&](const auto& k) { g.cells[k].push_back(t); });
  }
  size_t intersecting = 0;
  for (const auto& [key, list] : g.cells)
    for (size_t i = 0; i < list.size(); ++i)
      for (size_t j = i + 1; j < list.size(); ++j) {
        const uint32_t a = list[i], b = list[j];
        // Test each pair once: in the first cell of the overlap of their boxes.
        if (g.key(glm::max(lo[a], lo[b])) != key) continue;
        const auto& ta = mesh.triangles[a];
        const auto& tb = mesh.triangles[b];
        bool shared = false;
        for (int x = 0; x < 3; ++x)
          for (int y = 0; y < 3; ++y) shared |= ta[x] == tb[y];
        if (shared) continue;
        intersecting += intersect(triangle(mesh.positions, ta), triangle(mesh.positions, tb));
      }
  EXPECT_EQ(intersecting, 0u);
}

TEST(HumanoidSkin, WeightsAreNormalisedWithAtMostFourInfluences) {
  const Humanoid& h = humanoid();
  ASSERT_EQ(h.weights.weights.size(), h.mesh.positions.size());
  for (size_t v = 0; v < h.weights.weights.size(); ++v) {
    const glm::vec4 w = h.weights.weights[v];
    EXPECT_NEAR(double(w[0]) + w[1] + w[2] + w[3], 1.0, 1e-6) << "vertex " << v;
    for (int k = 0; k < 4; ++k) {
      EXPECT_GE(w[k], 0.0f);
      EXPECT_LT(h.weights.joints[v][k], kJointCount);
    }
  }
}

TEST(HumanoidSkin, EachRegionIsDominatedByItsBone) {
  // A hand's palm and a foot's sole follow the hand and the foot alone.
  const Humanoid& h = humanoid();
  for (size_t v = 0; v < h.mesh.positions.size(); ++v) {
    const glm::vec3 p = h.mesh.positions[v];
    if (std::abs(p.x) > 0.82f) {
      EXPECT_TRUE(h.weights.joints[v][0] == kLeftHand || h.weights.joints[v][0] == kRightHand);
    }
    if (p.y < 0.02f) {
      EXPECT_TRUE(h.weights.joints[v][0] == kLeftFoot || h.weights.joints[v][0] == kRightFoot);
    }
    if (p.y > 1.7f) {
      EXPECT_EQ(h.weights.joints[v][0], kHead);
    }
  }
}

TEST(HumanoidSkeleton, HasTheNineteenConventionalJointsRootedAtHips) {
  const Skeleton& s = humanoid().skeleton;
  const char* names[] = {"Hips", "Spine", "Chest", "Neck", "Head", "LeftShoulder", "LeftUpperArm", "LeftLowerArm",
                         "LeftHand", "RightShoulder", "RightUpperArm", "RightLowerArm", "RightHand", "LeftUpperLeg",
                         "LeftLowerLeg", "LeftFoot", "RightUpperLeg", "RightLowerLeg", "RightFoot"};
  ASSERT_EQ(s.size(), 19u);
  for (const char* n : names) EXPECT_EQ(std::count(s.names.begin(), s.names.end(), n), 1) << n;
  EXPECT_EQ(s.names[0], "Hips");
  EXPECT_EQ(s.parents[0], -1);
  for (uint32_t j = 1; j < s.size(); ++j) EXPECT_TRUE(s.parents[j] >= 0 && s.parents[j] < int(j)) << s.names[j];
}

TEST(HumanoidClips, FourClipsOfTwoToThreeSecondsWithHemisphereConsistentKeys) {
  const char* names[] = {"walk", "clap", "hands_on_hips", "cross_arms"};
  for (const char* n : names) {
    const Clip& c = clip(n);
    EXPECT_GE(c.duration(), 2.0) << n;
    EXPECT_LE(c.duration(), 3.0) << n;
    for (size_t f = 0; f < c.frames.size(); ++f)
      for (uint32_t j = 0; j < kJointCount; ++j) {
        EXPECT_NEAR(glm::length(c.frames[f].rotations[j]), 1.0, 1e-9);
        if (f > 0) {
          EXPECT_GE(glm::dot(c.frames[f].rotations[j], c.frames[f - 1].rotations[j]), 0.0) << n << " frame " << f;
        }
      }
  }
  // walk loops: the last frame is the first.
  const Clip& w = clip("walk");
  for (uint32_t j = 0; j < kJointCount; ++j) EXPECT_EQ(w.frames.front().rotations[j], w.frames.back().rotations[j]);
}

struct ContactCase {
  const char* clip;
  std::set<uint32_t> a, b;
};

TEST(HumanoidClips, ContactClipsTouchAtTheKeyFrameAndNotAtTheFirst) {
  const double threshold = 0.005 * rest_diagonal();
  const ContactCase cases[] = {
      {"clap", {kLeftHand}, {kRightHand}},
      {"hands_on_hips", {kLeftHand}, {kHips, kSpine}},
      {"hands_on_hips", {kRightHand}, {kHips, kSpine}},
      {"cross_arms", {kLeftLowerArm}, {kRightLowerArm}},
  };
  for (const ContactCase& cc : cases) {
    const Clip& c = clip(cc.clip);
    ASSERT_GE(c.key_frame, 0) << cc.clip;
    const auto a = region(cc.a), b = region(cc.b);
    ASSERT_FALSE(a.empty());
    ASSERT_FALSE(b.empty());
    const double at_key = region_distance(skinned(c, size_t(c.key_frame)), a, b, 0.1);
    const double at_start = region_distance(skinned(c, 0), a, b, 0.1);
    std::printf("%s: key frame %d distance %.5f m, frame 0 distance %s%.4f m (threshold %.4f m)\n", cc.clip, c.key_frame,
                at_key, at_start >= 0.1 ? ">= " : "", at_start, threshold);
    EXPECT_LE(at_key, threshold) << cc.clip;
    EXPECT_GT(at_start, threshold) << cc.clip;
  }
}

TEST(HumanoidClips, ClapHasAtLeastTwoClaps) {
  const Clip& c = clip("clap");
  const auto a = region({kLeftHand}), b = region({kRightHand});
  const double threshold = 0.005 * rest_diagonal();
  int claps = 0;
  bool touching = false;
  for (size_t f = 0; f < c.frames.size(); f += 1) {
    const bool now = region_distance(skinned(c, f), a, b, 0.05) <= threshold;
    claps += now && !touching;
    touching = now;
  }
  EXPECT_GE(claps, 2);
}

TEST(HumanoidClips, WalkKeepsHandsOffTheTorsoAndLegsApart) {
  const Clip& c = clip("walk");
  const double threshold = 0.005 * rest_diagonal();
  const auto hands = region({kLeftHand, kRightHand, kLeftLowerArm, kRightLowerArm});
  const auto torso = region({kHips, kSpine, kChest});
  const auto left_leg = region({kLeftUpperLeg, kLeftLowerLeg, kLeftFoot});
  const auto right_leg = region({kRightUpperLeg, kRightLowerLeg, kRightFoot});
  double hand_min = 1.0, leg_min = 1.0;
  for (size_t f = 0; f < c.frames.size(); f += 2) {
    const auto pos = skinned(c, f);
    hand_min = std::min(hand_min, region_distance(pos, hands, torso, 0.1));
    leg_min = std::min(leg_min, region_distance(pos, left_leg, right_leg, 0.1));
  }
  std::printf("walk: closest hand-torso %.4f m, leg-leg %.4f m (threshold %.4f m)\n", hand_min, leg_min, threshold);
  EXPECT_GT(hand_min, threshold);
  EXPECT_GT(leg_min, threshold);
}

}  // namespace
}  // namespace spherig::humanoid
