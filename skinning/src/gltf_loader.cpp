// glTF 2.0 loading on tinygltf. Implements the glTF 2.0 specification (Khronos, 2021):
// §3.6 accessors (component types, normalisation, byte strides, sparse), §3.7.2 skins and the
// rule that the skinned mesh node's transform is ignored, §3.7.2.1 joint influences,
// §3.11 animations, Appendix C interpolation. tinygltf only parses; every index, range and
// value is checked here before use, so a malformed file yields an Error, never a crash.
#include "spherig/gltf_loader.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "spherig/transform.h"

namespace spherig {
namespace {

// Fixed influence counts: JOINTS_0 alone gives 4; any further set gives 8 (keeping the largest).
constexpr uint32_t kBaseInfluences = 4;
constexpr uint32_t kMaxInfluences = 8;
// Largest element count accepted for one accessor; larger is certainly malformed here.
constexpr uint64_t kMaxAccessorCount = uint64_t(1) << 28;

std::string idx(std::string_view array, uint64_t i) {
  return std::string(array) + "[" + std::to_string(i) + "]";
}

// Everything the readers need: the parsed model, the file name for messages, and the
// warnings collected so far.
class Reader {
 public:
  Reader(const tinygltf::Model& model, std::string file) : m(model), file_(std::move(file)) {}

  const tinygltf::Model& m;

  Error error(const std::string& object, const std::string& problem) const {
    return Error{file_ + ": " + object + ": " + problem};
  }
  void warn(std::string message) { warnings.push_back(std::move(message)); }
  std::vector<std::string> warnings;

