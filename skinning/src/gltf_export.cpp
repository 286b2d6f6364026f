// Animated glTF export (issue 7): the source model through tinygltf, sphere nodes, materials,
// one shared sphere geometry and animation tracks appended (glTF 2.0 §3.11 animations: LINEAR
// translation and scale, STEP scale for the contact child).
#include "spherig/gltf_export.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include <tiny_gltf.h>
#include <unistd.h>

#include "spherig/renderer.h"

namespace spherig {
namespace {

constexpr float kContactScale = 1.02f;

bool finite(const Sphere& s) {
  return std::isfinite(s.center.x) && std::isfinite(s.center.y) && std::isfinite(s.center.z) &&
         std::isfinite(s.radius) && s.radius >= 0.0f;
}

// Appends raw floats or indices to buffers[0] as a new buffer view; returns its index.
class BufferWriter {
 public:
  explicit BufferWriter(tinygltf::Model& model) : model_(model) {}

  int view(const void* data, size_t bytes, int target) {
    std::vector<unsigned char>& buffer = model_.buffers[0].data;
    while (buffer.size() % 4) buffer.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buffer.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buffer.insert(buffer.end(), p, p + bytes);
    model_.bufferViews.push_back(v);
    return int(model_.bufferViews.size() - 1);
  }

  // A float accessor of `count` elements of `type` (TINYGLTF_TYPE_*), `width` floats each.
  int floats(const std::vector<float>& values, int type, int width, int target, bool min_max) {
    tinygltf::Accessor a;
    a.bufferView = view(values.data(), values.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = type;
    a.count = values.size() / size_t(width);
    if (min_max) {
      a.minValues.assign(size_t(width), INFINITY);
      a.maxValues.assign(size_t(width), -INFINITY);
      for (size_t i = 0; i < values.size(); ++i) {
        a.minValues[i % size_t(width)] = std::min(a.minValues[i % size_t(width)], double(values[i]));
        a.maxValues[i % size_t(width)] = std::max(a.maxValues[i % size_t(width)], double(values[i]));
      }
    }
    model_.accessors.push_back(a);
    return int(model_.accessors.size() - 1);
  }

 private:
  tinygltf::Model& model_;
};

// Unit UV sphere with single pole vertices: 2 + (rings - 1)·segments vertices.
void unit_sphere(uint32_t rings, uint32_t segments, std::vector<float>& positions, std::vector<uint16_t>& indices) {
  const float pi = 3.14159265358979f;
  positions = {0.0f, 1.0f, 0.0f};
  for (uint32_t r = 1; r < rings; ++r) {
    const float phi = pi * float(r) / float(rings);
    for (uint32_t s = 0; s < segments; ++s) {
      const float theta = 2.0f * pi * float(s) / float(segments);
      glm::vec3 p(std::sin(phi) * std::sin(theta), std::cos(phi), std::sin(phi) * std::cos(theta));
      p = glm::normalize(p);
      positions.insert(positions.end(), {p.x, p.y, p.z});
    }
  }
  positions.insert(positions.end(), {0.0f, -1.0f, 0.0f});
  const uint16_t bottom = uint16_t(1 + (rings - 1) * segments);
  auto ring = [&](uint32_t r, uint32_t s) { return uint16_t(1 + (r - 1) * segments + s % segments); };
  for (uint32_t s = 0; s < segments; ++s) {  // counter-clockwise seen from outside
    indices.insert(indices.end(), {0, ring(1, s), ring(1, s + 1)});
    for (uint32_t r = 1; r + 1 < rings; ++r)
      indices.insert(indices.end(), {ring(r, s), ring(r + 1, s), ring(r + 1, s + 1), ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
    indices.insert(indices.end(), {ring(rings - 1, s), bottom, ring(rings - 1, s + 1)});
  }
}

}  // namespace

Status export_gltf_with_spheres(const std::string& source, const SphereExport& e, const std::string& output) {
  const size_t n = e.rest.size();
  if (e.colour.size() != n || e.names.size() != n || (!e.rest_contact.empty() && e.rest_contact.size() != n))
    return Error{"export: per-sphere arrays of different sizes (" + std::to_string(n) + " rest spheres)"};
  for (size_t k = 0; k < n; ++k)
    if (!finite(e.rest[k])) return Error{"export: rest sphere " + std::to_string(k) + ": non-finite or negative"};

  tinygltf::TinyGLTF io;
  io.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                       void*) { return true; },
                    nullptr);
  tinygltf::Model model;
  std::string err, warn;
  std::FILE* probe = std::fopen(source.c_str(), "rb");
  if (!probe) return Error{source + ": cannot open for reading"};
  char magic[4] = {};
  const bool binary = std::fread(magic, 1, 4, probe) == 4 && std::memcmp(magic, "glTF", 4) == 0;
  std::fclose(probe);
  const bool loaded = binary ? io.LoadBinaryFromFile(&model, &err, &warn, source)
                             : io.LoadASCIIFromFile(&model, &err, &warn, source);
  if (!loaded) return Error{source + ": " + err};
  if (model.buffers.empty()) return Error{source + ": no buffers"};
  if (model.scenes.empty()) return Error{source + ": no scenes"};
  model.buffers[0].uri.clear();  // its data goes to the GLB binary chunk
  for (size_t c = 0; c < e.clips.size(); ++c) {
    const SphereClipTrack& t = e.clips[c];
    const std::string where = "export: clip track " + std::to_string(c);
    if (t.animation >= model.animations.size())
      return Error{where + ": animation " + std::to_string(t.animation) + " out of range (" +
                   std::to_string(model.animations.size()) + " animations)"};
    if (t.times.empty() || t.spheres.size() != t.times.size() * n || t.contact.size() != t.spheres.size())
      return Error{where + ": " + std::to_string(t.times.size()) + " times, " + std::to_string(t.spheres.size()) +
                   " spheres, " + std::to_string(t.contact.size()) + " contact flags for " + std::to_string(n) +
                   " spheres per frame"};
    for (size_t i = 0; i < t.times.size(); ++i)
      if (!std::isfinite(t.times[i]) || (i > 0 && !(t.times[i] > t.times[i - 1])))
        return Error{where + ": times[" + std::to_string(i) + "] not finite or not increasing"};
    for (size_t i = 0; i < t.spheres.size(); ++i)
      if (!finite(t.spheres[i]))
        return Error{where + ": frame " + std::to_string(i / std::max<size_t>(1, n)) + " sphere " +
                     std::to_string(i % std::max<size_t>(1, n)) + ": non-finite or negative"};
  }

