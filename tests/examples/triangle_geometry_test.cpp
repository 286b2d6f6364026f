#include "examples/triangle_geometry.h"

#include <gtest/gtest.h>

namespace spherig::test {
namespace {

const Triangle kBase = {glm::vec3(0, 0, 0), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0)};

TEST(TriangleGeometry, PiercingTrianglesIntersect) {
  const Triangle t = {glm::vec3(0.25f, 0.25f, -1), glm::vec3(0.25f, 0.25f, 1), glm::vec3(2, 2, 0.5f)};
  EXPECT_TRUE(triangles_intersect(kBase, t));
  EXPECT_EQ(triangle_distance(kBase, t), 0.0);
}

TEST(TriangleGeometry, TouchingAtAPointCountsAsIntersecting) {
  const Triangle t = {glm::vec3(0.25f, 0.25f, 0), glm::vec3(0.25f, 0.5f, 1), glm::vec3(0.5f, 0.25f, 1)};
  EXPECT_TRUE(triangles_intersect(kBase, t));
}

TEST(TriangleGeometry, CoplanarOverlapAndSeparation) {
  const Triangle overlap = {glm::vec3(0.2f, 0.2f, 0), glm::vec3(2, 0.2f, 0), glm::vec3(0.2f, 2, 0)};
  const Triangle apart = {glm::vec3(2, 2, 0), glm::vec3(3, 2, 0), glm::vec3(2, 3, 0)};
  EXPECT_TRUE(triangles_intersect(kBase, overlap));
  EXPECT_FALSE(triangles_intersect(kBase, apart));
}

TEST(TriangleGeometry, ParallelTrianglesAreTheirOffsetApart) {
  const Triangle above = {glm::vec3(0, 0, 0.5f), glm::vec3(1, 0, 0.5f), glm::vec3(0, 1, 0.5f)};
  EXPECT_FALSE(triangles_intersect(kBase, above));
  EXPECT_NEAR(triangle_distance(kBase, above), 0.5, 1e-12);
}

TEST(TriangleGeometry, EdgeToEdgeDistance) {
  // Edge (1,0,0)-(0,1,0) of the base against a segment-like triangle one unit above its middle.
  const Triangle t = {glm::vec3(0.5f, 0.5f, 1), glm::vec3(1.5f, 1.5f, 1), glm::vec3(1.5f, 1.5f, 2)};
  EXPECT_NEAR(triangle_distance(kBase, t), 1.0, 1e-7);
}

}  // namespace
}  // namespace spherig::test
