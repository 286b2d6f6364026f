#include "spherig/sphere_binding.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ostream>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "lib/refit_fixture.h"
#include "spherig/sphere_refit.h"

namespace spherig {

// Parameters print as their fields, not as bytes.
void PrintTo(const BindOptions& o, std::ostream* os) {
  *os << "{level_points " << o.level_points << ", gap_points " << o.gap_points << ", snap_to_vertices "
      << o.snap_to_vertices << ", min_ball_per_frame " << o.min_ball_per_frame << ", point_frame " << o.point_frame
      << "}";
}

namespace {

std::vector<Sphere> refit_at_bind(const SphereBinding& b, const TriangleMesh& mesh) {
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  const auto skinned = test::gather(b, mesh.positions);
  EXPECT_TRUE(refit_spheres(b, skinned, buffers.state(), out).ok());
  return out;
}

class SphereBindingOptions : public ::testing::TestWithParam<BindOptions> {};

TEST_P(SphereBindingOptions, BindPoseRefitReproducesTheRestSpheresBitExact) {
  const auto ch = test::bound_character(40, 20, 11);
  auto b = bind_spheres(ch.mesh, ch.set, GetParam());
  ASSERT_TRUE(b.ok()) << b.error().message;
  const auto out = refit_at_bind(b.value(), ch.mesh);
  uint32_t exact = 0;
  for (size_t k = 0; k < out.size(); ++k) {
    const Sphere& rest = ch.set.spheres[k].sphere;
    const float scale = std::max(rest.radius, glm::length(rest.center));
    EXPECT_LE(glm::distance(out[k].center, rest.center), 1e-6f * scale) << k;
    EXPECT_LE(std::abs(out[k].radius - rest.radius), 1e-6f * scale) << k;
    exact += out[k].center == rest.center && out[k].radius == rest.radius;
  }
  // The fixture fits its rest spheres on the rebuilt points, so none lies outside by rounding.
  EXPECT_EQ(exact, out.size()) << exact << " of " << out.size() << " bit-exact";
}

// Test names from the options, e.g. "Level6Gap2SnapAffine" ("All" for 0 = every contact).
std::string binding_name(const ::testing::TestParamInfo<BindOptions>& info) {
  const auto count = [](uint32_t n) { return n == 0 ? std::string("All") : std::to_string(n); };
  const BindOptions& o = info.param;
  return "Level" + count(o.level_points) + "Gap" + count(o.gap_points) + (o.snap_to_vertices ? "Snap" : "Triangle") +
         (o.min_ball_per_frame ? "Welzl" : "Affine") + (o.point_frame ? "PointFrame" : "");
}

INSTANTIATE_TEST_SUITE_P(EveryContactAndReduced, SphereBindingOptions,
                         ::testing::Values(kEveryContact, BindOptions{}, BindOptions{3, 1, true, false},
                                           BindOptions{4, 3, false, true}, BindOptions{4, 2, true, false, true},
                                           BindOptions{0, 0, false, true, true}),
                         binding_name);

TEST(SphereBinding, ReducedBindingKeepsFewSpreadPointsSnappedToCorners) {
  const auto ch = test::bound_character(40, 20, 11);
  const BindOptions options;  // the default: 6 per level sphere, 2 per gap sphere, snapped
  const auto b = bind_spheres(ch.mesh, ch.set, options).value();
  const auto every = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  EXPECT_LT(b.vertices.size() * 2, every.vertices.size());
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    const bool gap = ch.set.spheres[k].level == kGapLevel;
    EXPECT_LE(b.point_count(k), gap ? options.gap_points : options.level_points) << k;
    EXPECT_GE(b.point_count(k), 2u) << k;
    // M2 follows the affine rule; the others keep theirs.
    if (ch.set.spheres[k].method == FitMethod::kM2 && !gap) {
      EXPECT_EQ(b.rules[k], CentreRule::kAffine) << k;
    }
    // The first point is a whole contact (a gap sphere's: its touched sample).
    const uint32_t first = b.first_point(k);
    const auto contacts = ch.set.contacts_of(k);
    bool found = false;
    for (const SurfaceSample& s : contacts) {
      const glm::uvec3 t = ch.mesh.triangles[s.triangle];
      found = found || (b.vertices[b.point_slots[first].x] == t.x && b.vertices[b.point_slots[first].y] == t.y &&
                        b.vertices[b.point_slots[first].z] == t.z && b.point_weights[first].y == s.barycentric.x);
    }
    EXPECT_TRUE(found) << k;
    if (gap) {
      EXPECT_EQ(b.point_weights[first].y, contacts[0].barycentric.x) << k;
    }
    // The others: distinct corners of the sphere's contact triangles, weight 1.
    for (uint32_t i = first + 1; i < first + b.point_count(k); ++i) {
      EXPECT_EQ(b.point_slots[i].x, b.point_slots[i].y);
      EXPECT_EQ(b.point_slots[i].x, b.point_slots[i].z);
      EXPECT_EQ(b.point_weights[i], glm::vec3(1, 0, 0));
      const uint32_t v = b.vertices[b.point_slots[i].x];
      bool corner = false;
      for (const SurfaceSample& s : contacts)
        for (int j = 0; j < 3; ++j) corner = corner || ch.mesh.triangles[s.triangle][j] == v;
      EXPECT_TRUE(corner) << k;
      for (uint32_t j = first + 1; j < i; ++j) EXPECT_NE(b.point_slots[j].x, b.point_slots[i].x) << k;
    }
  }
}

TEST(SphereBinding, RulesFollowTheMethodsAndGapSpheresAreTangent) {
  const auto ch = test::bound_character(8, 12, 5);
  auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  const CentreRule want[4] = {CentreRule::kMean, CentreRule::kMinBall, CentreRule::kAffine, CentreRule::kTangent};
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    EXPECT_EQ(b.rules[k], want[k % 4]) << k;
    EXPECT_GE(b.margins[k], 0.0f);
    if (b.rules[k] == CentreRule::kTangent) {
      EXPECT_EQ(b.depths[k], ch.set.spheres[k].sphere.radius);
    } else {
      for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i) EXPECT_EQ(b.point_slack[i], 0.0f);
    }
    if (b.rules[k] == CentreRule::kAffine) {
      double sum = 0.0;
      glm::dvec3 mean(0.0);
      for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i) {
        sum += b.point_centre_weights[i];
        glm::vec3 p;  // the every-contact binding keeps the contacts in order
        evaluate_samples(ch.mesh.positions, ch.mesh.triangles, std::span(&ch.set.contacts[i], 1), std::span(&p, 1));
        mean += glm::dvec3(p) / double(b.point_count(k));
      }
      EXPECT_NEAR(sum, 1.0, 1e-5);
      // The convex combination lies between the points' mean and the point of their affine hull
      // nearest the rest centre, so the offset (the rest) is no longer than the centre's distance
      // to the mean (the frame is orthonormal).
      const double to_mean = glm::distance(glm::dvec3(ch.set.spheres[k].sphere.center), mean);
      EXPECT_LE(double(glm::length(b.centre_offsets[k])), to_mean + 1e-6) << k;
    }
  }
}