 private:
  std::string file_;
};

int component_size(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

int component_count(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4: return 4;
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

const char* type_name(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "unknown type";
  }
}

// Reads one component at `p`, applying glTF normalisation (§3.11, "normalized").
double read_component(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(double(v) / 127.0, -1.0) : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? double(v) / 255.0 : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(double(v) / 32767.0, -1.0) : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? double(v) / 65535.0 : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return double(v);
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return double(v);
    }
  }
}

// Bytes [offset, offset + length) of the buffer behind `view`, checked. The error message
// names the buffer view but not the file: callers prefix the object that uses it.
Result<std::pair<const unsigned char*, uint64_t>> view_bytes(const Reader& r, int view) {
  const std::string name = idx("bufferViews", uint64_t(view));
  if (view < 0 || size_t(view) >= r.m.bufferViews.size())
    return Error{name + " does not exist (" + std::to_string(r.m.bufferViews.size()) + " buffer views)"};
  const tinygltf::BufferView& bv = r.m.bufferViews[size_t(view)];
  if (bv.buffer < 0 || size_t(bv.buffer) >= r.m.buffers.size())
    return Error{name + ": buffer " + std::to_string(bv.buffer) + " does not exist"};
  const tinygltf::Buffer& buffer = r.m.buffers[size_t(bv.buffer)];
  const uint64_t size = buffer.data.size();
  if (bv.byteLength == 0) return Error{name + ": byteLength is 0"};
  if (uint64_t(bv.byteOffset) > size || uint64_t(bv.byteLength) > size - bv.byteOffset)
    return Error{name + ": bytes " + std::to_string(bv.byteOffset) + ".." +
                 std::to_string(uint64_t(bv.byteOffset) + bv.byteLength) + " run past the end of " +
                 idx("buffers", uint64_t(bv.buffer)) + " (" + std::to_string(size) + " bytes)"};
  return std::pair{buffer.data.data() + bv.byteOffset, uint64_t(bv.byteLength)};
}

// A decoded accessor: count elements of `components` doubles each.
struct AccessorData {
  std::vector<double> values;
  uint32_t count = 0;
  uint32_t components = 0;
};

// Reads accessor `index` as doubles (normalised integers mapped to [0,1] or [-1,1]), with
// every bound checked and sparse substitution applied. All values must be finite.
// Messages name `role` (the referring object) and the accessor.
Result<AccessorData> read_accessor(const Reader& r, const std::string& role, int index) {
  const std::string name = role + " (" + idx("accessors", uint64_t(index)) + ")";
  if (index < 0 || size_t(index) >= r.m.accessors.size())
    return r.error(role, idx("accessors", uint64_t(index)) + " does not exist (" +
                             std::to_string(r.m.accessors.size()) + " accessors)");
  const tinygltf::Accessor& a = r.m.accessors[size_t(index)];
  const int csize = component_size(a.componentType);
  const int ncomp = component_count(a.type);
  if (csize == 0) return r.error(name, "invalid componentType " + std::to_string(a.componentType));
  if (ncomp == 0) return r.error(name, "invalid type " + std::to_string(a.type));
  if (a.count == 0) return r.error(name, "count is 0");
  if (a.count > kMaxAccessorCount)
    return r.error(name, "count " + std::to_string(a.count) + " is implausibly large");
  if (csize < 4 && (a.type == TINYGLTF_TYPE_MAT2 || a.type == TINYGLTF_TYPE_MAT3))
    return r.error(name, "padded small-component matrices are not supported");

  AccessorData out;
  out.count = uint32_t(a.count);
  out.components = uint32_t(ncomp);
  out.values.assign(uint64_t(a.count) * uint64_t(ncomp), 0.0);
  const uint64_t element_size = uint64_t(csize) * uint64_t(ncomp);

  if (a.bufferView >= 0) {
    auto bytes = view_bytes(r, a.bufferView);
    if (!bytes) return r.error(name, bytes.error().message);
    const auto [data, length] = bytes.value();
    const tinygltf::BufferView& bv = r.m.bufferViews[size_t(a.bufferView)];
    uint64_t stride = element_size;
    if (bv.byteStride != 0) {
      if (bv.byteStride < element_size || bv.byteStride > 252 || bv.byteStride % 4 != 0)
        return r.error(name, "byteStride " + std::to_string(bv.byteStride) + " of " +
                                 idx("bufferViews", uint64_t(a.bufferView)) +
                                 " is invalid for " + std::to_string(element_size) +
                                 "-byte elements");
      stride = bv.byteStride;
    }
    if (a.byteOffset % uint64_t(csize) != 0)
      return r.error(name, "byteOffset " + std::to_string(a.byteOffset) +
                               " is not a multiple of the component size");
    const uint64_t end = uint64_t(a.byteOffset) + stride * (uint64_t(a.count) - 1) + element_size;
    if (uint64_t(a.byteOffset) > length || end > length)
      return r.error(name, std::to_string(a.count) + " elements from byteOffset " +
                               std::to_string(a.byteOffset) + " need " + std::to_string(end) +
                               " bytes but " + idx("bufferViews", uint64_t(a.bufferView)) +
                               " has " + std::to_string(length));
    for (uint64_t e = 0; e < a.count; ++e) {
      const unsigned char* p = data + a.byteOffset + e * stride;
      for (int c = 0; c < ncomp; ++c)
        out.values[e * uint64_t(ncomp) + uint64_t(c)] =
            read_component(p + c * csize, a.componentType, a.normalized);
    }
  }

  if (a.sparse.isSparse) {
    const std::string sname = name + ".sparse";
    const auto& s = a.sparse;
    if (s.count <= 0 || uint64_t(s.count) > a.count)
      return r.error(sname, "count " + std::to_string(s.count) + " is not in 1.." +
                                std::to_string(a.count));
    const int isize = component_size(s.indices.componentType);
    if (isize == 0 || s.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
        s.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
        s.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
      return r.error(sname + ".indices", "invalid componentType " +
                                             std::to_string(s.indices.componentType));
    auto ibytes = view_bytes(r, s.indices.bufferView);
    if (!ibytes) return r.error(sname + ".indices", ibytes.error().message);
    auto vbytes = view_bytes(r, s.values.bufferView);
    if (!vbytes) return r.error(sname + ".values", vbytes.error().message);
    const uint64_t n = uint64_t(s.count);
    if (s.indices.byteOffset < 0 || s.values.byteOffset < 0 ||
        uint64_t(s.indices.byteOffset) + n * uint64_t(isize) > ibytes.value().second)
      return r.error(sname + ".indices", "out of the bounds of its buffer view");
    if (uint64_t(s.values.byteOffset) + n * element_size > vbytes.value().second)
      return r.error(sname + ".values", "out of the bounds of its buffer view");
    const unsigned char* ip = ibytes.value().first + s.indices.byteOffset;
    const unsigned char* vp = vbytes.value().first + s.values.byteOffset;
    double previous = -1.0;
    for (uint64_t k = 0; k < n; ++k) {
      const double target = read_component(ip + k * uint64_t(isize), s.indices.componentType, false);
      if (target >= double(a.count) || target <= previous)
        return r.error(sname + ".indices", "index " + std::to_string(uint64_t(target)) +
                                               " at position " + std::to_string(k) +
                                               " is out of range or not increasing");
      previous = target;
      for (int c = 0; c < ncomp; ++c)
        out.values[uint64_t(target) * uint64_t(ncomp) + uint64_t(c)] =
            read_component(vp + k * element_size + uint64_t(c * csize), a.componentType,
                           a.normalized);
    }
  } else if (a.bufferView < 0) {
    // glTF: an accessor without bufferView (and no sparse) is all zeros. Nothing to read.
  }

  for (size_t i = 0; i < out.values.size(); ++i)
    if (!std::isfinite(out.values[i]))
      return r.error(name, "element " + std::to_string(i / size_t(ncomp)) +
                               " is not finite (NaN or Inf)");
  return out;
}

// Reads an accessor and checks its type against what the reader expects.
Result<AccessorData> read_typed(const Reader& r, const std::string& role, int index, int type,
                                std::initializer_list<int> component_types) {
  if (index >= 0 && size_t(index) < r.m.accessors.size()) {
    const tinygltf::Accessor& a = r.m.accessors[size_t(index)];
    const std::string name = role + " (" + idx("accessors", uint64_t(index)) + ")";
    if (a.type != type)
      return r.error(name, std::string("type is ") + type_name(a.type) + ", expected " + type_name(type));
    if (std::find(component_types.begin(), component_types.end(), a.componentType) ==
        component_types.end())
      return r.error(name, "componentType " + std::to_string(a.componentType) + " is not allowed here");
  }
  return read_accessor(r, role, index);
}

// Local transform of node `n`, checked: TRS components finite, rotation not zero.
Result<std::pair<Transform, glm::mat4>> node_transform(const Reader& r, size_t n) {
  const tinygltf::Node& node = r.m.nodes[n];
  const std::string name = idx("nodes", n);
  auto finite = [](const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
  };
  if (!finite(node.matrix) || !finite(node.translation) || !finite(node.rotation) ||
      !finite(node.scale))
    return r.error(name, "transform is not finite (NaN or Inf)");
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) return r.error(name, "matrix does not have 16 elements");
    glm::mat4 m(1.0f);
    for (int i = 0; i < 16; ++i) glm::value_ptr(m)[i] = float(node.matrix[size_t(i)]);
    return std::pair{decompose(m), m};
  }
  Transform t;
  if (!node.translation.empty()) {
    if (node.translation.size() != 3) return r.error(name, "translation does not have 3 elements");
    t.translation = glm::vec3(float(node.translation[0]), float(node.translation[1]),
                              float(node.translation[2]));
  }
  if (!node.rotation.empty()) {
    if (node.rotation.size() != 4) return r.error(name, "rotation does not have 4 elements");
    glm::quat q(float(node.rotation[3]), float(node.rotation[0]), float(node.rotation[1]),
                float(node.rotation[2]));
    const float len = glm::length(q);
    if (!(len > 1e-6f)) return r.error(name, "rotation quaternion has zero length");
    t.rotation = q / len;
  }
  if (!node.scale.empty()) {
    if (node.scale.size() != 3) return r.error(name, "scale does not have 3 elements");
    t.scale = glm::vec3(float(node.scale[0]), float(node.scale[1]), float(node.scale[2]));
  }
  return std::pair{t, compose(t)};
}

