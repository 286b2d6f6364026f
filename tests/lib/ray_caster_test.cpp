#include "spherig/ray_caster.h"

#include <bit>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "lib/test_shapes.h"
#include "spherig/random.h"

namespace spherig {
namespace {

glm::vec3 barycentric_point(const TriangleMesh& m, const RayHit& h) {
  const glm::uvec3 t = m.triangles[h.triangle];
  return (1.0f - h.u - h.v) * m.positions[t.x] + h.u * m.positions[t.y] + h.v * m.positions[t.z];
}

RayCaster make(const TriangleMesh& m, std::vector<uint32_t> labels = {}) {
  if (labels.empty()) labels.assign(m.triangles.size(), 0);
  auto rc = RayCaster::create(m, labels);
  EXPECT_TRUE(rc.ok()) << (rc.ok() ? "" : rc.error().message);
  return std::move(rc).value();
}

std::vector<RayHit> cast(const RayCaster& rc, uint32_t region, const std::vector<Ray>& rays,
                         RayBatching b = RayBatching::kPacket16) {
  std::vector<RayHit> hits(rays.size());
  rc.cast(region, rays, hits, b);
  return hits;
}

// Random rays from inside the unit cube: the exit distance is the nearest slab crossing.
std::vector<Ray> rays_inside_cube(uint32_t n, uint64_t seed) {
  Random rng(seed);
  std::vector<Ray> rays;
  for (uint32_t i = 0; i < n; ++i) {
    Ray r;
    r.origin = {float(0.1 + 0.8 * rng.uniform()), float(0.1 + 0.8 * rng.uniform()), float(0.1 + 0.8 * rng.uniform())};
    glm::vec3 d{float(rng.uniform() - 0.5), float(rng.uniform() - 0.5), float(rng.uniform() - 0.5)};
    r.direction = d / std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
    rays.push_back(r);
  }
  return rays;
}

bool same_bits(const RayHit& a, const RayHit& b) {
  return a.triangle == b.triangle && std::bit_cast<uint32_t>(a.u) == std::bit_cast<uint32_t>(b.u) &&
         std::bit_cast<uint32_t>(a.v) == std::bit_cast<uint32_t>(b.v) &&
         std::bit_cast<uint32_t>(a.distance) == std::bit_cast<uint32_t>(b.distance);
}

TEST(RayCaster, AxisRayHitsCubeFaceAtClosedFormDistance) {
  const TriangleMesh m = test::box({0, 0, 0}, {1, 1, 1});
  const RayCaster rc = make(m);
  const auto h = cast(rc, 0, {Ray{{0.3f, 0.6f, -1.0f}, {0, 0, 1}}});
  ASSERT_TRUE(h[0].hit());
  EXPECT_FLOAT_EQ(h[0].distance, 1.0f);
  const glm::uvec3 t = m.triangles[h[0].triangle];
  EXPECT_EQ(m.positions[t.x].z + m.positions[t.y].z + m.positions[t.z].z, 0.0f) << "not a z = 0 face triangle";
  const glm::vec3 p = barycentric_point(m, h[0]);
  EXPECT_NEAR(p.x, 0.3f, 1e-6f);
  EXPECT_NEAR(p.y, 0.6f, 1e-6f);
  EXPECT_NEAR(p.z, 0.0f, 1e-6f);
}

TEST(RayCaster, RaysFromInsideCubeExitAtNearestSlab) {
  const TriangleMesh m = test::box({0, 0, 0}, {1, 1, 1});
  const RayCaster rc = make(m);
  const auto rays = rays_inside_cube(500, 7);
  const auto hits = cast(rc, 0, rays);
  for (size_t i = 0; i < rays.size(); ++i) {
    ASSERT_TRUE(hits[i].hit()) << i;
    float t = INFINITY;
    for (int a = 0; a < 3; ++a) {
      const float d = rays[i].direction[a], o = rays[i].origin[a];
      if (d != 0.0f) t = std::min(t, ((d > 0 ? 1.0f : 0.0f) - o) / d);
    }
    EXPECT_NEAR(hits[i].distance, t, 1e-5f) << i;
    const glm::vec3 along = rays[i].origin + hits[i].distance * rays[i].direction;
    const glm::vec3 bary = barycentric_point(m, hits[i]);
    EXPECT_NEAR(glm::length(along - bary), 0.0f, 1e-5f) << i;
    EXPECT_GE(hits[i].u, 0.0f);
    EXPECT_GE(hits[i].v, 0.0f);
    EXPECT_LE(hits[i].u + hits[i].v, 1.0f + 1e-6f);
  }
}

TEST(RayCaster, RayOnlySeesTheRegionItAsksFor) {
  // Box A (label 5) at x in [0, 1], box B (label 9) at x in [2, 3]; a ray along +x crosses both.
  TriangleMesh m = test::box({0, 0, 0}, {1, 1, 1});
  m = test::merged(m, test::box({2, 0, 0}, {3, 1, 1}));
  std::vector<uint32_t> labels(24, 5);
  std::fill(labels.begin() + 12, labels.end(), 9u);
  const RayCaster rc = make(m, labels);
  const std::vector<Ray> ray{Ray{{-1.0f, 0.5f, 0.5f}, {1, 0, 0}}};
  const RayHit a = cast(rc, 5, ray)[0], b = cast(rc, 9, ray)[0], any = cast(rc, kAnyRegion, ray)[0];
  ASSERT_TRUE(a.hit() && b.hit() && any.hit());
  EXPECT_FLOAT_EQ(a.distance, 1.0f);
  EXPECT_LT(a.triangle, 12u);
  EXPECT_FLOAT_EQ(b.distance, 3.0f);
  EXPECT_GE(b.triangle, 12u);
  EXPECT_FLOAT_EQ(any.distance, 1.0f);
  EXPECT_LT(any.triangle, 12u);
  // From inside B towards -x, region 5 sees A's far face at x = 1, region 9 B's face at x = 2.
  const std::vector<Ray> back{Ray{{2.5f, 0.5f, 0.5f}, {-1, 0, 0}}};
  EXPECT_FLOAT_EQ(cast(rc, 5, back)[0].distance, 1.5f);
  EXPECT_FLOAT_EQ(cast(rc, 9, back)[0].distance, 0.5f);
  EXPECT_FALSE(cast(rc, 7, ray)[0].hit()) << "unknown label sees nothing";
  EXPECT_TRUE(rc.has_region(9));
  EXPECT_FALSE(rc.has_region(7));
  ASSERT_EQ(rc.regions().size(), 2u);
  EXPECT_EQ(rc.regions()[0], 5u);
  EXPECT_EQ(rc.region_triangles(9).size(), 12u);
  EXPECT_EQ(rc.region_triangles(9)[0], 12u);
}

TEST(RayCaster, RaysMissingTheMeshReportNoTriangle) {
  const RayCaster rc = make(test::box({0, 0, 0}, {1, 1, 1}));
  const auto hits = cast(rc, 0,
                         {Ray{{0.5f, 0.5f, -1.0f}, {0, 0, -1}}, Ray{{2, 2, 2}, {1, 0, 0}},
                          Ray{{0.5f, 0.5f, -1.0f}, {0, 0, 1}, 0.5f},            // stops short
                          Ray{{NAN, 0.5f, 0.5f}, {1, 0, 0}}, Ray{{0.5f, 0.5f, 0.5f}, {0, 0, 0}}});
  for (const RayHit& h : hits) {
    EXPECT_FALSE(h.hit());
    EXPECT_EQ(h.triangle, kNoTriangle);
  }
}

TEST(RayCaster, AllBatchingModesGiveBitIdenticalHits) {
  const TriangleMesh m = test::tube({.segments = 48, .rings = 8});
  const RayCaster rc = make(m);
  std::vector<Ray> rays = rays_inside_cube(333, 11);  // 333: a partial last packet
  for (Ray& r : rays) r.origin = {r.origin.x - 0.5f, 2.0f * r.origin.y, r.origin.z - 0.5f};
  rays[17].direction = {0, 0, 0};  // an invalid ray inside a packet
  const auto single = cast(rc, 0, rays, RayBatching::kSingle);
  const auto packet = cast(rc, 0, rays, RayBatching::kPacket16);
  const auto stream = cast(rc, 0, rays, RayBatching::kStream);
  size_t hit_count = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    EXPECT_TRUE(same_bits(single[i], packet[i])) << i;
    EXPECT_TRUE(same_bits(single[i], stream[i])) << i;
    hit_count += single[i].hit();
  }
  EXPECT_EQ(hit_count, rays.size() - 1);
}

TEST(RayCaster, IndependentBuildsGiveBitIdenticalHits) {
  const TriangleMesh m = test::tube({.segments = 48, .rings = 8});
  const auto rays = rays_inside_cube(200, 3);
  const auto a = cast(make(m), 0, rays);
  auto threaded = RayCaster::create(m, std::vector<uint32_t>(m.triangles.size(), 0), {.build_threads = 2});
  ASSERT_TRUE(threaded.ok());
  const auto b = cast(threaded.value(), 0, rays);
  for (size_t i = 0; i < rays.size(); ++i) EXPECT_TRUE(same_bits(a[i], b[i])) << i;
}

TEST(RayCaster, DegenerateTrianglesAreNeverHit) {
  TriangleMesh m = test::box({0, 0, 0}, {1, 1, 1});
  m.positions.push_back({0.5f, 0.5f, 0.5f});
  m.positions.push_back({0.5f, 0.5f, 0.5f});
  const uint32_t a = 8, b = 9;
  m.triangles.push_back({a, a, a});                    // a point
  m.triangles.push_back({a, b, a});                    // coincident vertices
  m.triangles.push_back({0, 1, 1});                    // an edge
  const RayCaster rc = make(m);
  const auto h = cast(rc, 0, {Ray{{0.5f, 0.5f, -1.0f}, {0, 0, 1}}, Ray{{0.5f, 0.5f, 0.5f}, {1, 0, 0}}});
  EXPECT_FLOAT_EQ(h[0].distance, 1.0f);
  EXPECT_LT(h[0].triangle, 12u);
  EXPECT_FLOAT_EQ(h[1].distance, 0.5f);
  EXPECT_LT(h[1].triangle, 12u);
}

TEST(RayCaster, RejectsBadMeshesWithMessages) {
  TriangleMesh m = test::box({0, 0, 0}, {1, 1, 1});
  auto wrong_count = RayCaster::create(m, std::vector<uint32_t>(3, 0));
  ASSERT_FALSE(wrong_count.ok());
  EXPECT_NE(wrong_count.error().message.find("3 region labels for 12 triangles"), std::string::npos);

  std::vector<uint32_t> labels(12, 0);
  labels[4] = kAnyRegion;
  auto reserved = RayCaster::create(m, labels);
  ASSERT_FALSE(reserved.ok());
  EXPECT_NE(reserved.error().message.find("triangles[4]"), std::string::npos);

  labels[4] = 0;
  TriangleMesh bad_index = m;
  bad_index.triangles[2].y = 8;
  auto out_of_range = RayCaster::create(bad_index, labels);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_NE(out_of_range.error().message.find("triangles[2]"), std::string::npos);

  TriangleMesh nan = m;
  nan.positions[6].z = NAN;
  auto not_finite = RayCaster::create(nan, labels);
  ASSERT_FALSE(not_finite.ok());
  EXPECT_NE(not_finite.error().message.find("positions[6]"), std::string::npos);
}

TEST(RayCaster, EmptyMeshAndMovedCasterWork) {
  RayCaster empty = make(TriangleMesh{}, {});
  EXPECT_EQ(empty.triangle_count(), 0u);
  EXPECT_FALSE(cast(empty, kAnyRegion, {Ray{}})[0].hit());

  RayCaster first = make(test::box({0, 0, 0}, {1, 1, 1}));
  RayCaster second = std::move(first);
  empty = std::move(second);
  EXPECT_FLOAT_EQ(cast(empty, 0, {Ray{{0.5f, 0.5f, 0.5f}, {0, 1, 0}}})[0].distance, 0.5f);
}

}  // namespace
}  // namespace spherig
