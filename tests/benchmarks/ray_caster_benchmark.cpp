// Ray casting speed for the disk traversal: 80-ray disks on a ~20k-triangle synthetic body
// (a bumpy tube in 4 regions), single rays vs 16-ray packets vs streams. Prints rays/s per
// mode, the packet/single and stream/single ratios, and a hash of the hits (equal across modes).
// Embree's COHERENT context flag was tried for packets and streams: slower here (disk rays
// diverge from one point) and its hits differ in the last bits, so the caster does not use it.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "lib/test_shapes.h"
#include "spherig/disk_traversal.h"
#include "spherig/ray_caster.h"

namespace spherig {
namespace {

constexpr uint32_t kRegions = 4, kRings = 78, kSegments = 128, kRaysPerDisk = 80, kDisks = 256;

struct Scene {
  TriangleMesh mesh;
  std::vector<uint32_t> labels;
  RayCaster caster;
  std::vector<Ray> rays;         // kDisks disks of kRaysPerDisk rays
  std::vector<uint32_t> region;  // per disk
};

Scene make_scene() {
  TriangleMesh m = test::tube({.y0 = 0.0f, .y1 = 4.0f, .segments = kSegments, .rings = kRings, .shear_x = 0.1f});
  for (glm::vec3& p : m.positions) {  // bumps, so that triangles are not all alike
    const float s = 1.0f + 0.15f * std::sin(3.0f * p.y) * std::cos(5.0f * std::atan2(p.z, p.x));
    p.x = 0.1f * p.y + (p.x - 0.1f * p.y) * s;
    p.z *= s;
  }
  std::vector<uint32_t> labels(m.triangles.size());
  for (size_t t = 0; t < labels.size(); ++t) {
    const float y = (m.positions[m.triangles[t].x].y + m.positions[m.triangles[t].y].y + m.positions[m.triangles[t].z].y) / 3;
    labels[t] = std::min(kRegions - 1, uint32_t(y / 4.0f * kRegions));
  }
  auto caster = RayCaster::create(m, labels);
  if (!caster.ok()) {
    std::fprintf(stderr, "%s\n", caster.error().message.c_str());
    std::abort();
  }
  Scene s{std::move(m), std::move(labels), std::move(caster).value(), {}, {}};
  const DiskBasis basis = disk_basis({0, 1, 0}).value();
  for (uint32_t d = 0; d < kDisks; ++d) {
    const float y = 0.02f + 3.96f * float(d) / kDisks;
    s.region.push_back(std::min(kRegions - 1, uint32_t(y / 4.0f * kRegions)));
    for (uint32_t i = 0; i < kRaysPerDisk; ++i)
      s.rays.push_back(Ray{{0.1f * y, y, 0.0f}, disk_ray_direction(basis, i, kRaysPerDisk)});
  }
  return s;
}

const Scene& scene() {
  static const Scene s = make_scene();
  return s;
}

uint64_t hash_hits(const std::vector<RayHit>& hits) {
  uint64_t h = 1469598103934665603ull;
  for (const RayHit& x : hits) {
    for (uint32_t w : {x.triangle, std::bit_cast<uint32_t>(x.u), std::bit_cast<uint32_t>(x.v),
                       std::bit_cast<uint32_t>(x.distance)})
      h = (h ^ w) * 1099511628211ull;
  }
  return h;
}

void BM_Disks(benchmark::State& state, RayBatching batching) {
  const Scene& s = scene();
  std::vector<RayHit> hits(s.rays.size());
  for (auto _ : state) {
    for (uint32_t d = 0; d < kDisks; ++d)
      s.caster.cast(s.region[d], std::span(s.rays).subspan(d * kRaysPerDisk, kRaysPerDisk),
                    std::span(hits).subspan(d * kRaysPerDisk, kRaysPerDisk), batching);
    benchmark::DoNotOptimize(hits.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(s.rays.size()));
  state.counters["triangles"] = double(s.mesh.triangles.size());
  state.SetLabel("hits hash " + std::to_string(hash_hits(hits)));
}

void BM_Traversal(benchmark::State& state) {
  const Scene& s = scene();
  size_t rays = 0;
  for (auto _ : state) {
    auto t = traverse_disk(s.caster, 1, {.start = {0.1f, 1.02f, 0.0f}, .axis = {0, 1, 0}, .length = 0.96f,
                                         .delta = 0.02f, .rays = kRaysPerDisk});
    rays += t.value().hits.size();
    benchmark::DoNotOptimize(t.value().hits.data());
  }
  state.SetItemsProcessed(int64_t(rays));
}

BENCHMARK_CAPTURE(BM_Disks, single, RayBatching::kSingle);
BENCHMARK_CAPTURE(BM_Disks, packet16, RayBatching::kPacket16);
BENCHMARK_CAPTURE(BM_Disks, stream, RayBatching::kStream);
BENCHMARK(BM_Traversal);

// Remembers items/s per benchmark so main can print the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const auto it = r.counters.find("items_per_second");
      if (it != r.counters.end()) rate[r.benchmark_name()] = it->second;
    }
  }
  std::map<std::string, double> rate;
};

}  // namespace
}  // namespace spherig

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  spherig::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& r = reporter.rate;
  // Plain runs, or the medians under --benchmark_repetitions.
  auto get = [&](const std::string& name) {
    for (const std::string& n : {name, name + "_median"})
      if (const auto it = r.find(n); it != r.end()) return it->second;
    return 0.0;
  };
  const double single = get("BM_Disks/single"), packet = get("BM_Disks/packet16"), stream = get("BM_Disks/stream");
  std::printf("\n80-ray disks: single %.2f Mrays/s, packet16 %.2f Mrays/s, stream %.2f Mrays/s\n", single * 1e-6,
              packet * 1e-6, stream * 1e-6);
  if (single > 0) std::printf("ratio packet16/single = %.2f, stream/single = %.2f\n", packet / single, stream / single);
  benchmark::Shutdown();
  return 0;
}
