// Renderer: deterministic CPU ray-traced pictures of a mesh and its spheres, no GPU (issue 7,
// "Pictures without a GPU"). Orthographic camera; the mesh through RayCaster (Embree), the
// spheres intersected analytically; Lambert plus ambient shading with a light fixed to the
// camera. Spheres are coloured by region from a fixed palette, contacting spheres in one
// highlight colour; optional translucent mesh (spheres inside show through its first surface);
// points (e.g. the uncovered surface samples of METRICS.md, the paper's Figure 23 view) drawn
// as red dots, hidden behind opaque surfaces. Single-threaded; same input, same pixels.
#pragma once

#include <cstdint>
#include <span>

#include <glm/vec3.hpp>
#include <glm/vec2.hpp>

#include "spherig/image.h"
#include "spherig/mesh.h"
#include "spherig/result.h"
#include "spherig/sphere.h"

namespace spherig {

// Orthographic camera: rays run along `forward` through a plane spanned by right() and `up`.
struct Camera {
  glm::vec3 center{0.0f};                 // model point at the image centre
  glm::vec3 forward{0.0f, 0.0f, -1.0f};   // unit viewing direction
  glm::vec3 up{0.0f, 1.0f, 0.0f};         // unit, orthogonal to forward: the image's up
  float half_height = 1.0f;               // model units from the centre to the top edge, > 0
  float near_distance = 10.0f;            // rays start this far before `center`: keep the scene
                                          // within it (anything nearer is clipped)
  glm::vec3 right() const;                // forward × up
};

// Standard views of a Y-up character facing +Z (glTF): front (from +Z), side (from +X),
// three-quarter (from 45° to the front-right, 20° above).
enum class View : uint8_t { kFront, kSide, kThreeQuarter };

// A camera looking at the box [lo, hi] from `view`, turned by `yaw_degrees` more about the
// vertical axis (turntables), framing the whole box with a 5 % margin in an image of
// aspect = width / height. A flat or point box gets a unit half height; a box that is not
// finite or has lo > hi somewhere (e.g. an empty scene's) frames [-1, 1]³ instead.
Camera frame_camera(View view, const glm::vec3& lo, const glm::vec3& hi, float aspect, float yaw_degrees = 0.0f);

// Continuous pixel coordinates of `p` (x right, y down; pixel (i, j) covers [i, i+1) × [j, j+1),
// so its centre is (i + 0.5, j + 0.5)) in a width × height image.
glm::vec2 project(const Camera& camera, uint32_t width, uint32_t height, const glm::vec3& p);

// What to draw. Spans are borrowed for the call only.
struct RenderScene {
  const TriangleMesh* mesh = nullptr;           // nullptr or no triangles: spheres only
  std::span<const Sphere> spheres;
  std::span<const uint32_t> sphere_colour;      // palette index per sphere (e.g. its region);
                                                // empty: all index 0
  std::span<const uint8_t> sphere_contact;      // nonzero: highlighted; empty: none
  std::span<const glm::vec3> points;            // red dots (e.g. uncovered samples)
};

struct RenderOptions {
  uint32_t width = 1024;               // pixels, 1..16384
  uint32_t height = 1024;
  uint32_t samples_per_pixel = 1;      // 1: the pixel centre; more: jittered, averaged (1..1024)
  uint64_t seed = 1;                   // jitter (spherig::Random), used when samples_per_pixel > 1
  bool translucent_mesh = false;       // mesh blended over what lies behind its first surface
  float mesh_opacity = 0.35f;          // translucent only, in [0, 1]
  float point_radius = 0.0f;           // dot radius in pixels; 0: max(1.5, width / 400)
  glm::vec3 background{0.96f, 0.96f, 0.96f};  // linear RGB in [0, 1]
};

// Colours (linear RGB in [0, 1], written to the image as round(255·c)).
inline constexpr glm::vec3 kMeshColour{0.80f, 0.78f, 0.74f};
inline constexpr glm::vec3 kContactColour{1.00f, 0.05f, 0.75f};  // magenta
inline constexpr glm::vec3 kPointColour{0.90f, 0.00f, 0.00f};    // red
// The palette colour of index i (12 colours, repeating), none red or magenta.
glm::vec3 palette_colour(uint32_t i);

// Shading: a lit surface gets base·(kAmbient + kDiffuse·max(0, n·l)), a scalar times its base
// colour (l: fixed in the camera frame, from the upper left behind the camera).
inline constexpr float kAmbient = 0.30f;
inline constexpr float kDiffuse = 0.70f;

// Renders `scene` seen by `camera`. Errors: sizes or samples out of range, span sizes that do
// not match the sphere count, a non-finite or negative sphere, a non-finite point, a bad
// camera (non-unit or non-orthogonal axes, half_height <= 0), an opacity outside [0, 1], and
// RayCaster failures (non-finite vertex, index out of range). Cost: the mesh's BVH build, then
// one ray per sample; spheres are tested only on the image rows their projection covers.
// Allocates the image and its scratch: a tool for pictures, not for the per-frame runtime.
Result<Image> render(const RenderScene& scene, const Camera& camera, const RenderOptions& options);

}  // namespace spherig
