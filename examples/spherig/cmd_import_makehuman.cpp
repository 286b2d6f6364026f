// `spherig import-makehuman --obj base.obj --skeleton RIG --weights WEIGHTS [--bvh POSE.bvh]...
// [--no-clips] [--scale S] -o out.glb`: a MakeHuman body (classic .mhskel/.mhw or MPFB2
// rig/weights JSON) as a skinned glTF character (makehuman_import.h), carrying the four
// authored clips walk, clap, hands_on_hips, cross_arms (clip_author.h) unless --no-clips, and
// each BVH pose as a clip named after its file. Docs: docs/makehuman.md.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"
#include "spherig/bvh_reader.h"
#include "spherig/character_gltf_writer.h"
#include "spherig/clip_author.h"
#include "spherig/makehuman_import.h"
#include "spherig/mesh_topology.h"

namespace spherig::cli {
namespace {

struct ImportCommand {
  std::string obj, skeleton, weights, output;
  std::vector<std::string> bvh;
  bool clips = false, no_clips = false;
  float scale = 1.0f;
};

int fail(const std::string& message) {
  std::fprintf(stderr, "spherig import-makehuman: %s\n", message.c_str());
  return 1;
}

int run_import(const ImportCommand& cmd) {
  MakeHumanImportOptions options;
  options.scale = cmd.scale;
  auto imported = import_makehuman(cmd.obj, cmd.skeleton, cmd.weights, options);
  if (!imported) return fail(imported.error().message);
  Character& ch = imported.value();
  const MeshTopology topo = analyze_topology(ch.bind_mesh);
  std::printf("body: %zu vertices, %zu triangles, %u components, %s, %s\n", ch.bind_mesh.positions.size(),
              ch.bind_mesh.triangles.size(), topo.components, topo.closed() ? "closed" : "open",
              topo.two_manifold() ? "2-manifold" : "not 2-manifold");
  std::printf("skeleton: %zu bones (%s)\n", ch.skeleton.nodes.size(), cmd.skeleton.c_str());
  for (const std::string& w : ch.warnings) std::printf("note: %s\n", w.c_str());

  std::vector<ClipContactNote> notes;
  if (!cmd.no_clips) {
    auto authored = author_clips(ch);
    if (!authored) return fail(authored.error().message);
    for (AuthoredClip& a : authored.value()) {
      std::printf("clip %s: %.2f s%s\n", a.clip.name.c_str(), a.clip.duration, a.contact.clip.empty() ? "" : a.summary.c_str());
      if (!a.contact.clip.empty()) notes.push_back(a.contact);
      a.clip.source = uint32_t(ch.clips.size());
      ch.clips.push_back(std::move(a.clip));
    }
  }
  for (const std::string& path : cmd.bvh) {
    auto bvh = read_bvh(path);
    if (!bvh) return fail(bvh.error().message);
    uint32_t matched = 0;
    auto clip = bvh_clip(bvh.value(), ch, std::filesystem::path(path).stem().string(), &matched);
    if (!clip) return fail(path + ": " + clip.error().message);
    std::printf("pose %s: %u of %zu BVH joints matched, %u frame(s)\n", clip.value().name.c_str(), matched,
                bvh.value().joints.size(), bvh.value().frame_count);
    clip.value().source = uint32_t(ch.clips.size());
    ch.clips.push_back(std::move(clip).value());
  }
  if (Status s = write_character_glb(ch, notes, cmd.output); !s) return fail(s.message());
  std::printf("wrote %s\n", cmd.output.c_str());
  return 0;
}

}  // namespace

void add_import_makehuman_command(CLI::App& app, int& exit_code) {
  auto cmd = std::make_shared<ImportCommand>();
  CLI::App* sub = app.add_subcommand("import-makehuman", "MakeHuman base.obj + rig + weights -> skinned glTF (.glb)");
  sub->add_option("--obj", cmd->obj, "hm08 base mesh (base.obj)")->required()->check(CLI::ExistingFile);
  sub->add_option("--skeleton", cmd->skeleton, "rig: default.mhskel or MPFB2 rig.*.json")->required()->check(CLI::ExistingFile);
  sub->add_option("--weights", cmd->weights, "weights: .mhw or MPFB2 weights.*.json")->required()->check(CLI::ExistingFile);
  sub->add_option("--bvh", cmd->bvh, "BVH poses to add as clips (matched by joint name)")->check(CLI::ExistingFile);
  sub->add_flag("--clips", cmd->clips, "author walk, clap, hands_on_hips, cross_arms (the default)");
  sub->add_flag("--no-clips", cmd->no_clips, "do not author the four clips");
  sub->add_option("--scale", cmd->scale, "multiply positions (0.1: hm08 decimetres to metres)")->check(CLI::PositiveNumber);
  sub->add_option("-o,--output", cmd->output, "output .glb")->required();
  sub->callback([cmd, &exit_code] { exit_code = run_import(*cmd); });
}

}  // namespace spherig::cli
