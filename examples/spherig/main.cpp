// spherig: fit spheres to a skinned glTF character, refit them per frame, query self-collision.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"spherig: sphere sets glued to skinned glTF characters"};
  app.require_subcommand(1);
  int exit_code = 0;
  spherig::cli::add_info_command(app, exit_code);
  spherig::cli::add_pose_command(app, exit_code);
  spherig::cli::add_regions_command(app, exit_code);
  spherig::cli::add_fit_command(app, exit_code);
  spherig::cli::add_play_command(app, exit_code);
  spherig::cli::add_experiment_command(app, exit_code);
  spherig::cli::add_bench_command(app, exit_code);
  spherig::cli::add_render_command(app, exit_code);
  spherig::cli::add_export_command(app, exit_code);
  spherig::cli::add_import_makehuman_command(app, exit_code);
  spherig::cli::add_author_clips_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  return exit_code;
}
