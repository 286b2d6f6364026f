// `spherig render FILE [--spheres spheres.json] [--clip C [--time T | --sheet N]] [--turntable N]
// [--view front|side|threequarter] [--size 1024] [--spp 1] [--translucent] -o out.png`: pictures
// of the mesh and its spheres without a GPU (renderer.h). Spheres are loaded from spherig fit's
// files or fitted now; at a clip time the full mesh is skinned for the picture and the spheres
// are refitted by the per-frame runtime (character_refit.h). Spheres are coloured by region,
// spheres in self-contact (sphere_collider.h, default filter) in magenta, and the METRICS.md
// surface samples farther than --uncovered % of D outside every sphere drawn as red dots.
// --sheet and --turntable tile their frames into one PNG grid. --cameras writes, per frame, its
// tile, camera and spheres with the colours drawn, so a check can project the spheres into the
// PNG (tests/examples/png_check.cpp). Docs: docs/render.md.
#include <memory>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "fit_options.h"
#include "sphere_setup.h"
#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"
#include "spherig/metrics.h"
#include "spherig/png_file.h"
#include "spherig/renderer.h"
#include "spherig/skinning.h"
#include "spherig/surface_sampling.h"

namespace spherig::cli {
namespace {

struct RenderCommand {
  std::string file;
  std::string spheres;
  std::string offsets = "direction";  // contact offsets of the contact flags (sphere_setup.h)
  std::string clip;
  double time = NAN;
  std::string view = "threequarter";
  uint32_t size = 1024;
  uint32_t spp = 1;
  bool translucent = false;
  uint32_t sheet = 0;
  uint32_t turntable = 0;
  double uncovered = 0.5;  // % of D
  std::string output;
  std::string cameras;
  FitArguments fit;
};

int fail(const std::string& message) {
  std::fprintf(stderr, "spherig render: %s\n", message.c_str());
  return 1;
}

// One frame to draw: a clip time (clip == nullptr: the rest pose) and a camera yaw.
struct Frame {
  const Clip* clip = nullptr;
  float time = 0.0f;
  float yaw = 0.0f;
};

// Everything the frames share; pose() refits and skins one frame into mesh / spheres.
class Scene {
 public:
  Scene(const Character& character, CharacterRefit refit, CharacterSpheres& spheres, std::vector<SurfaceSample> samples,
        float tolerance)
      : character_(character), refit_(std::move(refit)), spheres_(spheres), samples_(std::move(samples)),
        tolerance_(tolerance) {
    mesh_.triangles = character.bind_mesh.triangles;
    mesh_.positions.resize(character.vertex_count());
    sample_points_.resize(samples_.size());
    contact_flags_.resize(spheres.sphere_region.size());
  }

  Status pose(const Frame& f) {
    if (Status s = refit_.update(f.clip, f.time, TimeWrap::kClamp); !s) return s;
    skin_positions(character_, refit_.pose().skinning, mesh_.positions);
    return {};
  }

  // Bounding box of the posed mesh and spheres.
  void extend_box(glm::vec3& lo, glm::vec3& hi) const {
    for (const glm::vec3& p : mesh_.positions) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
    for (const Sphere& s : refit_.spheres()) {
      lo = glm::min(lo, s.center - s.radius);
      hi = glm::max(hi, s.center + s.radius);
    }
  }

  // Contacts and uncovered samples of the posed frame; the scene to render.
  Result<RenderScene> scene(uint32_t& contacts, uint32_t& uncovered) {
    const std::span<const Sphere> spheres = refit_.spheres();
    if (Status s = contact_flags(spheres_, spheres, refit_.pose().skinning, contacts_, summary_, contact_flags_); !s) return Error{s.message()};
    contacts = uint32_t(std::count(contact_flags_.begin(), contact_flags_.end(), uint8_t(1)));
    evaluate_samples(mesh_.positions, mesh_.triangles, samples_, sample_points_);
    uncovered_.clear();
    for (const glm::vec3& p : sample_points_) {
      float gap = INFINITY;
      for (const Sphere& s : spheres) gap = std::min(gap, glm::distance(p, s.center) - s.radius);
      if (gap > tolerance_) uncovered_.push_back(p);
    }
    uncovered = uint32_t(uncovered_.size());
    RenderScene scene;
    scene.mesh = &mesh_;
    scene.spheres = spheres;
    scene.sphere_colour = spheres_.sphere_region;
    scene.sphere_contact = contact_flags_;
    scene.points = uncovered_;
    return scene;
  }

