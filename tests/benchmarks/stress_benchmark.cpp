// Time per frame under stress (issue 8): random rotations of every joint of data/humanoid.glb
// (tests/skinning/stress_poses.h, far outside natural limits) next to the frames of its four
// clips at 30 fps. A frame is the per-frame runtime: refit (closed form or Ceres) and the
// sphere self-collision query. Prints mean and max frame time of each side and their ratios;
// the claim is that random poses stay within a small factor of the clips (bounded time). Frames
// are timed in thread CPU time, so that preemption on a loaded machine does not count as work.
#include <algorithm>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "skinning/stress_poses.h"
#include "spherig/character_fit.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/self_collision.h"

namespace {

using namespace spherig;

constexpr uint32_t kRandomFrames = 2000;

struct Fixture {
  Character character;
  CharacterFit fit;
  std::vector<uint32_t> sphere_region;
  std::vector<std::vector<glm::mat4>> clip_frames, random_frames;
  std::string problem;
};

Fixture& fixture() {
  static std::unique_ptr<Fixture> f;
  if (f) return *f;
  f = std::make_unique<Fixture>();
  auto c = load_character(std::string(SPHERIG_DATA_DIR) + "/humanoid.glb");
  if (!c) return f->problem = c.error().message, *f;
  f->character = std::move(c).value();
  auto fit = fit_character(f->character, CharacterFitOptions{});
  if (!fit) return f->problem = fit.error().message, *f;
  f->fit = std::move(fit).value();
  for (const FittedSphere& s : f->fit.body.set.spheres) f->sphere_region.push_back(s.region);
  Pose pose = make_pose(f->character);
  for (const Clip& clip : f->character.clips) {
    const uint32_t n = uint32_t(std::floor(double(clip.duration) * 30.0 + 1e-6)) + 1;
    for (uint32_t k = 0; k < n; ++k) {
      sample_pose(f->character, &clip, float(double(clip.start) + k / 30.0), TimeWrap::kClamp, pose);
      f->clip_frames.push_back(pose.skinning);
    }
  }
  test::StressPoses random(f->character, 8);
  for (uint32_t k = 0; k < kRandomFrames; ++k) {
    const auto m = random.next();
    f->random_frames.emplace_back(m.begin(), m.end());
  }
  return *f;
}

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e6 + double(t.tv_nsec) * 1e-3;
}

struct Figures {
  double mean_us = 0.0, max_us = 0.0;
  size_t frames = 0;
};
std::map<std::string, Figures>& figures() {
  static std::map<std::string, Figures> m;
  return m;
}

// One iteration = every frame of the set once; each frame timed on its own for the max.
void BM_Frames(benchmark::State& state, RefitMode mode, bool random) {
  Fixture& f = fixture();
  if (!f.problem.empty()) return state.SkipWithError(f.problem.c_str());
  CharacterRefitOptions options;
  options.mode = mode;
  options.refine.diagonal = f.fit.body.diagonal;
  auto refit = CharacterRefit::create(f.character, f.fit, options);
  auto collision = SelfCollision::create(f.character, f.fit.regions, f.fit.triangle_region, f.sphere_region,
                                         f.fit.sphere_joint);
  if (!refit || !collision) return state.SkipWithError("setup failed");
  const auto& frames = random ? f.random_frames : f.clip_frames;
  const size_t count = mode == RefitMode::kCeres ? std::min<size_t>(frames.size(), 200) : frames.size();
  double total = 0.0, worst = 0.0;
  size_t timed = 0;
  for (auto _ : state) {
    double iteration = 0.0;
    for (size_t k = 0; k < count; ++k) {
      const double t0 = thread_cpu_us();
      if (!refit.value().update(frames[k]).ok() || !collision.value().query_spheres(refit.value().spheres()).ok())
        return state.SkipWithError("frame failed");
      const double us = thread_cpu_us() - t0;
      iteration += us;
      worst = std::max(worst, us);
      ++timed;
    }
    total += iteration;
    state.SetIterationTime(iteration * 1e-6);
  }
  state.counters["mean_us"] = total / double(timed);
  state.counters["max_us"] = worst;
  state.counters["frames"] = double(count);
  figures()[std::string(mode == RefitMode::kCeres ? "ceres" : "closed") + (random ? "_random" : "_clips")] =
      {total / double(timed), worst, count};
}

BENCHMARK_CAPTURE(BM_Frames, closed_clips, RefitMode::kClosed, false)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Frames, closed_random, RefitMode::kClosed, true)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Frames, ceres_clips, RefitMode::kCeres, false)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Frames, ceres_random, RefitMode::kCeres, true)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\nframe = refit + sphere self-collision query, data/humanoid.glb, single thread, thread CPU time\n");
  std::printf("%-8s %22s %22s %16s\n", "refit", "clips mean / max us", "random mean / max us", "random/clips");
  for (const char* mode : {"closed", "ceres"}) {
    const auto c = figures().find(std::string(mode) + "_clips"), r = figures().find(std::string(mode) + "_random");
    if (c == figures().end() || r == figures().end()) continue;
    std::printf("%-8s %10.1f / %9.1f %10.1f / %9.1f %7.2fx / %5.2fx   (%zu clip, %zu random frames)\n", mode,
                c->second.mean_us, c->second.max_us, r->second.mean_us, r->second.max_us,
                r->second.mean_us / c->second.mean_us, r->second.max_us / c->second.max_us, c->second.frames,
                r->second.frames);
  }
  return 0;
}
