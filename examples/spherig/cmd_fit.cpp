// `spherig fit FILE ... -o spheres.json`: the paper's sphere fit of every body region in the
// bind pose, gaps closed, with the METRICS.md figures, and the binary binding beside it.
// JSON schema: docs/spheres.schema.json; the binding: docs/refit.md.
#include <memory>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "fit_options.h"
#include "spherig/character_fit.h"
#include "spherig/character_rig.h"
#include "spherig/gltf_loader.h"
#include "spherig/metrics.h"
#include "spherig/pose_aware_fit.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_file.h"
#include "spherig/sphere_fit.h"

namespace spherig::cli {
namespace {

struct FitCommand {
  std::string file;
  std::string output;
  std::string binding;
  FitArguments fit;
  bool metrics = true;
  bool pose_aware = false;  // choose the torso's p and rays on the clips (pose_aware_fit.h)
};

nlohmann::json vec(const glm::vec3& v) { return {v.x, v.y, v.z}; }

// spheres.json -> spheres.sphb (any other name: NAME.sphb).
std::string default_binding_path(const std::string& output) {
  std::filesystem::path p(output);
  p.replace_extension(".sphb");
  return p.string();
}

// `path` as the sphere file names it: relative to the sphere file's directory.
std::string relative_to(const std::string& path, const std::string& sphere_file) {
  const std::filesystem::path dir = std::filesystem::absolute(sphere_file).parent_path();
  return std::filesystem::absolute(path).lexically_relative(dir).string();
}

int run_fit(const FitCommand& cmd) {
  auto options = parse_fit_arguments(cmd.fit);
  if (!options) {
    std::fprintf(stderr, "spherig fit: %s\n", options.error().message.c_str());
    return 1;
  }
  auto loaded = load_character(cmd.file);
  if (!loaded) {
    std::fprintf(stderr, "spherig fit: %s\n", loaded.error().message.c_str());
    return 1;
  }
  const Character& character = loaded.value();
  const bool tty = stderr_is_tty();
  CharacterFitOptions fit_options = options.value();
  if (tty)
    fit_options.body.progress = [](double done) {
      constexpr int kWidth = 30;
      const int filled = int(done * kWidth + 0.5);
      std::fprintf(stderr, "\rfitting [%.*s%*s] %3d %%", filled, "##############################", kWidth - filled, "",
                   int(100.0 * done + 0.5));
      std::fflush(stderr);
    };
  const Stopwatch fit_clock;
  nlohmann::json pose_aware;
  CharacterFitOptions used = options.value();  // what the file records: the chosen candidate's
  const auto fit_chosen = [&]() -> Result<CharacterFit> {
    if (!cmd.pose_aware) return fit_character(character, fit_options);
    auto chosen = fit_character_in_poses(character, fit_options);
    if (!chosen) return chosen.error();
    PoseAwareFit& p = chosen.value();
    for (size_t i = 0; i < p.candidates.size(); ++i) {
      const PoseAwareCandidate& c = p.candidates[i];
      pose_aware["candidates"].push_back({{"torso_per_level", c.torso_per_level}, {"rays", c.rays},
                                          {"posed_overhang", c.posed_overhang},
                                          {"rest_coverage", c.rest_coverage}, {"rest_hausdorff", c.rest_hausdorff},
                                          {"worst_coverage", c.worst_coverage},
                                          {"worst_hausdorff", c.worst_hausdorff}, {"play_goals", c.play_goals},
                                          {"chosen", i == p.chosen}});
      std::printf("pose-aware candidate torso=%u rays %u posed overhang %.2f %%: rest %.2f %% / %.3f, sampled frames "
                  "worst %.2f %% / %.3f (%u of 2 play goals)%s\n",
                  c.torso_per_level, c.rays, 100.0 * c.posed_overhang, c.rest_coverage, c.rest_hausdorff,
                  c.worst_coverage, c.worst_hausdorff, c.play_goals, i == p.chosen ? "  <- chosen" : "");
    }
    if (!p.candidates.empty()) {
      used.torso_per_level = p.candidates[p.chosen].torso_per_level;
      used.body.rays = p.candidates[p.chosen].rays;
    }
    return std::move(p.fit);
  };
  Result<CharacterFit> fitted = fit_chosen();
  if (tty) std::fprintf(stderr, "\r%50s\r", "");
  if (!fitted) {
    std::fprintf(stderr, "spherig fit: %s: %s\n", cmd.file.c_str(), fitted.error().message.c_str());
    return 1;
  }
  const CharacterFit& fit = fitted.value();
  const TriangleMesh& mesh = character.bind_mesh;
  const SphereSet& set = fit.body.set;
  const float diag = fit.body.diagonal;

  // The runtime's part of the file (sphere_file.h), then the fit's parameters, reports and metrics.
  const std::string binding_path = cmd.binding.empty() ? default_binding_path(cmd.output) : cmd.binding;
  SphereFile core = sphere_file_from_fit(character, fit, cmd.file);
  core.binding_file = relative_to(binding_path, cmd.output);
  nlohmann::json doc = nlohmann::json::parse(sphere_file_json(core));
  doc["parameters"] = fit_parameters_json(cmd.fit, used, fit.body.max_spheres);
  // The candidates' figures (the chosen one's torso p and rays are the parameters above).
  if (!pose_aware.is_null()) doc["parameters"]["pose_aware"] = pose_aware;

  std::vector<uint32_t> region_triangles(fit.regions.regions.size(), 0);
  for (uint32_t r : fit.triangle_region) ++region_triangles[r];
  std::vector<double> region_f(fit.regions.regions.size(), 0.0);
  std::vector<uint32_t> region_points(fit.regions.regions.size(), 0);

  std::vector<Sphere> plain;
  double f_sum = 0.0, f_min = INFINITY;
  uint32_t f_count = 0;
  std::vector<glm::vec3> points;
  for (size_t s = 0; s < set.spheres.size(); ++s) {
    const FittedSphere& fs = set.spheres[s];
    plain.push_back(fs.sphere);
    points.clear();
    for (const SurfaceSample& c : set.contacts_of(s)) {
      const glm::uvec3 t = mesh.triangles[c.triangle];
      points.push_back((1.0f - c.barycentric.x - c.barycentric.y) * mesh.positions[t.x] +
                       c.barycentric.x * mesh.positions[t.y] + c.barycentric.y * mesh.positions[t.z]);
    }
    const SeedError f = seed_error(fs.sphere, points, {});
    f_sum += f.sum;
    f_count += f.count;
    if (f.count > 0) f_min = std::min(f_min, f.min);
    region_f[fs.region] += f.sum;
    region_points[fs.region] += f.count;
    doc["spheres"][s]["f"] = {{"sum", f.sum}, {"mean", f.mean}, {"min", f.min}};
  }

  nlohmann::json regions = nlohmann::json::array();
  std::printf("%s: %u triangles, %zu regions, D = %.4g (bind pose)\n", cmd.file.c_str(),
              uint32_t(mesh.triangles.size()), fit.specs.size(), double(diag));
  std::printf("  %-16s %9s %7s %6s %7s %7s %9s\n", "region", "triangles", "levels", "kept", "misses", "spheres", "mean f_i");
  for (size_t i = 0; i < fit.specs.size(); ++i) {
    const RegionFitSpec& spec = fit.specs[i];
    const RegionFitReport& rep = fit.body.regions[i];
    const Region& region = fit.regions.regions[spec.label];
    const double mean_f = region_points[spec.label] ? region_f[spec.label] / region_points[spec.label] : 0.0;
    std::printf("  %-16s %9u %7u %6u %7u %7u %8.3f%%\n", region.name.c_str(), region_triangles[spec.label], rep.levels,
                rep.kept_levels, rep.misses, rep.spheres, 100.0 * mean_f / diag);
    regions.push_back({{"name", region.name},
                       {"first_joint", character.skeleton.nodes[region.first_joint].name},
                       {"triangles", region_triangles[spec.label]},
                       {"per_level", spec.per_level},
                       {"delta", rep.delta},
                       {"levels", rep.levels},
                       {"kept_levels", rep.kept_levels},
                       {"rays", rep.rays},
                       {"misses", rep.misses},
                       {"spheres", rep.spheres},
                       {"axis", {{"origin", vec(spec.axis.origin)}, {"direction", vec(spec.axis.direction)},
                                 {"low", spec.axis.low}, {"high", spec.axis.high}}}});
  }
  doc["regions"] = regions;
  std::printf("  spheres: %zu (%u from levels, %u of them trimmed, %u dropped; %u gap spheres; %u removed for the budget, %u refill rounds, %u polished, %u descended, %u radii tightened; budget %u)\n",
              set.spheres.size(), fit.body.level_spheres, fit.body.trimmed, fit.body.dropped, fit.body.gap_spheres,
              fit.body.removed_for_budget, fit.body.refill_rounds, fit.body.polished, fit.body.descended, fit.body.tightened,
              fit.body.max_spheres);
  std::printf("  fit %.3f s (CPU %.3f s)\n", fit_clock.wall(), fit_clock.cpu());

  nlohmann::json metrics;
  metrics["sphere_count"] = set.spheres.size();
  metrics["seed_error"] = {{"F", f_sum}, {"mean_f", f_count ? f_sum / f_count : 0.0}, {"min_f", f_count ? f_min : 0.0}};
  if (cmd.metrics && !plain.empty()) {
    if (tty) std::fprintf(stderr, "measuring (METRICS.md) ...\r");
    const Stopwatch metric_clock;
    auto m = evaluate_sphere_set(mesh, plain, diag);
    if (!m) {
      std::fprintf(stderr, "spherig fit: metrics: %s\n", m.error().message.c_str());
      return 1;
    }
    const SphereSetMetrics& r = m.value();
    nlohmann::json coverage;
    for (size_t i = 0; i < r.coverage.size(); ++i) {
      std::ostringstream key;
      key << r.coverage_epsilons[i];
      coverage[key.str()] = r.coverage[i];
    }
    metrics["coverage"] = coverage;
    metrics["uncovered_max"] = r.uncovered_max;
    metrics["uncovered_mean"] = r.uncovered_mean;
    metrics["overhang_max"] = r.overhang_max;
    metrics["overhang_mean"] = r.overhang_mean;
    metrics["hausdorff"] = r.hausdorff;
    metrics["hausdorff_percent_D"] = r.percent_of_diagonal(r.hausdorff);
    std::printf("  coverage(0 / 0.5 / 1 / 2 %% D): %.2f / %.2f / %.2f / %.2f %%\n", 100 * r.coverage[0],
                100 * r.coverage[1], 100 * r.coverage[2], 100 * r.coverage[3]);
    std::printf("  uncovered max %.2f %% D, overhang max %.2f %% D, Hausdorff %.2f %% D\n",
                r.percent_of_diagonal(r.uncovered_max), r.percent_of_diagonal(r.overhang_max),
                r.percent_of_diagonal(r.hausdorff));
    if (r.volume) {
      metrics["outside_volume"] = r.volume->outside;
      metrics["covered_volume"] = r.volume->covered;
      metrics["iou"] = r.volume->iou;
      std::printf("  outside volume %.1f %%, covered volume %.1f %%, IoU %.1f %%\n", 100 * r.volume->outside,
                  100 * r.volume->covered, 100 * r.volume->iou);
    }
    std::printf("  mean f_i %.3f %% D, F = %.4g; metrics CPU %.2f s\n", 100.0 * (f_count ? f_sum / f_count : 0.0) / diag,
                f_sum, metric_clock.cpu());
  }
  doc["metrics"] = metrics;

  auto binding = bind_spheres(mesh, set);
  if (!binding) {
    std::fprintf(stderr, "spherig fit: %s: %s\n", cmd.file.c_str(), binding.error().message.c_str());
    return 1;
  }
  const std::vector<uint8_t> blob = serialize_binding(binding.value());
  // The runtime rig (sphere_rig.h): what an engine loads without the glTF file.
  std::vector<uint32_t> sphere_region;
  for (const FittedSphere& fs : set.spheres) sphere_region.push_back(fs.region);
  auto rig = make_sphere_rig(character, binding.value(), fit.sphere_joint, sphere_region, fit.regions);
  if (!rig) {
    std::fprintf(stderr, "spherig fit: %s: %s\n", cmd.file.c_str(), rig.error().message.c_str());
    return 1;
  }
  const std::vector<uint8_t> rig_blob = serialize_rig(rig.value());
  std::filesystem::path rig_path(cmd.output);
  rig_path.replace_extension(".sphr");
  std::string problem;
  // The binding first: a sphere file on disk always finds the binding it names.
  if (!write_atomically(binding_path, std::string(blob.begin(), blob.end()), &problem) ||
      !write_atomically(rig_path.string(), std::string(rig_blob.begin(), rig_blob.end()), &problem) ||
      !write_atomically(cmd.output, doc.dump(1) + "\n", &problem)) {
    std::fprintf(stderr, "spherig fit: %s\n", problem.c_str());
    return 1;
  }
  std::printf("  wrote %s and %s (binding: %u vertices, %u points, %zu bytes)\n", cmd.output.c_str(),
              binding_path.c_str(), uint32_t(binding.value().vertices.size()), binding.value().point_count(),
              blob.size());
  std::printf("  wrote %s (runtime rig: %u joints, %zu bytes)\n", rig_path.string().c_str(), rig.value().joint_count(),
              rig_blob.size());
  return 0;
}

}  // namespace

void add_fit_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("fit", "Fit spheres to every body region in the bind pose (JSON out)");
  auto c = std::make_shared<FitCommand>();  // owned by the callback below
  cmd->add_option("file", c->file, "glTF 2.0 file (.gltf or .glb)")->required();
  add_fit_arguments(*cmd, c->fit);
  cmd->add_flag("!--no-metrics", c->metrics, "skip the METRICS.md figures");
  cmd->add_option("-o,--output", c->output, "output JSON file")->required();
  cmd->add_option("--binding", c->binding, "binary binding file (default: the output with extension .sphb)");
  cmd->add_flag("--pose-aware", c->pose_aware,
                "fit the torso with p = 2, 3, 4, 5 (rays 80, 81, 80, 80; the rays and the torso's p replace --rays and "
                "--per-level's), each in the bind pose only and with its gap and level spheres kept within 1.45 % D "
                "of the posed meshes of 16 frames of every clip, and keep the one that best meets the play goals on "
                "those frames (docs/refit.md sessions 7, 8)");
  cmd->callback([c, &exit_code] { exit_code = run_fit(*c); });
}

}  // namespace spherig::cli
