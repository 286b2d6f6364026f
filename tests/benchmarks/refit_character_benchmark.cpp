// Per-frame sphere update on whole characters, next to the full-mesh LBS of the same frames
// (issue 5 goals): closed-form refit of all spheres (subset LBS + refit) / full LBS, goal <= 0.1;
// Ceres-refined update / full LBS, goal <= 5; rigid baseline / closed form, for scale. All in one
// run, single thread, on data/humanoid.glb, CesiumMan (the human with the most vertices in
// ../shared/data) and BrainStem (bigger, a robot). Every update cycles through 30 frames of the
// first clip (skinning matrices precomputed), so pose sampling is in neither side.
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

struct Fixture {
  Character character;
  std::vector<std::vector<glm::mat4>> frames;  // skinning matrices per frame
  std::unique_ptr<CharacterRefit> closed, ceres, rigid, closed_all;  // closed_all: every contact bound
  std::unique_ptr<CharacterRefit> closed_six;  // 6 points per level sphere (the default until session 3)
  uint32_t spheres = 0, bound_vertices = 0, points = 0, all_vertices = 0, all_points = 0, six_vertices = 0,
           six_points = 0;
  std::string problem;
};

const std::map<std::string, std::string>& files() {
  static const std::map<std::string, std::string> f = {
      {"humanoid", std::string(SPHERIG_DATA_DIR) + "/humanoid.glb"},
      {"CesiumMan", std::string(SPHERIG_SHARED_DATA_DIR) + "/CesiumMan/CesiumMan.glb"},
      {"BrainStem", std::string(SPHERIG_SHARED_DATA_DIR) + "/BrainStem/BrainStem.glb"}};
  return f;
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
  Pose pose = make_pose(f.character);
  const Clip* clip = f.character.clips.empty() ? nullptr : &f.character.clips[0];
  for (uint32_t k = 0; k < kFrames; ++k) {
    const float t = clip ? clip->start + clip->duration * float(k) / kFrames : 0.0f;
    sample_pose(f.character, clip, t, TimeWrap::kClamp, pose);
    f.frames.push_back(pose.skinning);
  }
  for (auto [mode, out] : {std::pair{RefitMode::kClosed, &f.closed}, std::pair{RefitMode::kCeres, &f.ceres},
                           std::pair{RefitMode::kRigid, &f.rigid}}) {
    CharacterRefitOptions options;
    options.mode = mode;
    options.refine.diagonal = fit.value().body.diagonal;
    auto r = CharacterRefit::create(f.character, fit.value(), options);
    if (!r) return f.problem = r.error().message, f;
    *out = std::make_unique<CharacterRefit>(std::move(r).value());
  }
  {
    // The binding of session 1, for the before/after ratio: every contact, whole triangles.
    auto all = bind_spheres(f.character.bind_mesh, fit.value().body.set, BindOptions{0, 0, false, true});
    if (!all) return f.problem = all.error().message, f;
    auto r = CharacterRefit::create(f.character, std::move(all).value(), fit.value().sphere_joint, CharacterRefitOptions{});
    if (!r) return f.problem = r.error().message, f;
    f.closed_all = std::make_unique<CharacterRefit>(std::move(r).value());
    f.all_vertices = uint32_t(f.closed_all->binding().vertices.size());
    f.all_points = f.closed_all->binding().point_count();
  }
  {
    BindOptions six;
    six.level_points = 6;
    auto b = bind_spheres(f.character.bind_mesh, fit.value().body.set, six);
    if (!b) return f.problem = b.error().message, f;
    auto r = CharacterRefit::create(f.character, std::move(b).value(), fit.value().sphere_joint, CharacterRefitOptions{});
    if (!r) return f.problem = r.error().message, f;
    f.closed_six = std::make_unique<CharacterRefit>(std::move(r).value());
    f.six_vertices = uint32_t(f.closed_six->binding().vertices.size());
    f.six_points = f.closed_six->binding().point_count();
  }
  f.spheres = f.closed->binding().sphere_count();
  f.bound_vertices = uint32_t(f.closed->binding().vertices.size());
  f.points = f.closed->binding().point_count();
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

enum class Binding { kDefault, kEveryContact, kSix };

void BM_Update(benchmark::State& state, const char* name, RefitMode mode, Binding binding = Binding::kDefault) {
  Fixture& f = fixture(name);
  if (!f.problem.empty()) return state.SkipWithError(f.problem.c_str());
  CharacterRefit& refit = binding == Binding::kEveryContact ? *f.closed_all
                          : binding == Binding::kSix        ? *f.closed_six
                          : mode == RefitMode::kClosed ? *f.closed
                          : mode == RefitMode::kCeres  ? *f.ceres
                                                       : *f.rigid;
  uint32_t k = 0;
  for (auto _ : state) {
    if (!refit.update(f.frames[k]).ok()) return state.SkipWithError("update failed");
    k = (k + 1) % kFrames;
    benchmark::DoNotOptimize(refit.spheres().data());
    benchmark::ClobberMemory();
  }
}

#define SPHERIG_CHARACTER(name)                                                                 \
  BENCHMARK_CAPTURE(BM_FullLbs, name, #name)->Unit(benchmark::kMicrosecond);                    \
  BENCHMARK_CAPTURE(BM_Update, name##_closed, #name, RefitMode::kClosed)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_CAPTURE(BM_Update, name##_closed_all_contacts, #name, RefitMode::kClosed, Binding::kEveryContact)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_CAPTURE(BM_Update, name##_closed_6_points, #name, RefitMode::kClosed, Binding::kSix)->Unit(benchmark::kMicrosecond); \
  BENCHMARK_CAPTURE(BM_Update, name##_ceres, #name, RefitMode::kCeres)->Unit(benchmark::kMicrosecond);   \
  BENCHMARK_CAPTURE(BM_Update, name##_rigid, #name, RefitMode::kRigid)->Unit(benchmark::kMicrosecond);

SPHERIG_CHARACTER(humanoid)
SPHERIG_CHARACTER(CesiumMan)
SPHERIG_CHARACTER(BrainStem)

// Console output plus the side-by-side ratios at the end.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs)
      if (!run.error_occurred) times_[run.benchmark_name()] = run.GetAdjustedCPUTime();  // CPU time: the machine is shared
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\nper frame, CPU microseconds; ratios measured in this run (single thread)\n");
    for (const auto& [name, path] : files()) {
      const double lbs = times_["BM_FullLbs/" + name], closed = times_["BM_Update/" + name + "_closed"],
                   ceres = times_["BM_Update/" + name + "_ceres"], rigid = times_["BM_Update/" + name + "_rigid"],
                   all = times_["BM_Update/" + name + "_closed_all_contacts"],
                   six = times_["BM_Update/" + name + "_closed_6_points"];
      if (lbs <= 0 || closed <= 0) continue;
      const Fixture& f = fixture(name);
      std::printf("%s: %u vertices, %u spheres, %u bound vertices (%.1f %%), %u defining points\n", name.c_str(),
                  f.character.vertex_count(), f.spheres, f.bound_vertices,
                  100.0 * f.bound_vertices / f.character.vertex_count(), f.points);
      std::printf("  binding of every contact (session 1): %u bound vertices (%.1f %%), %u points: closed %.1f = %.3f of full LBS\n",
                  f.all_vertices, 100.0 * f.all_vertices / f.character.vertex_count(), f.all_points, all, all / lbs);
      std::printf("  6 points per level sphere (default until session 3): %u bound vertices (%.1f %%), %u points: closed %.1f = %.3f of full LBS\n",
                  f.six_vertices, 100.0 * f.six_vertices / f.character.vertex_count(), f.six_points, six, six / lbs);
      std::printf("  full LBS %.1f, closed %.1f, ceres %.1f, rigid %.2f\n", lbs, closed, ceres, rigid);
      std::printf("  closed / full LBS = %.3f (goal <= 0.1)   ceres / full LBS = %.2f (goal <= 5)   rigid / closed = %.3f\n",
                  closed / lbs, ceres / lbs, rigid / closed);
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