  uint32_t sphere_count() const { return uint32_t(spheres_.sphere_region.size()); }

  // The posed spheres as [x, y, z, radius, r, g, b]: the base colour drawn (0..255, before
  // shading), contact or region, as scene() last saw them.
  nlohmann::json drawn_spheres() const {
    nlohmann::json out = nlohmann::json::array();
    const std::span<const Sphere> spheres = refit_.spheres();
    for (size_t k = 0; k < spheres.size(); ++k) {
      const glm::vec3 c = 255.0f * (contact_flags_[k] ? kContactColour : palette_colour(spheres_.sphere_region[k]));
      const Sphere& s = spheres[k];
      out.push_back({s.center.x, s.center.y, s.center.z, s.radius, c.r, c.g, c.b});
    }
    return out;
  }

 private:
  const Character& character_;
  CharacterRefit refit_;
  CharacterSpheres& spheres_;
  std::vector<SurfaceSample> samples_;
  float tolerance_;
  TriangleMesh mesh_;
  std::vector<glm::vec3> sample_points_, uncovered_;
  std::vector<Contact> contacts_;
  std::vector<RegionPairContact> summary_;
  std::vector<uint8_t> contact_flags_;
};

int run_render(const RenderCommand& cmd) {
  View view;
  if (cmd.view == "front") view = View::kFront;
  else if (cmd.view == "side") view = View::kSide;
  else if (cmd.view == "threequarter") view = View::kThreeQuarter;
  else return fail("--view " + cmd.view + ": expected front, side or threequarter");
  if (cmd.size < 16 || cmd.size > 8192) return fail("--size " + std::to_string(cmd.size) + ": must be in 16..8192");
  if (cmd.spp < 1 || cmd.spp > 256) return fail("--spp " + std::to_string(cmd.spp) + ": must be in 1..256");
  if (cmd.sheet > 64 || cmd.turntable > 64) return fail("--sheet and --turntable take at most 64 frames");
  if (cmd.sheet > 0 && cmd.turntable > 0) return fail("--sheet and --turntable exclude each other");
  if (cmd.sheet > 0 && cmd.clip.empty()) return fail("--sheet needs --clip");
  if (cmd.sheet > 0 && !std::isnan(cmd.time)) return fail("--sheet spans the whole clip: drop --time");
  if (cmd.turntable > 0 && !cmd.clip.empty()) return fail("--turntable shows the rest fit: drop --clip");
  if (!std::isnan(cmd.time) && cmd.clip.empty()) return fail("--time needs --clip");
  if (!std::isnan(cmd.time) && !std::isfinite(cmd.time)) return fail("--time: must be finite");
  if (!(cmd.uncovered >= 0.0) || !std::isfinite(cmd.uncovered)) return fail("--uncovered: must be >= 0");

  auto loaded = load_character(cmd.file);
  if (!loaded) return fail(loaded.error().message);
  const Character& character = loaded.value();
  const Clip* clip = nullptr;
  if (!cmd.clip.empty()) {
    clip = find_clip(character, cmd.clip);
    if (!clip)
      return fail(cmd.file + ": no clip named or numbered \"" + cmd.clip + "\" (" +
                  std::to_string(character.clips.size()) + " clips)");
  }

  auto offsets = parse_offsets(cmd.offsets);
  if (!offsets) return fail(offsets.error().message);
  auto made = character_spheres(character, cmd.spheres, cmd.fit);
  if (!made) return fail(made.error().message);
  CharacterSpheres& spheres = made.value();
  if (Status s = add_self_collider(character, spheres, offsets.value()); !s) return fail(s.message());

  // D and the surface samples from the rest pose (METRICS.md).
  Pose rest_pose = make_pose(character);
  sample_pose(character, nullptr, 0.0f, TimeWrap::kClamp, rest_pose);
  const TriangleMesh rest_mesh = skinned_mesh(character, rest_pose.skinning);
  const float diagonal = bounding_box_diagonal(rest_mesh);
  auto samples = sample_surface(rest_mesh, kMetricsSurfaceSamples, kMetricsSurfaceSeed);
  if (!samples) return fail(cmd.file + ": rest-pose samples: " + samples.error().message);

  auto refit = CharacterRefit::create(character, spheres.binding, spheres.sphere_joint, {});
  if (!refit) return fail(refit.error().message);
  Scene scene(character, std::move(refit).value(), spheres, std::move(samples).value(),
              float(cmd.uncovered / 100.0) * diagonal);

  std::vector<Frame> frames;
  if (cmd.sheet > 0) {
    for (uint32_t k = 0; k < cmd.sheet; ++k)
      frames.push_back({clip, float(double(clip->start) + double(clip->duration) * k / std::max(1u, cmd.sheet - 1)), 0.0f});
  } else if (cmd.turntable > 0) {
    for (uint32_t k = 0; k < cmd.turntable; ++k) frames.push_back({nullptr, 0.0f, 360.0f * float(k) / float(cmd.turntable)});
  } else {
    frames.push_back({clip, clip ? float(std::isnan(cmd.time) ? clip->start : cmd.time) : 0.0f, 0.0f});
  }

  // One box over every frame: a sheet keeps the character's motion in a fixed frame.
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const Frame& f : frames) {
    if (Status s = scene.pose(f); !s) return fail("t " + std::to_string(f.time) + ": " + s.message());
    scene.extend_box(lo, hi);
  }
  RenderOptions options;
  options.width = options.height = cmd.size;
  options.samples_per_pixel = cmd.spp;
  options.translucent_mesh = cmd.translucent;

