// Crowds (issue 9): N copies of data/humanoid.glb, each at its own phase of one of its four
// clips, refitted (closed form) and queried for self-collision per frame by CrowdUpdater.
// Prints characters per second with 1 and 2 threads, the scaling ratio (goal >= 1.8 on 2
// cores) and the cost per character from 1 to 1,000 characters (goal: flat, i.e. linear total
// cost). Joint matrices are precomputed (30 fps, every clip): the engine's animation is in
// neither side; copying them into the instances is, either by the caller before the update
// (serial) or by the update's own tasks (CrowdUpdater::update with a prepare function). A hash
// of the crowd's first frame (spheres and contacts) is printed per case: it must not depend on
// the thread count, on who copies or on the layout (the current one, and the old one kept to be
// timed beside it). The heap bytes one character owns are printed too; --frames=F runs a fixed
// workload for cachegrind instead (main).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>
#include "spherig/character_rig.h"
#include "spherig/crowd.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"
#include "spherig/sphere_refit.h"
#include "support/allocation_counter.h"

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

// The per-character layout before the per-frame block: one heap vector per buffer, room for a
// contact per allowed sphere pair whatever the contact mode, nothing cache-line aligned; the
// kernels of RigInstance::run with the default options, and CrowdUpdater's parallel loop.
// Kept so that one run times both layouts side by side (docs/api.md, Crowds).
class LegacyInstance {
 public:
  static LegacyInstance create(const SphereRig& rig) {
    LegacyInstance out;
    out.rig_ = &rig;
    auto filter = CollisionFilter::create(rig.region_parents, CollisionFilterSettings{});
    out.collider_ = SphereCollider::create(rig.sphere_regions, rig.sphere_joints, std::move(filter).value()).value();
    if (rig.contact_offset_grid)  // a copy of the direction table per character, as before it was shared
      (void)out.collider_.set_direction_offsets(rig.contact_offsets, rig.contact_offset_grid, rig.sphere_joints);
    else if (!rig.contact_offsets.empty())
      (void)out.collider_.set_offsets(rig.contact_offsets);
    const SphereBinding& b = rig.binding;
    out.matrices_.assign(rig.joint_count(), glm::mat4(1.0f));
    out.skinned_.resize(b.vertices.size());
    out.points_.resize(b.point_count());
    out.scratch_.resize(b.max_points);
    out.support_.resize(b.sphere_count());
    out.spheres_.resize(b.sphere_count());
    out.contacts_.resize(out.collider_.contact_bound());
    out.summary_.resize(out.collider_.region_pair_bound());
    return out;
  }
  std::span<glm::mat4> joint_matrices() { return matrices_; }
  std::span<const Sphere> spheres() const { return spheres_; }
  std::span<const Contact> contacts() const { return std::span(contacts_).first(counts_.contacts); }
  const Status& status() const { return status_; }
  Status update() {
    status_ = run();
    return status_;
  }

 private:
  Status run() {
    const SphereRig& rig = *rig_;
    skin_points(rig.bind_positions, rig.influences, rig.joints, rig.weights, matrices_, skinned_);
    const RefitState state{points_, scratch_, support_};
    if (Status s = refit_spheres(rig.binding, skinned_, state, spheres_); !s) return s;
    ContactQuery query;
    query.mode = ContactMode::kDeepestPerRegionPair;
    query.frames = matrices_;  // skinning matrices: the frames of direction offsets
    auto counts = collider_.collide_self(spheres_, query, contacts_, summary_);
    if (!counts) return Error{counts.error().message};
    counts_ = counts.value();
    return {};
  }

  // RigInstance's members before the block that the default options use.
  const SphereRig* rig_ = nullptr;
  SphereCollider collider_;
  std::vector<glm::mat4> matrices_;
  std::vector<glm::vec3> skinned_;
  std::vector<glm::vec3> points_;
  std::vector<uint32_t> scratch_;
  std::vector<RefitSupport> support_;
  std::vector<Sphere> spheres_;
  std::vector<Contact> contacts_;
  std::vector<RegionPairContact> summary_;
  ContactCounts counts_;
  Status status_;
};

