#include "spherig/disk_traversal.h"

#include <bit>
#include <cmath>
#include <numbers>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "lib/test_shapes.h"

namespace spherig {
namespace {

RayCaster caster_of(const TriangleMesh& m) {
  auto rc = RayCaster::create(m, std::vector<uint32_t>(m.triangles.size(), 3));
  EXPECT_TRUE(rc.ok());
  return std::move(rc).value();
}

DiskTraversal run(const RayCaster& rc, const DiskTraversalParams& p) {
  auto t = traverse_disk(rc, 3, p);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
  return std::move(t).value();
}

// Start just above the bottom cap, walk 1.9 along +y in steps of 0.1: levels at y = 0.05 + 0.1h.
DiskTraversalParams upward(glm::vec3 start = {0.0f, 0.05f, 0.0f}) {
  return DiskTraversalParams{.start = start, .axis = {0, 2, 0}, .length = 1.9f, .delta = 0.1f, .rays = 80};
}

TEST(DiskBasis, IsOrthonormalRightHandedAndDeterministic) {
  for (glm::vec3 axis : {glm::vec3(0, 1, 0), glm::vec3(1, 2, 3), glm::vec3(-5, 0.1f, 0), glm::vec3(0, 0, -1)}) {
    const auto b = disk_basis(axis);
    ASSERT_TRUE(b.ok());
    const DiskBasis& d = b.value();
    EXPECT_NEAR(glm::length(d.u0), 1.0f, 1e-6f);
    EXPECT_NEAR(glm::length(d.u1), 1.0f, 1e-6f);
    EXPECT_NEAR(glm::dot(d.u0, d.u1), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::dot(d.u0, d.v), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(glm::cross(d.u0, d.u1) - d.v), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::length(d.v - glm::normalize(axis)), 0.0f, 1e-6f);
  }
  // v = +y: least aligned axis is x (tie with z, lowest index), u0 = y × x = −z, u1 = v × u0 = −x.
  const DiskBasis up = disk_basis({0, 1, 0}).value();
  EXPECT_EQ(up.u0, glm::vec3(0, 0, -1));
  EXPECT_EQ(up.u1, glm::vec3(-1, 0, 0));
  const DiskBasis hinted = disk_basis({0, 1, 0}, {2, 5, 0}).value();
  EXPECT_NEAR(glm::length(hinted.u0 - glm::vec3(1, 0, 0)), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(disk_ray_direction(up, 20, 80) - up.u1), 0.0f, 1e-6f);  // 90°
}

TEST(DiskTraversal, CylinderRaysHitAtRadiusAndCentreStaysOnAxis) {
  const test::TubeShape shape{.segments = 64, .rings = 16};
  const TriangleMesh m = test::tube(shape);
  const RayCaster rc = caster_of(m);
  const DiskTraversal t = run(rc, upward());
  ASSERT_EQ(t.levels.size(), 20u);  // floor(1.9 / 0.1) + 1
  EXPECT_EQ(t.misses, 0u);
  EXPECT_FALSE(t.fell_off_region);
  EXPECT_EQ(t.centreline.size(), 20u);
  ASSERT_EQ(t.hits.size(), 20u * 80u);
  const float inradius = float(std::cos(std::numbers::pi / 64));
  for (const DiskLevel& level : t.levels) {
    const float y = 0.05f + 0.1f * float(level.index);
    EXPECT_NEAR(level.position, 0.1f * float(level.index), 1e-6f);
    EXPECT_NEAR(level.origin.y, y, 1e-5f);
    EXPECT_NEAR(level.centre.y, y, 1e-5f);
    EXPECT_NEAR(std::hypot(level.centre.x, level.centre.z), 0.0f, 2e-3f);
    EXPECT_EQ(level.hits, 80u);
    for (const DiskHit& h : t.level_hits(level.index)) {
      ASSERT_TRUE(h.hit());
      EXPECT_LT(h.triangle, 2u * 64u * 16u) << "a side triangle";
      EXPECT_GE(h.distance, inradius - 3e-3f);
      EXPECT_LE(h.distance, 1.0f + 3e-3f);
      EXPECT_NEAR(h.point.y, y, 1e-5f);
      const glm::uvec3 tri = m.triangles[h.triangle];
      const glm::vec3 bary = (1 - h.u - h.v) * m.positions[tri.x] + h.u * m.positions[tri.y] + h.v * m.positions[tri.z];
      EXPECT_NEAR(glm::distance(bary, h.point), 0.0f, 1e-5f);
    }
  }
  // Ray 0 points along u0 = −z: it hits near (0, y, −1).
  EXPECT_NEAR(t.hits[0].point.z, -1.0f, 1e-5f);
}

TEST(DiskTraversal, OffsetStartIsPulledHalfwayToTheAxisEachLevel) {
  // From (a, 0) inside a unit circle, equal-angle rays have mean hit (a/2, 0) (closed form).
  const RayCaster rc = caster_of(test::tube({.segments = 128, .rings = 16}));
  const float a = 0.4f;
  const DiskTraversal t = run(rc, upward({a, 0.05f, 0.0f}));
  ASSERT_EQ(t.levels.size(), 20u);
  EXPECT_NEAR(t.levels[0].centre.x, a / 2, 0.01f);
  EXPECT_NEAR(t.levels[1].origin.x, t.levels[0].centre.x, 1e-6f);
  EXPECT_NEAR(t.levels[1].centre.x, a / 4, 0.01f);
  for (size_t h = 1; h < 6; ++h) EXPECT_LT(std::abs(t.levels[h].centre.x), std::abs(t.levels[h - 1].centre.x));
  EXPECT_LT(std::hypot(t.levels.back().centre.x, t.levels.back().centre.z), 2e-3f);
}

TEST(DiskTraversal, CentreFollowsASlantedTube) {
  // x += 0.3 y: every level's section is the unit circle centred at x = 0.3 y. The axis moves
  // s = 0.3 δ per level and re-centring halves the offset, so the centre lags by s at steady state.
  const float shear = 0.3f;
  const RayCaster rc = caster_of(test::tube({.segments = 128, .rings = 16, .shear_x = shear}));
  const DiskTraversal t = run(rc, upward({shear * 0.05f, 0.05f, 0.0f}));
  ASSERT_EQ(t.levels.size(), 20u);
  EXPECT_EQ(t.misses, 0u);
  for (size_t h = 5; h < t.levels.size(); ++h) {
    const glm::vec3 c = t.levels[h].centre;
    EXPECT_NEAR(shear * c.y - c.x, shear * 0.1f, 0.01f) << h;
    EXPECT_NEAR(c.z, 0.0f, 2e-3f);
  }
  EXPECT_GT(t.centreline.back().x, 0.5f) << "a disk that did not re-centre would stay at x = 0.015";
}

TEST(DiskTraversal, LevelsPastAnOpenEndMissAndAreCounted) {
  const RayCaster rc = caster_of(test::tube({.y1 = 1.0f, .rings = 8, .cap_top = false}));
  const DiskTraversal t = run(rc, upward());
  ASSERT_EQ(t.levels.size(), 11u) << "10 levels inside (y < 1), then one that finds nothing";
  EXPECT_TRUE(t.fell_off_region);
  EXPECT_EQ(t.levels.back().hits, 0u);
  EXPECT_EQ(t.misses, 80u);
  EXPECT_EQ(t.centreline.size(), 10u);
  for (const DiskHit& h : t.level_hits(10)) EXPECT_FALSE(h.hit());
  for (uint32_t level = 0; level < 10; ++level) EXPECT_EQ(t.levels[level].hits, 80u);
}

TEST(DiskTraversal, HoleInTheSideGivesMissesOnlyAtItsLevelAndAngles) {
  // Remove ring 4 (y in [0.5, 0.625]) between vertex angles 0° and 45°.
  TriangleMesh m = test::tube({.segments = 64, .rings = 16});
  std::vector<glm::uvec3> kept;
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const bool hole = i / 128 == 4 && (i % 128) / 2 < 8 && i < 2 * 64 * 16;
    if (!hole) kept.push_back(m.triangles[i]);
  }
  m.triangles = kept;
  const RayCaster rc = caster_of(m);
  const DiskTraversal t = run(rc, upward());
  ASSERT_EQ(t.levels.size(), 20u);
  const uint32_t hole_level = 5;  // y = 0.55
  EXPECT_EQ(t.misses, 80u - t.levels[hole_level].hits);
  EXPECT_GE(80u - t.levels[hole_level].hits, 8u);  // 45° of 4.5° rays: 9 or 10 rays
  EXPECT_LE(80u - t.levels[hole_level].hits, 11u);
  const auto level = t.level_hits(hole_level);
  for (uint32_t i = 0; i < 80; ++i) {
    const glm::vec3 d = disk_ray_direction(t.basis, i, 80);
    const double deg = std::atan2(d.z, d.x) * 180.0 / std::numbers::pi;
    if (deg > 1.0 && deg < 44.0) {
      EXPECT_FALSE(level[i].hit()) << i;
    }
    if (deg < -1.0 || deg > 46.0) {
      EXPECT_TRUE(level[i].hit()) << i;
    }
  }
}

TEST(DiskTraversal, EllipticCylinderHitsLieOnTheEllipse) {
  const float rx = 1.5f, rz = 0.8f;
  const RayCaster rc = caster_of(test::tube({.radius_x = rx, .radius_z = rz, .segments = 128, .rings = 16}));
  const DiskTraversal t = run(rc, upward());
  ASSERT_EQ(t.levels.size(), 20u);
  EXPECT_EQ(t.misses, 0u);
  for (const DiskHit& h : t.hits) {
    const float e = (h.point.x / rx) * (h.point.x / rx) + (h.point.z / rz) * (h.point.z / rz);
    EXPECT_GT(e, 0.998f);
    EXPECT_LT(e, 1.0001f);
  }
  for (const DiskLevel& l : t.levels) EXPECT_LT(std::hypot(l.centre.x, l.centre.z), 2e-3f);
}

TEST(DiskTraversal, RejectsInvalidParametersWithMessages) {
  const RayCaster rc = caster_of(test::tube({}));
  auto expect_error = [&](DiskTraversalParams p, const std::string& needle, uint32_t region = 3) {
    const auto r = traverse_disk(rc, region, p);
    ASSERT_FALSE(r.ok()) << needle;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
  };
  DiskTraversalParams p = upward();
  p.rays = 2;
  expect_error(p, "rays per level");
  p = upward(), p.delta = 0.0f;
  expect_error(p, "delta");
  p.delta = NAN;
  expect_error(p, "delta");
  p.delta = -1.0f;
  expect_error(p, "delta");
  p = upward(), p.length = 0.0f;
  expect_error(p, "length");
  p.length = INFINITY;
  expect_error(p, "length");
  p = upward(), p.axis = {0, 0, 0};
  expect_error(p, "axis");
  p.axis = {NAN, 1, 0};
  expect_error(p, "axis");
  p = upward(), p.first_ray = {0, 3, 0};
  expect_error(p, "first ray");
  p = upward(), p.start = {INFINITY, 0, 0};
  expect_error(p, "start");
  p = upward(), p.delta = 1e-9f;
  expect_error(p, "raise delta");
  expect_error(upward(), "region 4 has no triangles", 4);
}

TEST(DiskTraversal, TwoRunsAreBitIdentical) {
  const TriangleMesh m = test::tube({.radius_x = 1.2f, .segments = 50, .rings = 7, .shear_x = 0.2f});
  const RayCaster a = caster_of(m), b = caster_of(m);
  const DiskTraversal ta = run(a, upward({0.1f, 0.05f, 0.05f})), tb = run(b, upward({0.1f, 0.05f, 0.05f}));
  ASSERT_EQ(ta.hits.size(), tb.hits.size());
  auto bits = [](float f) { return std::bit_cast<uint32_t>(f); };
  for (size_t i = 0; i < ta.hits.size(); ++i) {
    EXPECT_EQ(ta.hits[i].triangle, tb.hits[i].triangle);
    EXPECT_EQ(bits(ta.hits[i].u), bits(tb.hits[i].u));
    EXPECT_EQ(bits(ta.hits[i].v), bits(tb.hits[i].v));
    for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(ta.hits[i].point[k]), bits(tb.hits[i].point[k]));
  }
  for (size_t h = 0; h < ta.levels.size(); ++h)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(ta.levels[h].centre[k]), bits(tb.levels[h].centre[k]));
  // Single-ray casting walks the same path.
  DiskTraversalParams single = upward({0.1f, 0.05f, 0.05f});
  single.batching = RayBatching::kSingle;
  const DiskTraversal ts = run(a, single);
  for (size_t h = 0; h < ta.levels.size(); ++h)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(bits(ta.levels[h].centre[k]), bits(ts.levels[h].centre[k]));
}

