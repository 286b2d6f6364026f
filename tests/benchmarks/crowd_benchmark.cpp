// Crowds (issue 9): N copies of data/humanoid.glb, each at its own phase of one of its four
// clips, refitted (closed form) and queried for self-collision per frame by CrowdUpdater.
// Prints characters per second with 1 and 2 threads, the scaling ratio (goal >= 1.8 on 2
// cores) and the cost per character from 1 to 1,000 characters (goal: flat, i.e. linear total
// cost). Joint matrices are precomputed (30 fps, every clip): the engine's animation is in
// neither side; copying them into the instances is. A hash of the crowd's first frame (spheres
// and contacts) is printed per case: it must not depend on the thread count.
#include <cstdio>
#include <ctime>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "spherig/character_rig.h"
#include "spherig/crowd.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"

namespace {

using namespace spherig;

struct Fixture {
  SphereRig rig;
  std::vector<std::vector<glm::mat4>> frames;  // skinning matrices, every clip at 30 fps
  std::string problem;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture out;
    auto c = load_character(std::string(SPHERIG_DATA_DIR) + "/humanoid.glb");
    if (!c) return out.problem = c.error().message, out;
    auto rig = fit_sphere_rig(c.value());
    if (!rig) return out.problem = rig.error().message, out;
    out.rig = std::move(rig).value();
    Pose pose = make_pose(c.value());
    for (const Clip& clip : c.value().clips)
      for (float t = 0.0f; t <= clip.duration; t += 1.0f / 30.0f) {
        sample_pose(c.value(), &clip, clip.start + t, TimeWrap::kClamp, pose);
        out.frames.push_back(pose.skinning);
      }
    return out;
  }();
  return f;
}

// Character i at frame `frame`: its own offset into the frame table.
void pose_crowd(const Fixture& f, uint64_t frame, std::span<RigInstance> crowd) {
  for (size_t i = 0; i < crowd.size(); ++i) {
    const auto& m = f.frames[(frame + i * 37) % f.frames.size()];
    std::memcpy(crowd[i].joint_matrices().data(), m.data(), m.size() * sizeof(glm::mat4));
  }
}

uint64_t crowd_hash(std::span<const RigInstance> crowd) {
  uint64_t h = 0xCBF29CE484222325ull;
  auto mix = [&](const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const uint8_t*>(p)[i]) * 0x100000001B3ull;
  };
  for (const RigInstance& r : crowd) {
    mix(r.spheres().data(), r.spheres().size_bytes());
    for (const Contact& c : r.contacts()) mix(&c.depth, sizeof(float)), mix(&c.a, 2 * sizeof(uint32_t));
  }
  return h;
}

// CPU seconds of the whole process (every thread), to see the parallel overhead on a loaded machine.
double process_cpu() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

std::map<std::string, uint64_t>& hashes() {
  static std::map<std::string, uint64_t> h;
  return h;
}

void BM_Crowd(benchmark::State& state) {
  const Fixture& f = fixture();
  if (!f.problem.empty()) return state.SkipWithError(f.problem.c_str());
  const uint32_t threads = uint32_t(state.range(0)), characters = uint32_t(state.range(1));
  std::vector<RigInstance> crowd;
  for (uint32_t i = 0; i < characters; ++i) crowd.push_back(RigInstance::create(f.rig).value());
  CrowdUpdater pool(threads);
  pose_crowd(f, 0, crowd);
  if (Status s = pool.update(crowd); !s) return state.SkipWithError(s.message().c_str());
  const uint64_t h = crowd_hash(crowd);
  const std::string key = std::to_string(characters) + " characters, " + std::to_string(threads) + " threads";
  hashes()[key] = h;
  uint64_t frame = 1, contacts = 0;
  const double cpu0 = process_cpu();
  for (auto _ : state) {
    pose_crowd(f, frame++, crowd);
    if (Status s = pool.update(crowd); !s) return state.SkipWithError(s.message().c_str());
    contacts += crowd[0].contacts().size();
  }
  const double cpu = process_cpu() - cpu0;
  benchmark::DoNotOptimize(contacts);
  state.counters["cpu_us_per_char"] = 1e6 * cpu / (double(state.iterations()) * characters);
  state.SetItemsProcessed(int64_t(state.iterations()) * characters);
  state.counters["characters"] = characters;
}

