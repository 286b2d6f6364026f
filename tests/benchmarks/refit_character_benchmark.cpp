// Per-frame sphere update on whole characters, next to the full-mesh LBS of the same frames
// (issue 5 goals): closed-form refit of all spheres (subset LBS + refit) / full LBS, goal <= 0.1;
// Ceres-refined update / full LBS, goal <= 5; rigid baseline / closed form, for scale. All in one
// run, single thread, on data/humanoid.glb, CesiumMan and BrainStem (the biggest mesh in
// ../shared/data, a robot). The spheres are fitted with the default options, as `spherig fit`
// does: a budget of 128 spheres (or one per region when there are more regions); the
// unbudgeted fit (max_spheres = 0) is measured beside it. Every update cycles through 30 frames of the first
// clip (skinning matrices precomputed), so pose sampling is in neither side. Ratios use the
// fastest repetition of each benchmark (--benchmark_repetitions=N; the machine is shared).
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "spherig/character_fit.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"

namespace {

using namespace spherig;

constexpr uint32_t kFrames = 30;

// One runtime of a fit and a binding.
struct Variant {
  std::unique_ptr<CharacterRefit> refit;
  uint32_t spheres = 0, vertices = 0, points = 0;
};

enum class Kind { kClosed, kCeres, kRigid, kEveryContact, kFourPoints, kPointFrame, kClosedUnbudgeted, kCeresUnbudgeted };
constexpr Kind kKinds[] = {Kind::kClosed, Kind::kCeres, Kind::kRigid, Kind::kEveryContact, Kind::kFourPoints,
                           Kind::kPointFrame, Kind::kClosedUnbudgeted, Kind::kCeresUnbudgeted};

struct Fixture {
  Character character;
  std::vector<std::vector<glm::mat4>> frames;  // skinning matrices per frame
  PackedSkin all;                              // every vertex packed (full LBS with the subset kernel)
  std::map<Kind, Variant> variants;
  uint32_t budget = 0;
  std::string problem;
};

const std::map<std::string, std::string>& files() {
  static const std::map<std::string, std::string> f = {
      {"humanoid", std::string(SPHERIG_DATA_DIR) + "/humanoid.glb"},
      {"CesiumMan", std::string(SPHERIG_SHARED_DATA_DIR) + "/CesiumMan/CesiumMan.glb"},
      {"BrainStem", std::string(SPHERIG_SHARED_DATA_DIR) + "/BrainStem/BrainStem.glb"}};
  return f;
}

Status add_variant(Fixture& f, Kind kind, const CharacterFit& fit) {
  CharacterRefitOptions options;
  options.mode = kind == Kind::kCeres || kind == Kind::kCeresUnbudgeted ? RefitMode::kCeres
                 : kind == Kind::kRigid                                 ? RefitMode::kRigid
                                                                        : RefitMode::kClosed;
  options.refine.diagonal = fit.body.diagonal;
  BindOptions bind;
  if (kind == Kind::kEveryContact) bind = kEveryContact;  // session 1
  if (kind == Kind::kFourPoints) bind.level_points = 4;   // the default until session 4
  bind.point_frame = kind == Kind::kPointFrame;          // session 7's option
  auto binding = bind_spheres(f.character.bind_mesh, fit.body.set, bind);
  if (!binding) return Error{binding.error().message};
  auto r = CharacterRefit::create(f.character, std::move(binding).value(), fit.sphere_joint, options);
  if (!r) return Error{r.error().message};
  Variant& v = f.variants[kind];
  v.refit = std::make_unique<CharacterRefit>(std::move(r).value());
  v.spheres = v.refit->binding().sphere_count();
  v.vertices = uint32_t(v.refit->binding().vertices.size());
  v.points = v.refit->binding().point_count();
  return {};
}

Fixture& fixture(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Fixture>> cache;
  auto& slot = cache[name];
  if (slot) return *slot;
  slot = std::make_unique<Fixture>();
  Fixture& f = *slot;
  auto c = load_character(files().at(name));
  if (!c) return f.problem = c.error().message, f;
  f.character = std::move(c).value();
  auto fit = fit_character(f.character, CharacterFitOptions{});
  if (!fit) return f.problem = fit.error().message, f;
  f.budget = fit.value().body.max_spheres;
  CharacterFitOptions no_budget;
  no_budget.body.max_spheres = 0;
  auto unbudgeted = fit_character(f.character, no_budget);
  if (!unbudgeted) return f.problem = unbudgeted.error().message, f;
  Pose pose = make_pose(f.character);
  const Clip* clip = f.character.clips.empty() ? nullptr : &f.character.clips[0];
  for (uint32_t k = 0; k < kFrames; ++k) {
    const float t = clip ? clip->start + clip->duration * float(k) / kFrames : 0.0f;
    sample_pose(f.character, clip, t, TimeWrap::kClamp, pose);
    f.frames.push_back(pose.skinning);
  }
  std::vector<uint32_t> every(f.character.vertex_count());
  for (uint32_t v = 0; v < every.size(); ++v) every[v] = v;
  f.all = pack_skin(f.character, every);
  for (Kind kind : kKinds) {
    const bool free = kind == Kind::kClosedUnbudgeted || kind == Kind::kCeresUnbudgeted;
    if (Status s = add_variant(f, kind, free ? unbudgeted.value() : fit.value()); !s) return f.problem = s.message(), f;
  }
  return f;
}

void BM_FullLbs(benchmark::State& state, const char* name) {
  Fixture& f = fixture(name);
  if (!f.problem.empty()) return state.SkipWithError(f.problem.c_str());
  std::vector<glm::vec3> out(f.character.vertex_count());
  uint32_t k = 0;
  for (auto _ : state) {
    skin_positions(f.character, f.frames[k], out);
    k = (k + 1) % kFrames;
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}

// The full mesh through the packed kernel the runtime uses for its subset (for scale: the goal's
// reference is the library's full-mesh skin_positions above).
void BM_FullLbsPacked(benchmark::State& state, const char* name) {
  Fixture& f = fixture(name);
  if (!f.problem.empty()) return state.SkipWithError(f.problem.c_str());
  std::vector<glm::vec3> out(f.character.vertex_count());
  uint32_t k = 0;
  for (auto _ : state) {
    skin_packed(f.all, f.frames[k], out);
    k = (k + 1) % kFrames;
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
}

void BM_Update(benchmark::State& state, const char* name, Kind kind) {
  Fixture& f = fixture(name);
  if (!f.problem.empty()) return state.SkipWithError(f.problem.c_str());
  CharacterRefit& refit = *f.variants.at(kind).refit;
  uint32_t k = 0;
  for (auto _ : state) {
    if (!refit.update(f.frames[k]).ok()) return state.SkipWithError("update failed");
    k = (k + 1) % kFrames;
    benchmark::DoNotOptimize(refit.spheres().data());
    benchmark::ClobberMemory();
  }
}

#define SPHERIG_CHARACTER(name)                                                                                    \
  BENCHMARK_CAPTURE(BM_FullLbs, name, #name)->Unit(benchmark::kMicrosecond);                                       \
  BENCHMARK_CAPTURE(BM_FullLbsPacked, name, #name)->Unit(benchmark::kMicrosecond);                                 \
  BENCHMARK_CAPTURE(BM_Update, name##_closed, #name, Kind::kClosed)->Unit(benchmark::kMicrosecond);                \
  BENCHMARK_CAPTURE(BM_Update, name##_closed_all_contacts, #name, Kind::kEveryContact)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_CAPTURE(BM_Update, name##_closed_4_points, #name, Kind::kFourPoints)->Unit(benchmark::kMicrosecond);   \
  BENCHMARK_CAPTURE(BM_Update, name##_closed_point_frame, #name, Kind::kPointFrame)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_CAPTURE(BM_Update, name##_ceres, #name, Kind::kCeres)->Unit(benchmark::kMicrosecond);                  \
  BENCHMARK_CAPTURE(BM_Update, name##_rigid, #name, Kind::kRigid)->Unit(benchmark::kMicrosecond);                  \
  BENCHMARK_CAPTURE(BM_Update, name##_closed_unbudgeted, #name, Kind::kClosedUnbudgeted)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_CAPTURE(BM_Update, name##_ceres_unbudgeted, #name, Kind::kCeresUnbudgeted)->Unit(benchmark::kMicrosecond);

SPHERIG_CHARACTER(humanoid)
SPHERIG_CHARACTER(CesiumMan)
SPHERIG_CHARACTER(BrainStem)

// Console output plus the side-by-side ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.error_occurred || run.run_type != Run::RT_Iteration) continue;
      // CPU time (the machine is shared), fastest repetition (the least disturbed one).
      auto [it, fresh] = times_.try_emplace(run.benchmark_name(), run.GetAdjustedCPUTime());
      if (!fresh) it->second = std::min(it->second, run.GetAdjustedCPUTime());
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nper frame, CPU microseconds (fastest repetition); ratios measured in this run (single thread)\n");
    for (const auto& [name, path] : files()) {
      auto t = [&](const std::string& bench) {
        auto it = times_.find(bench);
        return it == times_.end() ? 0.0 : it->second;
      };
      const double lbs = t("BM_FullLbs/" + name), packed = t("BM_FullLbsPacked/" + name),
                   closed = t("BM_Update/" + name + "_closed"), ceres = t("BM_Update/" + name + "_ceres"),
                   rigid = t("BM_Update/" + name + "_rigid"), all = t("BM_Update/" + name + "_closed_all_contacts"),
                   four = t("BM_Update/" + name + "_closed_4_points"),
                   spread = t("BM_Update/" + name + "_closed_point_frame"),
                   free_closed = t("BM_Update/" + name + "_closed_unbudgeted"),
                   free_ceres = t("BM_Update/" + name + "_ceres_unbudgeted");
      if (lbs <= 0 || closed <= 0) continue;
      const Fixture& f = fixture(name);
      const double n = f.character.vertex_count();
      auto describe = [&](Kind kind) {
        const Variant& v = f.variants.at(kind);
        char text[160];
        std::snprintf(text, sizeof text, "%u spheres, %u bound vertices (%.1f %%), %u points", v.spheres, v.vertices,
                      100.0 * v.vertices / n, v.points);
        return std::string(text);
      };
      std::printf("%s: %u vertices; budget %u: %s\n", name.c_str(), f.character.vertex_count(), f.budget,
                  describe(Kind::kClosed).c_str());
      std::printf("  full LBS %.2f (packed kernel %.2f = %.3f of it), closed %.2f, ceres %.1f, rigid %.2f\n", lbs, packed,
                  packed / lbs, closed, ceres, rigid);
      std::printf("  closed / full LBS = %.3f (goal <= 0.1)   ceres / full LBS = %.2f (goal <= 5)   rigid / closed = %.3f"
                  "   closed / packed full LBS = %.3f\n",
                  closed / lbs, ceres / lbs, rigid / closed, closed / packed);
      // Variants left out by --benchmark_filter are not printed.
      if (four > 0)
        std::printf("  4 points per level sphere (default until session 4): %s: closed %.2f = %.3f of full LBS\n",
                    describe(Kind::kFourPoints).c_str(), four, four / lbs);
      if (spread > 0)
        std::printf("  point frame (BindOptions::point_frame): %s: closed %.2f = %.3f of full LBS\n",
                    describe(Kind::kPointFrame).c_str(), spread, spread / lbs);
      if (all > 0)
        std::printf("  every contact (session 1): %s: closed %.1f = %.3f of full LBS\n",
                    describe(Kind::kEveryContact).c_str(), all, all / lbs);
      if (free_closed > 0 && free_ceres > 0)
        std::printf("  no budget: %s: closed %.2f = %.3f, ceres %.1f = %.2f of full LBS\n",
                    describe(Kind::kClosedUnbudgeted).c_str(), free_closed, free_closed / lbs, free_ceres,
                    free_ceres / lbs);
    }
  }

 private:
  std::map<std::string, double> times_;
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
