// `spherig play FILE [--clip NAME|all] [--fps 30] [--refit closed|ceres|rigid] [--spheres
// spheres.json] -o frames.csv [--dump-spheres frames.jsonl]`: fits (or loads) the spheres, plays
// each clip through the per-frame runtime (character_refit.h) and measures every frame with
// METRICS.md "Under animation": surface samples drawn once on the rest-pose mesh as (triangle,
// barycentric), re-skinned per frame; D = the rest-pose diagonal. Full-mesh skinning here is for
// measuring only; the refit itself skins just the bound vertices. Formats: docs/refit.md.
// [--export out.glb] writes the played frames as an animated glTF through export_recorder.h,
// the code path of spherig export (docs/render.md).
#include <memory>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "export_recorder.h"
#include "fit_options.h"
#include "sphere_setup.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "spherig/metrics.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"
#include "spherig/surface_sampling.h"

namespace spherig::cli {
namespace {

struct PlayCommand {
  std::string file;
  std::string clip = "all";
  double fps = 30.0;
  std::string refit = "closed";
  std::string spheres;
  std::string offsets = "direction";  // contact offsets of the contact flags (sphere_setup.h)
  uint32_t ceres_iterations = 5;
  double time_cap_ms = 0.0;
  double smoothness = 0.0;
  double anchor = -1.0;  // < 0: RefineOptions' default
  std::vector<uint32_t> bind_points;  // empty: the file's binding (or BindOptions' default)
  uint32_t volume_every = 5;
  uint32_t blame = 0;  // spheres listed for each clip's worst-Hausdorff frame
  std::string output;
  std::string dump;
  std::string export_path;
  FitArguments fit;
};

// A sphere's own share of a frame's overhang (lengths in % of D).
struct Blame {
  uint32_t sphere = 0;
  double overhang = 0, radius = 0;
};

// One measured frame (lengths in % of D, shares in %).
struct FrameRow {
  std::string clip;
  int32_t clip_index = -1;  // -1: the rest pose
  uint32_t frame = 0;
  float t = 0.0f;
  double coverage[4] = {};
  double uncovered_max = 0, uncovered_mean = 0, overhang_max = 0, overhang_mean = 0, hausdorff = 0;
  double mean_f = 0, containment_min = 0;
  double outside_volume = -1;  // -1: not evaluated on this frame
  double refit_ms = 0;
  uint32_t refined = 0;
  std::vector<Blame> blame;  // the spheres with the largest own overhang, largest first
};

// One CSV line (the clip name quoted as a JSON string, which CSV readers accept).
std::string format_row(const FrameRow& r, uint32_t spheres) {
  char buf[640];
  char volume[32] = "";
  if (r.outside_volume >= 0) std::snprintf(volume, sizeof volume, "%.4f", r.outside_volume);
  std::snprintf(buf, sizeof buf,
                "%s,%d,%u,%.9g,%u,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.3g,%s,%.4f,%u\n", nlohmann::json(r.clip).dump().c_str(),
                r.clip_index, r.frame, double(r.t), spheres, r.coverage[0], r.coverage[1], r.coverage[2], r.coverage[3], r.uncovered_max,
                r.uncovered_mean, r.overhang_max, r.overhang_mean, r.hausdorff, r.mean_f, r.containment_min, volume,
                r.refit_ms, r.refined);
  return buf;
}

// Per-frame measurement: full skinning, re-skinned samples, METRICS.md figures, seed error.
class FrameMeter {
 public:
  FrameMeter(const Character& character, std::vector<SurfaceSample> samples, float diagonal)
      : character_(character), samples_(std::move(samples)), diagonal_(diagonal) {
    mesh_.triangles = character.bind_mesh.triangles;
    mesh_.positions.resize(character.vertex_count());
    sample_points_.resize(samples_.size());
  }

