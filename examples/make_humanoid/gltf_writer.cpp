// glTF 2.0 writing through tinygltf (its JSON is nlohmann's, whose key order and number
// formatting are fixed, so the bytes are deterministic).
#include "make_humanoid/gltf_writer.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <tiny_gltf.h>

namespace spherig::humanoid {
namespace {

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;

// Which parts each contact clip brings together (extras for loaders and tests).
std::vector<std::vector<std::string>> contact_parts(const std::string& clip) {
  if (clip == "clap") return {{"LeftHand"}, {"RightHand"}};
  if (clip == "hands_on_hips") return {{"LeftHand", "RightHand"}, {"Hips", "Spine"}};
  if (clip == "cross_arms") return {{"LeftLowerArm"}, {"RightLowerArm"}};
  return {};
}

class Builder {
 public:
  explicit Builder(tinygltf::Model& model) : model_(model) { model_.buffers.emplace_back(); }

  // Appends raw bytes as a new buffer view (4-byte aligned); returns its index.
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

  // Appends a float accessor of `components` per element (type `type`) with optional min/max.
  int floats(const std::vector<float>& data, int components, int type, int target, bool bounds) {
    tinygltf::Accessor a;
    a.bufferView = view(data.data(), data.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.count = data.size() / size_t(components);
    a.type = type;
    if (bounds) {
      a.minValues.assign(size_t(components), std::numeric_limits<double>::infinity());
      a.maxValues.assign(size_t(components), -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < data.size(); ++i) {
        const size_t c = i % size_t(components);
        a.minValues[c] = std::min(a.minValues[c], double(data[i]));
        a.maxValues[c] = std::max(a.maxValues[c], double(data[i]));
      }
    }
    model_.accessors.push_back(a);
    return int(model_.accessors.size() - 1);
  }

  int integers(const void* data, size_t count, size_t element_bytes, int component_type, int type, int target) {
    tinygltf::Accessor a;
    a.bufferView = view(data, count * element_bytes, target);
    a.componentType = component_type;
    a.count = count;
    a.type = type;
    model_.accessors.push_back(a);
    return int(model_.accessors.size() - 1);
  }

 private:
  tinygltf::Model& model_;
};

}  // namespace

Result<std::vector<uint8_t>> write_glb(const Humanoid& h) {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "spherig make_humanoid";
  Builder b(model);
  const Skeleton& sk = h.skeleton;
  const size_t n = h.mesh.positions.size();

  std::vector<float> positions, normals, weights;
  std::vector<uint16_t> joints;
  for (size_t v = 0; v < n; ++v) {
    for (int c = 0; c < 3; ++c) positions.push_back(h.mesh.positions[v][c]);
    for (int c = 0; c < 3; ++c) normals.push_back(h.normals[v][c]);
    for (int c = 0; c < 4; ++c) weights.push_back(h.weights.weights[v][c]);
    for (int c = 0; c < 4; ++c) joints.push_back(h.weights.joints[v][c]);
  }
  std::vector<uint32_t> indices;
  for (const auto& t : h.mesh.triangles) indices.insert(indices.end(), {t.x, t.y, t.z});

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = b.floats(positions, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, true);
  prim.attributes["NORMAL"] = b.floats(normals, 3, TINYGLTF_TYPE_VEC3, kArrayBuffer, false);
  prim.attributes["JOINTS_0"] = b.integers(joints.data(), n, 8, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_VEC4, kArrayBuffer);
  prim.attributes["WEIGHTS_0"] = b.floats(weights, 4, TINYGLTF_TYPE_VEC4, kArrayBuffer, false);
  prim.indices = b.integers(indices.data(), indices.size(), 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                            kElementArrayBuffer);
  prim.material = 0;
  tinygltf::Mesh mesh;
  mesh.name = "HumanoidBody";
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);

  tinygltf::Material skin_material;
  skin_material.name = "Skin";
  skin_material.pbrMetallicRoughness.baseColorFactor = {0.80, 0.62, 0.50, 1.0};
  skin_material.pbrMetallicRoughness.metallicFactor = 0.0;
  skin_material.pbrMetallicRoughness.roughnessFactor = 0.8;
  model.materials.push_back(skin_material);

