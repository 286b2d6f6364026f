// `spherig bench self-collision FILE... [--clip NAME|all] [--fps 30] [--spheres spheres.json]
// [--refit closed|ceres|rigid] [--offsets none|mean|p90|max|direction] [--coherence S]
// [--timing in-order|repeat] [--csv frames.csv] [--json] [--wall-clock]`: plays every clip, answers
// self-collision on the refitted spheres and on the fully skinned mesh (the exact ground truth,
// METRICS.md "Self-collision against exact ground truth", self_collision.h) and prints per
// character and clip precision, recall, F1 over the items (frame, region pair), the worst miss,
// and the speed of both sides measured in the same run (thread CPU time, docs/self_collision.md).
#include <memory>
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "fit_options.h"
#include "sphere_setup.h"
#include "spherig/character_fit.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/self_collision.h"
#include "spherig/sphere_file.h"

namespace spherig::cli {
namespace {

constexpr const char* kBaseline = "Embree 3 rtcCollide + exact triangle tests";
// Most first-contact exact queries per frame averaged for its time (each takes 10-1000 us).
constexpr uint32_t kExactRepeat = 10;
// The sphere queries' candidate-list skin (SelfCollisionOptions::coherence, fraction of D):
// docs/self_collision.md, skins tried.
constexpr double kDefaultCoherence = 0.005;

struct BenchCommand {
  std::vector<std::string> files;
  std::string clip = "all";
  double fps = 30.0;
  std::string refit = "closed";
  std::string spheres;
  uint32_t hops = kDefaultFilterHops;
  std::vector<std::string> include, exclude;
  double margin = 0.0;
  std::string offsets = "direction";
  uint32_t repeat = 100;
  double coherence = kDefaultCoherence;
  std::string timing = "in-order";
  std::string csv;
  bool json = false;
  bool wall_clock = false;
  FitArguments fit;
};

// A missed exact contact: the worst is the one with the most intersecting triangle pairs, then
// the smallest distance.
struct Miss {
  bool any = false;
  uint32_t frame = 0;
  float t = 0.0f;
  RegionPair pair;
  uint32_t intersecting = 0, close = 0;
  double min_distance = 0.0;  // model units
  bool worse_than(const Miss& o) const {
    if (!o.any) return true;
    if (intersecting != o.intersecting) return intersecting > o.intersecting;
    return min_distance < o.min_distance;
  }
};

// Sums over one clip (seconds are sums over frames; divide by frames for means).
struct ClipTally {
  std::string name;
  uint32_t frames = 0;
  ItemCounts items;
  Miss worst;
  std::vector<ItemCounts> by_pair;  // per filter pair (SelfCollision::pairs order)
  double refit_s = 0, sphere_query_s = 0, sphere_all_s = 0, pose_s = 0, mesh_s = 0, exact_query_s = 0,
         exact_full_s = 0;
  double list_builds = 0;  // candidate lists built per pass over the frames (coherence)
  void add(const ClipTally& o) {
    frames += o.frames;
    items.add(o.items);
    by_pair.resize(o.by_pair.size());
    for (size_t i = 0; i < o.by_pair.size(); ++i) by_pair[i].add(o.by_pair[i]);
    if (o.worst.any && o.worst.worse_than(worst)) worst = o.worst;
    refit_s += o.refit_s, sphere_query_s += o.sphere_query_s, sphere_all_s += o.sphere_all_s;
    pose_s += o.pose_s, mesh_s += o.mesh_s;
    exact_query_s += o.exact_query_s, exact_full_s += o.exact_full_s;
    list_builds += o.list_builds;
  }
  double mean(double sum) const { return frames ? sum / frames : 0.0; }
  double sphere_path_s() const { return mean(refit_s + sphere_query_s); }
  double exact_path_s() const { return mean(pose_s + mesh_s + exact_query_s); }
  double speed_ratio() const { return sphere_query_s > 0 ? exact_query_s / sphere_query_s : 0.0; }
  double path_ratio() const { return sphere_path_s() > 0 ? exact_path_s() / sphere_path_s() : 0.0; }
};

int fail(const std::string& message) {
  std::fprintf(stderr, "spherig bench self-collision: %s\n", message.c_str());
  return 1;
}

std::string pair_name(const RegionMap& regions, const RegionPair& p) {
  return regions.regions[p.a].name + ":" + regions.regions[p.b].name;
}

std::string format_time(double s) {
  char buf[32];
  if (s < 1e-3) std::snprintf(buf, sizeof buf, "%.3g us", s * 1e6);
  else std::snprintf(buf, sizeof buf, "%.3g ms", s * 1e3);
  return buf;
}

nlohmann::json tally_json(const std::string& file, const ClipTally& c, const RegionMap& regions, float diagonal) {
  nlohmann::json j = {{"character", file},
                      {"clip", c.name},
                      {"frames", c.frames},
                      {"items", c.items.items},
                      {"tp", c.items.tp},
                      {"fp", c.items.fp},
                      {"fn", c.items.fn},
                      {"precision", c.items.precision()},
                      {"recall", c.items.recall()},
                      {"f1", c.items.f1()},
                      {"sphere_query_s", c.mean(c.sphere_query_s)},
                      {"exact_query_s", c.mean(c.exact_query_s)},
                      {"exact_full_query_s", c.mean(c.exact_full_s)},
                      {"sphere_all_contacts_query_s", c.mean(c.sphere_all_s)},
                      {"speed_ratio_all_contacts", c.sphere_all_s > 0 ? c.exact_query_s / c.sphere_all_s : 0.0},
                      {"speed_ratio", c.speed_ratio()},
                      {"sphere_path_s", c.sphere_path_s()},
                      {"exact_path_s", c.exact_path_s()},
                      {"path_ratio", c.path_ratio()},
                      {"sphere_list_builds", c.list_builds},
                      {"baseline", kBaseline}};
  if (c.worst.any)
    j["worst_miss"] = {{"frame", c.worst.frame},
                       {"t", c.worst.t},
                       {"pair", pair_name(regions, c.worst.pair)},
                       {"intersecting_pairs", c.worst.intersecting},
                       {"close_pairs", c.worst.close},
                       {"min_distance_percent_d", 100.0 * c.worst.min_distance / diagonal}};
  else
    j["worst_miss"] = nullptr;
  return j;
}

void print_tally(const ClipTally& c, const RegionMap& regions, std::span<const RegionPair> pairs, float diagonal) {
  const ItemCounts& n = c.items;
  std::printf("%s (%u frames, %llu items): exact contacts %llu, sphere contacts %llu (tp %llu, fp %llu, fn %llu)\n",
              c.name.c_str(), c.frames, (unsigned long long)n.items, (unsigned long long)(n.tp + n.fn),
              (unsigned long long)(n.tp + n.fp), (unsigned long long)n.tp, (unsigned long long)n.fp,
              (unsigned long long)n.fn);
  std::printf("  precision %.4f, recall %.4f, F1 %.4f\n", n.precision(), n.recall(), n.f1());
  std::string errors;
  for (size_t i = 0; i < c.by_pair.size(); ++i) {
    const ItemCounts& p = c.by_pair[i];
    if (p.fp + p.fn == 0) continue;
    errors += (errors.empty() ? "" : ", ") + pair_name(regions, pairs[i]) + " (tp " + std::to_string(p.tp) + " fp " +
              std::to_string(p.fp) + " fn " + std::to_string(p.fn) + ")";
  }
  if (!errors.empty()) std::printf("  errors by pair: %s\n", errors.c_str());
  if (c.worst.any)
    std::printf("  worst miss: %s at frame %u (t %.4g): %u intersecting + %u close triangle pairs, min distance %.3f %% D\n",
                pair_name(regions, c.worst.pair).c_str(), c.worst.frame, double(c.worst.t), c.worst.intersecting,
                c.worst.close, 100.0 * c.worst.min_distance / diagonal);
  else
    std::printf("  worst miss: none\n");
  const double ratio = c.speed_ratio(), path = c.path_ratio();
  std::printf("  query: spheres %s, exact %s (full counts %s): exact/sphere %.0fx  [goal >= 500x: %s]\n",
              format_time(c.mean(c.sphere_query_s)).c_str(), format_time(c.mean(c.exact_query_s)).c_str(),
              format_time(c.mean(c.exact_full_s)).c_str(), ratio, ratio >= 500.0 ? "met" : "MISSED");
  std::printf("  sphere candidate lists built (coherence): %.4g in %u frames\n", c.list_builds, c.frames);
  std::printf("  every sphere contact (not only the deepest per pair): %s, exact/sphere %.0fx\n",
              format_time(c.mean(c.sphere_all_s)).c_str(),
              c.sphere_all_s > 0 ? c.exact_query_s / c.sphere_all_s : 0.0);
  std::printf("  whole path: spheres %s (pose + subset skinning + refit %s, query %s) vs exact %s (pose %s, full "
              "skinning + BVH refit %s, query %s): %.1fx  [goal >= 20x: %s]\n",
              format_time(c.sphere_path_s()).c_str(), format_time(c.mean(c.refit_s)).c_str(),
              format_time(c.mean(c.sphere_query_s)).c_str(), format_time(c.exact_path_s()).c_str(),
              format_time(c.mean(c.pose_s)).c_str(), format_time(c.mean(c.mesh_s)).c_str(),
              format_time(c.mean(c.exact_query_s)).c_str(), path, path >= 20.0 ? "met" : "MISSED");
}

// Benchmarks one character; appends CSV rows. Returns the exit code.
int bench_file(const BenchCommand& cmd, const std::string& file, const CharacterRefitOptions& refit_template,
               const CharacterFitOptions& fit_options, std::string& csv) {
  auto loaded = load_character(file);
  if (!loaded) return fail(loaded.error().message);
  const Character& character = loaded.value();
  auto selected = select_clips(character, cmd.clip);
  if (!selected) return fail(selected.error().message);
  const std::vector<const Clip*> clips = std::move(selected).value();
  if (clips.empty()) return fail(file + ": has no clips to play");

  // Regions, triangle labels, spheres with their regions and joints: fitted now or from a file.
  RegionMap regions;
  std::vector<uint32_t> triangle_region, sphere_region, sphere_joint;
  SphereBinding binding;
  if (!cmd.spheres.empty()) {
    auto s = load_spheres(cmd.spheres, character);
    if (!s) return fail(s.error().message);
    character_regions(character, regions, triangle_region);
    std::vector<uint32_t> file_regions;
    for (const FittedSphere& fs : s.value().file.set.spheres) file_regions.push_back(fs.region);
    auto mapped = map_sphere_regions(file_regions, s.value().file.region_names, regions);
    if (!mapped) return fail(cmd.spheres + ": " + mapped.error().message);
    sphere_region = std::move(mapped).value();
    binding = std::move(s.value().binding);
    sphere_joint = std::move(s.value().sphere_joint);
  } else {
    auto fitted = fit_character(character, fit_options);
    if (!fitted) return fail(file + ": " + fitted.error().message);
    CharacterFit& fit = fitted.value();
    auto b = bind_spheres(character.bind_mesh, fit.body.set);
    if (!b) return fail(file + ": " + b.error().message);
    binding = std::move(b).value();
    for (const FittedSphere& fs : fit.body.set.spheres) sphere_region.push_back(fs.region);
    sphere_joint = fit.sphere_joint;
    regions = std::move(fit.regions);
    triangle_region = std::move(fit.triangle_region);
  }

  SelfCollisionOptions options;
  options.hops = cmd.hops;
  options.include = cmd.include;
  options.exclude = cmd.exclude;
  options.margin = float(cmd.margin);
  options.coherence = float(cmd.coherence);
  auto made = SelfCollision::create(character, regions, triangle_region, sphere_region, sphere_joint, options);
  if (!made) return fail(file + ": " + made.error().message);
  SelfCollision& sc = made.value();
  const float diagonal = sc.diagonal();

  CharacterRefitOptions refit_options = refit_template;
  refit_options.refine.diagonal = diagonal;
  const uint32_t sphere_count = binding.sphere_count();
  auto refit_made = CharacterRefit::create(character, std::move(binding), sphere_joint, refit_options);
  if (!refit_made) return fail(file + ": " + refit_made.error().message);
  CharacterRefit& refit = refit_made.value();
  Pose pose = make_pose(character);
  // Per-sphere contact offsets from the rest pose (self_collision.h SurfaceOffset).
  if (Status s = refit.update(nullptr, 0.0f); !s) return fail(file + ": rest pose: " + s.message());
  const SurfaceOffset method = parse_offsets(cmd.offsets).value();  // checked in run_bench
  if (auto o = sc.calibrate(refit.spheres(), method, refit.pose().skinning, refit.sphere_slots()); !o)
    return fail(file + ": " + o.error().message);

  // Thread CPU time by default: on a loaded machine wall time also counts the time the process
  // waits for a core, which lands on whichever side is running. Everything timed runs on this
  // thread (Embree device "threads=1", no other threads).
  const clockid_t clock_id = cmd.wall_clock ? CLOCK_MONOTONIC : CLOCK_THREAD_CPUTIME_ID;
  const auto now = [clock_id] {
    timespec ts;
    clock_gettime(clock_id, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
  };
  auto seconds = [](double a, double b) { return b - a; };
  const bool tty = stderr_is_tty() && !cmd.json;
  const bool in_order = cmd.timing == "in-order";
  std::vector<ClipTally> tallies;
  std::vector<Sphere> clip_spheres;     // in-order timing: this clip's spheres, frame after frame
  std::vector<glm::mat4> clip_frames;   // and its skinning matrices (the direction offsets' frames)
  struct FrameTimes {
    double refit_s, all_s, query_s, pose_s, mesh_s, exact_s, full_s;
    ItemCounts items;
  };
  std::vector<FrameTimes> frame_times;
  for (const Clip* clip : clips) {
    ClipTally tally;
    tally.name = clip->name;
    tally.by_pair.resize(sc.pairs().size());
    refit.reset();
    sc.forget_coherence();
    const uint32_t frames = uint32_t(std::floor(double(clip->duration) * cmd.fps + 1e-6)) + 1;
    clip_spheres.clear();
    clip_frames.clear();
    frame_times.clear();
    const double builds_before = double(sc.coherence_builds());
    for (uint32_t k = 0; k < frames; ++k) {
      const float t = float(double(clip->start) + double(k) / cmd.fps);
      auto frame_fail = [&](const std::string& what) {
        return fail(file + ": " + clip->name + " frame " + std::to_string(k) + ": " + what);
      };
      // Sphere path: pose + subset skinning + refit, then the query: with --timing repeat timed
      // here (repeated for a stable mean: every contact, then the deepest per region pair, the
      // items); in order, once for the items here and timed after the clip.
      const double t0 = now();
      if (Status s = refit.update(clip, t, TimeWrap::kClamp); !s) return frame_fail(s.message());
      const double t1 = now();
      const uint32_t sphere_repeat = in_order ? 1 : cmd.repeat;
      if (!in_order)
        for (uint32_t r = 0; r < cmd.repeat; ++r)
          if (Status s = sc.query_spheres(refit.spheres(), ContactMode::kAll, refit.pose().skinning); !s)
            return frame_fail(s.message());
      const double t1b = now();
      for (uint32_t r = 0; r < sphere_repeat; ++r)
        if (Status s = sc.query_spheres(refit.spheres(), ContactMode::kDeepestPerRegionPair, refit.pose().skinning); !s)
          return frame_fail(s.message());
      const double t2 = now();
      clip_spheres.insert(clip_spheres.end(), refit.spheres().begin(), refit.spheres().end());
      clip_frames.insert(clip_frames.end(), refit.pose().skinning.begin(), refit.pose().skinning.end());
      // Exact path: pose + full-mesh skinning + BVH refit, then the first-contact query (the
      // fastest exact answer to "do these regions touch"; repeated up to kExactRepeat times, so
      // it is timed warm), then the full counts for the report.
      sample_pose(character, clip, t, TimeWrap::kClamp, pose);
      const double t3 = now();
      if (Status s = sc.pose_mesh(pose.skinning); !s) return frame_fail(s.message());
      const double t4 = now();
      const uint32_t exact_repeat = std::min(cmd.repeat, kExactRepeat);
      for (uint32_t r = 0; r < exact_repeat; ++r)
        if (Status s = sc.query_exact(ExactContactMode::kFirst); !s) return frame_fail(s.message());
      const double t5 = now();
      if (Status s = sc.query_exact(ExactContactMode::kFull); !s) return frame_fail(s.message());
      const double t6 = now();

      frame_times.push_back({seconds(t0, t1), seconds(t1, t1b) / cmd.repeat, seconds(t1b, t2) / cmd.repeat,
                             seconds(t2, t3), seconds(t3, t4), seconds(t4, t5) / exact_repeat, seconds(t5, t6),
                             sc.count_items()});
      tally.items.add(frame_times.back().items);
      ++tally.frames;
      for (size_t i = 0; i < sc.pairs().size(); ++i) {
        const ExactPairContact& e = sc.exact()[i];
        const bool sphere = sc.sphere_contact()[i] != 0;
        tally.by_pair[i].items += 1;
        tally.by_pair[i].tp += sphere && e.contact;
        tally.by_pair[i].fp += sphere && !e.contact;
        tally.by_pair[i].fn += !sphere && e.contact;
        if (!e.contact || sphere) continue;
        Miss m{true, k, t, sc.pairs()[i], e.intersecting_pairs, e.close_pairs, e.min_distance};
        if (m.worse_than(tally.worst)) tally.worst = m;
      }
      if (tty) std::fprintf(stderr, "\r%s: frame %u/%u ", clip->name.c_str(), k + 1, frames);
    }
    if (tty) std::fprintf(stderr, "\r%60s\r", "");
    tally.list_builds = double(sc.coherence_builds()) - builds_before;
    if (in_order) {
      // --repeat passes over the clip's frames in order, each pass between two clock reads,
      // each after a cut (forget_coherence: its first frame builds the list): the mean per
      // frame of every contact, then of the deepest per region pair.
      const size_t n = sphere_count, slots = refit.pose().skinning.size();
      const auto play = [&](ContactMode mode) -> Result<double> {
        double total = 0.0;
        for (uint32_t r = 0; r < cmd.repeat; ++r) {
          sc.forget_coherence();
          const double start = now();
          for (uint32_t k = 0; k < frames; ++k)
            if (Status s = sc.query_spheres(std::span(clip_spheres).subspan(k * n, n), mode,
                                            std::span(clip_frames).subspan(k * slots, slots));
                !s)
              return Error{"frame " + std::to_string(k) + " replayed: " + s.message()};
          total += now() - start;
        }
        return total / cmd.repeat / frames;
      };
      const Result<double> all_s = play(ContactMode::kAll);
      const double builds = double(sc.coherence_builds());
      const Result<double> query_s = play(ContactMode::kDeepestPerRegionPair);
      for (const Result<double>* r : {&all_s, &query_s})
        if (!*r) return fail(file + ": " + clip->name + ": " + r->error().message);
      tally.list_builds = (double(sc.coherence_builds()) - builds) / cmd.repeat;
      for (FrameTimes& f : frame_times) f.all_s = all_s.value(), f.query_s = query_s.value();
    }
    for (uint32_t k = 0; k < frames; ++k) {
      const FrameTimes& f = frame_times[k];
      tally.refit_s += f.refit_s, tally.sphere_query_s += f.query_s, tally.sphere_all_s += f.all_s;
      tally.pose_s += f.pose_s, tally.mesh_s += f.mesh_s, tally.exact_query_s += f.exact_s;
      tally.exact_full_s += f.full_s;
      const float t = float(double(clip->start) + double(k) / cmd.fps);
      const ItemCounts& n = f.items;
      char row[512];
      std::snprintf(row, sizeof row, "%s,%s,%u,%.9g,%llu,%llu,%llu,%llu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n",
                    nlohmann::json(file).dump().c_str(), nlohmann::json(clip->name).dump().c_str(), k, double(t),
                    (unsigned long long)n.items, (unsigned long long)n.tp, (unsigned long long)n.fp,
                    (unsigned long long)n.fn, f.query_s, f.exact_s, f.full_s, f.refit_s, f.refit_s + f.query_s,
                    f.pose_s, f.mesh_s, f.pose_s + f.mesh_s + f.exact_s,
                    (f.pose_s + f.mesh_s + f.exact_s) / (f.refit_s + f.query_s), f.all_s);
      csv += row;
    }
    tallies.push_back(std::move(tally));
  }
  ClipTally all;
  all.name = "all clips";
  for (const ClipTally& c : tallies) all.add(c);

  if (cmd.json) {
    for (const ClipTally& c : tallies) std::printf("%s\n", tally_json(file, c, regions, diagonal).dump().c_str());
    if (tallies.size() > 1) std::printf("%s\n", tally_json(file, all, regions, diagonal).dump().c_str());
    return 0;
  }
  std::printf("%s: %u spheres, %zu regions, %zu region pairs tested (filter: %u hops", file.c_str(), sphere_count,
              regions.regions.size(), sc.pairs().size(), cmd.hops);
  if (!cmd.include.empty()) std::printf(", %zu included", cmd.include.size());
  if (!cmd.exclude.empty()) std::printf(", %zu excluded", cmd.exclude.size());
  std::printf("), refit %s, %.4g fps\n", cmd.refit.c_str(), cmd.fps);
  std::printf("  D = %.4g (rest pose); exact contact: intersection or distance <= %.3g %% D; sphere contact: overlap",
              double(diagonal), 100.0 * sc.threshold() / diagonal);
  if (cmd.margin > 0) std::printf(" or gap <= %.3g %% D", 100.0 * cmd.margin);
  if (cmd.offsets != "none")
    std::printf(" with per-sphere offsets from the rest fit (--offsets %s: tau/2 - surface offset)", cmd.offsets.c_str());
  std::printf("\n  baseline: %s (first-contact mode, single thread); sphere query (coherence %.3g %% D) mean of "
              "%u %s, exact of %u repeats per frame; %s\n",
              kBaseline, 100.0 * cmd.coherence, cmd.repeat,
              in_order ? "passes over the clip's frames in order" : "repeats per frame", std::min(cmd.repeat, kExactRepeat),
              cmd.wall_clock ? "wall clock" : "thread CPU time");
  for (const ClipTally& c : tallies) print_tally(c, regions, sc.pairs(), diagonal);
  if (tallies.size() > 1) print_tally(all, regions, sc.pairs(), diagonal);
  const bool accuracy = all.items.recall() >= 0.95 && all.items.precision() >= 0.9;
  std::printf("accuracy goals (recall >= 0.95, precision >= 0.9 over all clips): %s\n", accuracy ? "met" : "MISSED");
  return 0;
}

int run_bench(const BenchCommand& cmd) {
  if (!(cmd.fps > 0.0) || !std::isfinite(cmd.fps) || cmd.fps > 10000.0)
    return fail("--fps " + std::to_string(cmd.fps) + ": must be in (0, 10000]");
  if (cmd.repeat == 0) return fail("--repeat: must be >= 1");
  if (!(cmd.coherence >= 0.0 && cmd.coherence <= 1.0)) return fail("--coherence: must be in [0, 1] (a fraction of D)");
  if (cmd.timing != "in-order" && cmd.timing != "repeat")
    return fail("--timing " + cmd.timing + ": expected in-order or repeat");
  if (!(cmd.margin >= 0.0) || !std::isfinite(cmd.margin)) return fail("--margin: must be finite and >= 0");
  if (auto o = parse_offsets(cmd.offsets); !o) return fail(o.error().message);
  if (!cmd.spheres.empty() && cmd.files.size() != 1) return fail("--spheres: give exactly one FILE with it");
  CharacterRefitOptions refit_options;
  if (cmd.refit == "closed") refit_options.mode = RefitMode::kClosed;
  else if (cmd.refit == "ceres") refit_options.mode = RefitMode::kCeres;
  else if (cmd.refit == "rigid") refit_options.mode = RefitMode::kRigid;
  else return fail("--refit " + cmd.refit + ": expected closed, ceres or rigid");
  auto fit_options = parse_fit_arguments(cmd.fit);
  if (!fit_options) return fail(fit_options.error().message);

  std::string csv =
      "character,clip,frame,t,items,tp,fp,fn,sphere_query_s,exact_query_s,exact_full_query_s,refit_s,sphere_path_s,"
      "pose_s,skin_bvh_s,exact_path_s,path_ratio,sphere_all_contacts_query_s\n";
  for (const std::string& file : cmd.files)
    if (int code = bench_file(cmd, file, refit_options, fit_options.value(), csv); code != 0) return code;
  std::string problem;
  if (!cmd.csv.empty() && !write_atomically(cmd.csv, csv, &problem)) return fail(problem);
  return 0;
}

}  // namespace

void add_bench_command(CLI::App& app, int& exit_code) {
  auto* bench = app.add_subcommand("bench", "Benchmarks against exact baselines");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand(
      "self-collision", "Sphere self-collision vs the exact mesh ground truth on every clip: accuracy and speed");
  auto c = std::make_shared<BenchCommand>();  // owned by the callback below
  cmd->add_option("file", c->files, "glTF 2.0 files (.gltf or .glb)")->required();
  cmd->add_option("--clip", c->clip, "clip name or index, or all")->capture_default_str();
  cmd->add_option("--fps", c->fps, "frames per second of clip time")->capture_default_str();
  cmd->add_option("--refit", c->refit, "closed, ceres or rigid")->capture_default_str();
  cmd->add_option("--spheres", c->spheres, "sphere file from spherig fit (default: fit now with the fit options)");
  cmd->add_option("--hops", c->hops, "filter: region pairs within this many region-tree edges are not tested")
      ->capture_default_str();
  cmd->add_option("--include", c->include, "filter: region pairs a:b tested even within --hops");
  cmd->add_option("--exclude", c->exclude, "filter: region pairs a:b never tested");
  cmd->add_option("--margin", c->margin, "sphere contact also for gaps <= margin (fraction of D)")
      ->capture_default_str();
  add_offsets_option(*cmd, c->offsets);
  cmd->add_option("--repeat", c->repeat,
                  "sphere query: passes over each clip (in order) or queries per frame (repeat) averaged for the time")
      ->capture_default_str();
  cmd->add_option("--coherence", c->coherence,
                  "sphere query: skin of the candidate list kept between frames (fraction of D; 0: off)")
      ->capture_default_str();
  cmd->add_option("--timing", c->timing,
                  "sphere query timing: in-order (passes over the clip's frames) or repeat (each frame --repeat times)")
      ->capture_default_str();
  cmd->add_option("--csv", c->csv, "per-frame CSV");
  cmd->add_flag("--wall-clock", c->wall_clock, "time with the wall clock instead of this thread's CPU time");
  cmd->add_flag("--json", c->json, "one JSON summary object per line, per character and clip");
  add_fit_arguments(*cmd, c->fit);
  cmd->callback([c, &exit_code] { exit_code = run_bench(*c); });
}

}  // namespace spherig::cli