  // Measures `spheres` (binding order) on the mesh skinned by `skinning`; row.blame gets the
  // `blame` spheres with the largest own overhang.
  Status measure(const SphereBinding& b, std::span<const Sphere> spheres, std::span<const glm::mat4> skinning,
                 bool volume, uint32_t blame, FrameRow& row) {
    skin_positions(character_, skinning, mesh_.positions);
    evaluate_samples(mesh_.positions, mesh_.triangles, samples_, sample_points_);
    MetricsOptions options;
    if (!volume) options.volume_points = 0;
    auto m = evaluate_sphere_set(mesh_, spheres, diagonal_, sample_points_, options);
    if (!m) return Error{m.error().message};
    const SphereSetMetrics& r = m.value();
    for (int i = 0; i < 4; ++i) row.coverage[i] = 100.0 * r.coverage[i];
    row.uncovered_max = r.percent_of_diagonal(r.uncovered_max);
    row.uncovered_mean = r.percent_of_diagonal(r.uncovered_mean);
    row.overhang_max = r.percent_of_diagonal(r.overhang_max);
    row.overhang_mean = r.percent_of_diagonal(r.overhang_mean);
    row.hausdorff = r.percent_of_diagonal(r.hausdorff);
    row.outside_volume = volume && r.volume ? 100.0 * r.volume->outside : -1.0;
    std::vector<uint32_t> order(spheres.size());
    for (uint32_t k = 0; k < order.size(); ++k) order[k] = k;
    const size_t listed = std::min<size_t>(blame, order.size());
    std::partial_sort(order.begin(), order.begin() + listed, order.end(), [&](uint32_t x, uint32_t y) {
      return r.sphere_overhang_max[x] > r.sphere_overhang_max[y] || (r.sphere_overhang_max[x] == r.sphere_overhang_max[y] && x < y);
    });
    for (size_t i = 0; i < listed; ++i)
      row.blame.push_back({order[i], r.percent_of_diagonal(r.sphere_overhang_max[order[i]]),
                           r.percent_of_diagonal(spheres[order[i]].radius)});
    // Seed error f_i = r - |c - s_i| of the defining points on this frame's mesh (any mode).
    bound_.resize(b.vertices.size());
    points_.resize(b.point_count());
    for (size_t j = 0; j < b.vertices.size(); ++j) bound_[j] = mesh_.positions[b.vertices[j]];
    evaluate_points(b, bound_, points_);
    double sum = 0.0, worst = INFINITY;
    for (uint32_t k = 0; k < b.sphere_count(); ++k) {
      const Sphere& s = spheres[k];
      for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i) {
        const double f = double(s.radius) - glm::distance(glm::dvec3(s.center), glm::dvec3(points_[i]));
        sum += f;
        worst = std::min(worst, f + double(b.point_slack[i]));
      }
    }
    row.mean_f = 100.0 * sum / std::max<uint32_t>(1, b.point_count()) / diagonal_;
    row.containment_min = 100.0 * worst / diagonal_;
    return {};
  }

