// A tiny glTF writer for tests: a 2-joint rig whose pieces each test can break on purpose.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace spherig::test {

struct GltfBuilder {
  nlohmann::json j;
  std::vector<unsigned char> bin;

  // Appends raw bytes (4-byte aligned) as a new bufferView; returns its index.
  template <typename T>
  int add_view(const std::vector<T>& data, int stride = 0) {
    while (bin.size() % 4 != 0) bin.push_back(0);
    const size_t offset = bin.size();
    bin.resize(offset + data.size() * sizeof(T));
    std::memcpy(bin.data() + offset, data.data(), data.size() * sizeof(T));
    nlohmann::json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", data.size() * sizeof(T)}};
    if (stride) v["byteStride"] = stride;
    j["bufferViews"].push_back(v);
    return int(j["bufferViews"].size()) - 1;
  }
  // Adds an accessor over bufferView `view`; returns its index.
  int add_accessor(int view, int component_type, const char* type, int count, bool normalized = false,
                   int byte_offset = 0) {
    nlohmann::json a = {{"bufferView", view}, {"componentType", component_type}, {"type", type},
                        {"count", count}};
    if (normalized) a["normalized"] = true;
    if (byte_offset) a["byteOffset"] = byte_offset;
    j["accessors"].push_back(a);
    return int(j["accessors"].size()) - 1;
  }
  template <typename T>
  int add(const std::vector<T>& data, int component_type, const char* type, int count, bool normalized = false) {
    return add_accessor(add_view(data), component_type, type, count, normalized);
  }

  // Writes FILE.gltf with FILE.bin beside it.
  std::string write_gltf(const std::filesystem::path& path) const {
    nlohmann::json out = j;
    const std::string bin_name = path.stem().string() + ".bin";
    out["buffers"] = {{{"uri", bin_name}, {"byteLength", bin.size()}}};
    std::ofstream(path) << out.dump();
    std::ofstream(path.parent_path() / bin_name, std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
    return path.string();
  }
  // The .glb bytes.
  std::vector<unsigned char> glb() const {
    nlohmann::json out = j;
    out["buffers"] = {{{"byteLength", bin.size()}}};
    std::string text = out.dump();
    while (text.size() % 4 != 0) text.push_back(' ');
    std::vector<unsigned char> b = bin;
    while (b.size() % 4 != 0) b.push_back(0);
    std::vector<unsigned char> file;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) file.push_back(uint8_t(v >> (8 * i)));
    };
    u32(0x46546C67u);
    u32(2);
    u32(uint32_t(12 + 8 + text.size() + 8 + b.size()));
    u32(uint32_t(text.size()));
    u32(0x4E4F534Au);
    file.insert(file.end(), text.begin(), text.end());
    u32(uint32_t(b.size()));
    u32(0x004E4942u);
    file.insert(file.end(), b.begin(), b.end());
    return file;
  }
};

inline void write_bytes(const std::filesystem::path& path, const std::vector<unsigned char>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

// Component type codes.
constexpr int kU8 = 5121, kU16 = 5123, kU32 = 5125, kF32 = 5126;

// The test rig: a unit quad in the XY plane, v0 v1 on joint 0 (root at the origin), v2 v3 on
// joint 1 (child at y = 1). Accessors: 0 POSITION, 1 JOINTS_0, 2 WEIGHTS_0, 3 indices,
// 4 inverse binds, 5 key times, 6 rotation keys (joint 0: identity, then 90 deg about Z).
// Nodes: 0 the mesh node (skin 0, translated by 5 to check that it is ignored), 1 joint 0,
// 2 joint 1.
inline GltfBuilder two_joint_rig() {
  GltfBuilder b;
  b.j["asset"] = {{"version", "2.0"}};
  b.add(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, kF32, "VEC3", 4);
  b.add(std::vector<uint16_t>{0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, kU16, "VEC4", 4);
  b.add(std::vector<float>{1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0}, kF32, "VEC4", 4);
  b.add(std::vector<uint16_t>{0, 1, 3, 0, 3, 2}, kU16, "SCALAR", 6);
  b.add(std::vector<float>{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,
                           1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, -1, 0, 1},
        kF32, "MAT4", 2);
  b.add(std::vector<float>{0, 1}, kF32, "SCALAR", 2);
  const float s = 0.70710678f;
  b.add(std::vector<float>{0, 0, 0, 1, 0, 0, s, s}, kF32, "VEC4", 2);
  nlohmann::json primitive = {{"attributes", {{"POSITION", 0}, {"JOINTS_0", 1}, {"WEIGHTS_0", 2}}},
                               {"indices", 3}};
  b.j["meshes"] = nlohmann::json::array({{{"primitives", nlohmann::json::array({primitive})}}});
  b.j["skins"] = nlohmann::json::array({{{"joints", {1, 2}}, {"inverseBindMatrices", 4}}});
  b.j["nodes"] = nlohmann::json::array({{{"mesh", 0}, {"skin", 0}, {"translation", {5, 0, 0}}},
                                        {{"name", "root"}, {"children", {2}}},
                                        {{"name", "tip"}, {"translation", {0, 1, 0}}}});
  b.j["scenes"] = nlohmann::json::array({{{"nodes", {0, 1}}}});
  b.j["scene"] = 0;
  nlohmann::json target = {{"node", 1}, {"path", "rotation"}};
  nlohmann::json sampler = {{"input", 5}, {"output", 6}, {"interpolation", "LINEAR"}};
  nlohmann::json ch = {{"sampler", 0}, {"target", target}};
  b.j["animations"] = nlohmann::json::array(
      {{{"channels", nlohmann::json::array({ch})}, {"samplers", nlohmann::json::array({sampler})}}});
  return b;
}

}  // namespace spherig::test