// CrowdUpdater::update's loop for the legacy layout (errors cannot happen on these frames).
class LegacyUpdater {
 public:
  explicit LegacyUpdater(uint32_t threads) : arena_(int(threads)) {}
  template <typename Prepare>
  Status update(std::span<LegacyInstance> crowd, Prepare&& prepare) {
    arena_.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, crowd.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          prepare(i, crowd[i]);
          (void)crowd[i].update();
        }
      }, partitioner_);
    });
    for (const LegacyInstance& c : crowd)
      if (!c.status()) return c.status();
    return {};
  }
  Status update(std::span<LegacyInstance> crowd) {
    return update(crowd, [](size_t, LegacyInstance&) {});
  }

 private:
  tbb::task_arena arena_;
  tbb::affinity_partitioner partitioner_;
};

template <typename Instance>
struct Layout;
template <>
struct Layout<RigInstance> {
  using Updater = CrowdUpdater;
  static constexpr const char* kName = "block";
  static RigInstance create(const SphereRig& rig) { return RigInstance::create(rig).value(); }
};
template <>
struct Layout<LegacyInstance> {
  using Updater = LegacyUpdater;
  static constexpr const char* kName = "legacy";
  static LegacyInstance create(const SphereRig& rig) { return LegacyInstance::create(rig); }
};

// Character i at frame `frame`: its own offset into the frame table.
template <typename Instance>
void pose_character(const Fixture& f, uint64_t frame, size_t i, Instance& character) {
  const auto& m = f.frames[(frame + i * 37) % f.frames.size()];
  std::memcpy(character.joint_matrices().data(), m.data(), m.size() * sizeof(glm::mat4));
}

template <typename Instance>
void pose_crowd(const Fixture& f, uint64_t frame, std::span<Instance> crowd) {
  for (size_t i = 0; i < crowd.size(); ++i) pose_character(f, frame, i, crowd[i]);
}