BENCHMARK(BM_Crowd)
    ->ArgNames({"threads", "characters"})
    ->ArgsProduct({{1, 2}, {1, 10, 100, 1000}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// One character, one thread, without the pool: the refit alone and refit + query, for the split.
void BM_OneCharacter(benchmark::State& state) {
  const Fixture& f = fixture();
  if (!f.problem.empty()) return state.SkipWithError(f.problem.c_str());
  RigOptions options;
  options.query = state.range(0) != 0;
  auto created = RigInstance::create(f.rig, options);
  if (!created) return state.SkipWithError(created.error().message.c_str());
  std::vector<RigInstance> one;
  one.push_back(std::move(created).value());
  uint64_t frame = 0;
  for (auto _ : state) {
    pose_crowd(f, frame++, one);
    if (Status s = one[0].update(); !s) return state.SkipWithError(s.message().c_str());
  }
}
BENCHMARK(BM_OneCharacter)->ArgName("query")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

class CrowdReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (!run.error_occurred && run.benchmark_name().rfind("BM_OneCharacter", 0) == 0)
        one_[run.benchmark_name()] = run.GetAdjustedCPUTime();
      if (!run.error_occurred && run.counters.count("characters")) {
        per_char_[run.benchmark_name()] = per_character(run);
        cpu_[run.benchmark_name()] = run.counters.at("cpu_us_per_char").value;
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const Fixture& f = fixture();
    std::printf("\ncrowd of data/humanoid.glb: %u spheres, %u bound vertices, %u joints per character; real time\n",
                f.rig.sphere_count(), f.rig.vertex_count(), f.rig.joint_count());
    std::printf("%10s %11s %11s %7s %11s %11s %13s %13s\n", "characters", "1T chars/s", "2T chars/s", "2T/1T",
                "1T us/char", "2T us/char", "1T CPU us/ch", "2T CPU us/ch");
    for (int n : {1, 10, 100, 1000}) {
      const double t1 = lookup(per_char_, 1, n), t2 = lookup(per_char_, 2, n);
      if (t1 <= 0 || t2 <= 0) continue;
      std::printf("%10d %11.0f %11.0f %7.2f %11.1f %11.1f %13.1f %13.1f\n", n, 1e6 / t1, 1e6 / t2, t1 / t2, t1, t2,
                  lookup(cpu_, 1, n), lookup(cpu_, 2, n));
    }
    const double base = lookup(per_char_, 1, 1), big = lookup(per_char_, 1, 1000);
    const double cbase = lookup(cpu_, 1, 1), cbig = lookup(cpu_, 1, 1000);
    if (base > 0 && big > 0)
      std::printf("cost per character at 1000 / at 1 (1 thread): real %.2f, CPU %.2f (1 = linear)\n", big / base,
                  cbig / cbase);
    std::printf("CPU us/ch counts every thread of the process: 2T/1T CPU near 1 means no parallel overhead,\n"
                "so on an idle 2-core machine the real-time ratio approaches 2; on a loaded one it cannot.\n");
    const double refit = one_["BM_OneCharacter/query:0"], both = one_["BM_OneCharacter/query:1"];
    if (refit > 0 && both > 0)
      std::printf("one character, CPU us: refit %.1f, refit + query %.1f (query %.0f %%)\n", refit, both,
                  100.0 * (both - refit) / both);
    std::printf("scaling goal: 2T/1T >= 1.8 on 2 cores\nfirst-frame hashes (equal across thread counts):\n");
    for (const auto& [key, h] : hashes())
      std::printf("  %-28s %016llx\n", key.c_str(), (unsigned long long)h);
  }

 private:
  // Microseconds of real time per character.
  static double per_character(const Run& run) {
    return run.real_accumulated_time * 1e6 / (double(run.iterations) * double(run.counters.at("characters").value));
  }
  static double lookup(const std::map<std::string, double>& table, int threads, int n) {
    const auto it = table.find("BM_Crowd/threads:" + std::to_string(threads) + "/characters:" + std::to_string(n) +
                                   "/real_time");
    return it == table.end() ? 0.0 : it->second;
  }
  std::map<std::string, double> per_char_, cpu_, one_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CrowdReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