// The node forest: parents checked (one parent each, no cycles), an order where parents come
// before children, and world matrices of every node.
struct NodeGraph {
  std::vector<int32_t> parent;
  std::vector<uint32_t> order;  // depth-first preorder from the roots
  std::vector<Transform> local;
  std::vector<glm::mat4> local_matrix;
  std::vector<glm::mat4> world;
  std::vector<uint32_t> roots;           // the chosen scene's root nodes
  std::vector<bool> in_scene;            // reachable from the chosen scene's roots
};

Result<NodeGraph> build_graph(Reader& r, const LoadOptions& options) {
  const size_t n = r.m.nodes.size();
  NodeGraph g;
  g.parent.assign(n, -1);
  for (size_t i = 0; i < n; ++i) {
    for (int c : r.m.nodes[i].children) {
      if (c < 0 || size_t(c) >= n)
        return r.error(idx("nodes", i), "child " + std::to_string(c) + " does not exist (" +
                                            std::to_string(n) + " nodes)");
      if (size_t(c) == i) return r.error(idx("nodes", i), "is its own child (recursive node graph)");
      if (g.parent[size_t(c)] != -1)
        return r.error(idx("nodes", size_t(c)),
                       "has two parents, nodes[" + std::to_string(g.parent[size_t(c)]) +
                           "] and nodes[" + std::to_string(i) + "] (node graph is not a tree)");
      g.parent[size_t(c)] = int32_t(i);
    }
  }
  // With one parent per node, a cycle is a parent chain that never reaches a root.
  std::vector<uint8_t> state(n, 0);  // 0 unseen, 1 on the current chain, 2 reaches a root
  std::vector<size_t> chain;
  for (size_t i = 0; i < n; ++i) {
    chain.clear();
    size_t v = i;
    while (state[v] == 0) {
      state[v] = 1;
      chain.push_back(v);
      if (g.parent[v] < 0) break;
      v = size_t(g.parent[v]);
    }
    if (state[v] == 1 && g.parent[v] >= 0)
      return r.error(idx("nodes", v), "is its own ancestor (recursive node graph)");
    for (size_t c : chain) state[c] = 2;
  }

  // Scene choice.
  if (!r.m.scenes.empty()) {
    int scene = options.scene >= 0 ? options.scene : (r.m.defaultScene >= 0 ? r.m.defaultScene : 0);
    if (size_t(scene) >= r.m.scenes.size())
      return r.error(idx("scenes", uint64_t(scene)),
                     "does not exist (" + std::to_string(r.m.scenes.size()) + " scenes)");
    for (int root : r.m.scenes[size_t(scene)].nodes) {
      if (root < 0 || size_t(root) >= n)
        return r.error(idx("scenes", uint64_t(scene)),
                       "root node " + std::to_string(root) + " does not exist");
      if (g.parent[size_t(root)] >= 0)
        return r.error(idx("scenes", uint64_t(scene)),
                       "root " + idx("nodes", uint64_t(root)) + " has a parent");
      if (std::find(g.roots.begin(), g.roots.end(), uint32_t(root)) != g.roots.end())
        return r.error(idx("scenes", uint64_t(scene)),
                       "lists " + idx("nodes", uint64_t(root)) + " twice");
      g.roots.push_back(uint32_t(root));
    }
  } else {
    if (options.scene >= 0) return r.error(idx("scenes", uint64_t(options.scene)), "the file has no scenes");
    r.warn("the file has no scenes: using every root node");
    for (size_t i = 0; i < n; ++i)
      if (g.parent[i] < 0) g.roots.push_back(uint32_t(i));
  }

  g.local.resize(n);
  g.local_matrix.resize(n);
  g.world.assign(n, glm::mat4(1.0f));
  g.in_scene.assign(n, false);
  for (size_t i = 0; i < n; ++i) {
    auto t = node_transform(r, i);
    if (!t) return Error{t.error().message};
    g.local[i] = t.value().first;
    g.local_matrix[i] = t.value().second;
  }
  // Preorder over every tree (scene roots first), iterative: a deep chain cannot blow the stack.
  std::vector<uint32_t> all_roots = g.roots;
  for (size_t i = 0; i < n; ++i)
    if (g.parent[i] < 0 && std::find(g.roots.begin(), g.roots.end(), uint32_t(i)) == g.roots.end())
      all_roots.push_back(uint32_t(i));
  std::vector<uint32_t> stack;
  for (size_t ri = 0; ri < all_roots.size(); ++ri) {
    const bool scene_tree = ri < g.roots.size();
    stack.push_back(all_roots[ri]);
    while (!stack.empty()) {
      const uint32_t v = stack.back();
      stack.pop_back();
      g.order.push_back(v);
      g.in_scene[v] = scene_tree;
      g.world[v] = g.parent[v] < 0 ? g.local_matrix[v] : g.world[size_t(g.parent[v])] * g.local_matrix[v];
      const auto& children = r.m.nodes[v].children;
      for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(uint32_t(*it));
    }
  }
  return g;
}

// One primitive decoded into local (per-primitive) vertex indices.
struct PrimitiveData {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // empty when absent
  std::vector<glm::uvec3> triangles;
  // Influence sets: per set, 4 (joint, weight) pairs per vertex.
  std::vector<std::vector<uint32_t>> joint_sets;
  std::vector<std::vector<float>> weight_sets;
};