  BufferWriter writer(model);
  // The shared geometry: a unit sphere, normals = positions.
  std::vector<float> positions;
  std::vector<uint16_t> indices;
  unit_sphere(8, 12, positions, indices);
  const int position_accessor = writer.floats(positions, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  const int normal_accessor = writer.floats(positions, TINYGLTF_TYPE_VEC3, 3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  tinygltf::Accessor index_accessor;
  index_accessor.bufferView =
      writer.view(indices.data(), indices.size() * sizeof(uint16_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  index_accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  index_accessor.type = TINYGLTF_TYPE_SCALAR;
  index_accessor.count = indices.size();
  model.accessors.push_back(index_accessor);
  const int index_id = int(model.accessors.size() - 1);

  // One material and mesh per colour used, plus the contact ones.
  auto add_mesh = [&](const std::string& name, const glm::vec3& colour) {
    tinygltf::Material m;
    m.name = name;
    m.pbrMetallicRoughness.baseColorFactor = {colour.r, colour.g, colour.b, 1.0};
    m.pbrMetallicRoughness.metallicFactor = 0.0;
    m.pbrMetallicRoughness.roughnessFactor = 0.6;
    model.materials.push_back(m);
    tinygltf::Primitive p;
    p.attributes["POSITION"] = position_accessor;
    p.attributes["NORMAL"] = normal_accessor;
    p.indices = index_id;
    p.material = int(model.materials.size() - 1);
    p.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh mesh;
    mesh.name = name;
    mesh.primitives.push_back(p);
    model.meshes.push_back(mesh);
    return int(model.meshes.size() - 1);
  };
  std::map<uint32_t, int> colour_mesh;
  for (uint32_t c : e.colour)
    if (!colour_mesh.count(c)) colour_mesh[c] = add_mesh("spherig_colour_" + std::to_string(c), palette_colour(c));
  const int contact_mesh = add_mesh("spherig_contact", kContactColour);

  tinygltf::Scene& scene = model.scenes[size_t(model.defaultScene >= 0 ? model.defaultScene : 0)];
  std::vector<int> sphere_node(n), contact_node(n);
  for (size_t k = 0; k < n; ++k) {
    tinygltf::Node contact;
    contact.name = "sphere_" + std::to_string(k) + "_contact";
    contact.mesh = contact_mesh;
    const float cs = !e.rest_contact.empty() && e.rest_contact[k] ? kContactScale : 0.0f;
    contact.scale = {cs, cs, cs};
    model.nodes.push_back(contact);
    contact_node[k] = int(model.nodes.size() - 1);
    tinygltf::Node node;
    node.name = "sphere_" + std::to_string(k) + "_" + e.names[k];
    node.mesh = colour_mesh[e.colour[k]];
    node.translation = {e.rest[k].center.x, e.rest[k].center.y, e.rest[k].center.z};
    node.scale = {e.rest[k].radius, e.rest[k].radius, e.rest[k].radius};
    node.children.push_back(contact_node[k]);
    model.nodes.push_back(node);
    sphere_node[k] = int(model.nodes.size() - 1);
    scene.nodes.push_back(sphere_node[k]);
  }

  for (const SphereClipTrack& t : e.clips) {
    tinygltf::Animation& animation = model.animations[t.animation];
    const int input = writer.floats(t.times, TINYGLTF_TYPE_SCALAR, 1, 0, true);
    const size_t frames = t.times.size();
    std::vector<float> translation(3 * frames), scale(3 * frames), contact(3 * frames);
    auto channel = [&](int node, const char* path, const std::vector<float>& values, const char* interpolation) {
      tinygltf::AnimationSampler sampler;
      sampler.input = input;
      sampler.output = writer.floats(values, TINYGLTF_TYPE_VEC3, 3, 0, false);
      sampler.interpolation = interpolation;
      animation.samplers.push_back(sampler);
      tinygltf::AnimationChannel ch;
      ch.sampler = int(animation.samplers.size() - 1);
      ch.target_node = node;
      ch.target_path = path;
      animation.channels.push_back(ch);
    };
    for (size_t k = 0; k < n; ++k) {
      for (size_t f = 0; f < frames; ++f) {
        const Sphere& s = t.spheres[f * n + k];
        const float cs = t.contact[f * n + k] ? kContactScale : 0.0f;
        for (int i = 0; i < 3; ++i) {
          translation[3 * f + size_t(i)] = s.center[i];
          scale[3 * f + size_t(i)] = s.radius;
          contact[3 * f + size_t(i)] = cs;
        }
      }
      channel(sphere_node[k], "translation", translation, "LINEAR");
      channel(sphere_node[k], "scale", scale, "LINEAR");
      channel(contact_node[k], "scale", contact, "STEP");
    }
  }
  model.buffers[0].data.resize((model.buffers[0].data.size() + 3) & ~size_t(3), 0);
  if (model.asset.generator.empty()) model.asset.generator = "spherig";
  else model.asset.generator += " + spherig spheres";

  const std::string temp = output + ".tmp." + std::to_string(::getpid());
  if (!io.WriteGltfSceneToFile(&model, temp, /*embedImages=*/false, /*embedBuffers=*/true, /*prettyPrint=*/false,
                               /*writeBinary=*/true)) {
    std::remove(temp.c_str());
    return Error{output + ": cannot write"};
  }
  std::error_code ec;
  std::filesystem::rename(temp, output, ec);
  if (ec) {
    std::remove(temp.c_str());
    return Error{output + ": " + ec.message()};
  }
  return {};
}

}  // namespace spherig
