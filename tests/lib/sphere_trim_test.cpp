#include "spherig/sphere_trim.h"

#include <gtest/gtest.h>

#include <array>

#include "lib/test_shapes.h"
#include "spherig/mesh_query.h"
#include "spherig/metrics.h"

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

}  // namespace
}  // namespace spherig