// Decodes meshes[mesh].primitives[prim]. Returns false in `*skipped` for non-triangle modes.
Result<PrimitiveData> read_primitive(Reader& r, size_t mesh, size_t prim, bool skinned,
                                     bool* skipped, bool* morphs) {
  const tinygltf::Primitive& p = r.m.meshes[mesh].primitives[prim];
  const std::string name = idx("meshes", mesh) + "." + idx("primitives", prim);
  *skipped = false;
  PrimitiveData out;
  const int mode = p.mode < 0 ? TINYGLTF_MODE_TRIANGLES : p.mode;
  if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE ||
      mode == TINYGLTF_MODE_LINE_LOOP || mode == TINYGLTF_MODE_LINE_STRIP) {
    r.warn(name + ": points/lines primitive (mode " + std::to_string(mode) + ") skipped");
    *skipped = true;
    return out;
  }
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN)
    return r.error(name, "invalid mode " + std::to_string(mode));
  if (!p.targets.empty()) *morphs = true;

  auto attribute = [&](const char* key) {
    auto it = p.attributes.find(key);
    return it == p.attributes.end() ? -1 : it->second;
  };
  const int pos_index = attribute("POSITION");
  if (pos_index < 0) return r.error(name, "has no POSITION attribute");
  auto pos = read_typed(r, name + ".attributes.POSITION", pos_index, TINYGLTF_TYPE_VEC3,
                        {TINYGLTF_COMPONENT_TYPE_FLOAT});
  if (!pos) return Error{pos.error().message};
  const uint32_t count = pos.value().count;
  out.positions.resize(count);
  for (uint32_t v = 0; v < count; ++v)
    out.positions[v] = glm::vec3(float(pos.value().values[v * 3]), float(pos.value().values[v * 3 + 1]),
                                 float(pos.value().values[v * 3 + 2]));
  auto check_count = [&](const AccessorData& d, const std::string& role) -> Status {
    if (d.count != count)
      return r.error(role, "count " + std::to_string(d.count) + " differs from POSITION count " +
                               std::to_string(count));
    return {};
  };

  if (int ni = attribute("NORMAL"); ni >= 0) {
    const std::string role = name + ".attributes.NORMAL";
    auto nrm = read_typed(r, role, ni, TINYGLTF_TYPE_VEC3, {TINYGLTF_COMPONENT_TYPE_FLOAT});
    if (!nrm) return Error{nrm.error().message};
    if (Status s = check_count(nrm.value(), role); !s) return Error{s.message()};
    out.normals.resize(count);
    bool zero = false;
    for (uint32_t v = 0; v < count; ++v) {
      glm::vec3 n(float(nrm.value().values[v * 3]), float(nrm.value().values[v * 3 + 1]),
                  float(nrm.value().values[v * 3 + 2]));
      const float len = glm::length(n);
      if (len > 0.0f) n /= len; else zero = true;
      out.normals[v] = n;
    }
    if (zero) r.warn(role + ": zero-length normals kept as zero");
  }

  if (skinned) {
    for (uint32_t set = 0;; ++set) {
      const std::string jkey = "JOINTS_" + std::to_string(set);
      const std::string wkey = "WEIGHTS_" + std::to_string(set);
      const int ji = attribute(jkey.c_str());
      const int wi = attribute(wkey.c_str());
      if (ji < 0 && wi < 0) break;
      if (ji < 0 || wi < 0)
        return r.error(name, (ji < 0 ? wkey + " without " + jkey : jkey + " without " + wkey));
      auto joints = read_typed(r, name + ".attributes." + jkey, ji, TINYGLTF_TYPE_VEC4,
                               {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
      if (!joints) return Error{joints.error().message};
      auto weights = read_typed(r, name + ".attributes." + wkey, wi, TINYGLTF_TYPE_VEC4,
                                {TINYGLTF_COMPONENT_TYPE_FLOAT,
                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                                 TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT});
      if (!weights) return Error{weights.error().message};
      if (Status s = check_count(joints.value(), name + ".attributes." + jkey); !s) return Error{s.message()};
      if (Status s = check_count(weights.value(), name + ".attributes." + wkey); !s) return Error{s.message()};
      const tinygltf::Accessor& wa = r.m.accessors[size_t(wi)];
      if (wa.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT && !wa.normalized)
        return r.error(name + ".attributes." + wkey, "integer weights must be normalized");
      std::vector<uint32_t> js(size_t(count) * 4);
      std::vector<float> ws(size_t(count) * 4);
      for (size_t k = 0; k < js.size(); ++k) {
        js[k] = uint32_t(joints.value().values[k]);
        ws[k] = float(weights.value().values[k]);
        if (ws[k] < 0.0f)
          return r.error(name + ".attributes." + wkey,
                         "vertex " + std::to_string(k / 4) + " has a negative weight");
      }
      out.joint_sets.push_back(std::move(js));
      out.weight_sets.push_back(std::move(ws));
    }
    if (out.joint_sets.empty()) return r.error(name, "skinned mesh primitive has no JOINTS_0/WEIGHTS_0");
  }

  // Indices (or the implicit 0..count-1), then triangles by mode.
  std::vector<uint32_t> indices;
  if (p.indices >= 0) {
    const std::string role = name + ".indices";
    auto ind = read_typed(r, role, p.indices, TINYGLTF_TYPE_SCALAR,
                          {TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                           TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT});
    if (!ind) return Error{ind.error().message};
    indices.resize(ind.value().count);
    for (uint32_t i = 0; i < ind.value().count; ++i) {
      const double v = ind.value().values[i];
      if (v >= double(count))
        return r.error(role + " (" + idx("accessors", uint64_t(p.indices)) + ")",
                       "index " + std::to_string(uint64_t(v)) + " at position " +
                           std::to_string(i) + " is past the vertex count " +
                           std::to_string(count));
      indices[i] = uint32_t(v);
    }
  } else {
    indices.resize(count);
    for (uint32_t i = 0; i < count; ++i) indices[i] = i;
  }
  const size_t ni = indices.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (ni % 3 != 0)
      return r.error(name, std::to_string(ni) + " indices is not a multiple of 3");
    out.triangles.reserve(ni / 3);
    for (size_t i = 0; i < ni; i += 3)
      out.triangles.emplace_back(indices[i], indices[i + 1], indices[i + 2]);
  } else {
    // Strips and fans (spec §3.7.2.1 "Primitive topology"); the degenerate triangles that
    // strips use for stitching are dropped.
    for (size_t i = 0; i + 2 < ni; ++i) {
      glm::uvec3 t = mode == TINYGLTF_MODE_TRIANGLE_STRIP
                         ? (i % 2 == 0 ? glm::uvec3(indices[i], indices[i + 1], indices[i + 2])
                                       : glm::uvec3(indices[i], indices[i + 2], indices[i + 1]))
                         : glm::uvec3(indices[i + 1], indices[i + 2], indices[0]);
      if (t.x != t.y && t.y != t.z && t.x != t.z) out.triangles.push_back(t);
    }
  }
  return out;
}

