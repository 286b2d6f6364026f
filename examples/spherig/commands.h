// Subcommands of the spherig program. Each registers its options on the app and returns the
// exit code from its callback through `exit_code`.
#pragma once

#include <CLI/CLI.hpp>

namespace spherig::cli {

// Adds `spherig info FILE`.
void add_info_command(CLI::App& app, int& exit_code);

// Adds `spherig pose FILE [--clip NAME|INDEX] [--time T | --rest] -o pose.json`.
void add_pose_command(CLI::App& app, int& exit_code);

// Adds `spherig fit FILE [fit options] -o spheres.json`.
void add_fit_command(CLI::App& app, int& exit_code);

// Adds `spherig play FILE [--clip NAME|all] [--fps F] [--refit closed|ceres|rigid] [--spheres S]
// -o frames.csv [--dump-spheres frames.jsonl]`.
void add_play_command(CLI::App& app, int& exit_code);

// Adds `spherig regions FILE`.
void add_regions_command(CLI::App& app, int& exit_code);

// Adds `spherig experiment FILE... -o table.md`.
void add_experiment_command(CLI::App& app, int& exit_code);

// Adds `spherig bench self-collision FILE... [--clip NAME|all] [--fps F] [--spheres S]
// [--refit closed|ceres|rigid] [--csv frames.csv] [--json]`.
void add_bench_command(CLI::App& app, int& exit_code);
// Adds `spherig render FILE [--spheres S] [--clip C [--time T | --sheet N]] [--turntable N]
// [--view V] [--size N] [--spp N] [--translucent] -o out.png`.
void add_render_command(CLI::App& app, int& exit_code);
// Adds `spherig export FILE [--spheres S] [--clip NAME|all] [--fps F] -o out.glb`.
void add_export_command(CLI::App& app, int& exit_code);
// Adds `spherig import-makehuman --obj base.obj --skeleton RIG --weights W [--bvh B]... [--no-clips] -o out.glb`.
void add_import_makehuman_command(CLI::App& app, int& exit_code);
// Adds `spherig author-clips FILE -o out.glb`: FILE with walk, clap, hands_on_hips, cross_arms authored for it.
void add_author_clips_command(CLI::App& app, int& exit_code);

}  // namespace spherig::cli