TEST(DefaultDelta, FollowsMeanEdgeLengthClampedByExtent) {
  // Each side triangle has one chord, one vertical and one diagonal edge.
  const TriangleMesh m = test::tube({.segments = 64, .rings = 16, .cap_bottom = false, .cap_top = false});
  std::vector<uint32_t> all(m.triangles.size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  const double chord = 2 * std::sin(std::numbers::pi / 64), height = 2.0 / 16;
  const double expected = (chord + height + std::hypot(chord, height)) / 3;
  const auto d = default_delta(m, all, 2.0f);
  ASSERT_TRUE(d.ok());
  EXPECT_NEAR(d.value(), expected, 1e-5);
  EXPECT_FLOAT_EQ(default_delta(m, all, 0.5f).value(), 0.5f / 8) << "coarse triangles: at least ~8 levels";
  EXPECT_FLOAT_EQ(default_delta(m, all, 100.0f).value(), 100.0f / 64) << "fine triangles: at most ~64 levels";
  EXPECT_FALSE(default_delta(m, {}, 2.0f).ok());
  EXPECT_FALSE(default_delta(m, all, 0.0f).ok());
  EXPECT_FALSE(default_delta(m, all, NAN).ok());
  const std::vector<uint32_t> bad{uint32_t(m.triangles.size())};
  EXPECT_FALSE(default_delta(m, bad, 2.0f).ok());
}

}  // namespace
}  // namespace spherig