// Parser messages quote raw file bytes: keep a one-line, printable ASCII message.
std::string printable(std::string_view text) {
  std::string out;
  for (char c : text) out.push_back(c == '\n' ? ';' : (c >= 32 && c < 127) ? c : '?');
  while (!out.empty() && (out.back() == ';' || out.back() == ' ')) out.pop_back();
  return out;
}

// tinygltf reports a missing external buffer as "File not found : NAME": find which
// buffers[i] has that uri so the message names the glTF object.
std::string name_missing_buffer(std::span<const unsigned char> text, const std::string& err) {
  const std::string prefix = "File not found : ";
  if (err.rfind(prefix, 0) != 0) return err;
  std::string missing = err.substr(prefix.size());
  while (!missing.empty() && (missing.back() == '\n' || missing.back() == ' ')) missing.pop_back();
  const nlohmann::json j = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (j.is_discarded() || !j.contains("buffers") || !j["buffers"].is_array()) return err;
  for (size_t i = 0; i < j["buffers"].size(); ++i) {
    const auto& b = j["buffers"][i];
    if (b.is_object() && b.contains("uri") && b["uri"].is_string() &&
        b["uri"].get<std::string>() == missing)
      return idx("buffers", i) + ": external file \"" + missing + "\" not found";
  }
  return err;
}

// Reads the whole file.
Result<std::vector<unsigned char>> read_file_bytes(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    return Error{path + ": " + (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file")};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open for reading"};
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Error{path + ": read error"};
  return bytes;
}

// Checks a .glb's container structure before tinygltf sees it, and parses. External buffers
// are read relative to `base_dir`; with `base_dir` empty (memory input) none is read.
Result<tinygltf::Model> parse_bytes(std::span<const unsigned char> bytes, const std::string& path,
                                    const std::string& base_dir) {
  if (bytes.empty()) return Error{path + ": file is empty"};
  if (bytes.size() > std::numeric_limits<unsigned int>::max())
    return Error{path + ": file is too large"};

  tinygltf::TinyGLTF loader;
  if (base_dir.empty()) {
    // Memory input: no file system access at all (external URIs then fail as missing).
    tinygltf::FsCallbacks fs{};
    fs.FileExists = [](const std::string&, void*) { return false; };
    fs.ExpandFilePath = [](const std::string& p, void*) { return p; };
    fs.ReadWholeFile = [](std::vector<unsigned char>*, std::string* err, const std::string& p, void*) {
      if (err) *err += "external file \"" + p + "\" not readable from memory input\n";
      return false;
    };
    fs.WriteWholeFile = [](std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; };
    fs.user_data = nullptr;
    loader.SetFsCallbacks(fs);
  }
  // Images are irrelevant to skinning: skip decoding (and failing on) them.
  loader.SetImageLoader(
      [](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
         int, void*) { return true; },
      nullptr);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  if (binary) {
    auto u32 = [&](size_t at) {
      uint32_t v;
      std::memcpy(&v, bytes.data() + at, 4);
      return v;
    };
    if (bytes.size() < 20) return Error{path + ": GLB header: file is truncated (" + std::to_string(bytes.size()) + " bytes)"};
    if (u32(4) != 2) return Error{path + ": GLB header: version " + std::to_string(u32(4)) + ", expected 2"};
    const uint64_t length = u32(8);
    if (length > bytes.size())
      return Error{path + ": GLB header: declares " + std::to_string(length) + " bytes but the file has " +
                   std::to_string(bytes.size()) + " (truncated)"};
    const uint64_t json_length = u32(12);
    if (u32(16) != 0x4E4F534Au) return Error{path + ": GLB chunk 0: not a JSON chunk"};
    if (20 + json_length > length)
      return Error{path + ": GLB chunk 0: JSON chunk of " + std::to_string(json_length) +
                   " bytes runs past the end of the file (truncated)"};
    uint64_t at = 20 + ((json_length + 3) & ~uint64_t(3));
    if (at < length) {
      if (at + 8 > length) return Error{path + ": GLB chunk 1: header is truncated"};
      const uint64_t bin_length = u32(size_t(at));
      if (at + 8 + bin_length > length)
        return Error{path + ": GLB chunk 1: BIN chunk of " + std::to_string(bin_length) +
                     " bytes runs past the end of the file (truncated)"};
    }
    ok = loader.LoadBinaryFromMemory(&model, &err, &warn, bytes.data(), unsigned(length), base_dir);
  } else {
    ok = loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(bytes.data()),
                                    unsigned(bytes.size()), base_dir);
  }
  if (!ok && !binary) err = name_missing_buffer(bytes, err);
  if (!ok) return Error{path + ": " + (err.empty() ? std::string("not a valid glTF file") : printable(err))};
  for (const std::string& ext : model.extensionsRequired)
    return Error{path + ": extensionsRequired: unsupported extension " + ext};
  return model;
}

// Opens the file and parses it (external buffers relative to its directory).
Result<tinygltf::Model> parse_file(const std::string& path) {
  auto bytes = read_file_bytes(path);
  if (!bytes) return bytes.error();
  std::error_code ec;
  std::string base_dir = std::filesystem::absolute(std::filesystem::path(path), ec).parent_path().string();
  if (base_dir.empty()) base_dir = ".";
  return parse_bytes(bytes.value(), path, base_dir);
}

// The parsed model of a file or of memory input (source.bytes set).
struct Source {
  std::string name;
  std::span<const unsigned char> bytes;
  bool memory = false;
};
Result<tinygltf::Model> parse_source(const Source& source) {
  return source.memory ? parse_bytes(source.bytes, source.name, "") : parse_file(source.name);
}

