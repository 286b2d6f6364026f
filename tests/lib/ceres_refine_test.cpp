#include "spherig/ceres_refine.h"

#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "lib/refit_fixture.h"
#include "spherig/sphere_fit.h"
#include "spherig/sphere_refit.h"

namespace spherig {
namespace {

constexpr float kDiagonal = 3.0f;  // the fixture's extent

struct Frame {
  std::vector<glm::vec3> points;
  std::vector<Sphere> closed;
};

// A noisy non-rigid frame, refitted closed-form.
Frame noisy_frame(const test::BoundCharacter& ch, const SphereBinding& b, RefitBuffers& buffers, Random& rng) {
  const auto full = test::deform(ch, 0.7f, 1.2f, 0.02f, glm::mat4(1.0f), rng);
  Frame f;
  f.closed.resize(b.sphere_count());
  EXPECT_TRUE(refit_spheres(b, test::gather(b, full), buffers.state(), f.closed).ok());
  f.points = buffers.points;
  return f;
}

double mean_f(const SphereBinding& b, const Frame& f, std::span<const Sphere> s, bool skip_gap) {
  double sum = 0.0;
  uint32_t n = 0;
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    if (skip_gap && b.rules[k] == CentreRule::kTangent) continue;
    const auto e = seed_error(s[k], std::span(f.points).subspan(b.first_point(k), b.point_count(k)), {});
    sum += e.sum;
    n += e.count;
  }
  return sum / n;
}

TEST(CeresRefine, LowersMeanSeedErrorAndKeepsEveryPointInside) {
  const auto ch = test::bound_character(40, 20, 31);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  SphereRefiner refiner(b);
  Random rng(1);
  RefineOptions options;
  options.diagonal = kDiagonal;
  std::vector<Sphere> out(b.sphere_count());
  std::vector<RefineStatus> status(b.sphere_count());
  for (int frame = 0; frame < 5; ++frame) {
    const Frame f = noisy_frame(ch, b, buffers, rng);
    ASSERT_TRUE(refiner.refine(b, f.points, f.closed, {}, options, out, status).ok());
    EXPECT_LT(mean_f(b, f, out, true), 0.95 * mean_f(b, f, f.closed, true)) << "frame " << frame;
    uint32_t refined = 0;
    for (uint32_t k = 0; k < b.sphere_count(); ++k) {
      refined += status[k] != RefineStatus::kClosedFormKept;
      if (b.rules[k] == CentreRule::kTangent) {
        EXPECT_EQ(status[k], RefineStatus::kClosedFormKept);
        continue;
      }
      for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i)
        EXPECT_LE(glm::distance(glm::dvec3(out[k].center), glm::dvec3(f.points[i])), double(out[k].radius)) << k;
      EXPECT_LE(out[k].radius, f.closed[k].radius) << k;  // refinement never inflates a sphere
      // The anchor keeps the centre near the closed form's (within its radius).
      EXPECT_LE(glm::distance(out[k].center, f.closed[k].center), f.closed[k].radius) << k;
    }
    // Of the 30 level spheres (the 10 gap spheres are copied) most are refined; a sphere whose
    // refinement would grow it, or whose penalty let a point sink past the bound, keeps its
    // closed form.
    EXPECT_GE(refined, 15u);
  }
}

TEST(CeresRefine, SmoothnessPullsTowardsThePreviousSphere) {
  // One point: tightness alone leaves the centre and puts r = |c - s|; an infinite smoothness
  // weight gives the previous sphere.
  SphereBinding b;
  b.vertices = {0};
  b.point_slots = {glm::uvec3(0)};
  b.point_weights = {glm::vec3(1, 0, 0)};
  b.point_centre_weights = {0};
  b.point_slack = {0};
  b.sphere_offsets = {0, 1};
  b.rules = {CentreRule::kMean};
  b.frames = {OffsetFrame::kTriangle};
  b.centre_offsets = {glm::vec3(0)};
  b.centre_residuals = {glm::vec3(0)};
  b.depths = {0};
  b.margins = {0.5f};
  b.rest = {Sphere{glm::vec3(0), 0.5f}};
  b.max_points = 1;
  ASSERT_TRUE(validate_binding(b).ok());
  SphereRefiner refiner(b);
  const std::vector<glm::vec3> points{glm::vec3(0.0f)};
  const std::vector<Sphere> closed{Sphere{glm::vec3(0.0f), 0.5f}};
  const std::vector<Sphere> previous{Sphere{glm::vec3(0.1f, 0.0f, 0.0f), 0.3f}};
  RefineOptions options;
  options.diagonal = 1.0f;
  options.max_iterations = 50;
  options.anchor = 0.0;  // the closed forms below have no anchor term
  std::vector<Sphere> out(1);
  std::vector<RefineStatus> status(1);
  // Without smoothness: r shrinks to the distance of the point (f = 0), centre stays.
  ASSERT_TRUE(refiner.refine(b, points, closed, {}, options, out, status).ok());
  EXPECT_NEAR(out[0].radius, 0.0f, 1e-4f);
  options.smoothness = 1e4;
  ASSERT_TRUE(refiner.refine(b, points, closed, previous, options, out, status).ok());
  EXPECT_NE(status[0], RefineStatus::kClosedFormKept);
  EXPECT_LT(glm::distance(out[0].center, previous[0].center), 1e-5f);
  EXPECT_NEAR(out[0].radius, previous[0].radius, 1e-5f);
  // A moderate weight lands in between, closed form: minimise (r - d)^2 + w^2 (c-c')^2 + w^2 (r-r')^2.
  options.smoothness = 1.0;
  ASSERT_TRUE(refiner.refine(b, points, closed, previous, options, out, status).ok());
  EXPECT_GT(glm::distance(out[0].center, glm::vec3(0.0f)), 0.01f);
  EXPECT_LT(glm::distance(out[0].center, previous[0].center), 0.09f);
}

