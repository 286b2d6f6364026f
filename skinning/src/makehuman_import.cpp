// MakeHuman import (issue 10). Conventions followed: MakeHuman 1.x skeleton.py (a joint is the
// mean of its vertices; a bone frame has Y along head→tail, Z = normalize(n × Y), X = Y × Z,
// with n the normal of the bone's rotation plane through joints (p1, p2, p3),
// n = normalize(normalize(p3 - p2) × normalize(p2 - p1))); MPFB2 rig files (Blender bones: the
// frame is Blender's vec_roll_to_mat3 of the bone direction, then the roll about Y, all in
// Blender's Z-up space, which maps to the OBJ's Y-up space by (x, y, z) -> (x, z, -y)).
#include "spherig/makehuman_import.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <nlohmann/json.hpp>

namespace spherig {
namespace {

using Json = nlohmann::json;

Result<std::string> read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Error{path + ": cannot open"};
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

Result<Json> read_json(const std::string& path) {
  auto text = read_text(path);
  if (!text) return text.error();
  try {
    return Json::parse(text.value());
  } catch (const Json::exception& e) {
    return Error{path + ": not JSON: " + e.what()};
  }
}

bool parse_float(std::string_view s, float& out) {
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && p == end && std::isfinite(out);
}

std::vector<std::string_view> split_ws(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

glm::dvec3 mean_of(const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& ids) {
  glm::dvec3 sum(0.0);
  for (uint32_t v : ids) sum += glm::dvec3(positions[v]);
  return sum / double(ids.size());
}

// Distinct vertices of a group's faces, ascending.
std::vector<uint32_t> group_vertices(const MakeHumanObj::Group& g) {
  std::set<uint32_t> ids;
  for (const auto& f : g.faces) ids.insert(f.begin(), f.end());
  return {ids.begin(), ids.end()};
}

// Orders bones parent-before-child: repeated passes over the names in sorted order, like
// MakeHuman's own loader, so the order is deterministic. `parent_of` maps a name to "" for roots.
Result<std::vector<std::string>> order_bones(const std::string& path, const std::map<std::string, std::string>& parent_of) {
  std::vector<std::string> order;
  std::set<std::string> placed;
  while (order.size() < parent_of.size()) {
    const size_t before = order.size();
    for (const auto& [name, parent] : parent_of)
      if (!placed.count(name) && (parent.empty() || placed.count(parent))) {
        order.push_back(name);
        placed.insert(name);
      }
    if (order.size() == before) {
      for (const auto& [name, parent] : parent_of)
        if (!placed.count(name)) {
          if (!parent_of.count(parent)) return Error{path + ": bones." + name + ".parent: unknown bone \"" + parent + "\""};
          return Error{path + ": bones." + name + ": parent chain forms a cycle"};
        }
    }
  }
  return order;
}

// MakeHuman's bone frame from head, tail and the rotation-plane normal.
glm::dmat3 makehuman_frame(const glm::dvec3& head, const glm::dvec3& tail, const glm::dvec3& normal) {
  const glm::dvec3 y = glm::normalize(tail - head);
  const glm::dvec3 z = glm::normalize(glm::cross(glm::normalize(normal), y));
  const glm::dvec3 x = glm::normalize(glm::cross(y, z));
  return glm::dmat3(x, y, z);
}

// Blender's bone matrix (vec_roll_to_mat3_normalized) for a unit direction in Blender space.
glm::dmat3 blender_bone_matrix(const glm::dvec3& nor, double roll) {
  constexpr double kSafe = 6.1e-3, kCritical = 2.5e-4;
  const double x = nor.x, y = nor.y, z = nor.z;
  double theta = 1.0 + y;
  const double theta_alt = x * x + z * z;
  glm::dmat3 b(1.0);
  if (theta > kSafe || theta_alt > kCritical * kCritical) {
    if (theta <= kSafe) theta = theta_alt * 0.5 + theta_alt * theta_alt * 0.125;
    // b[c] is column c: the bone's X, Y (= nor) and Z axes.
    b[0] = {1.0 - x * x / theta, -x, -x * z / theta};
    b[1] = {x, y, z};
    b[2] = {-x * z / theta, -z, 1.0 - z * z / theta};
  } else {
    b[0] = {-1.0, 0.0, 0.0};
    b[1] = {0.0, -1.0, 0.0};
  }
  const glm::dmat3 r = glm::mat3_cast(glm::angleAxis(roll, b[1]));
  return r * b;
}

// Blender Z-up to the OBJ's Y-up: (x, y, z) -> (x, z, -y), a proper rotation.
const glm::dmat3 kBlenderToObj(glm::dvec3(1, 0, 0), glm::dvec3(0, 0, -1), glm::dvec3(0, 1, 0));

Result<glm::dvec3> mhskel_joint(const std::string& where, const std::string& joint, const Json& joints,
                                const MakeHumanObj& obj) {
  if (!joints.contains(joint)) return Error{where + ": unknown joint \"" + joint + "\""};
  const Json& ids = joints[joint];
  const std::string key = "joints." + joint;
  if (!ids.is_array() || ids.empty()) return Error{where + " (" + key + "): not a non-empty array of vertex ids"};
  std::vector<uint32_t> v;
  for (const Json& id : ids) {
    if (!id.is_number_integer() || id.get<int64_t>() < 0 || id.get<int64_t>() >= int64_t(obj.positions.size()))
      return Error{where + " (" + key + "): vertex id " + id.dump() + " out of range of the " +
                   std::to_string(obj.positions.size()) + " OBJ vertices"};
    v.push_back(id.get<uint32_t>());
  }
  return mean_of(obj.positions, v);
}

Result<MakeHumanRig> read_mhskel(const std::string& path, const Json& j, const MakeHumanObj& obj) {
  MakeHumanRig rig;
  rig.path = path;
  rig.format = "mhskel";
  const Json& bones = j["bones"];
  const Json& joints = j["joints"];
  const Json planes = j.contains("planes") ? j["planes"] : Json::object();
  if (!bones.is_object() || !joints.is_object()) return Error{path + ": \"bones\" and \"joints\" must be objects"};
  std::map<std::string, std::string> parent_of;
  for (const auto& [name, b] : bones.items()) {
    if (!b.is_object()) return Error{path + ": bones." + name + ": not an object"};
    const Json p = b.value("parent", Json());
    if (!p.is_null() && !p.is_string()) return Error{path + ": bones." + name + ".parent: not a string"};
    parent_of[name] = p.is_string() ? p.get<std::string>() : "";
  }
  auto order = order_bones(path, parent_of);
  if (!order) return order.error();
  std::map<std::string, int32_t> index;
  for (const std::string& name : order.value()) {
    const Json& b = bones[name];
    const std::string where = path + ": bones." + name;
    if (!b.contains("head") || !b["head"].is_string() || !b.contains("tail") || !b["tail"].is_string())
      return Error{where + ": \"head\" and \"tail\" must name joints"};
    auto head = mhskel_joint(where + ".head", b["head"].get<std::string>(), joints, obj);
    if (!head) return head.error();
    auto tail = mhskel_joint(where + ".tail", b["tail"].get<std::string>(), joints, obj);
    if (!tail) return tail.error();
    if (glm::distance(head.value(), tail.value()) <= 0.0) return Error{where + ": head and tail coincide"};
    // The rotation plane's normal; MakeHuman falls back to +Y when there is none or it is degenerate.
    glm::dvec3 normal(0.0, 1.0, 0.0);
    const Json plane = b.value("rotation_plane", Json());
    if (plane.is_string()) {
      const std::string pname = plane.get<std::string>();
      if (!planes.contains(pname) || !planes[pname].is_array() || planes[pname].size() != 3)
        return Error{where + ".rotation_plane: unknown plane \"" + pname + "\" (planes." + pname + " must list 3 joints)"};
      glm::dvec3 p[3];
      for (int k = 0; k < 3; ++k) {
        const Json& jn = planes[pname][size_t(k)];
        if (!jn.is_string()) return Error{path + ": planes." + pname + ": not a joint name"};
        auto pos = mhskel_joint(path + ": planes." + pname, jn.get<std::string>(), joints, obj);
        if (!pos) return pos.error();
        p[k] = pos.value();
      }
      const glm::dvec3 n = glm::cross(p[2] - p[1], p[1] - p[0]);
      if (glm::length(p[1] - p[0]) > 0.0 && glm::length(p[2] - p[1]) > 0.0 && glm::length(n) > 1e-12)
        normal = glm::normalize(glm::cross(glm::normalize(p[2] - p[1]), glm::normalize(p[1] - p[0])));
    }
    const glm::dvec3 dir = glm::normalize(tail.value() - head.value());
    if (std::abs(glm::dot(glm::normalize(normal), dir)) > 1.0 - 1e-9) normal = glm::dvec3(0.0, 1.0, 0.0);
    if (std::abs(glm::dot(normal, dir)) > 1.0 - 1e-9) normal = glm::dvec3(1.0, 0.0, 0.0);
    RigBone bone;
    bone.name = name;
    bone.parent = parent_of[name].empty() ? -1 : index.at(parent_of[name]);
    bone.head = head.value();
    bone.tail = tail.value();
    bone.frame = makehuman_frame(bone.head, bone.tail, normal);
    index[name] = int32_t(rig.bones.size());
    rig.bones.push_back(std::move(bone));
  }
  return rig;
}

Result<glm::dvec3> mpfb_point(const std::string& where, const Json& e, const MakeHumanObj& obj,
                              std::map<std::string, std::vector<uint32_t>>& cube_cache) {
  if (!e.is_object() || !e.contains("strategy") || !e["strategy"].is_string())
    return Error{where + ": needs a \"strategy\""};
  const std::string strategy = e["strategy"].get<std::string>();
  auto vertex = [&](const Json& id) -> Result<uint32_t> {
    if (!id.is_number_integer() || id.get<int64_t>() < 0 || id.get<int64_t>() >= int64_t(obj.positions.size()))
      return Error{where + ": vertex id " + id.dump() + " out of range of the " + std::to_string(obj.positions.size()) +
                   " OBJ vertices"};
    return id.get<uint32_t>();
  };
  if (strategy == "CUBE") {
    if (!e.contains("cube_name") || !e["cube_name"].is_string()) return Error{where + ".cube_name: missing"};
    const std::string cube = e["cube_name"].get<std::string>();
    auto it = cube_cache.find(cube);
    if (it == cube_cache.end()) {
      const MakeHumanObj::Group* g = obj.find(cube);
      if (!g || g->faces.empty()) return Error{where + ".cube_name: no OBJ group \"" + cube + "\" in " + obj.path};
      it = cube_cache.emplace(cube, group_vertices(*g)).first;
    }
    return mean_of(obj.positions, it->second);
  }
  if (strategy == "VERTEX") {
    if (!e.contains("vertex_index")) return Error{where + ".vertex_index: missing"};
    auto v = vertex(e["vertex_index"]);
    if (!v) return v.error();
    return glm::dvec3(obj.positions[v.value()]);
  }
  if (strategy == "MEAN") {
    if (!e.contains("vertex_indices") || !e["vertex_indices"].is_array() || e["vertex_indices"].empty())
      return Error{where + ".vertex_indices: missing or empty"};
    std::vector<uint32_t> ids;
    for (const Json& id : e["vertex_indices"]) {
      auto v = vertex(id);
      if (!v) return v.error();
      ids.push_back(v.value());
    }
    return mean_of(obj.positions, ids);
  }
  return Error{where + ".strategy: unknown strategy \"" + strategy + "\" (expected CUBE, VERTEX or MEAN)"};
}

Result<MakeHumanRig> read_mpfb2(const std::string& path, const Json& j, const MakeHumanObj& obj) {
  MakeHumanRig rig;
  rig.path = path;
  rig.format = "mpfb2";
  std::map<std::string, std::string> parent_of;
  for (const auto& [name, b] : j.items()) {
    if (!b.is_object() || !b.contains("head") || !b.contains("tail"))
      return Error{path + ": " + name + ": not a bone (needs \"head\" and \"tail\")"};
    const Json p = b.value("parent", Json(""));
    if (!p.is_string()) return Error{path + ": " + name + ".parent: not a string"};
    parent_of[name] = p.get<std::string>();
  }
  auto order = order_bones(path, parent_of);
  if (!order) return order.error();
  std::map<std::string, int32_t> index;
  std::map<std::string, std::vector<uint32_t>> cubes;
  for (const std::string& name : order.value()) {
    const Json& b = j[name];
    const std::string where = path + ": " + name;
    auto head = mpfb_point(where + ".head", b["head"], obj, cubes);
    if (!head) return head.error();
    auto tail = mpfb_point(where + ".tail", b["tail"], obj, cubes);
    if (!tail) return tail.error();
    if (glm::distance(head.value(), tail.value()) <= 0.0) return Error{where + ": head and tail coincide"};
    const Json roll = b.value("roll", Json(0.0));
    if (!roll.is_number() || !std::isfinite(roll.get<double>())) return Error{where + ".roll: not a finite number"};
    RigBone bone;
    bone.name = name;
    bone.parent = parent_of[name].empty() ? -1 : index.at(parent_of[name]);
    bone.head = head.value();
    bone.tail = tail.value();
    const glm::dvec3 dir_blender = glm::transpose(kBlenderToObj) * glm::normalize(bone.tail - bone.head);
    bone.frame = kBlenderToObj * blender_bone_matrix(dir_blender, roll.get<double>());
    index[name] = int32_t(rig.bones.size());
    rig.bones.push_back(std::move(bone));
  }
  return rig;
}

std::vector<glm::vec3> vertex_normals(const TriangleMesh& mesh) {
  std::vector<glm::dvec3> n(mesh.positions.size(), glm::dvec3(0.0));
  for (const glm::uvec3& t : mesh.triangles) {
    const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
    const glm::dvec3 area_normal = glm::cross(b - a, c - a);  // length: twice the area
    n[t.x] += area_normal;
    n[t.y] += area_normal;
    n[t.z] += area_normal;
  }
  std::vector<glm::vec3> out(n.size(), glm::vec3(0.0f, 1.0f, 0.0f));
  for (size_t v = 0; v < n.size(); ++v)
    if (glm::length(n[v]) > 0.0) out[v] = glm::vec3(glm::normalize(n[v]));
  return out;
}

}  // namespace

const MakeHumanObj::Group* MakeHumanObj::find(const std::string& name) const {
  for (const Group& g : groups)
    if (g.name == name) return &g;
  return nullptr;
}

Result<MakeHumanObj> read_makehuman_obj(const std::string& path) {
  auto text = read_text(path);
  if (!text) return text.error();
  MakeHumanObj obj;
  obj.path = path;
  std::map<std::string, size_t> group_index;
  size_t current = SIZE_MAX;
  std::string_view all(text.value());
  size_t line_no = 0;
  for (size_t pos = 0; pos < all.size();) {
    size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    const std::string_view line = all.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const auto w = split_ws(line);
    if (w.empty() || w[0][0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no);
    if (w[0] == "v") {
      if (w.size() < 4) return Error{where + ": vertex needs 3 coordinates"};
      glm::vec3 p;
      for (int c = 0; c < 3; ++c)
        if (!parse_float(w[size_t(c) + 1], p[c])) return Error{where + ": bad coordinate \"" + std::string(w[size_t(c) + 1]) + "\""};
      obj.positions.push_back(p);
    } else if (w[0] == "g") {
      const std::string name = w.size() > 1 ? std::string(w[1]) : "";
      auto [it, added] = group_index.try_emplace(name, obj.groups.size());
      if (added) obj.groups.push_back({name, {}});
      current = it->second;
    } else if (w[0] == "f") {
      if (w.size() < 4) return Error{where + ": face needs at least 3 vertices"};
      if (current == SIZE_MAX) {
        auto [it, added] = group_index.try_emplace("", obj.groups.size());
        if (added) obj.groups.push_back({"", {}});
        current = it->second;
      }
      std::vector<uint32_t> face;
      for (size_t k = 1; k < w.size(); ++k) {
        const std::string_view ref = w[k].substr(0, w[k].find('/'));
        int64_t id = 0;
        auto [p, ec] = std::from_chars(ref.data(), ref.data() + ref.size(), id);
        if (ec != std::errc() || p != ref.data() + ref.size() || id == 0)
          return Error{where + ": bad vertex reference \"" + std::string(w[k]) + "\""};
        // OBJ indices are 1-based; negative ones count back from the last vertex read so far.
        // Positive ones may refer forwards: they are range-checked once the file is read.
        const int64_t resolved = id > 0 ? id - 1 : int64_t(obj.positions.size()) + id;
        if (resolved < 0 || resolved >= int64_t(UINT32_MAX))
          return Error{where + ": vertex reference " + std::string(ref) + " out of range"};
        face.push_back(uint32_t(resolved));
      }
      obj.groups[current].faces.push_back(std::move(face));
    }
  }
  // Forward references are legal in OBJ; check every index once all vertices are known.
  for (const auto& g : obj.groups)
    for (const auto& f : g.faces)
      for (uint32_t v : f)
        if (v >= obj.positions.size())
          return Error{path + ": group " + g.name + ": face vertex " + std::to_string(v + 1) + " out of range of the " +
                       std::to_string(obj.positions.size()) + " vertices"};
  return obj;
}

Result<MakeHumanRig> read_makehuman_rig(const std::string& path, const MakeHumanObj& obj) {
  auto j = read_json(path);
  if (!j) return j.error();
  const Json& root = j.value();
  if (!root.is_object() || root.empty()) return Error{path + ": not a MakeHuman rig (expected a JSON object)"};
  if (root.contains("bones") && root.contains("joints")) return read_mhskel(path, root, obj);
  const auto first = root.begin();
  if (first->is_object() && first->contains("head") && first->contains("tail")) return read_mpfb2(path, root, obj);
  return Error{path + ": not a MakeHuman rig: neither .mhskel (\"bones\" + \"joints\") nor MPFB2 ({bone: {head, tail, ...}})"};
}

Result<MakeHumanWeights> read_makehuman_weights(const std::string& path) {
  auto j = read_json(path);
  if (!j) return j.error();
  const Json& root = j.value();
  if (!root.is_object() || !root.contains("weights") || !root["weights"].is_object())
    return Error{path + ": weights: missing or not an object"};
  MakeHumanWeights w;
  w.path = path;
  for (const auto& [bone, list] : root["weights"].items()) {
    const std::string where = path + ": weights." + bone;
    if (!list.is_array()) return Error{where + ": not an array"};
    std::vector<std::pair<uint32_t, float>> pairs;
    for (size_t i = 0; i < list.size(); ++i) {
      const Json& e = list[i];
      if (!e.is_array() || e.size() != 2 || !e[0].is_number_integer() || !e[1].is_number() || e[0].get<int64_t>() < 0 ||
          e[0].get<int64_t>() > int64_t(UINT32_MAX) || !std::isfinite(e[1].get<double>()) || e[1].get<double>() < 0.0)
        return Error{where + "[" + std::to_string(i) + "]: expected [vertex >= 0, weight >= 0], got " + e.dump()};
      pairs.emplace_back(e[0].get<uint32_t>(), e[1].get<float>());
    }
    w.bones.emplace_back(bone, std::move(pairs));
  }
  return w;
}

Result<Character> build_makehuman_character(const MakeHumanObj& obj, const MakeHumanRig& rig,
                                            const MakeHumanWeights& weights, const MakeHumanImportOptions& options) {
  if (!(options.scale > 0.0f) || !std::isfinite(options.scale)) return Error{"import: scale must be finite and > 0"};
  const MakeHumanObj::Group* body = obj.find(options.body_group);
  if (!body || body->faces.empty()) return Error{obj.path + ": no faces in group \"" + options.body_group + "\""};
  if (rig.bones.empty()) return Error{rig.path + ": no bones"};
  if (rig.bones.size() > 65535) return Error{rig.path + ": more than 65535 bones"};
  const double scale = options.scale;

  Character ch;
  ch.source_path = obj.path;
  // Body vertices in file order, renumbered.
  const std::vector<uint32_t> ids = group_vertices(*body);
  std::vector<int64_t> new_id(obj.positions.size(), -1);
  for (uint32_t k = 0; k < ids.size(); ++k) new_id[ids[k]] = k;
  for (uint32_t v : ids) ch.bind_mesh.positions.push_back(obj.positions[v] * options.scale);
  for (const auto& f : body->faces)
    for (size_t k = 1; k + 1 < f.size(); ++k)  // fan: a quad (a, b, c, d) gives (a, b, c), (a, c, d)
      ch.bind_mesh.triangles.push_back({uint32_t(new_id[f[0]]), uint32_t(new_id[f[k]]), uint32_t(new_id[f[k + 1]])});
  ch.normals = vertex_normals(ch.bind_mesh);
  const uint32_t n = uint32_t(ids.size());
  for (uint32_t v = 0; v < n; ++v) ch.vertex_sources.push_back({0, 0, v});
  ch.primitives.push_back({uint32_t(rig.bones.size()), 0, 0, 0, n, 0, uint32_t(ch.bind_mesh.triangles.size())});

  // Skeleton: rest local TRS from the frames; the world matrices composed from those float TRS
  // give the inverse binds, so the rest pose reproduces the bind mesh up to float rounding.
  std::vector<glm::dmat4> world(rig.bones.size());
  std::map<std::string, uint32_t> bone_index;
  for (size_t b = 0; b < rig.bones.size(); ++b) {
    const RigBone& bone = rig.bones[b];
    bone_index[bone.name] = uint32_t(b);
    const glm::dmat3 parent_frame = bone.parent < 0 ? glm::dmat3(1.0) : rig.bones[size_t(bone.parent)].frame;
    const glm::dvec3 parent_head = bone.parent < 0 ? glm::dvec3(0.0) : rig.bones[size_t(bone.parent)].head;
    SkeletonNode node;
    node.name = bone.name;
    node.parent = bone.parent;
    node.gltf_node = uint32_t(b);
    node.is_joint = true;
    node.rest.translation = glm::vec3(glm::transpose(parent_frame) * (bone.head - parent_head) * scale);
    node.rest.rotation = glm::quat(glm::normalize(glm::quat_cast(glm::transpose(parent_frame) * bone.frame)));
    node.rest_matrix = compose(node.rest);
    const glm::dmat4 local(node.rest_matrix);
    world[b] = bone.parent < 0 ? local : world[size_t(bone.parent)] * local;
    ch.skeleton.nodes.push_back(std::move(node));
    ch.slots.push_back({uint32_t(b), 0, uint32_t(b), glm::mat4(glm::inverse(world[b]))});
  }

  // Influences: gather, sort descending (ties: lower bone first), keep 4, renormalise.
  std::vector<std::vector<std::pair<float, uint16_t>>> per_vertex(n);
  for (const auto& [bone, pairs] : weights.bones) {
    auto it = bone_index.find(bone);
    if (it == bone_index.end()) {
      bool any = false;
      for (const auto& p : pairs) any = any || p.second > 0.0f;
      if (!any) continue;  // an empty or all-zero list for a bone the rig lacks changes nothing
      return Error{weights.path + ": weights." + bone + ": bone not in the rig " + rig.path};
    }
    for (const auto& [v, w] : pairs) {
      if (v >= obj.positions.size())
        return Error{weights.path + ": weights." + bone + ": vertex " + std::to_string(v) + " out of range of the " +
                     std::to_string(obj.positions.size()) + " OBJ vertices"};
      if (new_id[v] < 0 || w <= 0.0f) continue;
      auto& list = per_vertex[size_t(new_id[v])];
      auto same = std::find_if(list.begin(), list.end(), [&](const auto& e) { return e.second == it->second; });
      if (same != list.end()) same->first += w;
      else list.emplace_back(w, uint16_t(it->second));
    }
  }
  constexpr uint32_t kK = 4;
  ch.influences_per_vertex = kK;
  ch.joints.assign(size_t(n) * kK, 0);
  ch.weights.assign(size_t(n) * kK, 0.0f);
  uint32_t unweighted = 0, pruned = 0;
  for (uint32_t v = 0; v < n; ++v) {
    auto& list = per_vertex[v];
    std::sort(list.begin(), list.end(), [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
    if (list.size() > kK) {
      ++pruned;
      list.resize(kK);
    }
    double sum = 0.0;
    for (const auto& e : list) sum += e.first;
    if (list.empty() || !(sum > 0.0)) {
      ++unweighted;
      ch.joints[size_t(v) * kK] = 0;
      ch.weights[size_t(v) * kK] = 1.0f;
      continue;
    }
    for (size_t k = 0; k < list.size(); ++k) {
      ch.joints[size_t(v) * kK + k] = list[k].second;
      ch.weights[size_t(v) * kK + k] = float(list[k].first / sum);
    }
  }
  if (pruned) ch.warnings.push_back(std::to_string(pruned) + " vertices had more than 4 influences: kept the 4 largest");
  if (unweighted)
    ch.warnings.push_back(std::to_string(unweighted) + " body vertices had no weights: bound to the root bone " + rig.bones[0].name);
  return ch;
}

Result<Character> import_makehuman(const std::string& obj_path, const std::string& rig_path, const std::string& weights_path,
                                   const MakeHumanImportOptions& options) {
  auto obj = read_makehuman_obj(obj_path);
  if (!obj) return obj.error();
  auto rig = read_makehuman_rig(rig_path, obj.value());
  if (!rig) return rig.error();
  auto weights = read_makehuman_weights(weights_path);
  if (!weights) return weights.error();
  return build_makehuman_character(obj.value(), rig.value(), weights.value(), options);
}

}  // namespace spherig