// Builds the skeleton (skin joints + their ancestors, preorder) for `skins`.
Result<std::vector<int32_t>> collect_skeleton(Reader& r, const NodeGraph& g,
                                              const std::vector<uint32_t>& skins,
                                              Skeleton& skeleton) {
  const size_t n = r.m.nodes.size();
  std::vector<bool> needed(n, false), joint(n, false);
  for (uint32_t s : skins) {
    const tinygltf::Skin& skin = r.m.skins[s];
    if (skin.joints.empty()) return r.error(idx("skins", s), "has no joints");
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      const int node = skin.joints[j];
      if (node < 0 || size_t(node) >= n)
        return r.error(idx("skins", s), "joints[" + std::to_string(j) + "] = " + std::to_string(node) +
                                            " is not a node (" + std::to_string(n) + " nodes)");
      joint[size_t(node)] = true;
      for (int32_t v = node; v >= 0 && !needed[size_t(v)]; v = g.parent[size_t(v)]) needed[size_t(v)] = true;
    }
  }
  std::vector<int32_t> to_skeleton(n, -1);
  for (uint32_t v : g.order) {
    if (!needed[v]) continue;
    SkeletonNode sn;
    sn.name = r.m.nodes[v].name.empty() ? "node" + std::to_string(v) : r.m.nodes[v].name;
    sn.parent = g.parent[v] < 0 ? -1 : to_skeleton[size_t(g.parent[v])];
    sn.gltf_node = v;
    sn.is_joint = joint[v];
    sn.rest = g.local[v];
    sn.rest_matrix = g.local_matrix[v];
    to_skeleton[v] = int32_t(skeleton.nodes.size());
    skeleton.nodes.push_back(std::move(sn));
  }
  return to_skeleton;
}

// Converts every animation into a Clip over skeleton nodes.
Status read_clips(Reader& r, const std::vector<int32_t>& to_skeleton, std::vector<Clip>& clips) {
  for (size_t a = 0; a < r.m.animations.size(); ++a) {
    const tinygltf::Animation& anim = r.m.animations[a];
    const std::string aname = idx("animations", a);
    Clip clip;
    clip.name = anim.name.empty() ? "clip" + std::to_string(a) : anim.name;
    clip.source = uint32_t(a);
    float lo = std::numeric_limits<float>::infinity(), hi = -lo;
    bool warned_weights = false;
    for (size_t c = 0; c < anim.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = anim.channels[c];
      const std::string cname = aname + "." + idx("channels", c);
      if (ch.target_path == "weights") {
        if (!warned_weights) r.warn(aname + ": morph target weights channels ignored");
        warned_weights = true;
        continue;
      }
      ChannelPath path;
      if (ch.target_path == "translation") path = ChannelPath::kTranslation;
      else if (ch.target_path == "rotation") path = ChannelPath::kRotation;
      else if (ch.target_path == "scale") path = ChannelPath::kScale;
      else return r.error(cname, "unknown target path \"" + ch.target_path + "\"");
      if (ch.target_node < 0 || size_t(ch.target_node) >= r.m.nodes.size())
        return r.error(cname, "target node " + std::to_string(ch.target_node) + " does not exist");
      if (ch.sampler < 0 || size_t(ch.sampler) >= anim.samplers.size())
        return r.error(cname, "sampler " + std::to_string(ch.sampler) + " does not exist");
      const tinygltf::AnimationSampler& smp = anim.samplers[size_t(ch.sampler)];
      const std::string sname = aname + "." + idx("samplers", size_t(ch.sampler));
      Channel out;
      out.path = path;
      if (smp.interpolation == "LINEAR" || smp.interpolation.empty()) out.interpolation = Interpolation::kLinear;
      else if (smp.interpolation == "STEP") out.interpolation = Interpolation::kStep;
      else if (smp.interpolation == "CUBICSPLINE") out.interpolation = Interpolation::kCubicSpline;
      else return r.error(sname, "unknown interpolation \"" + smp.interpolation + "\"");
      auto input = read_typed(r, sname + ".input", smp.input, TINYGLTF_TYPE_SCALAR, {TINYGLTF_COMPONENT_TYPE_FLOAT});
      if (!input) return Error{input.error().message};
      out.times.resize(input.value().count);
      for (size_t k = 0; k < out.times.size(); ++k) {
        out.times[k] = float(input.value().values[k]);
        if (k > 0 && out.times[k] < out.times[k - 1])
          return r.error(sname + ".input (" + idx("accessors", uint64_t(smp.input)) + ")",
                         "key times decrease at key " + std::to_string(k) + " (" +
                             std::to_string(out.times[k - 1]) + " then " + std::to_string(out.times[k]) + ")");
      }
      const bool rotation = path == ChannelPath::kRotation;
      const int type = rotation ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3;
      auto output = rotation
                        ? read_typed(r, sname + ".output", smp.output, type,
                                     {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                                      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT})
                        : read_typed(r, sname + ".output", smp.output, type, {TINYGLTF_COMPONENT_TYPE_FLOAT});
      if (!output) return Error{output.error().message};
      const size_t per_key = out.interpolation == Interpolation::kCubicSpline ? 3 : 1;
      if (output.value().count != out.times.size() * per_key)
        return r.error(sname + ".output (" + idx("accessors", uint64_t(smp.output)) + ")",
                       "count " + std::to_string(output.value().count) + ", expected " +
                           std::to_string(out.times.size() * per_key) + " for " +
                           std::to_string(out.times.size()) + " keys");
      out.values.resize(output.value().values.size());
      for (size_t k = 0; k < out.values.size(); ++k) out.values[k] = float(output.value().values[k]);
      if (rotation) {
        // Tangents of cubic splines are not unit quaternions; only the values get normalised.
        for (size_t k = 0; k < out.times.size() * per_key; ++k) {
          if (per_key == 3 && k % 3 != 1) continue;
          float* q = &out.values[k * 4];
          const float len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
          if (!(len > 1e-6f))
            return r.error(sname + ".output (" + idx("accessors", uint64_t(smp.output)) + ")",
                           "rotation key " + std::to_string(k / per_key) + " has zero length");
          for (int i = 0; i < 4; ++i) q[i] /= len;
        }
      }
      lo = std::min(lo, out.times.front());
      hi = std::max(hi, out.times.back());
      const int32_t target = to_skeleton[size_t(ch.target_node)];
      if (target < 0) continue;  // does not move the skin
      if (!r.m.nodes[size_t(ch.target_node)].matrix.empty())
        r.warn(cname + ": animates " + idx("nodes", uint64_t(ch.target_node)) +
               ", which has a matrix (glTF forbids it); its TRS decomposition is animated");
      out.node = uint32_t(target);
      clip.channels.push_back(std::move(out));
    }
    if (hi >= lo) {
      clip.start = lo;
      clip.duration = hi - lo;
    }
    clips.push_back(std::move(clip));
  }
  return {};
}