TEST(CeresRefine, ZeroIterationsOrAnExpiredTimeCapKeepTheClosedForm) {
  const auto ch = test::bound_character(20, 20, 32);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  SphereRefiner refiner(b);
  Random rng(2);
  const Frame f = noisy_frame(ch, b, buffers, rng);
  RefineOptions options;
  options.diagonal = kDiagonal;
  options.max_iterations = 0;
  std::vector<Sphere> out(b.sphere_count());
  std::vector<RefineStatus> status(b.sphere_count());
  ASSERT_TRUE(refiner.refine(b, f.points, f.closed, {}, options, out, status).ok());
  EXPECT_EQ(0, std::memcmp(out.data(), f.closed.data(), out.size() * sizeof(Sphere)));
  for (RefineStatus s : status) EXPECT_EQ(s, RefineStatus::kClosedFormKept);
  options.max_iterations = 10;
  options.time_cap_ms = 1e-9;  // expires before the second sphere
  ASSERT_TRUE(refiner.refine(b, f.points, f.closed, {}, options, out, status).ok());
  for (uint32_t k = 1; k < b.sphere_count(); ++k) {
    EXPECT_EQ(status[k], RefineStatus::kClosedFormKept) << k;
    EXPECT_EQ(0, std::memcmp(&out[k], &f.closed[k], sizeof(Sphere))) << k;
  }
  // One iteration: capped, still inside.
  options.time_cap_ms = 0.0;
  options.max_iterations = 1;
  ASSERT_TRUE(refiner.refine(b, f.points, f.closed, {}, options, out, status).ok());
  uint32_t capped = 0;
  for (RefineStatus s : status) capped += s == RefineStatus::kCapped;
  EXPECT_GT(capped, 0u);
}

TEST(CeresRefine, SameInputSameBitsAndOutMayAliasClosed) {
  const auto ch = test::bound_character(20, 20, 33);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  Random rng(3);
  Frame f = noisy_frame(ch, b, buffers, rng);
  RefineOptions options;
  options.diagonal = kDiagonal;
  options.smoothness = 0.1;
  const std::vector<Sphere> previous = f.closed;
  std::vector<Sphere> x(b.sphere_count()), y(b.sphere_count());
  std::vector<RefineStatus> status(b.sphere_count());
  SphereRefiner first(b), second(b);
  ASSERT_TRUE(first.refine(b, f.points, f.closed, previous, options, x, status).ok());
  ASSERT_TRUE(second.refine(b, f.points, f.closed, previous, options, y, status).ok());
  EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.size() * sizeof(Sphere)));
  ASSERT_TRUE(first.refine(b, f.points, f.closed, previous, options, f.closed, status).ok());
  EXPECT_EQ(0, std::memcmp(x.data(), f.closed.data(), x.size() * sizeof(Sphere)));
}

TEST(CeresRefine, RejectsBadOptionsAndSizes) {
  const auto ch = test::bound_character(4, 6, 34);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  RefitBuffers buffers(b);
  Random rng(4);
  const Frame f = noisy_frame(ch, b, buffers, rng);
  SphereRefiner refiner(b);
  std::vector<Sphere> out(b.sphere_count());
  std::vector<RefineStatus> status(b.sphere_count());
  RefineOptions options;
  options.diagonal = 0.0f;
  EXPECT_FALSE(refiner.refine(b, f.points, f.closed, {}, options, out, status).ok());
  options.diagonal = 1.0f;
  EXPECT_FALSE(refiner.refine(b, f.points, f.closed, {}, options, std::span(out).first(2), status).ok());
  EXPECT_FALSE(refiner.refine(b, std::span(f.points).first(3), f.closed, {}, options, out, status).ok());
}

}  // namespace
}  // namespace spherig
