// Sphere files (JSON written by `spherig fit`, binary binding beside it): writing the runtime's
// part, parsing it back with a message for every malformed member, and loading it for a
// character.
#include "spherig/sphere_file.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>

#include <nlohmann/json.hpp>

#include "spherig/surface_sampling.h"

namespace spherig {
namespace {

using nlohmann::json;

const char* method_name(const FittedSphere& s) {
  if (s.level == kGapLevel) return "gap";
  return s.method == FitMethod::kM1 ? "m1" : s.method == FitMethod::kM2 ? "m2" : "m1a";
}

// A member lookup that reports where it failed; `error` keeps the first problem.
struct Reader {
  std::string name;
  std::optional<std::string> error;

  const json* member(const json& obj, const char* key, const std::string& where) {
    if (error) return nullptr;
    auto it = obj.find(key);
    if (it == obj.end()) {
      error = where + ": missing \"" + key + "\"";
      return nullptr;
    }
    return &*it;
  }
  std::optional<double> number(const json& v, const std::string& where, bool non_negative = false) {
    if (error) return std::nullopt;
    if (!v.is_number()) {
      error = where + ": expected a number, got " + v.type_name();
      return std::nullopt;
    }
    const double d = v.get<double>();
    if (!std::isfinite(d) || !std::isfinite(float(d))) {
      error = where + ": not a finite float";
      return std::nullopt;
    }
    if (non_negative && d < 0.0) {
      error = where + ": must be >= 0";
      return std::nullopt;
    }
    return d;
  }
  std::optional<double> number(const json& obj, const char* key, const std::string& where, bool non_negative = false) {
    const json* v = member(obj, key, where);
    return v ? number(*v, where + "." + key, non_negative) : std::nullopt;
  }
  std::optional<int64_t> integer(const json& v, const std::string& where, int64_t low, int64_t high) {
    if (error) return std::nullopt;
    if (!v.is_number_integer()) {
      error = where + ": expected an integer, got " + (v.is_number() ? "a fraction" : v.type_name());
      return std::nullopt;
    }
    const int64_t i = v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(INT64_MAX) ? INT64_MAX : v.get<int64_t>();
    if (i < low || i > high) {
      error = where + ": " + std::to_string(i) + " out of range [" + std::to_string(low) + ", " + std::to_string(high) + "]";
      return std::nullopt;
    }
    return i;
  }
  std::optional<int64_t> integer(const json& obj, const char* key, const std::string& where, int64_t low, int64_t high) {
    const json* v = member(obj, key, where);
    return v ? integer(*v, where + "." + key, low, high) : std::nullopt;
  }
  std::optional<std::string> string(const json& obj, const char* key, const std::string& where) {
    const json* v = member(obj, key, where);
    if (!v) return std::nullopt;
    if (!v->is_string()) {
      error = where + "." + key + ": expected a string, got " + v->type_name();
      return std::nullopt;
    }
    return v->get<std::string>();
  }
  const json* array(const json& obj, const char* key, const std::string& where, size_t size = 0) {
    const json* v = member(obj, key, where);
    if (!v) return nullptr;
    if (!v->is_array() || (size && v->size() != size)) {
      error = where + "." + key + ": expected an array" + (size ? " of " + std::to_string(size) + " numbers" : "");
      return nullptr;
    }
    return v;
  }
};

bool same_bits(const Sphere& a, const Sphere& b) { return std::memcmp(&a, &b, sizeof(Sphere)) == 0; }

Result<std::string> read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open: " + std::strerror(errno)};
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Error{path + ": read error"};
  return text;
}

}  // namespace

SphereFile sphere_file_from_fit(const Character& character, const CharacterFit& fit, const std::string& source) {
  SphereFile out;
  out.source = source;
  out.diagonal = fit.body.diagonal;
  out.mesh_vertices = character.vertex_count();
  out.mesh_triangles = uint32_t(character.bind_mesh.triangles.size());
  out.set = fit.body.set;
  for (const Region& r : fit.regions.regions) out.region_names.push_back(r.name);
  for (uint32_t node : fit.sphere_joint) out.sphere_joints.push_back(character.skeleton.nodes[node].name);
  return out;
}