  // Joint nodes 0 .. J-1 (same order as the skeleton), then the mesh node.
  for (uint32_t j = 0; j < sk.size(); ++j) {
    tinygltf::Node node;
    node.name = sk.names[j];
    const glm::dvec3 t = sk.parents[j] < 0 ? sk.rest_positions[j] : sk.rest_positions[j] - sk.rest_positions[size_t(sk.parents[j])];
    node.translation = {double(float(t.x)), double(float(t.y)), double(float(t.z))};
    for (uint32_t c = 0; c < sk.size(); ++c)
      if (sk.parents[c] == int(j)) node.children.push_back(int(c));
    model.nodes.push_back(node);
  }
  std::vector<float> ibm;
  for (uint32_t j = 0; j < sk.size(); ++j) {
    // Rest frames are axis-aligned: the inverse bind matrix is a translation (column-major).
    const glm::vec3 t(-sk.rest_positions[j]);
    ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, t.x, t.y, t.z, 1});
  }
  tinygltf::Skin skin;
  skin.name = "HumanoidSkeleton";
  skin.inverseBindMatrices = b.floats(ibm, 16, TINYGLTF_TYPE_MAT4, -1, false);
  skin.skeleton = kHips;
  for (uint32_t j = 0; j < sk.size(); ++j) skin.joints.push_back(int(j));
  model.skins.push_back(skin);
  tinygltf::Node body;
  body.name = "Humanoid";
  body.mesh = 0;
  body.skin = 0;
  model.nodes.push_back(body);

  for (const Clip& clip : h.clips) {
    tinygltf::Animation anim;
    anim.name = clip.name;
    std::vector<float> times;
    for (size_t f = 0; f < clip.frames.size(); ++f) times.push_back(float(double(f) / kClipFps));
    const int input = b.floats(times, 1, TINYGLTF_TYPE_SCALAR, -1, true);
    auto channel = [&anim, input](int output, int node, const char* path) {
      tinygltf::AnimationSampler s;
      s.input = input;
      s.output = output;
      s.interpolation = "LINEAR";
      anim.samplers.push_back(s);
      tinygltf::AnimationChannel c;
      c.sampler = int(anim.samplers.size() - 1);
      c.target_node = node;
      c.target_path = path;
      anim.channels.push_back(c);
    };
    std::vector<float> root;
    for (const Pose& p : clip.frames)
      for (int c = 0; c < 3; ++c) root.push_back(float(p.root_translation[c]));
    channel(b.floats(root, 3, TINYGLTF_TYPE_VEC3, -1, false), kHips, "translation");
    for (uint32_t j = 0; j < sk.size(); ++j) {
      std::vector<float> q;
      for (const Pose& p : clip.frames) {
        const glm::dquat r = p.rotations[j];
        q.insert(q.end(), {float(r.x), float(r.y), float(r.z), float(r.w)});
      }
      channel(b.floats(q, 4, TINYGLTF_TYPE_VEC4, -1, false), int(j), "rotation");
    }
    if (clip.key_frame >= 0) {
      tinygltf::Value::Object extras;
      extras["contact_time"] = tinygltf::Value(double(clip.key_frame) / kClipFps);
      tinygltf::Value::Array parts;
      for (const auto& side : contact_parts(clip.name)) {
        tinygltf::Value::Array names;
        for (const auto& name : side) names.emplace_back(name);
        parts.emplace_back(std::move(names));
      }
      extras["contact_parts"] = tinygltf::Value(std::move(parts));
      anim.extras = tinygltf::Value(std::move(extras));
    }
    model.animations.push_back(anim);
  }

  tinygltf::Scene scene;
  scene.name = "Scene";
  scene.nodes = {kHips, int(sk.size())};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ostringstream out;
  tinygltf::TinyGLTF gltf;
  if (!gltf.WriteGltfSceneToStream(&model, out, false, true)) return Error{"write_glb: tinygltf could not serialise the model"};
  const std::string s = out.str();
  return std::vector<uint8_t>(s.begin(), s.end());
}

Status write_glb_file(const Humanoid& humanoid, const std::string& path) {
  auto bytes = write_glb(humanoid);
  if (!bytes) return bytes.error();
  std::ofstream f(path, std::ios::binary);
  if (!f) return Error{path + ": cannot open for writing"};
  f.write(reinterpret_cast<const char*>(bytes.value().data()), std::streamsize(bytes.value().size()));
  if (!f) return Error{path + ": write failed"};
  return {};
}

}  // namespace spherig::humanoid