TEST(SphereBinding, AffineCentreWeightsAreConvex) {
  // A few kept points of a ring rarely surround the rest centre: minimum-norm affine weights then
  // go negative and amplify the points' motion in the centre (CesiumMan, docs/refit.md).
  const auto ch = test::bound_character(40, 20, 11, {1, 2});
  for (const BindOptions& options : {BindOptions{}, BindOptions{3, 1, true, false}, BindOptions{6, 2, false, false}}) {
    const auto b = bind_spheres(ch.mesh, ch.set, options).value();
    uint32_t affine = 0;
    for (uint32_t k = 0; k < b.sphere_count(); ++k) {
      if (b.rules[k] != CentreRule::kAffine) continue;
      ++affine;
      double sum = 0.0;
      for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i) {
        EXPECT_GE(b.point_centre_weights[i], 0.0f) << k;
        sum += b.point_centre_weights[i];
      }
      EXPECT_NEAR(sum, 1.0, 1e-5) << k;
    }
    EXPECT_EQ(affine, b.sphere_count());
  }
}

// The centre of sphere k by the formula of sphere_binding.h with F built from three positions by
// Gram-Schmidt (an independent reference for the points frame).
glm::dvec3 reference_centre(const SphereBinding& b, uint32_t k, std::span<const glm::vec3> points) {
  const uint32_t first = b.first_point(k), n = b.point_count(k);
  glm::dvec3 rule(0.0);
  for (uint32_t i = 0; i < n; ++i)
    rule += (b.rules[k] == CentreRule::kMean ? 1.0 / n : double(b.point_centre_weights[first + i])) *
            glm::dvec3(points[first + i]);
  const glm::dvec3 a(points[first]), e = glm::dvec3(points[first + 1]) - a, f = glm::dvec3(points[first + 2]) - a;
  const glm::dvec3 x = glm::normalize(e);
  const glm::dvec3 y = glm::normalize(f - glm::dot(f, x) * x);
  const glm::dvec3 z = glm::cross(x, y);
  const glm::dvec3 o(b.centre_offsets[k]);
  return rule + o.x * x + o.y * y + o.z * z + glm::dvec3(b.centre_residuals[k]);
}