std::string sphere_file_json(const SphereFile& file) {
  json doc;
  doc["version"] = kSphereFileVersion;
  doc["generator"] = "spherig fit";
  doc["source"] = file.source;
  doc["pose"] = "bind";
  doc["space"] = "bind: the stored vertex positions, where every skinning matrix is identity";
  doc["diagonal"] = file.diagonal;
  doc["mesh"] = {{"vertices", file.mesh_vertices}, {"triangles", file.mesh_triangles}};
  json spheres = json::array();
  for (size_t s = 0; s < file.set.spheres.size(); ++s) {
    const FittedSphere& fs = file.set.spheres[s];
    json contacts = json::array();
    for (const SurfaceSample& c : file.set.contacts_of(s)) contacts.push_back({c.triangle, c.barycentric.x, c.barycentric.y});
    const glm::vec3 c = fs.sphere.center;
    spheres.push_back({{"center", {c.x, c.y, c.z}},
                       {"radius", fs.sphere.radius},
                       {"region", file.region_names[fs.region]},
                       {"joint", file.sphere_joints[s]},
                       {"level", fs.level},
                       {"arc", fs.arc},
                       {"method", method_name(fs)},
                       {"contacts", contacts}});
  }
  doc["spheres"] = spheres;
  if (!file.binding_file.empty())
    doc["binding"] = {{"file", file.binding_file}, {"format_version", kBindingFormatVersion}};
  // float -> double is exact and nlohmann prints doubles round-trip, so parsing gives the bits back.
  return doc.dump(1) + "\n";
}

Result<SphereFile> parse_sphere_file(std::string_view text, const std::string& name) {
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    return Error{name + ": not valid JSON (byte " + std::to_string(e.byte) + ")"};
  } catch (const json::exception&) {
    // nlohmann throws out_of_range (406) for a number beyond double even when parsing
    // otherwise succeeds (found by tests/fuzz/sphere_file_fuzz.cpp).
    return Error{name + ": not valid JSON (a number is out of the range of double)"};
  }
  if (!doc.is_object()) return Error{name + ": expected a JSON object at the top"};
  Reader rd{name, std::nullopt};
  SphereFile out;
  const auto version = rd.integer(doc, "version", name, 0, INT32_MAX);
  if (version && *version != kSphereFileVersion)
    return Error{name + ": sphere file version " + std::to_string(*version) + ", this build reads " +
                 std::to_string(kSphereFileVersion)};
  if (auto s = rd.string(doc, "source", name)) out.source = *s;
  if (auto d = rd.number(doc, "diagonal", name)) {
    out.diagonal = float(*d);
    if (!(out.diagonal > 0.0f)) rd.error = name + ".diagonal: must be > 0";
  }
  if (!rd.error && doc.contains("mesh")) {
    const json& mesh = doc["mesh"];
    if (!mesh.is_object()) return Error{name + ".mesh: expected an object"};
    if (auto v = rd.integer(mesh, "vertices", name + ".mesh", 0, UINT32_MAX)) out.mesh_vertices = uint32_t(*v);
    if (auto v = rd.integer(mesh, "triangles", name + ".mesh", 0, UINT32_MAX)) out.mesh_triangles = uint32_t(*v);
  }
  if (!rd.error && doc.contains("binding")) {
    const json& b = doc["binding"];
    if (!b.is_object()) return Error{name + ".binding: expected an object"};
    if (auto f = rd.string(b, "file", name + ".binding")) out.binding_file = *f;
    if (!rd.error && out.binding_file.empty()) rd.error = name + ".binding.file: empty";
  }
  const json* spheres = rd.array(doc, "spheres", name);
  if (rd.error) return Error{*rd.error};
  if (spheres->empty()) return Error{name + ".spheres: no spheres"};

  std::map<std::string, uint32_t> region_ids;
  for (size_t s = 0; s < spheres->size(); ++s) {
    const std::string where = name + ": spheres[" + std::to_string(s) + "]";
    const json& js = (*spheres)[s];
    if (!js.is_object()) return Error{where + ": expected an object"};
    FittedSphere fs;
    if (const json* c = rd.array(js, "center", where, 3))
      for (int i = 0; i < 3; ++i)
        if (auto v = rd.number((*c)[i], where + ".center[" + std::to_string(i) + "]")) fs.sphere.center[i] = float(*v);
    if (auto r = rd.number(js, "radius", where, true)) fs.sphere.radius = float(*r);
    if (auto region = rd.string(js, "region", where)) {
      auto [it, added] = region_ids.emplace(*region, uint32_t(out.region_names.size()));
      if (added) out.region_names.push_back(*region);
      fs.region = it->second;
    }
    if (auto joint = rd.string(js, "joint", where)) out.sphere_joints.push_back(*joint);
    if (auto level = rd.integer(js, "level", where, kGapLevel, INT32_MAX)) fs.level = int32_t(*level);
    if (auto arc = rd.integer(js, "arc", where, 0, UINT32_MAX)) fs.arc = uint32_t(*arc);
    if (auto method = rd.string(js, "method", where)) {
      const bool gap = *method == "gap";
      if (*method == "m1") fs.method = FitMethod::kM1;
      else if (*method == "m2" || gap) fs.method = FitMethod::kM2;
      else if (*method == "m1a") fs.method = FitMethod::kM1A;
      else rd.error = where + ".method: unknown method \"" + *method + "\" (m1, m2, m1a or gap)";
      if (!rd.error && gap != (fs.level == kGapLevel))
        rd.error = where + ": method \"" + *method + "\" with level " + std::to_string(fs.level) +
                   " (gap spheres, and only they, have level -1)";
    }
    const json* contacts = rd.array(js, "contacts", where);
    if (rd.error) return Error{*rd.error};
    if (contacts->empty()) return Error{where + ".contacts: a sphere needs at least one defining point"};
    fs.first_contact = uint32_t(out.set.contacts.size());
    fs.contact_count = uint32_t(contacts->size());
    for (size_t i = 0; i < contacts->size(); ++i) {
      const std::string cw = where + ".contacts[" + std::to_string(i) + "]";
      const json& jc = (*contacts)[i];
      if (!jc.is_array() || jc.size() != 3) return Error{cw + ": expected [triangle, u, v]"};
      SurfaceSample c;
      if (auto t = rd.integer(jc[0], cw + "[0]", 0, UINT32_MAX)) c.triangle = uint32_t(*t);
      if (auto u = rd.number(jc[1], cw + "[1]")) c.barycentric.x = float(*u);
      if (auto v = rd.number(jc[2], cw + "[2]")) c.barycentric.y = float(*v);
      if (rd.error) return Error{*rd.error};
      out.set.contacts.push_back(c);
    }
    out.set.spheres.push_back(fs);
  }
  return out;
}

