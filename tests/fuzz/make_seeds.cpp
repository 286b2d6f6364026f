// Writes the fuzzers' seed corpus (tests/fuzz/corpus/<target>/): tiny valid inputs of each
// format, so that the fuzzers start past the readers' first checks. Run from the fuzz build:
//   build-fuzz/tests/fuzz/make_fuzz_seeds tests/fuzz/corpus
// The committed seeds are its output.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "skinning/gltf_builder.h"
#include "spherig/body_fit.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_file.h"

namespace {

namespace fs = std::filesystem;
using namespace spherig;

void write(const fs::path& path, const std::vector<uint8_t>& bytes) {
  fs::create_directories(path.parent_path());
  test::write_bytes(path, bytes);
  std::printf("%s: %zu bytes\n", path.string().c_str(), bytes.size());
}

// A fit input (fit_input.h) for a closed box of 8 vertices and 12 triangles in `regions`.
std::vector<uint8_t> box_input(uint8_t rays_byte, uint8_t regions_byte, uint8_t flags) {
  // 3 + 5 = 8 vertices, 1 + 11 = 12 triangles, PD 0.3, M2.
  std::vector<uint8_t> b = {5, 11, rays_byte, 0, 30, 1, regions_byte, 0, flags};
  const int corners[8][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  for (const auto& c : corners)
    for (int k = 0; k < 3; ++k) {
      const int16_t v = int16_t(c[k] * (k == 1 ? 3072 : 1024));  // a 1 x 3 x 1 box
      b.push_back(uint8_t(uint16_t(v) & 0xFF));
      b.push_back(uint8_t(uint16_t(v) >> 8));
    }
  const int tris[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                           {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& t : tris)
    for (int k = 0; k < 3; ++k) b.push_back(uint8_t(t[k]));
  for (int t = 0; t < 12; ++t) b.push_back(uint8_t(t / 4));
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_fuzz_seeds CORPUS_DIR\n");
    return 2;
  }
  const fs::path root = argv[1];
  const test::GltfBuilder rig = test::two_joint_rig();
  write(root / "gltf_loader" / "two_joint_rig.glb", rig.glb());
  {
    nlohmann::json j = rig.j;
    std::string uri = "data:application/octet-stream;base64,";
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (size_t i = 0; i < rig.bin.size(); i += 3) {
      uint32_t v = uint32_t(rig.bin[i]) << 16;
      if (i + 1 < rig.bin.size()) v |= uint32_t(rig.bin[i + 1]) << 8;
      if (i + 2 < rig.bin.size()) v |= rig.bin[i + 2];
      uri += alphabet[(v >> 18) & 63];
      uri += alphabet[(v >> 12) & 63];
      uri += i + 1 < rig.bin.size() ? alphabet[(v >> 6) & 63] : '=';
      uri += i + 2 < rig.bin.size() ? alphabet[v & 63] : '=';
    }
    j["buffers"] = {{{"uri", uri}, {"byteLength", rig.bin.size()}}};
    const std::string text = j.dump();
    write(root / "gltf_loader" / "two_joint_rig_embedded.gltf", std::vector<uint8_t>(text.begin(), text.end()));
  }

  write(root / "fit" / "box_one_region.bin", box_input(5, 0, 1));
  write(root / "fit" / "box_three_regions_budget.bin", box_input(13, 2, 1 | 2 | (2 << 2)));

  // A sphere file and binding of the box fitted as one region.
  std::vector<uint8_t> box = box_input(5, 0, 1);
  TriangleMesh mesh;
  for (int v = 0; v < 8; ++v) {
    glm::vec3 q;
    for (int k = 0; k < 3; ++k) q[k] = float(int16_t(uint16_t(box[9 + 6 * v + 2 * k] | (box[10 + 6 * v + 2 * k] << 8)))) / 1024.0f;
    mesh.positions.push_back(q);
  }
  for (int t = 0; t < 12; ++t) mesh.triangles.push_back({box[57 + 3 * t], box[58 + 3 * t], box[59 + 3 * t]});
  std::vector<uint32_t> labels(12, 0), all(12);
  for (uint32_t t = 0; t < 12; ++t) all[t] = t;
  RegionFitSpec spec;
  spec.axis = principal_axis(mesh, all, glm::vec3(0.0f));
  BodyFitOptions options;
  options.rays = 8;
  options.gap_samples = 300;
  options.gap_fill = false;
  auto fit = fit_body(mesh, labels, std::span(&spec, 1), options);
  if (!fit.ok()) {
    std::fprintf(stderr, "box fit: %s\n", fit.error().message.c_str());
    return 1;
  }
  SphereFile file;
  file.source = "box.glb";
  file.diagonal = fit.value().diagonal;
  file.mesh_vertices = 8;
  file.mesh_triangles = 12;
  const uint32_t first_two[] = {0, 1};  // two spheres keep the seeds small
  file.set = fit.value().set.select(first_two);
  file.region_names = {"torso"};
  file.sphere_joints.assign(file.set.spheres.size(), "root");
  file.binding_file = "box.sphb";
  const std::string json = sphere_file_json(file);
  std::vector<uint8_t> json_seed = {0};
  json_seed.insert(json_seed.end(), json.begin(), json.end());
  write(root / "sphere_file" / "box.json.seed", json_seed);
  auto binding = bind_spheres(mesh, file.set);
  if (!binding.ok()) {
    std::fprintf(stderr, "box binding: %s\n", binding.error().message.c_str());
    return 1;
  }
  std::vector<uint8_t> sphb_seed = {1};
  const std::vector<uint8_t> sphb = serialize_binding(binding.value());
  sphb_seed.insert(sphb_seed.end(), sphb.begin(), sphb.end());
  write(root / "sphere_file" / "box.sphb.seed", sphb_seed);
  return 0;
}
