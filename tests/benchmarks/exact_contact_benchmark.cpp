// Exact region-pair contact per frame on a bending elbow: a capped tube (radius 0.5, length 8,
// 128 segments × 100 rings) split at the joint into an upper-arm and a forearm region of
// ~12.9k triangles each, sharing the seam ring. The forearm bends about the z axis through
// the joint, blended over ±1 radius (LBS-like), from 60° to 165° over 32 frames, so the
// inner sides come close and then interpenetrate. τ = 0.5 % of the rest-pose box diagonal.
// Per frame: update (copy + refit) + query, Embree rtcCollide vs all pairs of τ-grown boxes,
// in the same run; prints ms per frame, the ratio, and a hash of the results (equal across
// broad phases, or the program aborts).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <glm/geometric.hpp>

#include "lib/test_shapes.h"
#include "spherig/exact_contact.h"

namespace spherig {
namespace {

constexpr int kFrames = 32;
constexpr float kRadius = 0.5f, kHalfLength = 4.0f;

struct Elbow {
  TriangleMesh mesh;
  std::vector<uint32_t> labels;
  std::vector<std::vector<glm::vec3>> frames;
  float tau = 0.0f;
};

Elbow make_elbow() {
  Elbow e;
  e.mesh = test::tube({.radius_x = kRadius, .radius_z = kRadius, .y0 = -kHalfLength, .y1 = kHalfLength,
                       .segments = 128, .rings = 100});
  for (const glm::uvec3& t : e.mesh.triangles) {
    const float y = e.mesh.positions[t.x].y + e.mesh.positions[t.y].y + e.mesh.positions[t.z].y;
    e.labels.push_back(y > 0.0f ? 1u : 0u);
  }
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (const glm::vec3& p : e.mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  e.tau = 0.005f * glm::length(hi - lo);
  const float blend = kRadius;
  for (int f = 0; f < kFrames; ++f) {
    const double angle = (60.0 + 105.0 * f / (kFrames - 1)) * std::numbers::pi / 180.0;
    std::vector<glm::vec3> pos = e.mesh.positions;
    for (glm::vec3& p : pos) {
      const double s = std::clamp((p.y + blend) / (2.0 * blend), 0.0, 1.0), w = s * s * (3 - 2 * s);
      const double a = w * angle, c = std::cos(a), sn = std::sin(a);
      p = glm::vec3(float(c * p.x - sn * p.y), float(sn * p.x + c * p.y), p.z);
    }
    e.frames.push_back(std::move(pos));
  }
  return e;
}

const Elbow& elbow() {
  static const Elbow e = make_elbow();
  return e;
}

uint64_t hash_contacts(const std::vector<ExactPairContact>& per_frame) {
  uint64_t h = 1469598103934665603ull;
  for (const ExactPairContact& c : per_frame)
    for (uint64_t w : {uint64_t(c.contact), uint64_t(c.intersecting_pairs), uint64_t(c.close_pairs),
                       std::bit_cast<uint64_t>(c.min_distance)})
      h = (h ^ w) * 1099511628211ull;
  return h;
}

// Results of one pass over all frames, by broad phase and mode (for the equality check).
std::map<std::string, uint64_t>& hashes() {
  static std::map<std::string, uint64_t> h;
  return h;
}

void BM_Frame(benchmark::State& state, ContactBroadPhase broad, ExactContactMode mode, bool update_only) {
  const Elbow& e = elbow();
  auto created = ExactContactQuery::create(e.mesh, e.labels, e.tau);
  if (!created.ok()) {
    std::fprintf(stderr, "%s\n", created.error().message.c_str());
    std::abort();
  }
  ExactContactQuery& q = created.value();
  const RegionPair pair{0, 1};
  std::vector<ExactPairContact> last(kFrames);
  int frame = 0, contacts = 0;
  for (auto _ : state) {
    if (!q.update(e.frames[frame]).ok()) std::abort();
    if (!update_only) {
      if (!q.query({&pair, 1}, {&last[frame], 1}, mode, broad).ok()) std::abort();
      contacts += last[frame].contact;
    }
    frame = (frame + 1) % kFrames;
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
  state.counters["triangles_per_region"] = double(e.mesh.triangles.size()) / 2;
  state.counters["contact_frames"] = benchmark::Counter(double(contacts), benchmark::Counter::kAvgIterations);
  if (!update_only && state.iterations() >= kFrames && mode == ExactContactMode::kFull) {
    const uint64_t h = hash_contacts(last);
    hashes()[broad == ContactBroadPhase::kEmbreeCollide ? "embree" : "boxes"] = h;
    uint32_t pairs = 0, lo = UINT32_MAX, hi = 0, crossing = 0;
    for (const ExactPairContact& c : last) {
      const uint32_t n = c.intersecting_pairs + c.close_pairs;
      pairs += n;
      lo = std::min(lo, n);
      hi = std::max(hi, n);
      crossing += c.intersecting_pairs;
    }
    state.SetLabel("hash " + std::to_string(h) + ", contact triangle pairs per frame " + std::to_string(pairs / kFrames) +
                   " mean (" + std::to_string(lo) + ".." + std::to_string(hi) + "), " +
                   std::to_string(crossing / kFrames) + " crossing");
  }
}

BENCHMARK_CAPTURE(BM_Frame, embree_collide, ContactBroadPhase::kEmbreeCollide, ExactContactMode::kFull, false)
    ->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Frame, embree_collide_first, ContactBroadPhase::kEmbreeCollide, ExactContactMode::kFirst, false)
    ->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Frame, update_only, ContactBroadPhase::kEmbreeCollide, ExactContactMode::kFull, true)
    ->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Frame, box_all_pairs, ContactBroadPhase::kBoxAllPairs, ExactContactMode::kFull, false)
    ->Unit(benchmark::kMillisecond)->Iterations(kFrames);

// Remembers the CPU time per iteration (single-threaded work; robust on a shared machine).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) ms[r.benchmark_name()] = r.GetAdjustedCPUTime();
  }
  std::map<std::string, double> ms;
};

}  // namespace
}  // namespace spherig

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  spherig::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  auto get = [&](const std::string& name) {
    // Names carry suffixes such as "/min_time:2.000"; prefer the median under repetitions.
    double found = 0.0;
    for (const auto& [n, t] : reporter.ms)
      if (n.rfind(name, 0) == 0 && (found == 0.0 || n.ends_with("_median"))) found = t;
    return found;
  };
  const double embree = get("BM_Frame/embree_collide"), first = get("BM_Frame/embree_collide_first"),
               refit = get("BM_Frame/update_only"), boxes = get("BM_Frame/box_all_pairs");
  std::printf("\nelbow, 2 regions x %.0f triangles, CPU time per frame (update + query):\n",
              double(spherig::elbow().mesh.triangles.size()) / 2);
  std::printf("  embree rtcCollide %.3f ms (of which update/refit %.3f ms), first-contact mode %.3f ms\n", embree,
              refit, first);
  std::printf("  box all-pairs     %.3f ms\n", boxes);
  if (embree > 0) std::printf("  ratio box all-pairs / rtcCollide = %.1f\n", boxes / embree);
  const auto& h = spherig::hashes();
  if (h.count("embree") && h.count("boxes")) {
    std::printf("  results %s across broad phases (hash %llu)\n", h.at("embree") == h.at("boxes") ? "equal" : "DIFFER",
                (unsigned long long)h.at("embree"));
    if (h.at("embree") != h.at("boxes")) return 1;
  }
  benchmark::Shutdown();
  return 0;
}