Result<SphereFile> read_sphere_file(const std::string& path) {
  auto text = read_text(path);
  if (!text) return text.error();
  return parse_sphere_file(text.value(), path);
}

Result<LoadedSpheres> load_spheres(const std::string& path, const Character& character) {
  auto parsed = read_sphere_file(path);
  if (!parsed) return parsed.error();
  LoadedSpheres out;
  out.file = std::move(parsed).value();
  const SphereFile& file = out.file;
  const uint32_t triangles = uint32_t(character.bind_mesh.triangles.size());
  if ((file.mesh_vertices && file.mesh_vertices != character.vertex_count()) ||
      (file.mesh_triangles && file.mesh_triangles != triangles))
    return Error{path + ": fitted to a mesh of " + std::to_string(file.mesh_vertices) + " vertices and " +
                 std::to_string(file.mesh_triangles) + " triangles, " + character.source_path + " has " +
                 std::to_string(character.vertex_count()) + " and " + std::to_string(triangles)};
  for (size_t i = 0; i < file.set.contacts.size(); ++i)
    if (file.set.contacts[i].triangle >= triangles)
      return Error{path + ": contact " + std::to_string(i) + ": triangle " + std::to_string(file.set.contacts[i].triangle) +
                   " out of range (" + std::to_string(triangles) + " triangles)"};
  for (size_t k = 0; k < file.sphere_joints.size(); ++k) {
    uint32_t node = 0;
    while (node < character.skeleton.nodes.size() && character.skeleton.nodes[node].name != file.sphere_joints[k]) ++node;
    if (node == character.skeleton.nodes.size())
      return Error{path + ": spheres[" + std::to_string(k) + "].joint: no skeleton node named \"" + file.sphere_joints[k] +
                   "\""};
    out.sphere_joint.push_back(node);
  }

  if (file.binding_file.empty()) {
    auto bound = bind_spheres(character.bind_mesh, file.set);
    if (!bound) return Error{path + ": " + bound.error().message};
    out.binding = std::move(bound).value();
    return out;
  }
  const std::filesystem::path blob_path = std::filesystem::path(path).parent_path() / file.binding_file;
  auto bytes = read_text(blob_path.string());
  if (!bytes) return Error{path + ": binding: " + bytes.error().message};
  const std::string& b = bytes.value();
  auto binding = deserialize_binding(std::span(reinterpret_cast<const uint8_t*>(b.data()), b.size()));
  if (!binding) return Error{blob_path.string() + ": " + binding.error().message};
  out.binding = std::move(binding).value();
  if (out.binding.sphere_count() != file.set.spheres.size())
    return Error{blob_path.string() + ": " + std::to_string(out.binding.sphere_count()) + " spheres, " + path + " has " +
                 std::to_string(file.set.spheres.size())};
  for (uint32_t k = 0; k < out.binding.sphere_count(); ++k)
    if (!same_bits(out.binding.rest[k], file.set.spheres[k].sphere))
      return Error{blob_path.string() + ": spheres[" + std::to_string(k) + "] differs from " + path +
                   " (binding and sphere file from different fits)"};
  for (uint32_t v : out.binding.vertices)
    if (v >= character.vertex_count())
      return Error{blob_path.string() + ": vertex " + std::to_string(v) + " out of range (" +
                   std::to_string(character.vertex_count()) + " vertices)"};
  return out;
}

}  // namespace spherig
