// `spherig export FILE [--spheres spheres.json] [--clip NAME|all] [--fps 30] -o out.glb`: the
// character with its spheres as an animated binary glTF (gltf_export.h): every clip's frames at
// t = start + k / fps (end inclusive, as spherig play) refitted by the per-frame runtime, with
// the spheres in self-contact on each frame (default filter) switched to the contact material.
// Docs: docs/render.md ("Animated glTF").
#include <memory>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "export_recorder.h"
#include "fit_options.h"
#include "sphere_setup.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"

namespace spherig::cli {
namespace {

struct ExportCommand {
  std::string file;
  std::string spheres;
  std::string offsets = "direction";  // contact offsets of the contact flags (sphere_setup.h)
  std::string clip = "all";
  double fps = 30.0;
  std::string output;
  FitArguments fit;
};

int fail(const std::string& message) {
  std::fprintf(stderr, "spherig export: %s\n", message.c_str());
  return 1;
}

int run_export(const ExportCommand& cmd) {
  if (!(cmd.fps > 0.0) || !std::isfinite(cmd.fps) || cmd.fps > 1000.0)
    return fail("--fps " + std::to_string(cmd.fps) + ": must be in (0, 1000]");
  auto loaded = load_character(cmd.file);
  if (!loaded) return fail(loaded.error().message);
  const Character& character = loaded.value();
  auto selected = select_clips(character, cmd.clip);
  if (!selected) return fail(selected.error().message);
  const std::vector<const Clip*> clips = std::move(selected).value();
  auto offsets = parse_offsets(cmd.offsets);
  if (!offsets) return fail(offsets.error().message);
  auto made = character_spheres(character, cmd.spheres, cmd.fit);
  if (!made) return fail(made.error().message);
  CharacterSpheres& spheres = made.value();
  if (Status s = add_self_collider(character, spheres, offsets.value()); !s) return fail(s.message());
  auto refit = CharacterRefit::create(character, spheres.binding, spheres.sphere_joint, {});
  if (!refit) return fail(refit.error().message);
  CharacterRefit& runtime = refit.value();

  // The nodes' own transforms: the refit at the rest pose, in model space like the skinned mesh
  // (binding.rest is in bind space, which differs for e.g. CesiumMan).
  if (Status s = runtime.update(nullptr, 0.0f); !s) return fail("rest pose: " + s.message());
  auto recorder = ExportRecorder::create(std::move(spheres), runtime.spheres(), runtime.pose().skinning);
  if (!recorder) return fail(recorder.error().message);
  ExportRecorder& out = recorder.value();
  for (const Clip* clip : clips) {
    out.begin_clip(*clip);
    runtime.reset();
    const uint32_t frames = uint32_t(std::floor(double(clip->duration) * cmd.fps + 1e-6)) + 1;
    for (uint32_t k = 0; k < frames; ++k) {
      const float time = float(double(clip->start) + double(k) / cmd.fps);
      Status s = runtime.update(clip, time, TimeWrap::kClamp);
      if (s) s = out.add_frame(time, runtime.spheres(), runtime.pose().skinning);
      if (!s) return fail(clip->name + " frame " + std::to_string(k) + ": " + s.message());
    }
  }
  if (Status s = out.write(cmd.file, cmd.output); !s) return fail(s.message());
  std::printf("wrote %s: %u spheres, %u clips, %u frames (%u with contacts) at %.4g fps\n", cmd.output.c_str(),
              out.sphere_count(), out.clip_count(), out.frame_count(), out.contact_frame_count(), cmd.fps);
  return 0;
}

}  // namespace

void add_export_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("export", "Write the character with its animated spheres as a binary glTF");
  auto c = std::make_shared<ExportCommand>();  // owned by the callback below
  cmd->add_option("file", c->file, "glTF 2.0 file (.gltf or .glb)")->required();
  cmd->add_option("--spheres", c->spheres, "sphere file from spherig fit (default: fit now with the fit options)");
  add_offsets_option(*cmd, c->offsets);
  cmd->add_option("--clip", c->clip, "clip name or index, or all")->capture_default_str();
  cmd->add_option("--fps", c->fps, "sphere keyframes per second of clip time")->capture_default_str();
  cmd->add_option("-o,--output", c->output, "binary glTF file (.glb)")->required();
  add_fit_arguments(*cmd, c->fit);
  cmd->callback([c, &exit_code] { exit_code = run_export(*c); });
}

}  // namespace spherig::cli
