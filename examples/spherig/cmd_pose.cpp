// `spherig pose FILE [--clip NAME|INDEX] [--time T | --rest] -o pose.json`: world-space skinned
// position of every vertex, per source primitive in its POSITION order, as JSON
//   {"meshes":[{"mesh":M,"primitive":P,"positions":[x,y,z,...]}]}
// for comparison with other implementations. T is on the clip's own time axis (key times as
// stored); outside the clip the end values hold. --rest (the default without --time) skins
// with every node at its rest transform.
#include <memory>
#include <cstdio>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"

namespace spherig::cli {
namespace {

struct PoseOptions {
  std::string file;
  std::string clip;
  double time = 0.0;
  bool has_time = false;
  bool rest = false;
  std::string output;
};

int run_pose(const PoseOptions& o) {
  auto loaded = load_character(o.file);
  if (!loaded) {
    std::fprintf(stderr, "spherig pose: %s\n", loaded.error().message.c_str());
    return 1;
  }
  const Character& c = loaded.value();
  const Clip* clip = nullptr;
  if (!o.rest && (o.has_time || !o.clip.empty())) {
    if (c.clips.empty()) {
      std::fprintf(stderr, "spherig pose: %s: the file has no clips\n", o.file.c_str());
      return 1;
    }
    clip = o.clip.empty() ? &c.clips[0] : find_clip(c, o.clip);
    if (clip == nullptr) {
      std::fprintf(stderr, "spherig pose: %s: no clip named or numbered \"%s\" (%zu clips)\n",
                   o.file.c_str(), o.clip.c_str(), c.clips.size());
      return 1;
    }
  }
  Pose pose = make_pose(c);
  sample_pose(c, clip, float(o.time), TimeWrap::kClamp, pose);
  std::vector<glm::vec3> skinned(c.vertex_count());
  skin_positions(c, pose.skinning, skinned);

  std::string json = "{\"meshes\":[";
  char number[48];
  for (size_t i = 0; i < c.primitives.size(); ++i) {
    const PrimitiveRange& p = c.primitives[i];
    json += i == 0 ? "" : ",";
    json += "{\"mesh\":" + std::to_string(p.mesh) + ",\"primitive\":" + std::to_string(p.primitive) +
            ",\"positions\":[";
    for (uint32_t v = 0; v < p.vertex_count; ++v) {
      const glm::vec3& q = skinned[p.first_vertex + v];
      for (int k = 0; k < 3; ++k) {
        // %.9g round-trips a float exactly.
        std::snprintf(number, sizeof number, "%s%.9g", (v == 0 && k == 0) ? "" : ",", double(q[k]));
        json += number;
      }
    }
    json += "]}";
  }
  json += "]}\n";
  std::string problem;
  if (!write_atomically(o.output, json, &problem)) {
    std::fprintf(stderr, "spherig pose: %s\n", problem.c_str());
    return 1;
  }
  return 0;
}

}  // namespace

void add_pose_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("pose", "Write the skinned world-space positions of every vertex as JSON");
  auto o = std::make_shared<PoseOptions>();  // owned by the callback below
  cmd->add_option("file", o->file, "glTF 2.0 file (.gltf or .glb)")->required();
  cmd->add_option("--clip", o->clip, "clip name or index (default: the first clip)");
  auto* time = cmd->add_option("--time", o->time, "time in seconds on the clip's own time axis");
  auto* rest = cmd->add_flag("--rest", o->rest, "every node at its rest transform (default without --time)");
  time->excludes(rest);
  cmd->add_option("-o,--output", o->output, "output JSON file")->required();
  cmd->callback([o, time, &exit_code] {
    o->has_time = time->count() > 0;
    exit_code = run_pose(*o);
  });
}

}  // namespace spherig::cli
