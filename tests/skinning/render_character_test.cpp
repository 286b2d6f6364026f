// The renderer on a real fit (data/humanoid.glb, default fit): sphere pixels match the projected
// sphere positions (issue 7's CI check). Reference: per sphere, the first surface along the ray
// through its projected centre pixel found by brute force over the spheres and by RayCaster on
// the mesh; where that surface is the sphere, the pixel must have its region's colour.
#include "spherig/renderer.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "spherig/character_fit.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/ray_caster.h"
#include "spherig/skinning.h"

namespace spherig {
namespace {

bool has_hue(glm::u8vec3 pixel, const glm::vec3& base) {
  const glm::vec3 p(pixel);
  const float k = glm::dot(p, base) / glm::dot(base, base);
  return k > 10.0f && glm::length(p - k * base) < 3.0f;
}

class RenderCharacter : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto c = load_character(std::string(SPHERIG_DATA_DIR) + "/humanoid.glb");
    ASSERT_TRUE(c.ok()) << c.error().message;
    character_ = new Character(std::move(c).value());
    auto f = fit_character(*character_, {});
    ASSERT_TRUE(f.ok()) << f.error().message;
    fit_ = new CharacterFit(std::move(f).value());
    mesh_ = new TriangleMesh;
    mesh_->triangles = character_->bind_mesh.triangles;
    mesh_->positions.resize(character_->vertex_count());
    Pose pose = make_pose(*character_);
    sample_pose(*character_, nullptr, 0.0f, TimeWrap::kClamp, pose);
    skin_positions(*character_, pose.skinning, mesh_->positions);
  }
  static void TearDownTestSuite() {
    delete character_;
    delete fit_;
    delete mesh_;
  }

  // Checks every sphere whose centre pixel shows it first; returns how many were checked.
  static uint32_t check(View view, bool with_mesh) {
    std::vector<Sphere> spheres;
    std::vector<uint32_t> regions;
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const FittedSphere& fs : fit_->body.set.spheres) {
      spheres.push_back(fs.sphere);
      regions.push_back(fs.region);
      lo = glm::min(lo, fs.sphere.center - fs.sphere.radius);
      hi = glm::max(hi, fs.sphere.center + fs.sphere.radius);
    }
    for (const glm::vec3& p : mesh_->positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    RenderScene scene;
    if (with_mesh) scene.mesh = mesh_;
    scene.spheres = spheres;
    scene.sphere_colour = regions;
    RenderOptions options;
    options.width = options.height = 256;
    const Camera camera = frame_camera(view, lo, hi, 1.0f);
    auto image = render(scene, camera, options);
    EXPECT_TRUE(image.ok()) << image.error().message;
    if (!image.ok()) return 0;
    auto caster = RayCaster::create(*mesh_, std::vector<uint32_t>(mesh_->triangles.size(), 0u));
    EXPECT_TRUE(caster.ok());
    const float scale = 0.5f * 256.0f / camera.half_height;
    uint32_t checked = 0;
    for (size_t k = 0; k < spheres.size(); ++k) {
      const glm::vec2 q = project(camera, 256, 256, spheres[k].center);
      const uint32_t x = uint32_t(q.x), y = uint32_t(q.y);
      // The ray through that pixel's centre, in double.
      Ray ray;
      ray.origin = camera.center - camera.near_distance * camera.forward +
                   camera.right() * ((float(x) + 0.5f - 128.0f) / scale) + camera.up * ((128.0f - float(y) - 0.5f) / scale);
      ray.direction = camera.forward;
      double best = std::numeric_limits<double>::infinity(), second = best;
      size_t nearest = spheres.size();
      for (size_t j = 0; j < spheres.size(); ++j) {
        const glm::dvec3 oc = glm::dvec3(ray.origin) - glm::dvec3(spheres[j].center);
        const double b = glm::dot(oc, glm::dvec3(ray.direction));
        const double disc = b * b - (glm::dot(oc, oc) - double(spheres[j].radius) * spheres[j].radius);
        if (disc < 0) continue;
        const double t = -b - std::sqrt(disc);
        if (t < best) {
          second = best;
          best = t;
          nearest = j;
        } else {
          second = std::min(second, t);
        }
      }
      if (nearest != k || second - best < 1e-4) continue;  // hidden, or a tie at the pixel
      if (with_mesh) {
        RayHit hit;
        caster.value().cast(kAnyRegion, std::span(&ray, 1), std::span(&hit, 1));
        if (hit.hit() && double(hit.distance) < best + 1e-4) continue;  // the mesh is in front
      }
      EXPECT_TRUE(has_hue(image.value().at(x, y), palette_colour(regions[k])))
          << "sphere " << k << " at pixel " << x << "," << y;
      ++checked;
    }
    return checked;
  }

  static Character* character_;
  static CharacterFit* fit_;
  static TriangleMesh* mesh_;
};

Character* RenderCharacter::character_ = nullptr;
CharacterFit* RenderCharacter::fit_ = nullptr;
TriangleMesh* RenderCharacter::mesh_ = nullptr;

TEST_F(RenderCharacter, SpherePixelsMatchTheProjectedSpheresWithoutTheMesh) {
  EXPECT_GT(check(View::kFront, false), 40u);
  EXPECT_GT(check(View::kThreeQuarter, false), 40u);
}

TEST_F(RenderCharacter, SpherePixelsMatchTheProjectedSpheresInFrontOfTheMesh) {
  EXPECT_GT(check(View::kFront, true), 20u);
  EXPECT_GT(check(View::kSide, true), 10u);
}

}  // namespace
}  // namespace spherig
