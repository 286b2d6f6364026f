// Orthographic ray tracer for issue 7 "Pictures without a GPU". Per image row: the spheres whose
// projection covers the row (CSR bins built once), the row's rays cast through RayCaster in
// 16-ray packets, then each sample shaded; dots are drawn last against a depth buffer of the
// opaque surfaces at the pixel centres (or the first sample when jittered).
#include "spherig/renderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/trigonometric.hpp>

#include "spherig/random.h"
#include "spherig/ray_caster.h"

namespace spherig {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Area-weighted vertex normals (zero for vertices of degenerate triangles only).
std::vector<glm::vec3> vertex_normals(const TriangleMesh& mesh) {
  std::vector<glm::vec3> n(mesh.positions.size(), glm::vec3(0.0f));
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::vec3 a = mesh.positions[t.x], b = mesh.positions[t.y], c = mesh.positions[t.z];
    const glm::vec3 face = glm::cross(b - a, c - a);
    n[t.x] += face;
    n[t.y] += face;
    n[t.z] += face;
  }
  for (glm::vec3& v : n) {
    const float len = glm::length(v);
    if (len > 0.0f) v /= len;
  }
  return n;
}

float shade(const glm::vec3& normal, const glm::vec3& ray_direction, const glm::vec3& light) {
  // Two-sided: the normal turned towards the viewer.
  const glm::vec3 n = glm::dot(normal, ray_direction) > 0.0f ? -normal : normal;
  return kAmbient + kDiffuse * std::max(0.0f, glm::dot(n, light));
}

}  // namespace

glm::vec3 Camera::right() const { return glm::cross(forward, up); }

glm::vec3 palette_colour(uint32_t i) {
  // Tableau-like, distinct on white, without red or magenta (kept for points and contacts).
  static constexpr glm::vec3 kPalette[12] = {
      {0.12f, 0.47f, 0.71f}, {1.00f, 0.50f, 0.05f}, {0.17f, 0.63f, 0.17f}, {0.58f, 0.40f, 0.74f},
      {0.55f, 0.34f, 0.29f}, {0.09f, 0.75f, 0.81f}, {0.74f, 0.74f, 0.13f}, {0.40f, 0.40f, 0.40f},
      {0.68f, 0.78f, 0.91f}, {1.00f, 0.73f, 0.47f}, {0.60f, 0.87f, 0.54f}, {0.77f, 0.69f, 0.84f}};
  return kPalette[i % 12];
}