 private:
  const Character& character_;
  std::vector<SurfaceSample> samples_;
  float diagonal_;
  TriangleMesh mesh_;
  std::vector<glm::vec3> sample_points_, bound_, points_;
};

void append_dump(std::string& out, const std::string& clip, int32_t index, float t, std::span<const Sphere> spheres) {
  char buf[160];
  out += "{\"clip\":" + nlohmann::json(clip).dump() + ",\"clip_index\":" + std::to_string(index);
  std::snprintf(buf, sizeof buf, ",\"t\":%.9g,\"spheres\":[", double(t));
  out += buf;
  for (size_t k = 0; k < spheres.size(); ++k) {
    const Sphere& s = spheres[k];
    std::snprintf(buf, sizeof buf, "%s[%.9g,%.9g,%.9g,%.9g]", k ? "," : "", double(s.center.x), double(s.center.y),
                  double(s.center.z), double(s.radius));
    out += buf;
  }
  out += "]}\n";
}

// Worst frames and means of one clip.
struct ClipSummary {
  std::string name;
  uint32_t frames = 0;
  const FrameRow* worst_coverage = nullptr;   // lowest coverage(0.5 %)
  const FrameRow* worst_hausdorff = nullptr;  // largest Hausdorff
  double mean_coverage = 0, mean_hausdorff = 0, mean_f = 0, mean_overhang = 0, worst_containment = INFINITY;
  double max_outside = -1, mean_outside = 0;
  uint32_t volume_frames = 0;
  double mean_ms = 0, max_ms = 0;
};

ClipSummary summarise(const std::string& name, std::span<const FrameRow> rows) {
  ClipSummary s;
  s.name = name;
  s.frames = uint32_t(rows.size());
  for (const FrameRow& r : rows) {
    if (!s.worst_coverage || r.coverage[1] < s.worst_coverage->coverage[1]) s.worst_coverage = &r;
    if (!s.worst_hausdorff || r.hausdorff > s.worst_hausdorff->hausdorff) s.worst_hausdorff = &r;
    s.mean_coverage += r.coverage[1] / rows.size();
    s.mean_hausdorff += r.hausdorff / rows.size();
    s.mean_f += r.mean_f / rows.size();
    s.mean_overhang += r.overhang_mean / rows.size();
    s.worst_containment = std::min(s.worst_containment, r.containment_min);
    if (r.outside_volume >= 0) {
      s.max_outside = std::max(s.max_outside, r.outside_volume);
      s.mean_outside += r.outside_volume;
      ++s.volume_frames;
    }
    s.mean_ms += r.refit_ms / rows.size();
    s.max_ms = std::max(s.max_ms, r.refit_ms);
  }
  if (s.volume_frames) s.mean_outside /= s.volume_frames;
  return s;
}

int fail(const std::string& message) {
  std::fprintf(stderr, "spherig play: %s\n", message.c_str());
  return 1;
}

int run_play(const PlayCommand& cmd) {
  if (!(cmd.fps > 0.0) || !std::isfinite(cmd.fps) || cmd.fps > 10000.0)
    return fail("--fps " + std::to_string(cmd.fps) + ": must be in (0, 10000]");
  CharacterRefitOptions refit_options;
  if (cmd.refit == "closed") refit_options.mode = RefitMode::kClosed;
  else if (cmd.refit == "ceres") refit_options.mode = RefitMode::kCeres;
  else if (cmd.refit == "rigid") refit_options.mode = RefitMode::kRigid;
  else return fail("--refit " + cmd.refit + ": expected closed, ceres or rigid");
  if (!(cmd.time_cap_ms >= 0.0) || !std::isfinite(cmd.time_cap_ms)) return fail("--time-cap-ms: must be >= 0");
  if (!(cmd.smoothness >= 0.0) || !std::isfinite(cmd.smoothness)) return fail("--smoothness: must be >= 0");

  auto loaded = load_character(cmd.file);
  if (!loaded) return fail(loaded.error().message);
  const Character& character = loaded.value();
  auto selected = select_clips(character, cmd.clip);
  if (!selected) return fail(selected.error().message);
  const std::vector<const Clip*> clips = std::move(selected).value();
  if (clips.empty()) std::fprintf(stderr, "spherig play: %s has no clips: only the rest pose is measured\n", cmd.file.c_str());

  // Spheres and binding: loaded from spherig fit's files, or fitted now.
  std::optional<BindOptions> rebind;
  if (!cmd.bind_points.empty()) {
    if (cmd.bind_points.size() < 2) return fail("--bind-points: expected LEVEL,GAP[,SNAP[,WELZL[,FRAME]]] (0,0 = every contact)");
    BindOptions& o = rebind.emplace();
    o.level_points = cmd.bind_points[0];
    o.gap_points = cmd.bind_points[1];
    const bool every = o.level_points == 0 && o.gap_points == 0;
    o.snap_to_vertices = cmd.bind_points.size() > 2 ? cmd.bind_points[2] != 0 : !every;
    o.min_ball_per_frame = cmd.bind_points.size() > 3 ? cmd.bind_points[3] != 0 : every;
    o.point_frame = cmd.bind_points.size() > 4 && cmd.bind_points[4] != 0;
  }
  auto made_spheres = character_spheres(character, cmd.spheres, cmd.fit, rebind);
  if (!made_spheres) return fail(made_spheres.error().message);
  CharacterSpheres& spheres = made_spheres.value();

  // D and the surface samples from the rest pose (METRICS.md).
  Pose rest_pose = make_pose(character);
  sample_pose(character, nullptr, 0.0f, TimeWrap::kClamp, rest_pose);
  const TriangleMesh rest_mesh = skinned_mesh(character, rest_pose.skinning);
  const float diagonal = bounding_box_diagonal(rest_mesh);
  auto samples = sample_surface(rest_mesh, kMetricsSurfaceSamples, kMetricsSurfaceSeed);
  if (!samples) return fail(cmd.file + ": rest-pose samples: " + samples.error().message);

  refit_options.refine.max_iterations = cmd.ceres_iterations;
  refit_options.refine.time_cap_ms = cmd.time_cap_ms;
  refit_options.refine.smoothness = cmd.smoothness;
  if (cmd.anchor >= 0.0) refit_options.refine.anchor = cmd.anchor;
  refit_options.refine.diagonal = diagonal;
  const uint32_t sphere_count = spheres.binding.sphere_count();
  auto made = CharacterRefit::create(character, spheres.binding, spheres.sphere_joint, refit_options);
  if (!made) return fail(made.error().message);
  CharacterRefit& refit = made.value();
  FrameMeter meter(character, std::move(samples).value(), diagonal);

  const bool tty = stderr_is_tty();
  std::vector<FrameRow> rows;
  std::vector<size_t> clip_first;  // first row of each clip (rows[0] is the rest pose)
  std::string dump;
  using Clock = std::chrono::steady_clock;
  auto run_frame = [&](const Clip& clip, uint32_t frame, float t, bool volume) -> Status {
    FrameRow row;
    row.clip = clip.name;
    row.clip_index = int32_t(clip.source);
    row.frame = frame;
    row.t = t;
    const Clock::time_point start = Clock::now();
    Status s = refit.update(&clip, t, TimeWrap::kClamp);
    row.refit_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
    if (!s) return s;
    for (RefineStatus r : refit.refine_status()) row.refined += r != RefineStatus::kClosedFormKept;
    if (refit_options.mode != RefitMode::kCeres) row.refined = 0;
    if (Status m = meter.measure(refit.binding(), refit.spheres(), refit.pose().skinning, volume, cmd.blame, row); !m)
      return m;
    if (!cmd.dump.empty()) append_dump(dump, clip.name, int32_t(clip.source), t, refit.spheres());
    rows.push_back(row);
    return {};
  };

  // --blame names each sphere by its region and rule (the spheres may move into the recorder).
  std::vector<std::string> sphere_names;
  for (uint32_t k = 0; k < sphere_count; ++k) {
    static constexpr const char* kRule[] = {"m1", "m2", "affine", "gap"};
    sphere_names.push_back(spheres.regions.regions[spheres.sphere_region[k]].name + " " +
                           kRule[uint8_t(spheres.binding.rules[k])]);
  }
  std::vector<double> rest_radius;  // per sphere at the rest pose, % of D
  // The reference: the fitted spheres carried to the rest pose by the closed form, whatever the
  // mode (the goals compare to it). Bind space may differ from the rest pose's model space (e.g.
  // CesiumMan's Z-up bind mesh under a Y-up scene), so the bind-space spheres are not it.
  {
    FrameRow row;
    row.clip = "rest";
    CharacterRefitOptions closed = refit_options;
    closed.mode = RefitMode::kClosed;
    refit.set_options(closed);
    Status s = refit.update(nullptr, 0.0f);
    if (s) s = meter.measure(refit.binding(), refit.spheres(), rest_pose.skinning, cmd.volume_every > 0, 0, row);
    if (!s) return fail("rest pose: " + s.message());
    for (const Sphere& rest_sphere : refit.spheres()) rest_radius.push_back(100.0 * rest_sphere.radius / diagonal);
    refit.set_options(refit_options);
    rows.push_back(row);
  }
  // --export: the same spheres with their self-collision query colour the contacts.
  std::optional<ExportRecorder> recorder;
  if (!cmd.export_path.empty()) {
    auto offsets = parse_offsets(cmd.offsets);
    if (!offsets) return fail(offsets.error().message);
    if (Status s = add_self_collider(character, spheres, offsets.value()); !s) return fail(s.message());
    auto made_recorder = ExportRecorder::create(std::move(spheres), refit.spheres(), refit.pose().skinning);
    if (!made_recorder) return fail(made_recorder.error().message);
    recorder.emplace(std::move(made_recorder).value());
  }
  for (const Clip* clip : clips) {
    clip_first.push_back(rows.size());
    refit.reset();
    if (recorder) recorder->begin_clip(*clip);
    // Frames at t = start + k / fps, up to the end inclusive (a tolerance keeps a grid point that
    // rounding puts just past the end).
    const uint32_t frames = uint32_t(std::floor(double(clip->duration) * cmd.fps + 1e-6)) + 1;
    for (uint32_t k = 0; k < frames; ++k) {
      const float t = float(double(clip->start) + double(k) / cmd.fps);
      const bool volume = cmd.volume_every > 0 && k % cmd.volume_every == 0;
      Status s = run_frame(*clip, k, t, volume);
      if (s && recorder) s = recorder->add_frame(t, refit.spheres(), refit.pose().skinning);
      if (!s) return fail(clip->name + " frame " + std::to_string(k) + ": " + s.message());
      if (tty) std::fprintf(stderr, "\r%s: frame %u/%u ", clip->name.c_str(), k + 1, frames);
    }
    if (tty) std::fprintf(stderr, "\r%60s\r", "");
  }

  std::string csv =
      "clip,clip_index,frame,t,spheres,coverage_0,coverage_0.5,coverage_1,coverage_2,uncovered_max,uncovered_mean,"
      "overhang_max,overhang_mean,hausdorff,mean_f,containment_min,outside_volume,refit_ms,refined\n";
  for (const FrameRow& r : rows) csv += format_row(r, sphere_count);
  std::string problem;
  if (!write_atomically(cmd.output, csv, &problem)) return fail(problem);
  if (!cmd.dump.empty() && !write_atomically(cmd.dump, dump, &problem)) return fail(problem);
  if (recorder) {
    if (Status s = recorder->write(cmd.file, cmd.export_path); !s) return fail(s.message());
    std::printf("wrote %s: %u spheres, %u clips, %u frames (%u with contacts)\n", cmd.export_path.c_str(),
                recorder->sphere_count(), recorder->clip_count(), recorder->frame_count(),
                recorder->contact_frame_count());
  }

  const FrameRow& rest = rows[0];
  std::printf("%s: %u spheres, refit %s, D = %.4g (rest pose), %.4g fps; lengths in %% of D\n", cmd.file.c_str(),
              sphere_count, cmd.refit.c_str(), double(diagonal), cmd.fps);
  if (cmd.volume_every > 0)
    std::printf("outside volume on frames 0, %u, %u, ... of each clip (--volume-every %u)\n", cmd.volume_every,
                2 * cmd.volume_every, cmd.volume_every);
  std::printf("rest pose (fitted spheres, closed form): coverage(0.5%%) %.2f %%, Hausdorff %.3f, overhang mean %.3f, mean f_i %.4f",
              rest.coverage[1], rest.hausdorff, rest.overhang_mean, rest.mean_f);
  if (rest.outside_volume >= 0) std::printf(", outside volume %.2f %%", rest.outside_volume);
  std::printf("\n");
  bool goals = true;
  for (size_t c = 0; c < clips.size(); ++c) {
    const size_t end = c + 1 < clip_first.size() ? clip_first[c + 1] : rows.size();
    const ClipSummary s = summarise(clips[c]->name, std::span(rows).subspan(clip_first[c], end - clip_first[c]));
    const FrameRow& wc = *s.worst_coverage;
    const FrameRow& wh = *s.worst_hausdorff;
    const bool coverage_ok = wc.coverage[1] >= 99.0 && wc.coverage[1] >= rest.coverage[1] - 0.5;
    const bool hausdorff_ok = wh.hausdorff <= 1.5 * rest.hausdorff;
    goals = goals && coverage_ok && hausdorff_ok;
    std::printf("%s (%u frames):\n", s.name.c_str(), s.frames);
    std::printf("  worst coverage(0.5%%) %.2f %% at frame %u (t %.4g), mean %.2f %%  [goal >= 99 and >= rest - 0.5: %s]\n",
                wc.coverage[1], wc.frame, double(wc.t), s.mean_coverage, coverage_ok ? "met" : "MISSED");
    std::printf("  worst Hausdorff %.3f at frame %u (t %.4g) = %.2fx rest, mean %.3f  [goal <= 1.5x rest: %s]\n",
                wh.hausdorff, wh.frame, double(wh.t), wh.hausdorff / rest.hausdorff, s.mean_hausdorff,
                hausdorff_ok ? "met" : "MISSED");
    for (const Blame& b : wh.blame)
      std::printf("    sphere %u (%s): own overhang %.3f, radius %.3f (rest %.3f)\n", b.sphere, sphere_names[b.sphere].c_str(),
                  b.overhang, b.radius, rest_radius[b.sphere]);
    std::printf("  mean f_i %.4f, mean overhang %.3f, worst containment %.2g", s.mean_f, s.mean_overhang,
                s.worst_containment);
    if (s.volume_frames)
      std::printf(", outside volume mean %.2f %% max %.2f %% (%u frames)", s.mean_outside, s.max_outside, s.volume_frames);
    std::printf("\n  refit %.3f ms mean, %.3f ms max per frame\n", s.mean_ms, s.max_ms);
  }
  if (!clips.empty()) std::printf("goals %s\n", goals ? "met on every clip" : "missed on some clip (see above)");
  return 0;
}

}  // namespace

