// Render speed (issue 7: "a 1024×1024 frame renders in seconds on this machine"): the rest fit
// of data/humanoid.glb (default fit), three-quarter view, single-threaded. Prints ms per frame
// for sizes, samples per pixel and translucency, and the ratios mesh+spheres / mesh only (the
// sphere cost) and 4 spp / 1 spp (ideally 4).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "spherig/character_fit.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/renderer.h"
#include "spherig/skinning.h"

namespace spherig {
namespace {

struct Fixture {
  TriangleMesh mesh;
  std::vector<Sphere> spheres;
  std::vector<uint32_t> regions;
  Camera camera;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    auto c = load_character(std::string(SPHERIG_DATA_DIR) + "/humanoid.glb");
    if (!c) std::abort();
    auto fit = fit_character(c.value(), {});
    if (!fit) std::abort();
    x.mesh.triangles = c.value().bind_mesh.triangles;
    x.mesh.positions.resize(c.value().vertex_count());
    Pose pose = make_pose(c.value());
    sample_pose(c.value(), nullptr, 0.0f, TimeWrap::kClamp, pose);
    skin_positions(c.value(), pose.skinning, x.mesh.positions);
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : x.mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    for (const FittedSphere& s : fit.value().body.set.spheres) {
      x.spheres.push_back(s.sphere);
      x.regions.push_back(s.region);
    }
    x.camera = frame_camera(View::kThreeQuarter, lo, hi, 1.0f);
    return x;
  }();
  return f;
}

std::map<std::string, double> g_ms;

void BM_Render(benchmark::State& state) {
  const Fixture& f = fixture();
  RenderScene scene;
  scene.mesh = &f.mesh;
  const bool spheres = state.range(3) != 0;
  if (spheres) {
    scene.spheres = f.spheres;
    scene.sphere_colour = f.regions;
  }
  RenderOptions o;
  o.width = o.height = uint32_t(state.range(0));
  o.samples_per_pixel = uint32_t(state.range(1));
  o.translucent_mesh = state.range(2) != 0;
  double total = 0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    auto image = render(scene, f.camera, o);
    total += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    benchmark::DoNotOptimize(image);
  }
  const std::string key = std::to_string(o.width) + " spp " + std::to_string(o.samples_per_pixel) +
                          (o.translucent_mesh ? " translucent" : " opaque") + (spheres ? "" : " mesh only");
  g_ms[key] = total / double(state.iterations());
}
BENCHMARK(BM_Render)
    ->ArgNames({"size", "spp", "translucent", "spheres"})
    ->Args({512, 1, 0, 1})
    ->Args({1024, 1, 0, 0})
    ->Args({1024, 1, 0, 1})
    ->Args({1024, 1, 1, 1})
    ->Args({1024, 4, 0, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spherig

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  using spherig::g_ms;
  for (const auto& [key, ms] : g_ms) std::printf("%-36s %8.1f ms per frame\n", key.c_str(), ms);
  const auto at = [](const char* k) { return g_ms.count(k) ? g_ms.at(k) : 0.0; };
  if (at("1024 spp 1 opaque mesh only") > 0)
    std::printf("mesh + spheres / mesh only (1024, 1 spp): %.2fx\n", at("1024 spp 1 opaque") / at("1024 spp 1 opaque mesh only"));
  if (at("1024 spp 1 opaque") > 0)
    std::printf("4 spp / 1 spp (1024): %.2fx\n", at("1024 spp 4 opaque") / at("1024 spp 1 opaque"));
  return 0;
}