template <typename Instance>
uint64_t crowd_hash(std::span<const Instance> crowd) {
  uint64_t h = 0xCBF29CE484222325ull;
  auto mix = [&](const void* p, size_t n) {
    for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<const uint8_t*>(p)[i]) * 0x100000001B3ull;
  };
  for (const Instance& r : crowd) {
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

// First-frame hash per crowd size, per case (threads, layout, copy).
std::map<uint32_t, std::map<std::string, uint64_t>>& hashes() {
  static std::map<uint32_t, std::map<std::string, uint64_t>> h;
  return h;
}

// Heap bytes per character of a 1,000-character crowd, per layout (0 legacy, 1 block).
std::map<int, double>& bytes_per_character() {
  static std::map<int, double> bytes;
  return bytes;
}

template <typename Instance>
void run_crowd(benchmark::State& state) {
  const Fixture& f = fixture();
  if (!f.problem.empty()) return state.SkipWithError(f.problem.c_str());
  const uint32_t threads = uint32_t(state.range(0)), characters = uint32_t(state.range(1));
  const bool in_tasks = state.range(3) != 0;
  std::vector<Instance> crowd;
  crowd.reserve(characters);
  const int64_t heap0 = test::thread_heap_bytes();  // this thread's: no other thread's frees
  for (uint32_t i = 0; i < characters; ++i) crowd.push_back(Layout<Instance>::create(f.rig));
  if (characters == 1000)
    bytes_per_character()[int(state.range(2))] = double(test::thread_heap_bytes() - heap0) / characters;
  typename Layout<Instance>::Updater pool(threads);
  uint64_t frame = 0;
  const auto update = [&] {
    if (in_tasks) return pool.update(crowd, [&](size_t i, Instance& r) { pose_character(f, frame, i, r); });
    pose_crowd(f, frame, std::span(crowd));
    return pool.update(crowd);
  };
  if (Status s = update(); !s) return state.SkipWithError(s.message().c_str());
  const std::string key =
      std::to_string(threads) + "T" + (state.range(2) ? "" : " legacy") + (in_tasks ? " in tasks" : "");
  hashes()[characters][key] = crowd_hash(std::span<const Instance>(crowd));
  uint64_t contacts = 0;
  const double cpu0 = process_cpu();
  for (auto _ : state) {
    ++frame;
    if (Status s = update(); !s) return state.SkipWithError(s.message().c_str());
    contacts += crowd[0].contacts().size();
  }
  const double cpu = process_cpu() - cpu0;
  benchmark::DoNotOptimize(contacts);
  state.counters["cpu_us_per_char"] = 1e6 * cpu / (double(state.iterations()) * characters);
  state.SetItemsProcessed(int64_t(state.iterations()) * characters);
  state.counters["characters"] = characters;
}

// layout 1: RigInstance and CrowdUpdater; 0: LegacyInstance. in_tasks 0: the caller copies every
// character's matrices, then updates; 1: the update's tasks copy them (prepare).
void BM_Crowd(benchmark::State& state) {
  if (state.range(2) != 0) run_crowd<RigInstance>(state);
  else run_crowd<LegacyInstance>(state);
}

BENCHMARK(BM_Crowd)
    ->ArgNames({"threads", "characters", "layout", "in_tasks"})
    ->ArgsProduct({{1, 2}, {1, 10, 100, 1000}, {1, 0}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

// The machine's own 2-thread ceiling, measured beside the crowd: the same arena and parallel loop
// over 1,000 items, each a fixed ~15 us of arithmetic that reads and writes nothing shared. On a
// virtual machine whose host is busy this ratio moves from run to run; the crowd's scaling is
// read against it (docs/api.md, Crowds).
void BM_Ceiling(benchmark::State& state) {
  const uint32_t threads = uint32_t(state.range(0)), items = 1000;
  tbb::task_arena arena{static_cast<int>(threads)};
  tbb::affinity_partitioner partitioner;  // as CrowdUpdater's
  struct alignas(64) Slot { double value = 0.0; };
  std::vector<Slot> out(items);
  for (auto _ : state) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<size_t>(0, items, 1), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          double x[8];
          for (int k = 0; k < 8; ++k) x[k] = 1.0 + 1e-3 * double(k + i);
          for (int step = 0; step < 6000; ++step)
            for (int k = 0; k < 8; ++k) x[k] = x[k] * 0.9999999 + 1e-7;
          out[i].value = x[0] + x[7];
        }
      }, partitioner);
    });
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * items);
  state.counters["items"] = items;
}
BENCHMARK(BM_Ceiling)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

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
    pose_crowd(f, frame++, std::span(one));
    if (Status s = one[0].update(); !s) return state.SkipWithError(s.message().c_str());
  }
}
BENCHMARK(BM_OneCharacter)->ArgName("query")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

class CrowdReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    // Every repetition is kept: the tables print the fastest (the least disturbed by whatever
    // else the host runs) and the median.
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
      const std::string& name = run.benchmark_name();
      if (name.rfind("BM_OneCharacter", 0) == 0) samples_[name].push_back({run.GetAdjustedCPUTime(), run.GetAdjustedCPUTime()});
      if (name.rfind("BM_Ceiling", 0) == 0) samples_[name].push_back({run.real_accumulated_time / double(run.iterations), 0.0});
      if (run.counters.count("characters"))
        samples_[name].push_back({per_character(run), run.counters.at("cpu_us_per_char").value});
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    const Fixture& f = fixture();
    std::printf("\ncrowd of data/humanoid.glb: %u spheres, %u bound vertices, %u joints per character; real time\n",
                f.rig.sphere_count(), f.rig.vertex_count(), f.rig.joint_count());
    for (int layout : {1, 0})
      for (int in_tasks : {0, 1}) {
        std::printf("%s, %s\n", layout ? "per-frame block (RigInstance)" : "legacy layout (a vector per buffer)",
                    in_tasks ? "matrices copied by the update's tasks (CrowdUpdater::update(crowd, prepare)):"
                             : "matrices copied by the caller before the update (serial):");
        std::printf("%10s %11s %11s %7s %11s %11s %13s %13s %13s\n", "characters", "1T chars/s", "2T chars/s", "2T/1T",
                    "1T us/char", "2T us/char", "1T CPU us/ch", "2T CPU us/ch", "2T/1T median");
        for (int n : {1, 10, 100, 1000}) {
          const Sample one = fastest(crowd_name(1, n, layout, in_tasks)), two = fastest(crowd_name(2, n, layout, in_tasks));
          if (one.real <= 0 || two.real <= 0) continue;
          std::printf("%10d %11.0f %11.0f %7.2f %11.1f %11.1f %13.1f %13.1f %13.2f\n", n, 1e6 / one.real,
                      1e6 / two.real, one.real / two.real, one.real, two.real, one.cpu, two.cpu,
                      median(crowd_name(1, n, layout, in_tasks)) / median(crowd_name(2, n, layout, in_tasks)));
        }
        const Sample base = fastest(crowd_name(1, 1, layout, in_tasks));
        const Sample big = fastest(crowd_name(1, 1000, layout, in_tasks));
        if (base.real > 0 && big.real > 0)
          std::printf("cost per character at 1000 / at 1 (1 thread): real %.2f, CPU %.2f (1 = linear)\n",
                      big.real / base.real, big.cpu / base.cpu);
      }
    for (const auto& [layout, bytes] : bytes_per_character())
      std::printf("heap per character (1,000 instances), %s: %.0f bytes\n", layout ? "block" : "legacy", bytes);
    std::printf("CPU us/ch counts every thread of the process: 2T/1T CPU near 1 means no parallel overhead,\n"
                "so on an idle 2-core machine the real-time ratio approaches 2; on a loaded one it cannot.\n");
    const double refit = fastest("BM_OneCharacter/query:0").cpu, both = fastest("BM_OneCharacter/query:1").cpu;
    if (refit > 0 && both > 0)
      std::printf("one character, CPU us: refit %.1f, refit + query %.1f (query %.0f %%)\n", refit, both,
                  100.0 * (both - refit) / both);
    std::printf("scaling goal: 2T/1T >= 1.8 on 2 cores\n");
    const double c1 = fastest("BM_Ceiling/threads:1/real_time").real, c2 = fastest("BM_Ceiling/threads:2/real_time").real;
    const double crowd1 = fastest(crowd_name(1, 1000, 1, 1)).real, crowd2 = fastest(crowd_name(2, 1000, 1, 1)).real;
    if (c1 > 0 && c2 > 0) {
      const double m = median("BM_Ceiling/threads:1/real_time") / median("BM_Ceiling/threads:2/real_time");
      std::printf("machine ceiling in this run (same pool, 1,000 compute-only items, nothing shared): 2T/1T %.2f "
                  "(median %.2f)\n", c1 / c2, m);
      if (crowd1 > 0 && crowd2 > 0) {
        const double cm = median(crowd_name(1, 1000, 1, 1)) / median(crowd_name(2, 1000, 1, 1));
        std::printf("crowd of 1,000 (block, matrices copied in tasks): 2T/1T %.2f = %.0f %% of the ceiling "
                    "(median %.2f = %.0f %%)\n", crowd1 / crowd2, 100.0 * (crowd1 / crowd2) / (c1 / c2), cm,
                    100.0 * cm / m);
      }
    }
    std::printf("first-frame hash of the crowd's spheres and contacts:\n");
    for (const auto& [characters, cases] : hashes()) {
      bool same = true;
      for (const auto& [key, h] : cases) same = same && h == cases.begin()->second;
      std::printf("  %4u characters: %016llx, %s\n", characters, (unsigned long long)cases.begin()->second,
                  same ? "equal in every case (threads, layout, copy)" : "DIFFERS between cases:");
      if (!same)
        for (const auto& [key, h] : cases) std::printf("    %-20s %016llx\n", key.c_str(), (unsigned long long)h);
    }
  }

 private:
  // One repetition: real time (microseconds per character for crowds; CPU time for one
  // character) and CPU microseconds per character, every thread (crowds only).
  struct Sample {
    double real = 0.0, cpu = 0.0;
  };
  // Microseconds of real time per character.
  static double per_character(const Run& run) {
    return run.real_accumulated_time * 1e6 / (double(run.iterations) * double(run.counters.at("characters").value));
  }
  static std::string crowd_name(int threads, int n, int layout, int in_tasks) {
    return "BM_Crowd/threads:" + std::to_string(threads) + "/characters:" + std::to_string(n) +
           "/layout:" + std::to_string(layout) + "/in_tasks:" + std::to_string(in_tasks) + "/real_time";
  }
  // The fastest repetition of a benchmark (zeros when it did not run).
  Sample fastest(const std::string& name) const {
    const auto it = samples_.find(name);
    if (it == samples_.end() || it->second.empty()) return {};
    return *std::min_element(it->second.begin(), it->second.end(),
                             [](const Sample& a, const Sample& b) { return a.real < b.real; });
  }
  // Median of a benchmark's repetitions (0 when it did not run).
  double median(const std::string& name) const {
    const auto it = samples_.find(name);
    if (it == samples_.end() || it->second.empty()) return 0.0;
    std::vector<double> v;
    for (const Sample& r : it->second) v.push_back(r.real);
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  }
  std::map<std::string, std::vector<Sample>> samples_;  // every repetition, by benchmark name
};

