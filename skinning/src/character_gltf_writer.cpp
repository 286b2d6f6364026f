// Character → glTF 2.0 (§3.7 meshes, §3.8 skins, §3.11 animations) through tinygltf, whose JSON
// (nlohmann) has a fixed key order and number format, so the bytes are deterministic.
#include "spherig/character_gltf_writer.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include <tiny_gltf.h>
#include <unistd.h>

namespace spherig {
namespace {

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

class Buffers {
 public:
  explicit Buffers(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  int view(const void* data, size_t bytes, int target) {
    auto& buf = model_.buffers[0].data;
    buf.resize((buf.size() + 3) & ~size_t(3), 0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model_.bufferViews.push_back(v);
    return int(model_.bufferViews.size() - 1);
  }

  int floats(const std::vector<float>& data, int width, int type, int target, bool bounds) {
    tinygltf::Accessor a;
    a.bufferView = view(data.data(), data.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = data.size() / size_t(width);
    a.type = type;
    if (bounds) {
      a.minValues.assign(size_t(width), std::numeric_limits<double>::infinity());
      a.maxValues.assign(size_t(width), -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < data.size(); ++i) {
        a.minValues[i % size_t(width)] = std::min(a.minValues[i % size_t(width)], double(data[i]));
        a.maxValues[i % size_t(width)] = std::max(a.maxValues[i % size_t(width)], double(data[i]));
      }
    }
    model_.accessors.push_back(a);
    return int(model_.accessors.size() - 1);
  }

  int integers(const void* data, size_t count, size_t element_bytes, int component, int type, int target) {
    tinygltf::Accessor a;
    a.bufferView = view(data, count * element_bytes, target);
    a.componentType = component;
    a.count = count;
    a.type = type;
    model_.accessors.push_back(a);
    return int(model_.accessors.size() - 1);
  }

 private:
  tinygltf::Model& model_;
};

const char* interpolation_name(Interpolation i) {
  switch (i) {
    case Interpolation::kStep: return "STEP";
    case Interpolation::kCubicSpline: return "CUBICSPLINE";
    default: return "LINEAR";
  }
}

}  // namespace

Status write_character_glb(const Character& ch, std::span<const ClipContactNote> notes, const std::string& path) {
  const size_t n = ch.bind_mesh.positions.size();
  const uint32_t k_inf = ch.influences_per_vertex;
  if (n == 0 || ch.bind_mesh.triangles.empty()) return Error{path + ": character has no vertices or triangles"};
  if (k_inf != 4 && k_inf != 8) return Error{path + ": influences_per_vertex must be 4 or 8"};
  if (ch.joints.size() != n * k_inf || ch.weights.size() != n * k_inf) return Error{path + ": joints/weights arrays of the wrong size"};
  if (ch.slots.empty() || ch.slots.size() > 65535) return Error{path + ": 1..65535 skin slots needed"};
  const size_t nodes = ch.skeleton.nodes.size();
  for (size_t s = 0; s < ch.slots.size(); ++s)
    if (ch.slots[s].node >= nodes) return Error{path + ": slot " + std::to_string(s) + " names node out of range"};
  for (uint16_t j : ch.joints)
    if (j >= ch.slots.size()) return Error{path + ": a vertex joint id is out of range of the slots"};

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "spherig";
  Buffers b(model);

  std::vector<float> positions, normals, weights;
  for (const glm::vec3& p : ch.bind_mesh.positions) positions.insert(positions.end(), {p.x, p.y, p.z});
  for (const glm::vec3& p : ch.normals) normals.insert(normals.end(), {p.x, p.y, p.z});
  std::vector<uint32_t> indices;
  for (const glm::uvec3& t : ch.bind_mesh.triangles) {
    if (t.x >= n || t.y >= n || t.z >= n) return Error{path + ": triangle index out of range"};
    indices.insert(indices.end(), {t.x, t.y, t.z});
  }
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = b.floats(positions, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, true);
  if (ch.normals.size() == n) prim.attributes["NORMAL"] = b.floats(normals, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
  for (uint32_t set = 0; set < k_inf / 4; ++set) {
    std::vector<uint16_t> j4;
    std::vector<float> w4;
    for (size_t v = 0; v < n; ++v)
      for (uint32_t c = 0; c < 4; ++c) {
        j4.push_back(ch.joints[v * k_inf + set * 4 + c]);
        w4.push_back(ch.weights[v * k_inf + set * 4 + c]);
      }
    const std::string suffix = "_" + std::to_string(set);
    prim.attributes["JOINTS" + suffix] =
        b.integers(j4.data(), n, 8, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, kArrayBuffer);
    prim.attributes["WEIGHTS" + suffix] = b.floats(w4, 4, TINYGLTF_TYPE_VEC4, kArrayBuffer, false);
  }
  prim.indices = b.integers(indices.data(), indices.size(), 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                            kElementArrayBuffer);
  prim.material = 0;
  tinygltf::Mesh mesh;
  mesh.name = "body";
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);
  tinygltf::Material material;
  material.name = "skin";
  material.pbrMetallicRoughness.baseColorFactor = {0.80, 0.62, 0.50, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  model.materials.push_back(material);

  // Nodes 0 .. nodes-1: the skeleton in its own order; then the mesh node.
  tinygltf::Scene scene;
  for (size_t i = 0; i < nodes; ++i) {
    const SkeletonNode& s = ch.skeleton.nodes[i];
    tinygltf::Node node;
    node.name = s.name;
    const Transform& t = s.rest;
    node.translation = {t.translation.x, t.translation.y, t.translation.z};
    node.rotation = {t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w};
    if (t.scale != glm::vec3(1.0f)) node.scale = {t.scale.x, t.scale.y, t.scale.z};
    for (size_t c = 0; c < nodes; ++c)
      if (ch.skeleton.nodes[c].parent == int32_t(i)) node.children.push_back(int(c));
    if (s.parent < 0) scene.nodes.push_back(int(i));
    model.nodes.push_back(node);
  }
  std::vector<float> ibm;
  tinygltf::Skin skin;
  skin.name = "skeleton";
  for (const SkinSlot& slot : ch.slots) {
    skin.joints.push_back(int(slot.node));
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) ibm.push_back(slot.inverse_bind[c][r]);
  }
  skin.inverseBindMatrices = b.floats(ibm, 16, TINYGLTF_TYPE_MAT4, -1, false);
  model.skins.push_back(skin);
  tinygltf::Node body;
  body.name = "body";
  body.mesh = 0;
  body.skin = 0;
  scene.nodes.push_back(int(nodes));
  model.nodes.push_back(body);

  for (const Clip& clip : ch.clips) {
    tinygltf::Animation anim;
    anim.name = clip.name;
    for (const Channel& c : clip.channels) {
      if (c.node >= nodes) return Error{path + ": clip " + clip.name + ": channel node out of range"};
      if (c.times.empty()) return Error{path + ": clip " + clip.name + ": channel without keys"};
      const int width = c.path == ChannelPath::kRotation ? 4 : 3;
      const size_t per_key = size_t(width) * (c.interpolation == Interpolation::kCubicSpline ? 3 : 1);
      if (c.values.size() != c.times.size() * per_key) return Error{path + ": clip " + clip.name + ": channel values of the wrong size"};
      tinygltf::AnimationSampler s;
      s.input = b.floats(c.times, 1, TINYGLTF_TYPE_SCALAR, -1, true);
      s.output = b.floats(c.values, width, width == 4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3, -1, false);
      s.interpolation = interpolation_name(c.interpolation);
      anim.samplers.push_back(s);
      tinygltf::AnimationChannel ac;
      ac.sampler = int(anim.samplers.size() - 1);
      ac.target_node = int(c.node);
      ac.target_path = c.path == ChannelPath::kTranslation ? "translation" : c.path == ChannelPath::kRotation ? "rotation" : "scale";
      anim.channels.push_back(ac);
    }
    for (const ClipContactNote& note : notes) {
      if (note.clip != clip.name) continue;
      tinygltf::Value::Object extras;
      extras["contact_time"] = tinygltf::Value(double(note.time));
      tinygltf::Value::Array sides;
      for (const auto* list : {&note.regions_a, &note.regions_b}) {
        tinygltf::Value::Array names;
        for (const std::string& r : *list) names.emplace_back(r);
        sides.emplace_back(std::move(names));
      }
      extras["contact_regions"] = tinygltf::Value(std::move(sides));
      anim.extras = tinygltf::Value(std::move(extras));
    }
    if (!anim.channels.empty()) model.animations.push_back(anim);
  }
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  tinygltf::TinyGLTF io;
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  if (!io.WriteGltfSceneToFile(&model, temp, false, true, false, true)) {
    std::remove(temp.c_str());
    return Error{path + ": cannot write"};
  }
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::remove(temp.c_str());
    return Error{path + ": " + ec.message()};
  }
  return {};
}

}  // namespace spherig
