// Sphere files: the JSON core and the binary binding round-trip bit for bit, load_spheres gives
// the binding bind_spheres would, and every malformed file is rejected with a message naming
// the member.
#include "spherig/sphere_file.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/scratch_dir.h"
#include <nlohmann/json.hpp>

#include "spherig/character_refit.h"
#include "spherig/gltf_loader.h"

namespace spherig {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct Fixture {
  Character character;
  CharacterFit fit;
};

const Fixture& humanoid() {
  static const Fixture f = [] {
    Fixture out;
    auto c = load_character(std::string(SPHERIG_DATA_DIR) + "/humanoid.glb");
    EXPECT_TRUE(c.ok());
    out.character = std::move(c).value();
    auto fit = fit_character(out.character, CharacterFitOptions{});
    EXPECT_TRUE(fit.ok());
    out.fit = std::move(fit).value();
    return out;
  }();
  return f;
}

fs::path scratch() { return test::scratch_dir("sphere_file"); }

void write(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The humanoid's sphere file (and binding) in the scratch directory under `stem`.
fs::path write_files(const std::string& stem, bool with_binding) {
  const Fixture& f = humanoid();
  SphereFile file = sphere_file_from_fit(f.character, f.fit, "humanoid.glb");
  if (with_binding) {
    auto b = bind_spheres(f.character.bind_mesh, f.fit.body.set);
    EXPECT_TRUE(b.ok());
    const std::vector<uint8_t> blob = serialize_binding(b.value());
    write(scratch() / (stem + ".sphb"), std::string(blob.begin(), blob.end()));
    file.binding_file = stem + ".sphb";
  }
  const fs::path path = scratch() / (stem + ".json");
  write(path, sphere_file_json(file));
  return path;
}

bool same(const Sphere& a, const Sphere& b) { return std::memcmp(&a, &b, sizeof(Sphere)) == 0; }

void expect_same_binding(const SphereBinding& a, const SphereBinding& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.point_slots, b.point_slots);
  EXPECT_EQ(a.point_weights, b.point_weights);
  EXPECT_EQ(a.point_centre_weights, b.point_centre_weights);
  EXPECT_EQ(a.point_slack, b.point_slack);
  EXPECT_EQ(a.sphere_offsets, b.sphere_offsets);
  EXPECT_EQ(a.rules, b.rules);
  EXPECT_EQ(a.centre_offsets, b.centre_offsets);
  EXPECT_EQ(a.depths, b.depths);
  EXPECT_EQ(a.margins, b.margins);
  ASSERT_EQ(a.rest.size(), b.rest.size());
  for (size_t k = 0; k < a.rest.size(); ++k) EXPECT_TRUE(same(a.rest[k], b.rest[k])) << k;
  EXPECT_EQ(a.max_points, b.max_points);
}

TEST(SphereFile, JsonRoundTripKeepsEverySphereAndContactBitForBit) {
  const Fixture& f = humanoid();
  const SphereFile file = sphere_file_from_fit(f.character, f.fit, "humanoid.glb");
  auto parsed = parse_sphere_file(sphere_file_json(file), "mem");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  const SphereFile& p = parsed.value();
  EXPECT_EQ(p.source, "humanoid.glb");
  EXPECT_EQ(p.diagonal, file.diagonal);
  EXPECT_EQ(p.mesh_vertices, f.character.vertex_count());
  EXPECT_EQ(p.mesh_triangles, f.character.bind_mesh.triangles.size());
  EXPECT_EQ(p.sphere_joints, file.sphere_joints);
  ASSERT_EQ(p.set.spheres.size(), file.set.spheres.size());
  for (size_t k = 0; k < p.set.spheres.size(); ++k) {
    const FittedSphere &a = p.set.spheres[k], &b = file.set.spheres[k];
    EXPECT_TRUE(same(a.sphere, b.sphere)) << k;
    EXPECT_EQ(p.region_names[a.region], file.region_names[b.region]) << k;
    EXPECT_EQ(a.level, b.level);
    EXPECT_EQ(a.arc, b.arc);
    if (b.level != kGapLevel) {
      EXPECT_EQ(a.method, b.method);
    }
    ASSERT_EQ(a.contact_count, b.contact_count);
    for (uint32_t i = 0; i < a.contact_count; ++i) {
      const SurfaceSample &ca = p.set.contacts[a.first_contact + i], &cb = file.set.contacts[b.first_contact + i];
      EXPECT_EQ(ca.triangle, cb.triangle);
      EXPECT_EQ(ca.barycentric, cb.barycentric);
    }
  }
}

TEST(SphereFile, BinaryBindingRoundTripsAndLoadsLikeAFreshBinding) {
  const Fixture& f = humanoid();
  auto fresh = bind_spheres(f.character.bind_mesh, f.fit.body.set);
  ASSERT_TRUE(fresh.ok());
  const std::vector<uint8_t> blob = serialize_binding(fresh.value());
  auto back = deserialize_binding(blob);
  ASSERT_TRUE(back.ok()) << back.error().message;
  expect_same_binding(back.value(), fresh.value());

  for (bool with_binding : {true, false}) {
    SCOPED_TRACE(with_binding ? "from .sphb" : "bound from the JSON contacts");
    auto loaded = load_spheres(write_files(with_binding ? "with" : "without", with_binding).string(), f.character);
    ASSERT_TRUE(loaded.ok()) << loaded.error().message;
    expect_same_binding(loaded.value().binding, fresh.value());
    EXPECT_EQ(loaded.value().sphere_joint, f.fit.sphere_joint);
    // The loaded runtime refits exactly as the one built from the fit.
    auto a = CharacterRefit::create(f.character, std::move(loaded.value().binding), loaded.value().sphere_joint, {});
    auto b = CharacterRefit::create(f.character, f.fit, {});
    ASSERT_TRUE(a.ok() && b.ok());
    const Clip& clip = f.character.clips[3];
    ASSERT_TRUE(a.value().update(&clip, 1.3f).ok() && b.value().update(&clip, 1.3f).ok());
    for (size_t k = 0; k < b.value().spheres().size(); ++k)
      EXPECT_TRUE(same(a.value().spheres()[k], b.value().spheres()[k])) << k;
  }
}

// The humanoid's JSON, edited by `edit`, must fail to load with a message containing `expect`.
void expect_rejected(const std::function<void(json&)>& edit, const std::string& expect) {
  const Fixture& f = humanoid();
  json doc = json::parse(sphere_file_json(sphere_file_from_fit(f.character, f.fit, "humanoid.glb")));
  edit(doc);
  const fs::path path = scratch() / "bad.json";
  write(path, doc.dump());
  auto r = load_spheres(path.string(), f.character);
  ASSERT_FALSE(r.ok()) << "accepted; expected: " << expect;
  EXPECT_NE(r.error().message.find(expect), std::string::npos) << r.error().message;
}

TEST(SphereFile, MalformedMembersAreRejectedWithTheirPlace) {
  expect_rejected([](json& d) { d["version"] = 7; }, "version 7");
  expect_rejected([](json& d) { d.erase("spheres"); }, "missing \"spheres\"");
  expect_rejected([](json& d) { d["spheres"] = json::array(); }, "no spheres");
  expect_rejected([](json& d) { d["diagonal"] = -1.0; }, "diagonal: must be > 0");
  expect_rejected([](json& d) { d["spheres"][2]["center"] = {1.0, 2.0}; }, "spheres[2].center: expected an array of 3");
  expect_rejected([](json& d) { d["spheres"][2]["center"][1] = "nan"; }, "spheres[2].center[1]: expected a number");
  expect_rejected([](json& d) { d["spheres"][3]["radius"] = -0.5; }, "spheres[3].radius: must be >= 0");
  expect_rejected([](json& d) { d["spheres"][3]["radius"] = 1e300; }, "spheres[3].radius: not a finite float");
  expect_rejected([](json& d) { d["spheres"][4]["method"] = "m3"; }, "unknown method \"m3\"");
  expect_rejected([](json& d) { d["spheres"][4]["method"] = "gap"; }, "spheres[4]: method \"gap\" with level");
  expect_rejected([](json& d) { d["spheres"][5]["contacts"] = json::array(); }, "spheres[5].contacts: a sphere needs");
  expect_rejected([](json& d) { d["spheres"][5]["contacts"][0] = {1, 0.5}; }, "spheres[5].contacts[0]: expected [triangle, u, v]");
  expect_rejected([](json& d) { d["spheres"][5]["contacts"][1][0] = -3; }, "spheres[5].contacts[1][0]: -3 out of range");
  expect_rejected([](json& d) { d["spheres"][5]["contacts"][1][0] = 1.5; }, "contacts[1][0]: expected an integer");
  expect_rejected([](json& d) { d["spheres"][5]["contacts"][1][0] = 999999; }, "triangle 999999 out of range");
  expect_rejected([](json& d) { d["spheres"][6]["joint"] = "Tail"; }, "spheres[6].joint: no skeleton node named \"Tail\"");
  expect_rejected([](json& d) { d["spheres"][6].erase("level"); }, "spheres[6]: missing \"level\"");
  expect_rejected([](json& d) { d["mesh"]["vertices"] = 12; }, "fitted to a mesh of 12 vertices");
  expect_rejected([](json& d) { d["binding"] = {{"file", "nowhere.sphb"}}; }, "cannot open");
}

TEST(SphereFile, InvalidJsonAndMissingFilesAreRejected) {
  const Fixture& f = humanoid();
  const fs::path path = scratch() / "truncated.json";
  const std::string text = sphere_file_json(sphere_file_from_fit(f.character, f.fit, "humanoid.glb"));
  write(path, text.substr(0, text.size() / 2));
  auto r = load_spheres(path.string(), f.character);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not valid JSON"), std::string::npos) << r.error().message;
  auto missing = load_spheres((scratch() / "no_such.json").string(), f.character);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot open"), std::string::npos) << missing.error().message;
  auto top = parse_sphere_file("[1, 2]", "array.json");
  ASSERT_FALSE(top.ok());
  EXPECT_NE(top.error().message.find("array.json: expected a JSON object"), std::string::npos);
}

TEST(SphereFile, ANumberBeyondDoubleIsAnErrorNotAnException) {
  // Found by tests/fuzz/sphere_file_fuzz.cpp: nlohmann's parser threw out_of_range for this.
  for (const char* text : {"{\"version\": 1, \"diagonal\": 1e999}", "{\"version\": 0.50e5935430526733}"}) {
    auto r = parse_sphere_file(text, "overflow.json");
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.error().message.find("overflow.json: not valid JSON"), std::string::npos) << r.error().message;
  }
}

TEST(SphereFile, ABindingFromAnotherFitOrCorruptedIsRejected) {
  const Fixture& f = humanoid();
  const fs::path json_path = write_files("mismatch", true);
  const fs::path blob_path = scratch() / "mismatch.sphb";
  // Another fit: the same binding with one rest sphere changed (and a valid checksum).
  auto b = bind_spheres(f.character.bind_mesh, f.fit.body.set);
  ASSERT_TRUE(b.ok());
  SphereBinding other = b.value();
  other.rest[7].radius *= 1.5f;
  std::vector<uint8_t> blob = serialize_binding(other);
  write(blob_path, std::string(blob.begin(), blob.end()));
  auto r = load_spheres(json_path.string(), f.character);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("spheres[7] differs"), std::string::npos) << r.error().message;
  // Corrupted and truncated blobs.
  blob = serialize_binding(b.value());
  blob[blob.size() / 2] ^= 0x40;
  write(blob_path, std::string(blob.begin(), blob.end()));
  r = load_spheres(json_path.string(), f.character);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("checksum"), std::string::npos) << r.error().message;
  write(blob_path, std::string(blob.begin(), blob.begin() + 100));
  r = load_spheres(json_path.string(), f.character);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("truncated"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace spherig