Camera frame_camera(View view, const glm::vec3& lo, const glm::vec3& hi, float aspect, float yaw_degrees) {
  float yaw = 0.0f, pitch = 0.0f;  // camera position angles about +Y from +Z, above the horizon
  switch (view) {
    case View::kFront: break;
    case View::kSide: yaw = 90.0f; break;
    case View::kThreeQuarter: yaw = 45.0f; pitch = 20.0f; break;
  }
  const float a = glm::radians(yaw + yaw_degrees), e = glm::radians(pitch);
  const glm::vec3 to_camera(std::sin(a) * std::cos(e), std::sin(e), std::cos(a) * std::cos(e));
  Camera c;
  if (!finite(lo) || !finite(hi) || !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z)) {
    return frame_camera(view, glm::vec3(-1.0f), glm::vec3(1.0f), aspect, yaw_degrees);
  }
  c.forward = -to_camera;
  c.up = glm::normalize(glm::vec3(0.0f, 1.0f, 0.0f) - to_camera * to_camera.y);
  const glm::vec3 right = c.right();
  c.center = 0.5f * (lo + hi);
  float half_w = 0.0f, half_h = 0.0f, depth = 0.0f;
  for (int k = 0; k < 8; ++k) {
    const glm::vec3 corner((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
    const glm::vec3 d = corner - c.center;
    half_w = std::max(half_w, std::abs(glm::dot(d, right)));
    half_h = std::max(half_h, std::abs(glm::dot(d, c.up)));
    depth = std::max(depth, std::abs(glm::dot(d, c.forward)));
  }
  if (!(aspect > 0.0f) || !std::isfinite(aspect)) aspect = 1.0f;
  c.half_height = 1.05f * std::max(half_h, half_w / aspect);
  if (!(c.half_height > 0.0f) || !std::isfinite(c.half_height)) c.half_height = 1.0f;
  c.near_distance = 2.0f * depth + c.half_height;
  return c;
}

glm::vec2 project(const Camera& camera, uint32_t width, uint32_t height, const glm::vec3& p) {
  const float scale = 0.5f * float(height) / camera.half_height;  // pixels per model unit
  const glm::vec3 d = p - camera.center;
  return {0.5f * float(width) + glm::dot(d, camera.right()) * scale, 0.5f * float(height) - glm::dot(d, camera.up) * scale};
}

Result<Image> render(const RenderScene& scene, const Camera& camera, const RenderOptions& o) {
  if (o.width < 1 || o.width > 16384 || o.height < 1 || o.height > 16384)
    return Error{"render: image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                 " outside 1..16384"};
  if (o.samples_per_pixel < 1 || o.samples_per_pixel > 1024)
    return Error{"render: samples per pixel " + std::to_string(o.samples_per_pixel) + " outside 1..1024"};
  if (!(o.mesh_opacity >= 0.0f && o.mesh_opacity <= 1.0f)) return Error{"render: mesh opacity outside [0, 1]"};
  if (!(o.point_radius >= 0.0f) || !std::isfinite(o.point_radius)) return Error{"render: negative point radius"};
  if (!finite(o.background)) return Error{"render: non-finite background"};
  if (!finite(camera.center) || !finite(camera.forward) || !finite(camera.up) ||
      std::abs(glm::length(camera.forward) - 1.0f) > 1e-4f || std::abs(glm::length(camera.up) - 1.0f) > 1e-4f ||
      std::abs(glm::dot(camera.forward, camera.up)) > 1e-4f)
    return Error{"render: camera axes must be finite, unit and orthogonal"};
  if (!(camera.half_height > 0.0f) || !std::isfinite(camera.half_height) || !(camera.near_distance >= 0.0f) ||
      !std::isfinite(camera.near_distance))
    return Error{"render: camera half height must be > 0 and near distance >= 0, both finite"};
  const size_t n = scene.spheres.size();
  if (!scene.sphere_colour.empty() && scene.sphere_colour.size() != n)
    return Error{"render: " + std::to_string(scene.sphere_colour.size()) + " sphere colours for " + std::to_string(n) +
                 " spheres"};
  if (!scene.sphere_contact.empty() && scene.sphere_contact.size() != n)
    return Error{"render: " + std::to_string(scene.sphere_contact.size()) + " contact flags for " +
                 std::to_string(n) + " spheres"};
  for (size_t k = 0; k < n; ++k)
    if (!finite(scene.spheres[k].center) || !(scene.spheres[k].radius >= 0.0f) || !std::isfinite(scene.spheres[k].radius))
      return Error{"render: spheres[" + std::to_string(k) + "]: non-finite or negative"};
  for (size_t i = 0; i < scene.points.size(); ++i)
    if (!finite(scene.points[i])) return Error{"render: points[" + std::to_string(i) + "]: non-finite"};

  const bool has_mesh = scene.mesh != nullptr && !scene.mesh->triangles.empty();
  std::vector<glm::vec3> normals;
  std::vector<RayCaster> caster;  // zero or one (RayCaster has no empty state)
  if (has_mesh) {
    const std::vector<uint32_t> labels(scene.mesh->triangles.size(), 0u);
    auto made = RayCaster::create(*scene.mesh, labels);
    if (!made) return Error{"render: " + made.error().message};
    caster.push_back(std::move(made).value());
    normals = vertex_normals(*scene.mesh);
  }

  const uint32_t W = o.width, H = o.height, spp = o.samples_per_pixel;
  const float scale = 0.5f * float(H) / camera.half_height;  // pixels per model unit
  const glm::vec3 right = camera.right();
  const glm::vec3 light = glm::normalize(-0.8f * camera.forward + 0.5f * camera.up - 0.35f * right);
  const glm::vec3 plane_origin = camera.center - camera.near_distance * camera.forward;

  // Row bins: sphere k is listed on every row its projected disc [cy - r, cy + r] touches.
  std::vector<glm::vec3> projected(n);  // x, y in pixels, radius in pixels
  std::vector<uint32_t> row_begin(size_t(H) + 1, 0), row_spheres;
  auto row_range = [&](size_t k, int64_t& first, int64_t& last) {
    first = std::max<int64_t>(0, int64_t(std::floor(projected[k].y - projected[k].z)));
    last = std::min<int64_t>(int64_t(H) - 1, int64_t(std::floor(projected[k].y + projected[k].z)));
  };
  for (size_t k = 0; k < n; ++k) {
    const glm::vec2 p = project(camera, W, H, scene.spheres[k].center);
    projected[k] = glm::vec3(p, scene.spheres[k].radius * scale + 1.0f);  // +1: rounding slack
    int64_t first, last;
    row_range(k, first, last);
    for (int64_t y = first; y <= last; ++y) ++row_begin[size_t(y) + 1];
  }
  for (uint32_t y = 0; y < H; ++y) row_begin[y + 1] += row_begin[y];
  row_spheres.resize(row_begin[H]);
  {
    std::vector<uint32_t> fill(row_begin.begin(), row_begin.end() - 1);
    for (size_t k = 0; k < n; ++k) {
      int64_t first, last;
      row_range(k, first, last);
      for (int64_t y = first; y <= last; ++y) row_spheres[fill[size_t(y)]++] = uint32_t(k);
    }
  }

  std::vector<float> accum(3 * size_t(W) * H, 0.0f);
  std::vector<float> depth(size_t(W) * H, kInf);  // opaque surfaces, distance from the ray plane
  std::vector<Ray> rays(W);
  std::vector<RayHit> hits(W);
  std::vector<glm::vec2> offsets(W);
  Random random(o.seed);
  const float alpha = o.translucent_mesh ? o.mesh_opacity : 1.0f;

  for (uint32_t y = 0; y < H; ++y) {
    const std::span<const uint32_t> row(row_spheres.data() + row_begin[y], row_begin[y + 1] - row_begin[y]);
    for (uint32_t s = 0; s < spp; ++s) {
      for (uint32_t x = 0; x < W; ++x) {
        offsets[x] = spp == 1 ? glm::vec2(0.5f) : glm::vec2(float(random.uniform()), float(random.uniform()));
        const float px = float(x) + offsets[x].x, py = float(y) + offsets[x].y;
        rays[x].origin = plane_origin + right * ((px - 0.5f * float(W)) / scale) + camera.up * ((0.5f * float(H) - py) / scale);
        rays[x].direction = camera.forward;
        rays[x].max_distance = kInf;
      }
      if (has_mesh) caster[0].cast(kAnyRegion, rays, hits);
      for (uint32_t x = 0; x < W; ++x) {
        const Ray& ray = rays[x];
        const float px = float(x) + offsets[x].x, py = float(y) + offsets[x].y;
        // Nearest sphere (direction is unit: t is a distance).
        float t_sphere = kInf;
        uint32_t nearest = 0;
        for (uint32_t k : row) {
          const glm::vec3& q = projected[k];
          if (std::abs(px - q.x) > q.z || std::abs(py - q.y) > q.z) continue;
          const Sphere& sp = scene.spheres[k];
          const glm::vec3 oc = ray.origin - sp.center;
          const float b = glm::dot(oc, ray.direction);
          const float disc = b * b - (glm::dot(oc, oc) - sp.radius * sp.radius);
          if (disc < 0.0f) continue;
          const float t = -b - std::sqrt(disc);
          if (t > 0.0f && t < t_sphere) {
            t_sphere = t;
            nearest = k;
          }
        }
        glm::vec3 sphere_rgb = o.background;
        if (t_sphere < kInf) {
          const Sphere& sp = scene.spheres[nearest];
          const glm::vec3 normal = sp.radius > 0.0f ? (ray.origin + t_sphere * ray.direction - sp.center) / sp.radius
                                                    : -ray.direction;
          const bool contact = !scene.sphere_contact.empty() && scene.sphere_contact[nearest] != 0;
          const glm::vec3 base =
              contact ? kContactColour : palette_colour(scene.sphere_colour.empty() ? 0u : scene.sphere_colour[nearest]);
          sphere_rgb = base * shade(normal, ray.direction, light);
        }
        const RayHit& hit = hits[x];
        const float t_mesh = has_mesh && hit.hit() ? hit.distance : kInf;
        glm::vec3 rgb = sphere_rgb;
        if (t_mesh < t_sphere) {
          const glm::uvec3 tri = scene.mesh->triangles[hit.triangle];
          const glm::vec3 nv = (1.0f - hit.u - hit.v) * normals[tri.x] + hit.u * normals[tri.y] + hit.v * normals[tri.z];
          glm::vec3 normal = glm::length(nv) > 0.0f ? glm::normalize(nv) : -ray.direction;
          const glm::vec3 mesh_rgb = kMeshColour * shade(normal, ray.direction, light);
          rgb = alpha * mesh_rgb + (1.0f - alpha) * sphere_rgb;
        }
        float* a = &accum[3 * (size_t(y) * W + x)];
        a[0] += rgb.r;
        a[1] += rgb.g;
        a[2] += rgb.b;
        if (s == 0) depth[size_t(y) * W + x] = std::min(t_sphere, o.translucent_mesh ? kInf : t_mesh);
      }
    }
  }

  Image image;
  image.width = W;
  image.height = H;
  image.rgb.resize(accum.size());
  const float inv = 1.0f / float(spp);
  for (size_t i = 0; i < accum.size(); ++i)
    image.rgb[i] = uint8_t(std::lround(255.0f * std::clamp(accum[i] * inv, 0.0f, 1.0f)));

  // Dots: a disc per point, drawn where the point is not behind an opaque surface (tolerance:
  // 1 % of the frame height, so dots on a slanted surface are not cut by their own surface).
  const float radius = o.point_radius > 0.0f ? o.point_radius : std::max(1.5f, float(W) / 400.0f);
  const float tolerance = 0.02f * camera.half_height;
  const glm::u8vec3 dot(uint8_t(std::lround(255.0f * kPointColour.r)), uint8_t(std::lround(255.0f * kPointColour.g)),
                        uint8_t(std::lround(255.0f * kPointColour.b)));
  for (const glm::vec3& p : scene.points) {
    const glm::vec2 q = project(camera, W, H, p);
    const float d = glm::dot(p - plane_origin, camera.forward);
    const int64_t x0 = std::max<int64_t>(0, int64_t(std::floor(q.x - radius)));
    const int64_t x1 = std::min<int64_t>(int64_t(W) - 1, int64_t(std::floor(q.x + radius)));
    const int64_t y0 = std::max<int64_t>(0, int64_t(std::floor(q.y - radius)));
    const int64_t y1 = std::min<int64_t>(int64_t(H) - 1, int64_t(std::floor(q.y + radius)));
    for (int64_t py = y0; py <= y1; ++py)
      for (int64_t px = x0; px <= x1; ++px) {
        const float dx = float(px) + 0.5f - q.x, dy = float(py) + 0.5f - q.y;
        if (dx * dx + dy * dy > radius * radius) continue;
        const size_t i = size_t(py) * W + size_t(px);
        if (d > depth[i] + tolerance) continue;
        image.rgb[3 * i] = dot.r;
        image.rgb[3 * i + 1] = dot.g;
        image.rgb[3 * i + 2] = dot.b;
      }
  }
  return image;
}

}  // namespace spherig
