#include "spherig/renderer.h"

#include <cmath>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

namespace spherig {
namespace {

// The square [-1, 1]² in the plane z = 0, facing +Z (the front camera).
TriangleMesh square() {
  TriangleMesh m;
  m.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

Camera front_camera() { return frame_camera(View::kFront, {-1, -1, -1}, {1, 1, 1}, 1.0f); }

RenderOptions small(uint32_t size = 128) {
  RenderOptions o;
  o.width = size;
  o.height = size;
  return o;
}

glm::u8vec3 centre_pixel(const Image& image, const Camera& camera, const glm::vec3& p) {
  const glm::vec2 q = project(camera, image.width, image.height, p);
  return image.at(uint32_t(q.x), uint32_t(q.y));
}

// True when the pixel is the base colour times one scalar (shading), within rounding.
bool has_hue(glm::u8vec3 pixel, const glm::vec3& base) {
  const glm::vec3 p(pixel);
  const float k = glm::dot(p, base) / glm::dot(base, base);
  return k > 10.0f && glm::length(p - k * base) < 3.0f;
}

glm::vec3 as_float(glm::u8vec3 c) { return glm::vec3(c) / 255.0f; }

TEST(Renderer, ImageHasTheRequestedSizeAndShowsMeshAndSphere) {
  const TriangleMesh mesh = square();
  const Sphere sphere{{0.4f, 0.3f, 0.5f}, 0.3f};
  RenderScene scene;
  scene.mesh = &mesh;
  scene.spheres = std::span(&sphere, 1);
  RenderOptions o = small();
  o.width = 160;
  o.height = 96;
  auto image = render(scene, frame_camera(View::kFront, {-1, -1, -1}, {1, 1, 1}, 160.0f / 96.0f), o);
  ASSERT_TRUE(image.ok()) << image.error().message;
  EXPECT_EQ(image.value().width, 160u);
  EXPECT_EQ(image.value().height, 96u);
  ASSERT_EQ(image.value().rgb.size(), 3u * 160 * 96);
  uint32_t mesh_pixels = 0, sphere_pixels = 0;
  for (uint32_t y = 0; y < 96; ++y)
    for (uint32_t x = 0; x < 160; ++x) {
      mesh_pixels += has_hue(image.value().at(x, y), kMeshColour);
      sphere_pixels += has_hue(image.value().at(x, y), palette_colour(0));
    }
  EXPECT_GT(mesh_pixels, 1000u);
  EXPECT_GT(sphere_pixels, 100u);
}

TEST(Renderer, SpherePixelsMatchTheProjectedSpherePositions) {
  const TriangleMesh mesh = square();
  // Five spheres in front of the square, each its own colour.
  std::vector<Sphere> spheres;
  std::vector<uint32_t> colours;
  for (uint32_t k = 0; k < 5; ++k) {
    spheres.push_back({{-0.8f + 0.4f * float(k), 0.5f - 0.25f * float(k), 0.3f}, 0.12f});
    colours.push_back(k + 1);
  }
  RenderScene scene;
  scene.mesh = &mesh;
  scene.spheres = spheres;
  scene.sphere_colour = colours;
  const Camera camera = front_camera();
  auto image = render(scene, camera, small(200));
  ASSERT_TRUE(image.ok()) << image.error().message;
  for (uint32_t k = 0; k < 5; ++k)
    EXPECT_TRUE(has_hue(centre_pixel(image.value(), camera, spheres[k].center), palette_colour(k + 1))) << "sphere " << k;
  // The mesh away from the spheres; the background outside the square (the frame has a margin).
  EXPECT_TRUE(has_hue(centre_pixel(image.value(), camera, {0.6f, -0.7f, 0.0f}), kMeshColour));
  EXPECT_EQ(as_float(image.value().at(0, 0)), as_float(glm::u8vec3(glm::round(255.0f * RenderOptions{}.background))));
  // The projection itself: the frame centre is the image centre.
  const glm::vec2 c = project(camera, 200, 200, camera.center);
  EXPECT_FLOAT_EQ(c.x, 100.0f);
  EXPECT_FLOAT_EQ(c.y, 100.0f);
}

TEST(Renderer, ViewsLookFromWhereTheySay) {
  // A point on +X is right of centre seen from +Z (front) and centred seen from +X (side).
  const Sphere s{{0.5f, 0.0f, 0.0f}, 0.1f};
  const glm::vec3 lo(-1.0f), hi(1.0f);
  const Camera front = frame_camera(View::kFront, lo, hi, 1.0f);
  const Camera side = frame_camera(View::kSide, lo, hi, 1.0f);
  EXPECT_GT(project(front, 100, 100, s.center).x, 60.0f);
  EXPECT_NEAR(project(side, 100, 100, s.center).x, 50.0f, 1e-3f);
  // Up is up in every view, including the three-quarter one seen from above.
  const Camera three = frame_camera(View::kThreeQuarter, lo, hi, 1.0f);
  EXPECT_LT(project(three, 100, 100, {0, 1, 0}).y, project(three, 100, 100, {0, -1, 0}).y);
  // An empty scene's box (lo = +inf, hi = -inf) frames the unit cube, not NaN.
  const Camera empty = frame_camera(View::kFront, glm::vec3(INFINITY), glm::vec3(-INFINITY), 1.0f);
  EXPECT_EQ(empty.center, glm::vec3(0.0f));
  EXPECT_FLOAT_EQ(empty.half_height, 1.05f);
  // Every box corner is inside the frame.
  for (int k = 0; k < 8; ++k) {
    const glm::vec2 q = project(three, 100, 100, {(k & 1) ? 1.f : -1.f, (k & 2) ? 1.f : -1.f, (k & 4) ? 1.f : -1.f});
    EXPECT_TRUE(q.x >= 0 && q.x <= 100 && q.y >= 0 && q.y <= 100) << k;
  }
}

TEST(Renderer, TranslucentMeshShowsTheSphereBehindIt) {
  const TriangleMesh mesh = square();
  const Sphere sphere{{0.0f, 0.0f, -0.5f}, 0.3f};  // behind the square
  RenderScene scene;
  scene.mesh = &mesh;
  scene.spheres = std::span(&sphere, 1);
  const Camera camera = front_camera();
  auto opaque = render(scene, camera, small());
  RenderOptions o = small();
  o.translucent_mesh = true;
  auto translucent = render(scene, camera, o);
  ASSERT_TRUE(opaque.ok() && translucent.ok());
  const glm::u8vec3 hidden = centre_pixel(opaque.value(), camera, sphere.center);
  EXPECT_TRUE(has_hue(hidden, kMeshColour));
  // Both surfaces face the camera at that pixel (one shading factor): the pixel has the hue of
  // opacity·mesh + (1 - opacity)·sphere.
  const glm::vec3 blend = o.mesh_opacity * kMeshColour + (1.0f - o.mesh_opacity) * palette_colour(0);
  EXPECT_TRUE(has_hue(centre_pixel(translucent.value(), camera, sphere.center), blend));
  EXPECT_FALSE(has_hue(centre_pixel(translucent.value(), camera, sphere.center), kMeshColour));
}

TEST(Renderer, ContactingSpheresAreHighlighted) {
  const Sphere spheres[2] = {{{-0.5f, 0, 0}, 0.3f}, {{0.5f, 0, 0}, 0.3f}};
  const uint8_t contact[2] = {0, 1};
  RenderScene scene;
  scene.spheres = spheres;
  scene.sphere_contact = contact;
  const Camera camera = front_camera();
  auto image = render(scene, camera, small());
  ASSERT_TRUE(image.ok());
  EXPECT_TRUE(has_hue(centre_pixel(image.value(), camera, spheres[0].center), palette_colour(0)));
  EXPECT_TRUE(has_hue(centre_pixel(image.value(), camera, spheres[1].center), kContactColour));
}

TEST(Renderer, PointsAreRedDotsUnlessBehindAnOpaqueSurface) {
  const TriangleMesh mesh = square();
  const Sphere sphere{{0.5f, 0.5f, 0.4f}, 0.2f};
  const glm::vec3 points[2] = {{-0.5f, -0.5f, 0.0f}, {0.5f, 0.5f, 0.0f}};  // on the square; the 2nd under the sphere
  RenderScene scene;
  scene.mesh = &mesh;
  scene.spheres = std::span(&sphere, 1);
  scene.points = points;
  const Camera camera = front_camera();
  auto image = render(scene, camera, small());
  ASSERT_TRUE(image.ok());
  const glm::u8vec3 red(glm::round(255.0f * kPointColour));
  EXPECT_EQ(centre_pixel(image.value(), camera, points[0]), red);
  EXPECT_TRUE(has_hue(centre_pixel(image.value(), camera, points[1]), palette_colour(0)));
}

TEST(Renderer, SameInputSameBytesAndJitterFollowsTheSeed) {
  const TriangleMesh mesh = square();
  const Sphere sphere{{0.2f, 0.1f, 0.3f}, 0.4f};
  RenderScene scene;
  scene.mesh = &mesh;
  scene.spheres = std::span(&sphere, 1);
  RenderOptions o = small(64);
  o.samples_per_pixel = 4;
  const Camera camera = front_camera();
  auto a = render(scene, camera, o);
  auto b = render(scene, camera, o);
  o.seed = 2;
  auto c = render(scene, camera, o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_EQ(a.value().rgb, b.value().rgb);
  EXPECT_NE(a.value().rgb, c.value().rgb);  // edges are sampled elsewhere
}

TEST(Renderer, BadArgumentsAreErrorsNamingTheProblem) {
  const Sphere sphere{{0, 0, 0}, 0.5f};
  const Sphere nan_sphere{{NAN, 0, 0}, 0.5f};
  const uint32_t two_colours[2] = {0, 1};
  RenderScene scene;
  scene.spheres = std::span(&sphere, 1);
  const Camera camera = front_camera();
  RenderOptions o = small();
  o.width = 0;
  auto r = render(scene, camera, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("image size"), std::string::npos);
  o = small();
  o.samples_per_pixel = 0;
  EXPECT_FALSE(render(scene, camera, o).ok());
  RenderScene wrong = scene;
  wrong.sphere_colour = two_colours;
  r = render(wrong, camera, small());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("2 sphere colours for 1 spheres"), std::string::npos);
  RenderScene bad = scene;
  bad.spheres = std::span(&nan_sphere, 1);
  r = render(bad, camera, small());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("spheres[0]"), std::string::npos);
  Camera skew = camera;
  skew.up = glm::vec3(0, 0, 1);
  EXPECT_FALSE(render(scene, skew, small()).ok());
  TriangleMesh broken = square();
  broken.triangles[1].z = 9;
  RenderScene with_broken = scene;
  with_broken.mesh = &broken;
  EXPECT_FALSE(render(with_broken, camera, small()).ok());
}

}  // namespace
}  // namespace spherig