void add_play_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("play", "Refit the spheres on every frame of the clips and measure them (CSV out)");
  auto c = std::make_shared<PlayCommand>();  // owned by the callback below
  cmd->add_option("file", c->file, "glTF 2.0 file (.gltf or .glb)")->required();
  cmd->add_option("--clip", c->clip, "clip name or index, or all")->capture_default_str();
  cmd->add_option("--fps", c->fps, "frames per second of clip time")->capture_default_str();
  cmd->add_option("--refit", c->refit, "closed (closed form), ceres (closed form + Ceres) or rigid (baseline)")
      ->capture_default_str();
  cmd->add_option("--spheres", c->spheres, "sphere file from spherig fit (default: fit now with the fit options)");
  add_offsets_option(*cmd, c->offsets);
  cmd->add_option("--ceres-iterations", c->ceres_iterations, "Levenberg-Marquardt iterations per sphere and stage")
      ->capture_default_str();
  cmd->add_option("--time-cap-ms", c->time_cap_ms, "Ceres time per frame; 0 = no cap (deterministic)")
      ->capture_default_str();
  cmd->add_option("--smoothness", c->smoothness, "Ceres smoothness weight to the previous frame")->capture_default_str();
  cmd->add_option("--ceres-anchor", c->anchor, "Ceres weight pulling the centre to the closed form (default: RefineOptions)");
  cmd->add_option("--bind-points", c->bind_points,
                  "LEVEL,GAP[,SNAP[,WELZL[,FRAME]]]: defining points bound per level / gap sphere (0 = all), snapped to "
                  "vertices (1/0), M2 by Welzl per frame (1/0), level offsets turning with the first three points "
                  "instead of the first triangle (1/0); 0,0 = the every-contact binding; rebinds the file's spheres")
      ->delimiter(',')
      ->expected(2, 5);
  cmd->add_option("--volume-every", c->volume_every, "outside volume on every k-th frame (0 = never)")
      ->capture_default_str();
  cmd->add_option("--blame", c->blame, "list the N spheres with the largest own overhang on each clip's worst-Hausdorff frame")
      ->capture_default_str();
  cmd->add_option("-o,--output", c->output, "per-frame CSV")->required();
  cmd->add_option("--dump-spheres", c->dump, "one JSON line of spheres per frame");
  cmd->add_option("--export", c->export_path, "the played frames as an animated binary glTF (.glb), as spherig export");
  add_fit_arguments(*cmd, c->fit);
  cmd->callback([c, &exit_code] { exit_code = run_play(*c); });
}

}  // namespace spherig::cli