// F frames of one N-character crowd on one thread (matrices copied by the caller), then the
// hash: a fixed amount of work for valgrind --tool=cachegrind, whose miss counts do not depend
// on the machine's load. Misses per character per frame: the difference of two runs with
// different F, divided by N times the difference of F.
template <typename Instance>
int fixed_frames(uint32_t characters, uint32_t frames) {
  const Fixture& f = fixture();
  if (!f.problem.empty()) return std::fprintf(stderr, "%s\n", f.problem.c_str()), 1;
  std::vector<Instance> crowd;
  crowd.reserve(characters);
  for (uint32_t i = 0; i < characters; ++i) crowd.push_back(Layout<Instance>::create(f.rig));
  typename Layout<Instance>::Updater pool(1);
  for (uint32_t frame = 0; frame < frames; ++frame) {
    pose_crowd(f, frame, std::span(crowd));
    if (Status s = pool.update(crowd); !s) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  }
  std::printf("%u frames of %u characters, %s layout: hash %016llx\n", frames, characters,
              Layout<Instance>::kName, (unsigned long long)crowd_hash(std::span<const Instance>(crowd)));
  return 0;
}

}  // namespace

// Flags of our own: --frames=F [--characters=N (1000)] [--layout=0 legacy | 1 block (1)] runs
// fixed_frames instead of the benchmarks.
int main(int argc, char** argv) {
  uint32_t frames = 0, characters = 1000, layout = 1;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const auto value = [&](const char* flag) { return uint32_t(std::stoul(arg.substr(std::strlen(flag)))); };
    if (arg.rfind("--frames=", 0) == 0) frames = value("--frames=");
    else if (arg.rfind("--characters=", 0) == 0) characters = value("--characters=");
    else if (arg.rfind("--layout=", 0) == 0) layout = value("--layout=");
    else argv[kept++] = argv[i];
  }
  argc = kept;
  if (frames > 0)
    return layout ? fixed_frames<RigInstance>(characters, frames) : fixed_frames<LegacyInstance>(characters, frames);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  CrowdReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
