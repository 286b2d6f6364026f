// Identical output across runs and thread counts (issue 8). The only threaded code is the
// Embree BVH build (RayCaster's build_threads, reached through BodyFitOptions::build_threads);
// everything else runs on the calling thread, and Ceres refinement is deterministic only
// without a time cap (ceres_refine.h). Checked here bit for bit on data/humanoid.glb: ray hits
// on the 14-region scene built with 1 and 2 threads, the whole fit (sphere file and .sphb bytes)
// with 1 and 2 threads and twice, and a played clip (closed form and Ceres) twice.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "skinning/humanoid_fixture.h"
#include "spherig/character_fit.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "spherig/metrics.h"
#include "spherig/random.h"
#include "spherig/ray_caster.h"
#include "spherig/sphere_file.h"

namespace spherig {
namespace {

const Character& humanoid() { return test::humanoid_character(); }

// The fit's outputs as bytes: the sphere file JSON and the serialised binding.
std::pair<std::string, std::vector<uint8_t>> fit_bytes(uint32_t build_threads) {
  CharacterFitOptions o;
  o.body.build_threads = build_threads;
  auto fit = fit_character(humanoid(), o);
  EXPECT_TRUE(fit.ok()) << fit.error().message;
  if (!fit) return {};
  auto binding = bind_spheres(humanoid().bind_mesh, fit.value().body.set);
  EXPECT_TRUE(binding.ok()) << binding.error().message;
  if (!binding) return {};
  return {sphere_file_json(sphere_file_from_fit(humanoid(), fit.value(), "humanoid.glb")),
          serialize_binding(binding.value())};
}

TEST(Determinism, RayHitsDoNotDependOnTheBuildThreads) {
  RegionMap regions;
  std::vector<uint32_t> labels;
  character_regions(humanoid(), regions, labels);
  const TriangleMesh& mesh = humanoid().bind_mesh;
  auto one = RayCaster::create(mesh, labels, {.build_threads = 1});
  auto two = RayCaster::create(mesh, labels, {.build_threads = 2});
  ASSERT_TRUE(one.ok() && two.ok());
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const glm::vec3& p : mesh.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  Random random(17);
  std::vector<Ray> rays(4096);
  for (Ray& r : rays) {
    for (int k = 0; k < 3; ++k) r.origin[k] = lo[k] + float(random.uniform()) * (hi[k] - lo[k]);
    r.direction = glm::vec3(float(random.uniform()) - 0.5f, float(random.uniform()) - 0.5f, float(random.uniform()) - 0.5f);
  }
  std::vector<RayHit> a(rays.size()), b(rays.size());
  uint32_t hits = 0;
  std::vector<uint32_t> queried(one.value().regions().begin(), one.value().regions().end());
  queried.push_back(kAnyRegion);
  for (uint32_t region : queried) {
    one.value().cast(region, rays, a);
    two.value().cast(region, rays, b);
    for (const RayHit& h : a) hits += h.hit();
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(RayHit))) << "region " << region;
  }
  EXPECT_GT(hits, 1000u);
}

TEST(Determinism, FitIsBitIdenticalWithOneAndTwoThreadsAndAcrossRuns) {
  const auto once = fit_bytes(1), again = fit_bytes(1), threaded = fit_bytes(2);
  ASSERT_FALSE(once.first.empty());
  ASSERT_FALSE(once.second.empty());
  EXPECT_EQ(once.first, again.first);
  EXPECT_EQ(once.second, again.second);
  EXPECT_EQ(once.first, threaded.first);
  EXPECT_EQ(once.second, threaded.second);
}

TEST(Determinism, PlayedClipIsBitIdenticalAcrossRunsInClosedAndCeresModes) {
  auto fit = fit_character(humanoid(), CharacterFitOptions{});
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  for (RefitMode mode : {RefitMode::kClosed, RefitMode::kCeres}) {
    SCOPED_TRACE(int(mode));
    CharacterRefitOptions options;
    options.mode = mode;
    options.refine.diagonal = fit.value().body.diagonal;
    options.refine.time_cap_ms = 0.0;  // a time cap makes the refinement depend on the clock
    auto a = CharacterRefit::create(humanoid(), fit.value(), options);
    auto b = CharacterRefit::create(humanoid(), fit.value(), options);
    ASSERT_TRUE(a.ok() && b.ok());
    const Clip& clip = humanoid().clips.at(0);
    const uint32_t frames = mode == RefitMode::kCeres ? 10 : 60;
    for (uint32_t k = 0; k < frames; ++k) {
      const float t = clip.start + clip.duration * float(k) / float(frames - 1);
      ASSERT_TRUE(a.value().update(&clip, t).ok());
      ASSERT_TRUE(b.value().update(&clip, t).ok());
      ASSERT_EQ(0, std::memcmp(a.value().spheres().data(), b.value().spheres().data(), a.value().spheres().size_bytes()))
          << "frame " << k;
    }
  }
}

}  // namespace
}  // namespace spherig