TEST(SphereBinding, PointFrameTurnsTheOffsetWithTheFirstThreePoints) {
  const auto ch = test::bound_character(40, 20, 11, {0, 2, 3});
  const BindOptions options{4, 2, true, false, true};
  const auto b = bind_spheres(ch.mesh, ch.set, options).value();
  uint32_t spread = 0;
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    // Gap spheres keep their triangle (the tangent rule's normal); the others have 4 points.
    EXPECT_EQ(b.frames[k], b.rules[k] == CentreRule::kTangent ? OffsetFrame::kTriangle : OffsetFrame::kPoints) << k;
    spread += b.frames[k] == OffsetFrame::kPoints;
  }
  EXPECT_GT(spread, 20u);
  EXPECT_EQ(bind_spheres(ch.mesh, ch.set).value().frames, std::vector<OffsetFrame>(b.sphere_count(), OffsetFrame::kTriangle));
  Random rng(7);
  const auto full = test::deform(ch, 0.4f, 1.2f, 0.003f, test::rigid({1, 2, 3}, 0.7f, {0.2f, -0.1f, 0.3f}), rng);
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  ASSERT_TRUE(refit_spheres(b, test::gather(b, full), buffers.state(), out).ok());
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    if (b.frames[k] != OffsetFrame::kPoints) continue;
    const glm::dvec3 want = reference_centre(b, k, buffers.points);
    EXPECT_LE(glm::distance(glm::dvec3(out[k].center), want), 1e-5 * (1.0 + glm::length(want))) << k;
  }
}

TEST(SphereBinding, PointFrameNeedsThreePointsNotInALine) {
  auto ch = test::bound_character(4, 12, 3, {0});
  // Sphere 1's contacts all at one spot: its snapped points coincide, no frame can be spread.
  const FittedSphere& one = ch.set.spheres[1];
  for (uint32_t i = one.first_contact; i < one.first_contact + one.contact_count; ++i)
    ch.set.contacts[i] = ch.set.contacts[one.first_contact];
  const BindOptions options{4, 2, true, false, true};
  auto b = bind_spheres(ch.mesh, ch.set, options).value();
  EXPECT_EQ(b.frames[0], OffsetFrame::kPoints);
  EXPECT_EQ(b.frames[1], OffsetFrame::kTriangle);
  EXPECT_TRUE(validate_binding(b).ok());
  b.sphere_offsets[1] = b.sphere_offsets[0] + 2;  // sphere 0 left with two points
  b.max_points = 0;
  for (uint32_t k = 0; k < b.sphere_count(); ++k) b.max_points = std::max(b.max_points, b.point_count(k));
  const Status s = validate_binding(b);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("spheres[0]: a points frame needs 3 points"), std::string::npos) << s.message();
}