Result<Character> load_character_unsafe(const Source& source, const LoadOptions& options) {
  const std::string& path = source.name;
  auto parsed = parse_source(source);
  if (!parsed) return Error{parsed.error().message};
  Reader r(parsed.value(), path);
  auto graph = build_graph(r, options);
  if (!graph) return Error{graph.error().message};
  const NodeGraph& g = graph.value();

  // Skinned mesh nodes of the scene, in preorder.
  std::vector<uint32_t> skinned_nodes, skins;
  bool static_meshes = false;
  for (uint32_t v : g.order) {
    if (!g.in_scene[v]) continue;
    const tinygltf::Node& node = r.m.nodes[v];
    if (node.mesh >= 0 && size_t(node.mesh) >= r.m.meshes.size())
      return r.error(idx("nodes", v), "mesh " + std::to_string(node.mesh) + " does not exist");
    if (node.skin >= 0 && size_t(node.skin) >= r.m.skins.size())
      return r.error(idx("nodes", v), "skin " + std::to_string(node.skin) + " does not exist");
    if (node.mesh < 0) continue;
    if (node.skin < 0) {
      static_meshes = true;
      continue;
    }
    skinned_nodes.push_back(v);
    if (std::find(skins.begin(), skins.end(), uint32_t(node.skin)) == skins.end())
      skins.push_back(uint32_t(node.skin));
  }
  if (skinned_nodes.empty()) return Error{path + ": not a skinned character (the scene has no mesh node with a skin)"};
  if (static_meshes) r.warn("mesh nodes without a skin are not part of the character and were ignored");

  Character ch;
  ch.source_path = path;
  auto to_skeleton = collect_skeleton(r, g, skins, ch.skeleton);
  if (!to_skeleton) return Error{to_skeleton.error().message};

  // Slots: each used skin's joints, skins in first-use order.
  std::vector<uint32_t> slot_base(r.m.skins.size(), 0);
  for (uint32_t s : skins) {
    const tinygltf::Skin& skin = r.m.skins[s];
    slot_base[s] = uint32_t(ch.slots.size());
    std::vector<double> ibm;
    if (skin.inverseBindMatrices >= 0) {
      auto m = read_typed(r, idx("skins", s) + ".inverseBindMatrices", skin.inverseBindMatrices,
                          TINYGLTF_TYPE_MAT4, {TINYGLTF_COMPONENT_TYPE_FLOAT});
      if (!m) return Error{m.error().message};
      if (m.value().count < skin.joints.size())
        return r.error(idx("skins", s) + ".inverseBindMatrices",
                       std::to_string(m.value().count) + " matrices for " +
                           std::to_string(skin.joints.size()) + " joints");
      ibm = std::move(m.value().values);
    }
    for (size_t j = 0; j < skin.joints.size(); ++j) {
      SkinSlot slot;
      slot.node = uint32_t(to_skeleton.value()[size_t(skin.joints[j])]);
      slot.skin = s;
      slot.joint = uint32_t(j);
      if (!ibm.empty())
        for (int e = 0; e < 16; ++e) glm::value_ptr(slot.inverse_bind)[e] = float(ibm[j * 16 + size_t(e)]);
      ch.slots.push_back(slot);
    }
  }
  if (ch.slots.size() > 65536) return r.error("skins", "more than 65536 joints in total");

  // Decode every primitive first: the influence count depends on all of them.
  struct Pending {
    uint32_t node, mesh, prim, skin;
    PrimitiveData data;
  };
  std::vector<Pending> pending;
  bool morphs = false;
  for (uint32_t v : skinned_nodes) {
    const tinygltf::Node& node = r.m.nodes[v];
    const tinygltf::Mesh& mesh = r.m.meshes[size_t(node.mesh)];
    for (size_t p = 0; p < mesh.primitives.size(); ++p) {
      bool skipped = false;
      auto data = read_primitive(r, size_t(node.mesh), p, true, &skipped, &morphs);
      if (!data) return Error{data.error().message};
      if (skipped) continue;
      pending.push_back({v, uint32_t(node.mesh), uint32_t(p), uint32_t(node.skin), std::move(data.value())});
    }
  }
  if (morphs) r.warn("morph targets are not supported: the base mesh was loaded");
  if (pending.empty()) return Error{path + ": not a skinned character (its skinned meshes have no triangles)"};

  size_t max_sets = 1;
  bool all_normals = true;
  uint64_t total_vertices = 0;
  for (const Pending& p : pending) {
    max_sets = std::max(max_sets, p.data.joint_sets.size());
    all_normals = all_normals && !p.data.normals.empty();
    total_vertices += p.data.positions.size();
  }
  if (total_vertices > std::numeric_limits<uint32_t>::max()) return Error{path + ": too many vertices"};
  const uint32_t K = max_sets > 1 ? kMaxInfluences : kBaseInfluences;
  ch.influences_per_vertex = K;
  ch.bind_mesh.positions.reserve(total_vertices);
  ch.joints.reserve(total_vertices * K);
  ch.weights.reserve(total_vertices * K);
  if (all_normals) ch.normals.reserve(total_vertices);

  std::vector<std::pair<float, uint32_t>> influences;
  for (const Pending& p : pending) {
    const std::string name = idx("meshes", p.mesh) + "." + idx("primitives", p.prim);
    const uint32_t nv = uint32_t(p.data.positions.size());
    const uint32_t first = uint32_t(ch.bind_mesh.positions.size());
    const uint32_t joint_count = uint32_t(r.m.skins[p.skin].joints.size());
    PrimitiveRange range{p.node, p.mesh, p.prim, first, nv, uint32_t(ch.bind_mesh.triangles.size()),
                         uint32_t(p.data.triangles.size())};
    ch.primitives.push_back(range);
    for (uint32_t v = 0; v < nv; ++v) {
      ch.bind_mesh.positions.push_back(p.data.positions[v]);
      if (all_normals) ch.normals.push_back(p.data.normals[v]);
      ch.vertex_sources.push_back({p.mesh, p.prim, v});
      // Gather all sets, merge repeated joints, keep the K largest, renormalise.
      influences.clear();
      for (size_t s = 0; s < p.data.joint_sets.size(); ++s) {
        for (int k = 0; k < 4; ++k) {
          const float w = p.data.weight_sets[s][v * 4 + uint32_t(k)];
          if (w == 0.0f) continue;
          const uint32_t j = p.data.joint_sets[s][v * 4 + uint32_t(k)];
          if (j >= joint_count)
            return r.error(name + ".attributes.JOINTS_" + std::to_string(s),
                           "vertex " + std::to_string(v) + " uses joint " + std::to_string(j) +
                               " past the end of " + idx("skins", p.skin) + " (" +
                               std::to_string(joint_count) + " joints)");
          auto it = std::find_if(influences.begin(), influences.end(),
                                 [&](const auto& e) { return e.second == j; });
          if (it != influences.end()) it->first += w;
          else influences.emplace_back(w, j);
        }
      }
      // Stable insertion sort, descending by weight: at most 4 per set, no temporary buffer.
      for (size_t i = 1; i < influences.size(); ++i)
        for (size_t k = i; k > 0 && influences[k].first > influences[k - 1].first; --k)
          std::swap(influences[k], influences[k - 1]);
      if (influences.size() > K) influences.resize(K);
      float sum = 0.0f;
      for (const auto& e : influences) sum += e.first;
      if (!(sum > 0.0f))
        return r.error(name, "vertex " + std::to_string(v) + ": all skin weights are zero");
      for (uint32_t k = 0; k < K; ++k) {
        if (k < influences.size()) {
          ch.joints.push_back(uint16_t(slot_base[p.skin] + influences[k].second));
          ch.weights.push_back(influences[k].first / sum);
        } else {
          ch.joints.push_back(0);
          ch.weights.push_back(0.0f);
        }
      }
    }
    for (const glm::uvec3& t : p.data.triangles) ch.bind_mesh.triangles.push_back(t + glm::uvec3(first));
  }

  if (Status s = read_clips(r, to_skeleton.value(), ch.clips); !s) return Error{s.message()};
  for (std::string& w : r.warnings) ch.warnings.push_back(path + ": " + w);
  return ch;
}

