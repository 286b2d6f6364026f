// Skinning throughput on the largest shared character (BrainStem): full-mesh LBS next to a
// plain streaming copy of the same bytes (positions + joints + weights in, positions out) in
// the same run, their ratio (goal >= 0.5, single thread), and the subset LBS cost per vertex at
// 100, 1k, 10k and all vertices (should stay flat).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/random.h"
#include "spherig/skinning.h"

namespace {

using namespace spherig;

struct Fixture {
  Character character;
  Pose pose;
  bool ok = false;
  std::string problem;
};

// file: "BrainStem/BrainStem.glb" (the claim) or "CesiumMan/CesiumMan.glb" (context: blended
// 4-influence vertices, where BrainStem's are rigid).
Fixture& fixture(const std::string& file = "BrainStem/BrainStem.glb") {
  static std::map<std::string, Fixture> cache;
  auto found = cache.find(file);
  if (found != cache.end()) return found->second;
  Fixture& f = cache[file];
  f = [&] {
    Fixture out;
    const std::string path = std::string(SPHERIG_SHARED_DATA_DIR) + "/" + file;
    auto r = load_character(path);
    if (!r) {
      out.problem = r.error().message;
      return out;
    }
    out.character = std::move(r.value());
    out.pose = make_pose(out.character);
    const Clip* clip = out.character.clips.empty() ? nullptr : &out.character.clips[0];
    sample_pose(out.character, clip, clip ? clip->start + 0.5f * clip->duration : 0.0f, TimeWrap::kClamp,
                out.pose);
    out.ok = true;
    return out;
  }();
  return f;
}

const char* const kCesium = "CesiumMan/CesiumMan.glb";

void BM_LbsFull(benchmark::State& state, const char* file) {
  Fixture& f = fixture(file);
  if (!f.ok) return state.SkipWithError(f.problem.c_str());
  std::vector<glm::vec3> out(f.character.vertex_count());
  for (auto _ : state) {
    skin_positions(f.character, f.pose.skinning, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * f.character.vertex_count());
}
BENCHMARK_CAPTURE(BM_LbsFull, BrainStem, "BrainStem/BrainStem.glb");
BENCHMARK_CAPTURE(BM_LbsFull, CesiumMan, kCesium);

// The same bytes LBS reads (positions, joints, weights) streamed to equally sized outputs.
void BM_StreamingCopy(benchmark::State& state, const char* file) {
  Fixture& f = fixture(file);
  if (!f.ok) return state.SkipWithError(f.problem.c_str());
  const Character& c = f.character;
  std::vector<glm::vec3> positions(c.vertex_count());
  std::vector<uint16_t> joints(c.joints.size());
  std::vector<float> weights(c.weights.size());
  for (auto _ : state) {
    std::memcpy(positions.data(), c.bind_mesh.positions.data(), positions.size() * sizeof(glm::vec3));
    std::memcpy(joints.data(), c.joints.data(), joints.size() * sizeof(uint16_t));
    std::memcpy(weights.data(), c.weights.data(), weights.size() * sizeof(float));
    benchmark::DoNotOptimize(positions.data());
    benchmark::DoNotOptimize(joints.data());
    benchmark::DoNotOptimize(weights.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * c.vertex_count());
}
BENCHMARK_CAPTURE(BM_StreamingCopy, BrainStem, "BrainStem/BrainStem.glb");
BENCHMARK_CAPTURE(BM_StreamingCopy, CesiumMan, kCesium);

// Subset LBS: state.range(0) distinct vertex ids (0 = all), sorted like a binding's list.
void BM_LbsSubset(benchmark::State& state) {
  Fixture& f = fixture();
  if (!f.ok) return state.SkipWithError(f.problem.c_str());
  const uint32_t n = f.character.vertex_count();
  const uint32_t size = state.range(0) == 0 ? n : std::min<uint32_t>(uint32_t(state.range(0)), n);
  std::vector<uint32_t> all(n);
  for (uint32_t i = 0; i < n; ++i) all[i] = i;
  Random random(1);
  for (uint32_t i = 0; i < size; ++i) std::swap(all[i], all[i + random.below(n - i)]);
  std::vector<uint32_t> ids(all.begin(), all.begin() + size);
  std::sort(ids.begin(), ids.end());
  std::vector<glm::vec3> out(size);
  for (auto _ : state) {
    skin_positions(f.character, f.pose.skinning, ids, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * size);
}
BENCHMARK(BM_LbsSubset)->Arg(100)->Arg(1000)->Arg(10000)->Arg(0);

// Console output plus the side-by-side ratio at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      auto it = run.counters.find("items_per_second");
      if (it != run.counters.end()) rates_[run.benchmark_name()] = it->second.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n");
    for (const char* name : {"BrainStem", "CesiumMan"}) {
      const Fixture& f = fixture(std::string(name) + "/" + name + ".glb");
      if (!f.ok) continue;
      const double lbs = rates_[std::string("BM_LbsFull/") + name];
      const double copy = rates_[std::string("BM_StreamingCopy/") + name];
      const uint32_t K = f.character.influences_per_vertex;
      uint32_t used = 0;
      for (float w : f.character.weights) used += w > 0.0f;
      std::printf("%s: %u vertices, %.2f influences per vertex on average (K = %u), %zu bytes in per vertex\n",
                  name, f.character.vertex_count(), double(used) / f.character.vertex_count(), K,
                  sizeof(glm::vec3) + K * (sizeof(uint16_t) + sizeof(float)));
      if (lbs > 0 && copy > 0)
        std::printf("  full LBS %.1f M vertices/s, streaming copy %.1f M vertices/s, ratio LBS/copy = %.2f%s\n",
                    lbs * 1e-6, copy * 1e-6, lbs / copy, name[0] == 'B' ? " (goal >= 0.5)" : "");
    }
    for (const char* name : {"BM_LbsSubset/100", "BM_LbsSubset/1000", "BM_LbsSubset/10000", "BM_LbsSubset/0"})
      if (rates_[name] > 0) std::printf("subset %-20s %.2f ns per vertex\n", name, 1e9 / rates_[name]);
  }

 private:
  std::map<std::string, double> rates_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