TEST(SphereBinding, VerticesAreTheSortedUnionOfTheContactTriangles) {
  const auto ch = test::bound_character(6, 10, 2);
  const auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  std::set<uint32_t> want;
  for (const SurfaceSample& s : ch.set.contacts)
    for (int j = 0; j < 3; ++j) want.insert(ch.mesh.triangles[s.triangle][j]);
  EXPECT_EQ(b.vertices, std::vector<uint32_t>(want.begin(), want.end()));
  for (uint32_t i = 0; i < b.point_count(); ++i) {
    const glm::uvec3 t = ch.mesh.triangles[ch.set.contacts[i].triangle];
    for (int j = 0; j < 3; ++j) EXPECT_EQ(b.vertices[b.point_slots[i][j]], t[j]);
    EXPECT_EQ(b.point_weights[i].y, ch.set.contacts[i].barycentric.x);
  }
  EXPECT_EQ(b.max_points, 10u);
  EXPECT_TRUE(validate_binding(b).ok());
}

TEST(SphereBinding, RejectsBadSetsNamingTheSphere) {
  auto ch = test::bound_character(4, 6, 3);
  auto bad = ch.set;
  bad.spheres[2].contact_count = 0;
  auto r = bind_spheres(ch.mesh, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("spheres[2]"), std::string::npos) << r.error().message;
  bad = ch.set;
  bad.contacts[7].triangle = uint32_t(ch.mesh.triangles.size());
  r = bind_spheres(ch.mesh, bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("spheres[1]"), std::string::npos) << r.error().message;
  auto mesh = ch.mesh;
  mesh.positions[ch.mesh.triangles[ch.set.contacts[0].triangle].x].x = NAN;
  EXPECT_FALSE(bind_spheres(mesh, ch.set).ok());
}

TEST(SphereBinding, BlobRoundTripIsBitExact) {
  const auto ch = test::bound_character(12, 15, 8);
  auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  b.frames[5] = OffsetFrame::kPoints;  // both frame kinds in one blob
  const auto bytes = serialize_binding(b);
  auto back = deserialize_binding(bytes);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(serialize_binding(back.value()), bytes);
  const SphereBinding& c = back.value();
  EXPECT_EQ(c.vertices, b.vertices);
  EXPECT_EQ(c.sphere_offsets, b.sphere_offsets);
  EXPECT_EQ(c.rules, b.rules);
  EXPECT_EQ(c.frames, b.frames);
  EXPECT_EQ(c.max_points, b.max_points);
  // Bitwise equal floats give bitwise equal refits.
  const auto x = refit_at_bind(b, ch.mesh), y = refit_at_bind(c, ch.mesh);
  EXPECT_EQ(0, std::memcmp(x.data(), y.data(), x.size() * sizeof(Sphere)));
}

TEST(SphereBinding, BlobRejectsEveryTruncationAndCorruption) {
  const auto ch = test::bound_character(3, 5, 9);
  const auto bytes = serialize_binding(bind_spheres(ch.mesh, ch.set, kEveryContact).value());
  for (size_t n = 0; n < bytes.size(); ++n)
    EXPECT_FALSE(deserialize_binding(std::span(bytes).first(n)).ok()) << "length " << n;
  auto longer = bytes;
  longer.push_back(0);
  auto r = deserialize_binding(longer);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("trailing"), std::string::npos) << r.error().message;
  for (size_t i = 0; i < bytes.size(); ++i) {
    auto flipped = bytes;
    flipped[i] ^= 0x10;
    EXPECT_FALSE(deserialize_binding(flipped).ok()) << "byte " << i;
  }
  auto version = bytes;
  version[4] = uint8_t(kBindingFormatVersion + 1);
  r = deserialize_binding(version);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("version " + std::to_string(kBindingFormatVersion + 1)), std::string::npos)
      << r.error().message;
  version[4] = 3;  // the format before the frame kinds
  r = deserialize_binding(version);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("format version 3, this build reads 4 (re-run spherig fit"), std::string::npos)
      << r.error().message;
}

TEST(SphereBinding, ValidateCatchesOutOfRangeSlots) {
  const auto ch = test::bound_character(3, 5, 9);
  auto b = bind_spheres(ch.mesh, ch.set, kEveryContact).value();
  b.point_slots[4].y = uint32_t(b.vertices.size());
  const Status s = validate_binding(b);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("points[4]"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace spherig
