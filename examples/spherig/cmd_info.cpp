// `spherig info FILE`: what a character file holds: meshes, skin, joint tree, clips,
// closedness of the welded bind mesh, and whether the default node pose is the bind pose.
#include <memory>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "spherig/gltf_loader.h"
#include "spherig/mesh_topology.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"

namespace spherig::cli {
namespace {

void print_topology(const TriangleMesh& mesh) {
  const MeshTopology t = analyze_topology(mesh);
  std::printf("topology (bit-identical positions welded): %u welded vertices, %u components\n",
              t.welded_vertices, t.components);
  std::printf("  closed: %s; %u boundary edges in %u holes; %u non-manifold edges; "
              "%u inconsistently oriented edges; %u degenerate triangles\n",
              t.closed() ? "yes" : "no", t.boundary_edges, t.boundary_loops, t.non_manifold_edges,
              t.inconsistent_edges, t.degenerate_triangles);
}

void print_extent(const char* label, const std::vector<glm::vec3>& points) {
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const glm::vec3& p : points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  const glm::vec3 e = hi - lo;
  std::printf("%s: %.4g x %.4g x %.4g (min %.4g %.4g %.4g, max %.4g %.4g %.4g), diagonal %.4g\n",
              label, e.x, e.y, e.z, lo.x, lo.y, lo.z, hi.x, hi.y, hi.z,
              std::sqrt(e.x * e.x + e.y * e.y + e.z * e.z));
}

int count_meshes(const std::vector<PrimitiveRange>& primitives) {
  std::vector<uint32_t> meshes;
  for (const PrimitiveRange& p : primitives) meshes.push_back(p.mesh);
  std::sort(meshes.begin(), meshes.end());
  return int(std::unique(meshes.begin(), meshes.end()) - meshes.begin());
}

void print_character(const Character& c) {
  std::printf("skinned meshes: %d meshes, %zu primitives, %u vertices, %zu triangles, %s normals\n",
              count_meshes(c.primitives), c.primitives.size(), c.vertex_count(),
              c.bind_mesh.triangles.size(), c.normals.empty() ? "no" : "with");
  for (const PrimitiveRange& p : c.primitives)
    std::printf("  nodes[%u] meshes[%u].primitives[%u]: %u vertices, %u triangles\n", p.node, p.mesh,
                p.primitive, p.vertex_count, p.triangle_count);

  std::vector<bool> used(c.slots.size(), false);
  for (size_t i = 0; i < c.weights.size(); ++i)
    if (c.weights[i] > 0.0f) used[c.joints[i]] = true;
  std::vector<uint32_t> skins;
  for (const SkinSlot& s : c.slots)
    if (std::find(skins.begin(), skins.end(), s.skin) == skins.end()) skins.push_back(s.skin);
  std::printf("skin: %zu skin(s), %zu joints (%zu carry weights), up to %u influences per vertex\n",
              skins.size(), c.slots.size(), size_t(std::count(used.begin(), used.end(), true)),
              c.influences_per_vertex);

  std::printf("skeleton (%zu nodes; * = not a joint):\n", c.skeleton.nodes.size());
  std::vector<int> depth(c.skeleton.nodes.size(), 0);
  for (size_t i = 0; i < c.skeleton.nodes.size(); ++i) {
    const SkeletonNode& n = c.skeleton.nodes[i];
    depth[i] = n.parent < 0 ? 0 : depth[size_t(n.parent)] + 1;
    std::printf("  %*s%s%s (nodes[%u])\n", 2 * depth[i], "", n.name.c_str(), n.is_joint ? "" : " *",
                n.gltf_node);
  }

  std::printf("clips: %zu\n", c.clips.size());
  for (size_t i = 0; i < c.clips.size(); ++i) {
    const Clip& clip = c.clips[i];
    std::printf("  %zu %s: %.4f s (keys %.4f..%.4f s, %zu channels)\n", i, clip.name.c_str(),
                clip.duration, clip.start, clip.start + clip.duration, clip.channels.size());
  }

  print_topology(c.bind_mesh);

  // Default node pose vs bind pose: skinning matrices at rest are identity when they agree.
  Pose pose = make_pose(c);
  float to_identity = 0.0f, to_common = 0.0f;
  int first = -1;
  for (size_t s = 0; s < c.slots.size(); ++s) {
    if (!used[s]) continue;
    if (first < 0) first = int(s);
    for (int col = 0; col < 4; ++col)
      for (int row = 0; row < 4; ++row) {
        const float v = pose.skinning[s][col][row];
        to_identity = std::max(to_identity, std::fabs(v - (col == row ? 1.0f : 0.0f)));
        to_common = std::max(to_common, std::fabs(v - pose.skinning[size_t(first)][col][row]));
      }
  }
  std::printf("rest pose vs bind pose: max |world*inverse_bind - I| = %.3g, max difference "
              "between joints = %.3g (%s)\n",
              to_identity, to_common,
              to_identity <= 1e-4f ? "default node pose is the bind pose"
              : to_common <= 1e-4f ? "the bind pose up to one common transform"
                                   : "default node pose differs from the bind pose");
  std::vector<glm::vec3> rest(c.vertex_count());
  skin_positions(c, pose.skinning, rest);
  print_extent("rest-pose extent (model space)", rest);
  for (const std::string& w : c.warnings) std::printf("warning: %s\n", w.c_str());
}

void print_static(const SceneMeshes& s) {
  std::printf("static meshes: %u meshes, %zu primitives, %zu vertices, %zu triangles\n", s.mesh_count,
              s.primitives.size(), s.mesh.positions.size(), s.mesh.triangles.size());
  std::printf("skin: none (not a skinned character)\n");
  if (!s.mesh.positions.empty()) {
    print_topology(s.mesh);
    print_extent("extent (model space)", s.mesh.positions);
  }
  for (const std::string& w : s.warnings) std::printf("warning: %s\n", w.c_str());
}

}  // namespace

void add_info_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("info", "Print meshes, skin, joints, clips and closedness of a glTF file");
  auto file = std::make_shared<std::string>();  // owned by the callback below
  cmd->add_option("file", *file, "glTF 2.0 file (.gltf or .glb)")->required();
  cmd->callback([file, &exit_code] {
    auto scene = load_scene_meshes(*file);
    if (!scene) {
      std::fprintf(stderr, "spherig info: %s\n", scene.error().message.c_str());
      exit_code = 1;
      return;
    }
    std::printf("file: %s\n", file->c_str());
    if (scene.value().skinned_mesh_nodes == 0) {
      print_static(scene.value());
      return;
    }
    auto character = load_character(*file);
    if (!character) {
      std::fprintf(stderr, "spherig info: %s\n", character.error().message.c_str());
      exit_code = 1;
      return;
    }
    print_character(character.value());
  });
}

}  // namespace spherig::cli
