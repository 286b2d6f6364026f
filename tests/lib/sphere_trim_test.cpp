#include "spherig/sphere_trim.h"

#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "lib/test_shapes.h"
#include "spherig/mesh_query.h"
#include "spherig/body_fit.h"
#include "spherig/metrics.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_refit.h"

namespace spherig {
namespace {

// Largest distance to the surface of the sphere's Fibonacci probes outside the mesh.
float overhang(const MeshQuery& q, const Sphere& s) {
  std::array<glm::vec3, 256> probes;
  fibonacci_points(probes);
  float worst = 0.0f;
  for (const glm::vec3& u : probes) {
    const glm::vec3 p = s.center + u * s.radius;
    if (!q.inside(p)) worst = std::max(worst, q.distance(p));
  }
  return worst;
}

// A 4 × 1 × 1 box along x, and a sphere at its +x end that sticks out 0.6 past the end and
// 0.2 past the sides.
struct Fixture {
  TriangleMesh box = test::box({0, 0, 0}, {4, 1, 1});
  MeshQuery query = MeshQuery::build(box).value();
  SphereSet set;
  Fixture() {
    FittedSphere fs;
    fs.sphere = {{3.9f, 0.5f, 0.5f}, 0.7f};
    fs.level = 3;
    fs.contact_count = 2;
    // Defining points: (3.5, 0, 0.4) on the y = 0 face, (4, 0.5, 0.25) on the end face.
    set.contacts = {{4, {0.475f, 0.4f}}, {10, {0.25f, 0.25f}}};
    set.spheres.push_back(fs);
  }
};

TEST(SphereTrim, OverhangEndsWithinTheLimitAndTheFarSideHolds) {
  Fixture f;
  const Sphere before = f.set.spheres[0].sphere;
  ASSERT_GT(overhang(f.query, before), 0.55f);
  const TrimStats stats = trim_overhang(f.box, f.query, 0.1f, f.set);
  EXPECT_EQ(stats.trimmed, 1u);
  ASSERT_EQ(f.set.spheres.size(), 1u);
  const Sphere& after = f.set.spheres[0].sphere;
  EXPECT_LE(overhang(f.query, after), 0.1f + 0.02f);
  EXPECT_LT(after.radius, before.radius);
  // The side facing -x (inside the box) stays where it was.
  EXPECT_NEAR(after.center.x - after.radius, before.center.x - before.radius, 0.02f);
}

TEST(SphereTrim, DefiningPointsLeftOutsideAreDropped) {
  Fixture f;
  trim_overhang(f.box, f.query, 0.1f, f.set);
  ASSERT_EQ(f.set.spheres.size(), 1u);
  EXPECT_EQ(f.set.spheres[0].contact_count, 1u);  // the side point is left outside
  for (size_t s = 0; s < f.set.spheres.size(); ++s)
    for (const SurfaceSample& c : f.set.contacts_of(s)) {
      const glm::uvec3 t = f.box.triangles[c.triangle];
      const glm::vec3 p = (1.0f - c.barycentric.x - c.barycentric.y) * f.box.positions[t.x] +
                          c.barycentric.x * f.box.positions[t.y] + c.barycentric.y * f.box.positions[t.z];
      EXPECT_TRUE(contains(f.set.spheres[s].sphere, p));
    }
}

TEST(SphereTrim, SpheresWithinTheLimitAndGapSpheresAreUntouched) {
  Fixture f;
  f.set.spheres[0].level = kGapLevel;
  FittedSphere inside;
  inside.sphere = {{2, 0.5f, 0.5f}, 0.5f};
  inside.first_contact = 0;
  inside.contact_count = 1;
  f.set.spheres.push_back(inside);
  const SphereSet before = f.set;
  const TrimStats stats = trim_overhang(f.box, f.query, 0.1f, f.set);
  EXPECT_EQ(stats.trimmed, 0u);
  ASSERT_EQ(f.set.spheres.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(f.set.spheres[i].sphere.center, before.spheres[i].sphere.center);
    EXPECT_EQ(f.set.spheres[i].sphere.radius, before.spheres[i].sphere.radius);
  }
}

TEST(SphereTrim, SphereLeftWithoutDefiningPointsIsRemoved) {
  Fixture f;
  f.set.spheres[0].sphere = {{4.6f, 0.5f, 0.5f}, 0.7f};  // mostly outside, points near x = 3.5
  const TrimStats stats = trim_overhang(f.box, f.query, 0.05f, f.set);
  EXPECT_EQ(stats.dropped, 1u);
  EXPECT_TRUE(f.set.spheres.empty());
  EXPECT_TRUE(f.set.contacts.empty());
}

// The level spheres of a capsule along x (the body fit without gap pass or trimming) and a posed
// copy squashed to 0.8 of its radius along z on the x > 0 half: rings there shrink under them.
struct PosedCapsule {
  TriangleMesh rest = test::capsule(0.1f, 0.5f, 48, 12);
  TriangleMesh posed = rest;
  SphereSet set;
  PosedCapsule() {
    for (glm::vec3& p : posed.positions)
      if (p.x > 0.0f) p.z *= 0.8f;
    BodyFitOptions o;
    o.gap_fill = false;
    o.max_overhang = 0.0f;
    std::vector<uint32_t> labels(rest.triangles.size(), 0), all(rest.triangles.size());
    for (uint32_t t = 0; t < all.size(); ++t) all[t] = t;
    RegionFitSpec spec;
    spec.axis = principal_axis(rest, all, {-10, 0, 0});
    set = fit_body(rest, labels, std::vector<RegionFitSpec>{spec}, o).value().set;
  }
  // r' - distance(c') (r' + distance outside) of every sphere refitted as the runtime does on `mesh`.
  std::vector<float> bounds(const SphereSet& s, const TriangleMesh& mesh) const {
    const SphereBinding b = bind_spheres(rest, s).value();
    std::vector<glm::vec3> skinned(b.vertices.size());
    for (size_t j = 0; j < b.vertices.size(); ++j) skinned[j] = mesh.positions[b.vertices[j]];
    RefitBuffers buffers(b);
    std::vector<Sphere> out(b.sphere_count());
    EXPECT_TRUE(refit_spheres(b, skinned, buffers.state(), out).ok());
    const MeshQuery q = MeshQuery::build(mesh).value();
    std::vector<float> r;
    for (const Sphere& m : out)
      r.push_back(q.inside(m.center) ? m.radius - q.distance(m.center) : m.radius + q.distance(m.center));
    return r;
  }
};

TEST(SpherePosedTrim, OnTheRestMeshWithinTheLimitNothingChanges) {
  PosedCapsule c;
  ASSERT_FALSE(c.set.spheres.empty());
  const SphereSet before = c.set;
  std::vector<MeshQuery> same;
  same.push_back(MeshQuery::build(c.rest).value());
  const std::vector<float> rest = c.bounds(c.set, c.rest);
  auto stats = trim_posed_overhang(c.rest, same, *std::max_element(rest.begin(), rest.end()), 4, c.set);
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  EXPECT_EQ(stats.value().trimmed, 0u);
  EXPECT_EQ(stats.value().dropped, 0u);
  ASSERT_EQ(c.set.spheres.size(), before.spheres.size());
  EXPECT_EQ(std::memcmp(c.set.spheres.data(), before.spheres.data(), before.spheres.size() * sizeof(FittedSphere)), 0);
}

// Spheres over the squashed half stick out of it once refitted; after the posed trim every sphere
// left is within the limit there (measured through a fresh binding and refit), and those that
// were within it are untouched.
TEST(SpherePosedTrim, SpheresThatWouldStickOutOfAPoseShrinkOrGo) {
  PosedCapsule c;
  const std::vector<float> before = c.bounds(c.set, c.posed);
  constexpr float kLimit = 0.01f;
  ASSERT_GT(*std::max_element(before.begin(), before.end()), kLimit);
  std::vector<Sphere> untouched;
  for (size_t k = 0; k < before.size(); ++k)
    if (before[k] <= kLimit) untouched.push_back(c.set.spheres[k].sphere);
  ASSERT_FALSE(untouched.empty());
  std::vector<MeshQuery> posed;
  posed.push_back(MeshQuery::build(c.posed).value());
  const size_t count = c.set.spheres.size();
  auto stats = trim_posed_overhang(c.rest, posed, kLimit, 8, c.set);
  ASSERT_TRUE(stats.ok()) << stats.error().message;
  EXPECT_GT(stats.value().trimmed + stats.value().dropped, 0u);
  EXPECT_EQ(c.set.spheres.size() + stats.value().dropped, count);
  for (float b : c.bounds(c.set, c.posed)) EXPECT_LE(b, kLimit + 1e-5f);
  for (const Sphere& s : untouched) {
    bool found = false;
    for (const FittedSphere& fs : c.set.spheres) found = found || std::memcmp(&fs.sphere, &s, sizeof(Sphere)) == 0;
    EXPECT_TRUE(found);
  }
}

}  // namespace
}  // namespace spherig
