#include "spherig/sphere_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include <glm/geometric.hpp>

#include "spherig/random.h"

namespace spherig {
namespace {

using glm::dvec3;

constexpr uint32_t kRays = 80;
constexpr double kPi = 3.14159265358979323846;

// A tilted disk away from the origin, so nothing relies on axis alignment.
DiskFrame tilted_disk() {
  DiskFrame d;
  const glm::vec3 v = glm::normalize(glm::vec3(0.3f, 1.0f, -0.2f));
  d.u0 = glm::normalize(glm::cross(v, glm::vec3(0, 0, 1)));
  d.u1 = glm::cross(v, d.u0);
  d.center = {1.5f, -2.0f, 0.75f};
  return d;
}

// A level's slots on the ellipse with semi-axis a along u0 and b along u1: ray i at angle
// i*360/rays from the disk centre hits at distance 1/sqrt(cos^2/a^2 + sin^2/b^2).
struct Level {
  std::vector<glm::vec3> points;
  std::vector<int32_t> triangles;
};
Level ellipse(const DiskFrame& d, double a, double b, uint32_t rays = kRays) {
  Level l;
  for (uint32_t i = 0; i < rays; ++i) {
    const double th = 2 * kPi * i / rays, c = std::cos(th), s = std::sin(th);
    const double t = 1 / std::sqrt(c * c / (a * a) + s * s / (b * b));
    l.points.push_back(glm::vec3(dvec3(d.center) + t * (c * dvec3(d.u0) + s * dvec3(d.u1))));
    l.triangles.push_back(int32_t(i));
  }
  return l;
}

std::vector<ArcSphere> fit(const Level& l, uint32_t p, FitMethod m, const DiskFrame& d) {
  std::vector<glm::vec3> pts(l.points.size());
  std::vector<uint32_t> idx(l.points.size());
  std::vector<ArcSphere> out(p);
  Result<uint32_t> n = fit_arcs(l.points, l.triangles, p, m, d, {pts, idx}, out);
  EXPECT_TRUE(n.ok()) << (n.ok() ? "" : n.error().message);
  out.resize(n.ok() ? n.value() : 0);
  return out;
}

// Hit points of one arc.
std::vector<glm::vec3> arc_points(const Level& l, ArcRange r) {
  std::vector<glm::vec3> p;
  for (uint32_t i = r.first; i < r.first + r.count; ++i)
    if (l.triangles[i] >= 0) p.push_back(l.points[i]);
  return p;
}

void expect_contains(const Sphere& s, std::span<const glm::vec3> pts) {
  for (const auto& p : pts) EXPECT_LE(glm::distance(dvec3(s.center), dvec3(p)), double(s.radius));
}

TEST(ValidateFitParameters, AcceptsTheUsualAndNamesEachRejection) {
  EXPECT_TRUE(validate_fit_parameters(80, 1, 0.0).ok());
  EXPECT_TRUE(validate_fit_parameters(80, 2, 0.3).ok());
  EXPECT_TRUE(validate_fit_parameters(80, 80, 0.999).ok());
  EXPECT_TRUE(validate_fit_parameters(3, 3, 0.5).ok());
  auto rejects = [](uint32_t r, uint32_t p, double pd, const char* word) {
    const Status s = validate_fit_parameters(r, p, pd);
    EXPECT_FALSE(s.ok()) << r << " " << p << " " << pd;
    EXPECT_NE(s.message().find(word), std::string::npos) << s.message();
  };
  rejects(2, 1, 0.3, "rays");
  rejects(80, 0, 0.3, "per_level");
  rejects(80, 3, 0.3, "does not divide");
  rejects(80, 160, 0.3, "does not divide");
  rejects(80, 2, 1.0, "pd");
  rejects(80, 2, -0.01, "pd");
  rejects(80, 2, NAN, "pd");
}

TEST(ArcRange, ArcsAreConsecutiveAndTileTheSlots) {
  for (uint32_t p : {1u, 2u, 4u, 5u, 8u, 16u, 80u}) {
    uint32_t next = 0;
    for (uint32_t k = 0; k < p; ++k) {
      const ArcRange a = arc_range(kRays, p, k);
      EXPECT_EQ(a.first, next);
      EXPECT_EQ(a.count, kRays / p);
      next = a.first + a.count;
    }
    EXPECT_EQ(next, kRays);
  }
  EXPECT_EQ(arc_range(80, 2, 1).first, 40u);
}

TEST(FitM1, CentreIsTheMeanAndRadiusTheFarthestPoint) {
  const std::vector<glm::vec3> octa = {{3, 0, 0}, {-1, 0, 0}, {1, 2, 0}, {1, -2, 0}, {1, 0, 2}, {1, 0, -2}};
  const Sphere s = fit_m1(octa);
  EXPECT_EQ(s.center, glm::vec3(1, 0, 0));
  EXPECT_FLOAT_EQ(s.radius, 2.0f);
  const std::vector<glm::vec3> lopsided = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {4, 0, 0}};
  const Sphere l = fit_m1(lopsided);
  EXPECT_EQ(l.center, glm::vec3(1, 0, 0));
  EXPECT_FLOAT_EQ(l.radius, 3.0f);
  EXPECT_EQ(fit_m1({}).radius, 0.0f);
}

TEST(SeedError, ClosedFormPerPointAndPerSlot) {
  const Sphere s{{0, 0, 0}, 2.0f};
  const std::vector<glm::vec3> pts = {{1, 0, 0}, {0, 2, 0}, {0, 0, 3}};
  std::vector<float> f(3);
  const SeedError e = seed_error(s, pts, f);
  EXPECT_DOUBLE_EQ(e.sum, 0.0);  // 1 + 0 - 1
  EXPECT_DOUBLE_EQ(e.min, -1.0);  // the outside point is negative
  EXPECT_DOUBLE_EQ(e.mean, 0.0);
  EXPECT_EQ(e.count, 3u);
  EXPECT_EQ(f, (std::vector<float>{1.0f, 0.0f, -1.0f}));

  const std::vector<int32_t> tri = {5, -1, 7};
  std::vector<float> slot(3, -99.0f);
  const SeedError es = seed_error(s, pts, tri, ArcRange{0, 3}, slot);
  EXPECT_EQ(es.count, 2u);
  EXPECT_DOUBLE_EQ(es.sum, 0.0);
  EXPECT_EQ(slot, (std::vector<float>{1.0f, -99.0f, -1.0f})) << "a miss slot is left alone";
  EXPECT_EQ(seed_error(s, std::span<const glm::vec3>{}, {}).count, 0u);
}

TEST(FitArcs, MissesAreSkippedAndAnArcWithoutHitsYieldsNoSphere) {
  const DiskFrame d = tilted_disk();
  Level l = ellipse(d, 2, 1);
  for (uint32_t i = 20; i < 40; ++i) l.triangles[i] = -1;  // arc 1 of 4 missed entirely
  l.triangles[3] = -1;
  l.points[3] = glm::vec3(NAN);  // a miss's point is never read
  for (FitMethod m : {FitMethod::kM1, FitMethod::kM2, FitMethod::kM1A}) {
    const auto s = fit(l, 4, m, d);
    ASSERT_EQ(s.size(), 3u);
    EXPECT_EQ(s[0].arc, 0u);
    EXPECT_EQ(s[1].arc, 2u);
    EXPECT_EQ(s[2].arc, 3u);
    EXPECT_EQ(s[0].hits, 19u);
    EXPECT_EQ(s[1].hits, 20u);
    for (const ArcSphere& a : s) {
      const auto pts = arc_points(l, arc_range(kRays, 4, a.arc));
      expect_contains(a.sphere, pts);
      ASSERT_GE(a.support_size, 1u);
      for (uint32_t q = 0; q < a.support_size; ++q) {
        const uint32_t slot = a.support[q];
        EXPECT_GE(l.triangles[slot], 0) << "support is a hit slot";
        EXPECT_EQ(slot / 20, a.arc) << "support lies in its arc";
        EXPECT_NEAR(glm::distance(a.sphere.center, l.points[slot]), a.sphere.radius, 1e-5f);
      }
    }
  }
}

TEST(FitArcs, RejectsBadInputWithAMessage) {
  const DiskFrame d = tilted_disk();
  Level l = ellipse(d, 2, 1);
  std::vector<glm::vec3> pts(80);
  std::vector<uint32_t> idx(80);
  std::vector<ArcSphere> out(4);
  auto message = [&](std::span<const glm::vec3> p, std::span<const int32_t> t, uint32_t per,
                     FitMethod m, const DiskFrame& disk, FitScratch sc, std::span<ArcSphere> o) {
    Result<uint32_t> r = fit_arcs(p, t, per, m, disk, sc, o);
    EXPECT_FALSE(r.ok());
    return r.ok() ? std::string() : r.error().message;
  };
  EXPECT_NE(message(l.points, std::span(l.triangles).first(79), 2, FitMethod::kM1, d, {pts, idx}, out).find("slot triangles"), std::string::npos);
  EXPECT_NE(message(l.points, l.triangles, 3, FitMethod::kM1, d, {pts, idx}, out).find("divide"), std::string::npos);
  EXPECT_NE(message(l.points, l.triangles, 4, FitMethod::kM1, d, {pts, idx}, std::span(out).first(3)).find("out"), std::string::npos);
  EXPECT_NE(message(l.points, l.triangles, 4, FitMethod::kM2, d, {std::span(pts).first(19), idx}, out).find("scratch"), std::string::npos);
  DiskFrame skew = d;
  skew.u1 = glm::normalize(d.u1 + 0.5f * d.u0);
  EXPECT_NE(message(l.points, l.triangles, 2, FitMethod::kM1A, skew, {pts, idx}, out).find("orthonormal"), std::string::npos);
  l.points[41].z = INFINITY;
  EXPECT_NE(message(l.points, l.triangles, 2, FitMethod::kM2, d, {pts, idx}, out).find("slot_points[41]"), std::string::npos);
}

TEST(AdjustM1, NeverLeavesAPointOutsideNeverGrowsAndNeverRaisesF) {
  Random rng(21);
  const DiskFrame d = tilted_disk();
  for (int trial = 0; trial < 200; ++trial) {
    // Noisy ellipse arcs of random shape, some points off the disk plane.
    const double a = 0.5 + 3 * rng.uniform(), b = 0.5 + 3 * rng.uniform();
    Level l = ellipse(d, a, b);
    for (auto& p : l.points) p += 0.05f * glm::vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
    const uint32_t p = 1u << rng.below(4);  // 1, 2, 4, 8
    for (uint32_t k = 0; k < p; ++k) {
      const auto pts = arc_points(l, arc_range(kRays, p, k));
      const Sphere m1 = fit_m1(pts);
      const Sphere m1a = adjust_m1(m1, pts, d);
      expect_contains(m1a, pts);
      EXPECT_LE(m1a.radius, m1.radius);
      EXPECT_LE(seed_error(m1a, pts, {}).sum, seed_error(m1, pts, {}).sum);
    }
  }
}

TEST(AdjustM1, DoesNotDependOnWhichBasisVectorIsFirst) {
  const DiskFrame d = tilted_disk();
  DiskFrame swapped = d;
  std::swap(swapped.u0, swapped.u1);
  const Level l = ellipse(d, 2.5, 1.0);
  for (uint32_t k = 0; k < 4; ++k) {
    const auto pts = arc_points(l, arc_range(kRays, 4, k));
    const Sphere m1 = fit_m1(pts);
    const Sphere x = adjust_m1(m1, pts, d), y = adjust_m1(m1, pts, swapped);
    EXPECT_NEAR(seed_error(x, pts, {}).sum, seed_error(y, pts, {}).sum, 1e-4);
    EXPECT_NEAR(x.radius, y.radius, 1e-5);
  }
}

TEST(FitArcs, DeterministicBits) {
  const DiskFrame d = tilted_disk();
  const Level l = ellipse(d, 2.0, 0.7);
  for (FitMethod m : {FitMethod::kM1, FitMethod::kM2, FitMethod::kM1A}) {
    const auto x = fit(l, 4, m, d), y = fit(l, 4, m, d);
    ASSERT_EQ(x.size(), y.size());
    EXPECT_EQ(std::memcmp(x.data(), y.data(), x.size() * sizeof(ArcSphere)), 0);
  }
}

// The paper's qualitative findings (§6-7) on synthetic cross-sections of 80 rays.

TEST(PaperClaims, OnACircleWithOneSphereM1AndM2AreTheCircle) {
  const DiskFrame d = tilted_disk();
  const Level l = ellipse(d, 1.7, 1.7);
  for (FitMethod m : {FitMethod::kM1, FitMethod::kM2, FitMethod::kM1A}) {
    const auto s = fit(l, 1, m, d);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_NEAR(glm::distance(s[0].sphere.center, d.center), 0.0f, 1e-5f);
    EXPECT_NEAR(s[0].sphere.radius, 1.7f, 1e-5f);
    EXPECT_NEAR(seed_error(s[0].sphere, l.points, {}).mean, 0.0, 1e-5);
  }
}

TEST(PaperClaims, M2RadiusNeverExceedsM1AndAllMethodsContainTheirPoints) {
  const DiskFrame d = tilted_disk();
  for (double ratio : {1.0, 1.2, 1.5, 2.0, 3.0}) {
    for (bool major_on_u0 : {true, false}) {
      const Level l = major_on_u0 ? ellipse(d, ratio, 1.0) : ellipse(d, 1.0, ratio);
      for (uint32_t p : {1u, 2u, 4u}) {
        const auto m1 = fit(l, p, FitMethod::kM1, d), m2 = fit(l, p, FitMethod::kM2, d),
                   m1a = fit(l, p, FitMethod::kM1A, d);
        ASSERT_EQ(m1.size(), p);
        for (uint32_t k = 0; k < p; ++k) {
          const auto pts = arc_points(l, arc_range(kRays, p, k));
          EXPECT_LE(m2[k].sphere.radius, m1[k].sphere.radius) << ratio << " p " << p << " arc " << k;
          EXPECT_LE(m1a[k].sphere.radius, m1[k].sphere.radius);
          expect_contains(m1[k].sphere, pts);
          expect_contains(m2[k].sphere, pts);
          expect_contains(m1a[k].sphere, pts);
        }
      }
    }
  }
}

// Mean f_i over the level's spheres (each over its own arc's points).
double level_mean_f(const Level& l, const std::vector<ArcSphere>& s, uint32_t p) {
  double sum = 0;
  uint32_t n = 0;
  for (const ArcSphere& a : s) {
    const SeedError e = seed_error(a.sphere, l.points, l.triangles, arc_range(kRays, p, a.arc), {});
    sum += e.sum;
    n += e.count;
  }
  return sum / n;
}

// With ray 0 on u0, p = 2 cuts the ellipse along u0. Major axis on u0: each arc is a long flat
// side, the M1 centre sits inside it and the move towards the disk centre pays off, so M1-A
// beats M2 (the paper's finding). Major axis on u1: each arc is a rounded end cap whose M1
// centre is already nearer the disk centre than M2's, and the paper's rule only moves towards
// it, so M1-A cannot reach M2 (measured: 3:1 gives M1-A ~ M1). Only M1-A <= M1 holds there.
TEST(PaperClaims, OnEllipsesWithTwoSpheresM1ABeatsM1AndOnLongSidesBeatsM2) {
  const DiskFrame d = tilted_disk();
  for (double ratio : {1.0, 1.25, 1.5, 2.0, 3.0}) {
    for (bool major_on_u0 : {true, false}) {
      const Level l = major_on_u0 ? ellipse(d, ratio, 1.0) : ellipse(d, 1.0, ratio);
      const double f1 = level_mean_f(l, fit(l, 2, FitMethod::kM1, d), 2);
      const double f2 = level_mean_f(l, fit(l, 2, FitMethod::kM2, d), 2);
      const double f1a = level_mean_f(l, fit(l, 2, FitMethod::kM1A, d), 2);
      std::printf("axes %.2f:1 major on %s, p=2: mean f  M1 %.4f  M2 %.4f  M1-A %.4f\n", ratio,
                  major_on_u0 ? "u0" : "u1", f1, f2, f1a);
      EXPECT_LE(f1a, f1);
      if (major_on_u0) {
        EXPECT_LT(f1a, f2) << ratio << ":1, arcs are the long sides";
      }
    }
  }
}

}  // namespace
}  // namespace spherig
