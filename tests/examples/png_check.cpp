// png_check FILE WIDTH HEIGHT [--cameras FILE.json]: exit 0 when FILE decodes (stb_image) to a
// WIDTH × HEIGHT RGB picture that is not empty: at least 1 % of its pixels differ from the
// top-left (background) pixel and at least 0.2 % are strongly coloured (channel spread > 80:
// spheres, not the grey mesh). Prints one line saying what it found. Used by the ctest runs of
// `spherig render`.
//
// --cameras (written by `spherig render --cameras`): per frame, every sphere's centre is
// projected with that frame's orthographic camera (computed here, not by the renderer) into
// its tile, and the sphere in front along the ray through that pixel is found by brute force
// over the frame's spheres. The pixel must then be what the renderer can draw there: a shade
// of that sphere's colour, the mesh's shade in front of it (opaque mesh), or the blend of the
// two (translucent mesh: the sphere always shows), i.e. pixel ≈ a·mesh + b·colour with a, b in
// [0, 1], and never the background.
// Skipped: centres outside the tile, ties between spheres, red dots, and (several samples
// per pixel) pixels whose corners see another sphere. At least half the spheres of each frame
// (a quarter with several samples per pixel) must be checked, and on an opaque mesh at least 5 % must show their colour.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>

namespace {

struct V {
  double x = 0, y = 0, z = 0;
};
V operator-(V a, V b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V operator+(V a, V b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V operator*(double k, V a) { return {k * a.x, k * a.y, k * a.z}; }
double dot(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V cross(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V vec(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

struct Sphere {
  V centre, colour;
  double radius = 0;
};

// Pixel ≈ a·m + b·c with a, b >= 0 (non-negative least squares in two unknowns); the residual.
double cone_fit(V p, V m, V c, double& a, double& b) {
  const double mm = dot(m, m), cc = dot(c, c), mc = dot(m, c), pm = dot(p, m), pc = dot(p, c);
  const double det = mm * cc - mc * mc;
  a = det > 1e-9 ? (pm * cc - pc * mc) / det : -1;
  b = det > 1e-9 ? (pc * mm - pm * mc) / det : -1;
  if (a < 0 || b < 0) {
    const double b_only = std::max(0.0, pc / cc), a_only = std::max(0.0, pm / mm);
    const V rb = p - b_only * c, ra = p - a_only * m;
    if (dot(rb, rb) <= dot(ra, ra)) a = 0, b = b_only;
    else a = a_only, b = 0;
  }
  const V r = p - (a * m + b * c);
  return std::sqrt(dot(r, r));
}

// Checks the spheres of every frame of `cameras` against the picture; prints failures.
bool check_cameras(const char* path, const unsigned char* image, int width, int height) {
  nlohmann::json doc;
  try {
    std::ifstream in(path);
    doc = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "png_check: %s: %s\n", path, e.what());
    return false;
  }
  const double size = doc.at("size").get<double>();
  const bool translucent = doc.at("translucent").get<bool>();
  const bool jittered = doc.at("samples_per_pixel").get<int>() > 1;
  const V mesh = vec(doc.at("mesh_rgb")), dot_rgb = vec(doc.at("point_rgb"));
  bool ok = true;
  size_t frame_index = 0;
  for (const nlohmann::json& f : doc.at("frames")) {
    const int x0 = f.at("x").get<int>(), y0 = f.at("y").get<int>();
    const nlohmann::json& cam = f.at("camera");
    const V centre = vec(cam.at("center")), forward = vec(cam.at("forward")), up = vec(cam.at("up"));
    const V right = cross(forward, up);
    const double half_height = cam.at("half_height").get<double>(), near = cam.at("near_distance").get<double>();
    const double scale = 0.5 * size / half_height;  // pixels per model unit
    std::vector<Sphere> spheres;
    for (const nlohmann::json& s : f.at("spheres"))
      spheres.push_back({V{s.at(0).get<double>(), s.at(1).get<double>(), s.at(2).get<double>()},
                         V{s.at(4).get<double>(), s.at(5).get<double>(), s.at(6).get<double>()}, s.at(3).get<double>()});
    // The sphere first hit by the ray through continuous pixel (px, py) of the tile, or -1.
    auto front = [&](double px, double py, double& tie) {
      const V origin = centre - near * forward + ((px - 0.5 * size) / scale) * right + ((0.5 * size - py) / scale) * up;
      double best = std::numeric_limits<double>::infinity(), second = best;
      int nearest = -1;
      for (size_t j = 0; j < spheres.size(); ++j) {
        const V oc = origin - spheres[j].centre;
        const double b = dot(oc, forward), disc = b * b - (dot(oc, oc) - spheres[j].radius * spheres[j].radius);
        if (disc < 0) continue;
        const double t = -b - std::sqrt(disc);
        if (t <= 0) continue;
        if (t < best) second = best, best = t, nearest = int(j);
        else second = std::min(second, t);
      }
      tie = second - best;
      return nearest;
    };
    size_t checked = 0, shown = 0;
    for (size_t k = 0; k < spheres.size(); ++k) {
      const V d = spheres[k].centre - centre;
      const double qx = 0.5 * size + dot(d, right) * scale, qy = 0.5 * size - dot(d, up) * scale;
      if (!(qx >= 0 && qx < size && qy >= 0 && qy < size)) continue;
      const int x = int(qx), y = int(qy);
      double tie = 0;
      const int j = front(x + 0.5, y + 0.5, tie);
      if (j < 0 || tie < 1e-4 * half_height) continue;
      if (jittered) {
        bool same = true;
        for (int c = 0; c < 4 && same; ++c) {
          double corner_tie = 0;
          same = front(x + 0.02 + 0.96 * (c & 1), y + 0.02 + 0.96 * (c >> 1), corner_tie) == j;
        }
        if (!same) continue;
      }
      const int ix = x0 + x, iy = y0 + y;
      if (ix >= width || iy >= height) {
        std::printf("  frame %zu sphere %zu: pixel %d,%d outside the %dx%d picture\n", frame_index, k, ix, iy, width, height);
        ok = false;
        continue;
      }
      const unsigned char* q = image + 3 * (size_t(iy) * size_t(width) + size_t(ix));
      const V p{double(q[0]), double(q[1]), double(q[2])};
      if (std::abs(p.x - std::round(dot_rgb.x)) + std::abs(p.y - std::round(dot_rgb.y)) + std::abs(p.z - std::round(dot_rgb.z)) < 1.5)
        continue;
      const V bg = vec(doc.at("background_rgb"));
      const bool background = std::abs(p.x - std::round(bg.x)) + std::abs(p.y - std::round(bg.y)) + std::abs(p.z - std::round(bg.z)) < 1.5;
      double a = 0, b = 0;
      const double residual = cone_fit(p, mesh, spheres[size_t(j)].colour, a, b);
      const bool sphere_shows = b >= 0.15;
      const bool fits = !background && residual <= 6.0 && a <= 1.02 && b <= 1.02 && (sphere_shows || !translucent);
      ++checked;
      shown += sphere_shows;
      if (!fits) {
        std::printf("  frame %zu sphere %zu (front: sphere %d): pixel %d,%d = (%d, %d, %d) is not its colour (%.0f, %.0f, "
                    "%.0f) over the mesh: a %.2f b %.2f residual %.1f\n",
                    frame_index, k, j, ix, iy, q[0], q[1], q[2], spheres[size_t(j)].colour.x,
                    spheres[size_t(j)].colour.y, spheres[size_t(j)].colour.z, a, b, residual);
        ok = false;
      }
    }
    const bool enough = (jittered ? 4 : 2) * checked >= spheres.size() && (translucent || 20 * shown >= spheres.size());
    std::printf("  frame %zu: %zu spheres, %zu checked, %zu showing their colour%s\n", frame_index, spheres.size(),
                checked, shown, enough ? "" : ": too few");
    ok = ok && enough;
    ++frame_index;
  }
  if (frame_index == 0) std::printf("  %s: no frames\n", path);
  return ok && frame_index > 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4 && !(argc == 6 && std::string(argv[4]) == "--cameras")) {
    std::fprintf(stderr, "usage: png_check FILE WIDTH HEIGHT [--cameras FILE.json]\n");
    return 2;
  }
  int w = 0, h = 0, channels = 0;
  unsigned char* p = stbi_load(argv[1], &w, &h, &channels, 3);
  if (!p) {
    std::fprintf(stderr, "png_check: %s: %s\n", argv[1], stbi_failure_reason());
    return 1;
  }
  const long want_w = std::strtol(argv[2], nullptr, 10), want_h = std::strtol(argv[3], nullptr, 10);
  long differ = 0, coloured = 0;
  const long n = long(w) * h;
  for (long i = 0; i < n; ++i) {
    const unsigned char* q = p + 3 * i;
    if (q[0] != p[0] || q[1] != p[1] || q[2] != p[2]) ++differ;
    int lo = q[0], hi = q[0];
    for (int c = 1; c < 3; ++c) {
      lo = q[c] < lo ? q[c] : lo;
      hi = q[c] > hi ? q[c] : hi;
    }
    if (hi - lo > 80) ++coloured;
  }
  bool ok = w == want_w && h == want_h && differ * 100 >= n && coloured * 500 >= n;
  std::printf("png_check %s: %dx%d (want %ldx%ld), %.2f %% non-background, %.2f %% coloured: %s\n", argv[1], w, h,
              want_w, want_h, 100.0 * double(differ) / double(n), 100.0 * double(coloured) / double(n), ok ? "ok" : "FAIL");
  if (argc == 6) {
    const bool spheres_ok = check_cameras(argv[5], p, w, h);
    std::printf("png_check %s: sphere pixels vs projected centres (%s): %s\n", argv[1], argv[5], spheres_ok ? "ok" : "FAIL");
    ok = ok && spheres_ok;
  }
  stbi_image_free(p);
  return ok ? 0 : 1;
}
