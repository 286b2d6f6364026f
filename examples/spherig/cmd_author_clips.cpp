// `spherig author-clips FILE [--keep-clips] -o out.glb`: a humanoid glTF character with the four
// clips walk, clap, hands_on_hips, cross_arms authored for its own body (clip_author.h),
// written as a new .glb (character_gltf_writer.h: mesh, skin and clips; materials and textures
// are not carried). --keep-clips keeps the file's own clips after the authored ones, renamed
// "<name>_source". Docs: docs/makehuman.md.
#include <cstdio>
#include <string>

#include "commands.h"
#include "spherig/character_gltf_writer.h"
#include "spherig/clip_author.h"
#include "spherig/gltf_loader.h"

namespace spherig::cli {
namespace {

struct AuthorCommand {
  std::string file, output;
  bool keep = false;
};

int run_author(const AuthorCommand& cmd) {
  auto loaded = load_character(cmd.file);
  if (!loaded) {
    std::fprintf(stderr, "spherig author-clips: %s\n", loaded.error().message.c_str());
    return 1;
  }
  Character ch = std::move(loaded).value();
  auto authored = author_clips(ch);
  if (!authored) {
    std::fprintf(stderr, "spherig author-clips: %s\n", authored.error().message.c_str());
    return 1;
  }
  std::vector<Clip> own = std::move(ch.clips);
  ch.clips.clear();
  std::vector<ClipContactNote> notes;
  for (AuthoredClip& a : authored.value()) {
    std::printf("clip %s: %.2f s%s\n", a.clip.name.c_str(), a.clip.duration, a.summary.c_str());
    if (!a.contact.clip.empty()) notes.push_back(a.contact);
    ch.clips.push_back(std::move(a.clip));
  }
  if (cmd.keep)
    for (Clip& c : own) {
      c.name += "_source";
      ch.clips.push_back(std::move(c));
    }
  if (Status s = write_character_glb(ch, notes, cmd.output); !s) {
    std::fprintf(stderr, "spherig author-clips: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("wrote %s\n", cmd.output.c_str());
  return 0;
}

}  // namespace

void add_author_clips_command(CLI::App& app, int& exit_code) {
  auto cmd = std::make_shared<AuthorCommand>();
  CLI::App* sub = app.add_subcommand("author-clips", "author walk, clap, hands_on_hips, cross_arms for a humanoid glTF");
  sub->add_option("file", cmd->file, "skinned humanoid glTF (.gltf/.glb)")->required()->check(CLI::ExistingFile);
  sub->add_flag("--keep-clips", cmd->keep, "keep the file's own clips (renamed <name>_source)");
  sub->add_option("-o,--output", cmd->output, "output .glb")->required();
  sub->callback([cmd, &exit_code] { exit_code = run_author(*cmd); });
}

}  // namespace spherig::cli
