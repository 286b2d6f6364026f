// Self-collision query speed: region boxes vs the allowed pairs brute force vs all pairs on the same animated frames, for 50,
// 100, 200 and 1000 spheres laid along the 14 limb segments of a humanoid (tests/lib/
// test_collision.h), humanoid filter with the default hop rule. Prints µs per query per mode,
// the allowed/boxes and allpairs/boxes ratios, and a hash of the contacts (equal across modes).
#include <benchmark/benchmark.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "lib/test_collision.h"
#include "spherig/sphere_collider.h"

namespace spherig {
namespace {

constexpr uint32_t kFrames = 60;
constexpr uint32_t kSizes[] = {50, 100, 200, 1000};

// kFrames frames of a small animation: every region sways on its own phase.
struct Clip {
  test::SphereLayout layout;
  std::vector<std::vector<Sphere>> frames;
};

const Clip& clip(uint32_t n) {
  static std::map<uint32_t, Clip> clips;
  Clip& c = clips[n];
  if (c.frames.empty()) {
    c.layout = test::body_layout(n, 42);
    for (uint32_t f = 0; f < kFrames; ++f) {
      std::vector<Sphere> s = c.layout.spheres;
      for (size_t i = 0; i < s.size(); ++i) {
        const float phase = 0.1f * float(f) + 0.7f * float(c.layout.regions[i]);
        s[i].center += 0.04f * glm::vec3(std::sin(phase), std::cos(1.3f * phase), std::sin(0.7f * phase));
      }
      c.frames.push_back(std::move(s));
    }
  }
  return c;
}

uint64_t hash_contacts(std::span<const Contact> contacts) {
  uint64_t h = 1469598103934665603ull;
  for (const Contact& x : contacts)
    for (uint32_t w : {x.a, x.b, std::bit_cast<uint32_t>(x.depth)}) h = (h ^ w) * 1099511628211ull;
  return h;
}

void BM_Self(benchmark::State& state, BroadPhase broad_phase) {
  const Clip& c = clip(uint32_t(state.range(0)));
  const CollisionFilter filter = CollisionFilter::create(test::kHumanoidParents).value();
  SphereCollider collider = SphereCollider::create(c.layout.regions, c.layout.joints, filter, broad_phase).value();
  std::vector<Contact> contacts(collider.contact_bound());
  std::vector<RegionPairContact> summary(collider.region_pair_bound());
  uint64_t frame = 0, found = 0, hash = 0;
  for (auto _ : state) {
    // Ping-pong through the clip so consecutive queries are consecutive frames.
    const uint64_t k = frame++ % (2 * kFrames - 2);
    const auto& spheres = c.frames[k < kFrames ? k : 2 * kFrames - 2 - k];
    const ContactCounts n = collider.collide_self(spheres, {}, contacts, summary).value();
    found += n.contacts_found;
    if (k == 0) hash = hash_contacts(std::span(contacts).first(n.contacts));
    benchmark::DoNotOptimize(contacts.data());
  }
  state.counters["contacts"] = double(found) / double(state.iterations());
  state.SetLabel("frame 0 hash " + std::to_string(hash));
}

void sizes(benchmark::internal::Benchmark* b) {
  for (uint32_t n : kSizes) b->Arg(n);
  b->Unit(benchmark::kMicrosecond);
}

BENCHMARK_CAPTURE(BM_Self, boxes, BroadPhase::kRegionBoxes)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Self, allowed, BroadPhase::kAllowedPairs)->Apply(sizes);
BENCHMARK_CAPTURE(BM_Self, allpairs, BroadPhase::kAllPairs)->Apply(sizes);

// Remembers CPU µs per query per benchmark so main can print the ratios (CPU time: the machine
// may be shared, and wall time then counts the waits for a core).
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) us[r.benchmark_name()] = r.GetAdjustedCPUTime();
  }
  std::map<std::string, double> us;
};

}  // namespace
}  // namespace spherig

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  spherig::RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto get = [&](const std::string& name) {
    for (const std::string& n : {name, name + "_median"})
      if (const auto it = reporter.us.find(n); it != reporter.us.end()) return it->second;
    return 0.0;
  };
  std::printf("\nCPU time per query\nspheres  boxes µs  allowed µs  allpairs µs  allowed/boxes  allpairs/boxes\n");
  for (uint32_t n : spherig::kSizes) {
    const std::string k = std::to_string(n);
    const double b = get("BM_Self/boxes/" + k), p = get("BM_Self/allowed/" + k), a = get("BM_Self/allpairs/" + k);
    if (b > 0 && a > 0 && p > 0) std::printf("%7u  %8.2f  %10.2f  %11.2f  %13.1f  %14.1f\n", n, b, p, a, p / b, a / b);
  }
  benchmark::Shutdown();
  return 0;
}