  // The legend: region names with their palette colour (as in the picture's sphere colours).
  auto hex = [](const glm::vec3& c) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", unsigned(std::lround(255 * c.r)) & 255u,
                  unsigned(std::lround(255 * c.g)) & 255u, unsigned(std::lround(255 * c.b)) & 255u);
    return std::string(buf);
  };
  std::printf("colours:");
  for (size_t r = 0; r < spheres.regions.regions.size(); ++r)
    std::printf(" %s %s", spheres.regions.regions[r].name.c_str(), hex(palette_colour(uint32_t(r))).c_str());
  std::printf("; contact %s, uncovered samples %s\n", hex(kContactColour).c_str(), hex(kPointColour).c_str());

  const bool tty = stderr_is_tty();
  const uint32_t columns = uint32_t(std::ceil(std::sqrt(double(frames.size()))));
  constexpr uint32_t kGap = 4;  // pixels between tiles
  auto vec = [](const glm::vec3& v) { return nlohmann::json{v.x, v.y, v.z}; };
  nlohmann::json cameras = {{"size", cmd.size},
                            {"translucent", cmd.translucent},
                            {"mesh_opacity", options.mesh_opacity},
                            {"samples_per_pixel", cmd.spp},
                            {"mesh_rgb", vec(255.0f * kMeshColour)},
                            {"background_rgb", vec(255.0f * options.background)},
                            {"point_rgb", vec(255.0f * kPointColour)},
                            {"frames", nlohmann::json::array()}};
  std::vector<Image> images;
  double render_ms = 0.0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    if (Status s = scene.pose(f); !s) return fail("t " + std::to_string(f.time) + ": " + s.message());
    uint32_t contacts = 0, uncovered = 0;
    auto what = scene.scene(contacts, uncovered);
    if (!what) return fail(what.error().message);
    const Camera camera = frame_camera(view, lo, hi, 1.0f, f.yaw);
    const auto start = std::chrono::steady_clock::now();
    auto image = render(what.value(), camera, options);
    render_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!image) return fail(image.error().message);
    images.push_back(std::move(image).value());
    if (!cmd.cameras.empty()) {
      const bool tiled = frames.size() > 1;
      cameras["frames"].push_back(
          {{"clip", f.clip ? f.clip->name : std::string("rest")},
           {"t", f.time},
           {"yaw", f.yaw},
           {"x", tiled ? kGap + (i % columns) * (cmd.size + kGap) : 0},
           {"y", tiled ? kGap + (i / columns) * (cmd.size + kGap) : 0},
           {"camera", {{"center", vec(camera.center)}, {"forward", vec(camera.forward)}, {"up", vec(camera.up)},
                       {"half_height", camera.half_height}, {"near_distance", camera.near_distance}}},
           {"spheres", scene.drawn_spheres()}});
    }
    std::printf("frame %zu: %s t %.4g yaw %.4g: %u spheres, %u in contact, %u uncovered samples (> %.3g %% of D)\n", i,
                f.clip ? f.clip->name.c_str() : "rest", double(f.time), double(f.yaw), scene.sphere_count(), contacts,
                uncovered, cmd.uncovered);
    if (tty) std::fprintf(stderr, "\rframe %zu/%zu ", i + 1, frames.size());
  }
  if (tty) std::fprintf(stderr, "\r%40s\r", "");

  Image out;
  if (images.size() == 1) {
    out = std::move(images[0]);
  } else {
    auto sheet = tile_images(images, columns, kGap, {255, 255, 255});
    if (!sheet) return fail(sheet.error().message);
    out = std::move(sheet).value();
  }
  if (Status s = write_png(cmd.output, out); !s) return fail(s.message());
  std::string problem;
  if (!cmd.cameras.empty() && !write_atomically(cmd.cameras, cameras.dump() + "\n", &problem)) return fail(problem);
  std::printf("wrote %s (%ux%u, %zu frame%s of %ux%u, %u spp): render %.0f ms per frame\n", cmd.output.c_str(), out.width,
              out.height, images.size(), images.size() == 1 ? "" : "s", cmd.size, cmd.size, cmd.spp,
              render_ms / double(images.size()));
  return 0;
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("render", "Ray-trace a PNG of the mesh and its spheres (no GPU)");
  auto c = std::make_shared<RenderCommand>();  // owned by the callback below
  cmd->add_option("file", c->file, "glTF 2.0 file (.gltf or .glb)")->required();
  cmd->add_option("--spheres", c->spheres, "sphere file from spherig fit (default: fit now with the fit options)");
  add_offsets_option(*cmd, c->offsets);
  cmd->add_option("--clip", c->clip, "clip name or index (default: the rest pose)");
  cmd->add_option("--time", c->time, "clip time in seconds (default: the clip's start)");
  cmd->add_option("--view", c->view, "front, side or threequarter")->capture_default_str();
  cmd->add_option("--size", c->size, "image width and height in pixels (per frame)")->capture_default_str();
  cmd->add_option("--spp", c->spp, "samples per pixel (jittered when > 1)")->capture_default_str();
  cmd->add_flag("--translucent", c->translucent, "translucent mesh: the spheres inside show");
  cmd->add_option("--sheet", c->sheet, "contact sheet: N frames evenly across the clip, one PNG grid");
  cmd->add_option("--turntable", c->turntable, "N views of the rest fit around the vertical axis, one PNG grid");
  cmd->add_option("--uncovered", c->uncovered, "red dots: samples farther than this % of D outside every sphere")
      ->capture_default_str();
  cmd->add_option("-o,--output", c->output, "PNG file")->required();
  cmd->add_option("--cameras", c->cameras, "JSON: per frame its tile, camera and spheres with the colours drawn");
  add_fit_arguments(*cmd, c->fit);
  cmd->callback([c, &exit_code] { exit_code = run_render(*c); });
}

}  // namespace spherig::cli