Result<SceneMeshes> load_scene_meshes_unsafe(const Source& source, const LoadOptions& options) {
  const std::string& path = source.name;
  auto parsed = parse_source(source);
  if (!parsed) return Error{parsed.error().message};
  Reader r(parsed.value(), path);
  auto graph = build_graph(r, options);
  if (!graph) return Error{graph.error().message};
  const NodeGraph& g = graph.value();
  SceneMeshes out;
  std::vector<bool> used(r.m.meshes.size(), false);
  bool morphs = false;
  for (uint32_t v : g.order) {
    if (!g.in_scene[v]) continue;
    const int mesh = r.m.nodes[v].mesh;
    if (mesh < 0) continue;
    if (size_t(mesh) >= r.m.meshes.size())
      return r.error(idx("nodes", v), "mesh " + std::to_string(mesh) + " does not exist");
    used[size_t(mesh)] = true;
    if (r.m.nodes[v].skin >= 0) ++out.skinned_mesh_nodes;
    const glm::mat4& world = g.world[v];
    for (size_t p = 0; p < r.m.meshes[size_t(mesh)].primitives.size(); ++p) {
      bool skipped = false;
      auto data = read_primitive(r, size_t(mesh), p, false, &skipped, &morphs);
      if (!data) return Error{data.error().message};
      if (skipped) continue;
      const uint32_t first = uint32_t(out.mesh.positions.size());
      out.primitives.push_back({v, uint32_t(mesh), uint32_t(p), first, uint32_t(data.value().positions.size()),
                                uint32_t(out.mesh.triangles.size()), uint32_t(data.value().triangles.size())});
      for (const glm::vec3& q : data.value().positions) out.mesh.positions.push_back(glm::vec3(world * glm::vec4(q, 1.0f)));
      for (const glm::uvec3& t : data.value().triangles) out.mesh.triangles.push_back(t + glm::uvec3(first));
    }
  }
  if (morphs) r.warn("morph targets are not supported: the base mesh was loaded");
  out.mesh_count = uint32_t(std::count(used.begin(), used.end(), true));
  for (std::string& w : r.warnings) out.warnings.push_back(path + ": " + w);
  return out;
}

// tinygltf and its JSON parser may throw (std::bad_alloc, json errors): stop them here.
template <typename T>
Result<T> guarded(const std::string& name, Result<T> (*load)(const Source&, const LoadOptions&),
                  const Source& source, const LoadOptions& options) {
  try {
    return load(source, options);
  } catch (const std::exception& e) {
    return Error{name + ": " + printable(e.what())};
  } catch (...) {
    return Error{name + ": unknown failure while parsing"};
  }
}

}  // namespace

Result<Character> load_character(const std::string& path, const LoadOptions& options) {
  return guarded<Character>(path, load_character_unsafe, Source{path, {}, false}, options);
}

Result<SceneMeshes> load_scene_meshes(const std::string& path, const LoadOptions& options) {
  return guarded<SceneMeshes>(path, load_scene_meshes_unsafe, Source{path, {}, false}, options);
}

Result<Character> load_character_from_memory(std::span<const uint8_t> bytes, const std::string& name,
                                             const LoadOptions& options) {
  return guarded<Character>(name, load_character_unsafe, Source{name, bytes, true}, options);
}

Result<SceneMeshes> load_scene_meshes_from_memory(std::span<const uint8_t> bytes, const std::string& name,
                                                  const LoadOptions& options) {
  return guarded<SceneMeshes>(name, load_scene_meshes_unsafe, Source{name, bytes, true}, options);
}

}  // namespace spherig
