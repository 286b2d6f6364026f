// SphereRig and its .sphr file: built from the default character it holds the bound vertices'
// own skin; the file round-trips bit for bit, and every truncation, corruption and invalid
// field is rejected with a message saying what (safe for untrusted bytes).
#include "spherig/sphere_rig.h"

#include <fstream>

#include <gtest/gtest.h>

#include "rig_fixture.h"
#include "spherig/byte_stream.h"
#include "spherig/self_collision.h"
#include "spherig/sphere_file.h"
#include "support/scratch_dir.h"

namespace spherig {
namespace {

using test::humanoid_rig;

// Rewrites the trailing checksum so that a hand-edited file passes it.
void reseal(std::vector<uint8_t>& bytes) {
  const uint64_t h = fnv1a64(std::span(bytes).first(bytes.size() - 8));
  for (int i = 0; i < 8; ++i) bytes[bytes.size() - 8 + i] = uint8_t(h >> (8 * i));
}

TEST(SphereRig, HoldsTheSkinOfEveryBoundVertex) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  const SphereRig& rig = f.rig;
  const Character& c = f.character;
  ASSERT_EQ(rig.influences, c.influences_per_vertex);
  ASSERT_EQ(rig.joint_count(), c.slots.size());
  for (size_t j = 0; j < rig.vertex_count(); ++j) {
    const uint32_t v = rig.binding.vertices[j];
    EXPECT_EQ(rig.bind_positions[j], c.bind_mesh.positions[v]);
    for (uint32_t k = 0; k < rig.influences; ++k) {
      EXPECT_EQ(rig.joints[j * rig.influences + k], c.joints[v * rig.influences + k]);
      EXPECT_EQ(rig.weights[j * rig.influences + k], c.weights[v * rig.influences + k]);
    }
  }
  for (size_t s = 0; s < c.slots.size(); ++s) {
    EXPECT_EQ(rig.joint_names[s], c.skeleton.nodes[c.slots[s].node].name);
    EXPECT_EQ(rig.inverse_binds[s], c.slots[s].inverse_bind);
  }
  ASSERT_EQ(rig.region_names.size(), f.fit.regions.regions.size());
  for (uint32_t k = 0; k < rig.sphere_count(); ++k)
    EXPECT_EQ(c.slots[rig.sphere_joints[k]].node, f.fit.sphere_joint[k]) << "sphere " << k;
  EXPECT_GT(rig.diagonal, 0.0f);
}

TEST(SphereRig, FileRoundTripsBitForBit) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  const std::vector<uint8_t> bytes = serialize_rig(f.rig);
  auto back = deserialize_rig(bytes);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(serialize_rig(back.value()), bytes);
  EXPECT_EQ(serialize_binding(back.value().binding), serialize_binding(f.rig.binding));
  EXPECT_EQ(back.value().joint_names, f.rig.joint_names);
  EXPECT_EQ(back.value().region_parents, f.rig.region_parents);
  ASSERT_EQ(f.rig.contact_offsets.size(), f.rig.sphere_count() * kContactOffsetGrid * kContactOffsetGrid);
  EXPECT_EQ(back.value().contact_offsets, f.rig.contact_offsets);
  EXPECT_EQ(back.value().contact_offset_grid, kContactOffsetGrid);
  // Scalar offsets (grid 0, one per sphere) round-trip too.
  SphereRig scalar = f.rig;
  scalar.contact_offset_grid = 0;
  scalar.contact_offsets.assign(f.rig.sphere_count(), 0.25f);
  auto scalar_back = deserialize_rig(serialize_rig(scalar));
  ASSERT_TRUE(scalar_back.ok()) << scalar_back.error().message;
  EXPECT_EQ(scalar_back.value().contact_offset_grid, 0u);
  EXPECT_EQ(scalar_back.value().contact_offsets, scalar.contact_offsets);
  // A rig without offsets (hand-made) round-trips too.
  SphereRig bare = f.rig;
  bare.contact_offsets.clear();
  auto bare_back = deserialize_rig(serialize_rig(bare));
  ASSERT_TRUE(bare_back.ok()) << bare_back.error().message;
  EXPECT_TRUE(bare_back.value().contact_offsets.empty());
}

TEST(SphereRig, SphereFileRigEqualsTheFitsRig) {
  // The files spherig fit writes (sphere JSON naming its .sphb) load into the same rig.
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  const auto dir = test::scratch_dir("rig");
  SphereFile file = sphere_file_from_fit(f.character, f.fit, f.character.source_path);
  file.binding_file = "spheres.sphb";
  const std::vector<uint8_t> blob = serialize_binding(f.rig.binding);
  std::ofstream((dir / "spheres.sphb").string(), std::ios::binary)
      .write(reinterpret_cast<const char*>(blob.data()), std::streamsize(blob.size()));
  std::ofstream((dir / "spheres.json").string()) << sphere_file_json(file);
  auto loaded = load_sphere_rig((dir / "spheres.json").string(), f.character);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(serialize_rig(loaded.value()), serialize_rig(f.rig));
}

TEST(SphereRig, ReadsTheFileItWrote) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  const std::string path = (test::scratch_dir("rig") / "humanoid.sphr").string();
  const std::vector<uint8_t> bytes = serialize_rig(f.rig);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  auto back = read_rig_file(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(serialize_rig(back.value()), bytes);
  auto missing = read_rig_file(path + ".absent");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find(".absent: cannot open"), std::string::npos);
}

TEST(SphereRig, RejectsEveryTruncation) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  const std::vector<uint8_t> bytes = serialize_rig(f.rig);
  // Every length near both ends, and a stride through the middle (each try hashes the file).
  for (size_t n = 0; n < bytes.size(); n += (n < 512 || n + 512 > bytes.size()) ? 1 : 61) {
    auto r = deserialize_rig(std::span(bytes).first(n));
    ASSERT_FALSE(r.ok()) << n << " bytes accepted";
  }
}

TEST(SphereRig, RejectsCorruptBytesByChecksum) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<uint8_t> bytes = serialize_rig(f.rig);
  bytes[bytes.size() / 2] ^= 0x10;
  auto r = deserialize_rig(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("checksum"), std::string::npos) << r.error().message;
}

TEST(SphereRig, RejectsBadMagicAndVersion) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<uint8_t> bytes = serialize_rig(f.rig);
  std::vector<uint8_t> magic = bytes;
  magic[0] = 'X';
  EXPECT_NE(deserialize_rig(magic).error().message.find("magic"), std::string::npos);
  std::vector<uint8_t> version = bytes;
  version[4] = 99;
  reseal(version);
  EXPECT_NE(deserialize_rig(version).error().message.find("version 99"), std::string::npos);
  // Versions 1 (before the contact offsets), 2 (scalar offsets, no grid) and 3 (SPHB 3 inside)
  // say what to do.
  for (uint8_t old : {1, 2, 3}) {
    version[4] = old;
    reseal(version);
    EXPECT_NE(deserialize_rig(version).error().message.find("re-run spherig fit"), std::string::npos)
        << deserialize_rig(version).error().message;
  }
}

TEST(SphereRig, RejectsHugeCountsWithAValidChecksum) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  std::vector<uint8_t> bytes = serialize_rig(f.rig);
  // Vertex count (bytes 12..15) = 0xFFFFFFFF: must fail before any allocation of that size.
  for (int i = 12; i < 16; ++i) bytes[i] = 0xFF;
  reseal(bytes);
  auto r = deserialize_rig(bytes);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("counts larger than the file"), std::string::npos) << r.error().message;
}

TEST(SphereRig, ValidateNamesEachProblem) {
  const auto& f = humanoid_rig();
  ASSERT_TRUE(f.ok);
  auto expect = [](SphereRig rig, const std::string& text) {
    const Status s = validate_rig(rig);
    ASSERT_FALSE(s.ok()) << text;
    EXPECT_NE(s.message().find(text), std::string::npos) << s.message();
    // The file form of the same rig is refused with the same reason.
    auto r = deserialize_rig(serialize_rig(rig));
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find(text), std::string::npos) << r.error().message;
  };
  SphereRig rig = f.rig;
  rig.joints[5] = uint16_t(rig.joint_count());
  expect(rig, "vertex 1: joint");
  rig = f.rig;
  rig.weights[2] = NAN;
  expect(rig, "vertex 0: weight 2");
  rig = f.rig;
  rig.inverse_binds[3][1][2] = INFINITY;
  expect(rig, "inverse_binds[3]");
  rig = f.rig;
  rig.bind_positions[7].y = NAN;
  expect(rig, "bind_positions[7]");
  rig = f.rig;
  rig.region_parents[0] = int32_t(rig.region_parents.size()) - 1;  // the last region's chain loops back
  expect(rig, "regions:");
  rig = f.rig;
  rig.sphere_regions[4] = uint32_t(rig.region_names.size());
  expect(rig, "spheres[4]: region");
  rig = f.rig;
  rig.sphere_joints[6] = rig.joint_count();
  expect(rig, "spheres[6]: joint");
  rig = f.rig;
  rig.influences = 5;
  expect(rig, "5 influences");
  rig = f.rig;
  rig.diagonal = 0.0f;
  expect(rig, "diagonal");
  rig = f.rig;
  rig.binding.margins[0] = -1.0f;
  expect(rig, "binding: sphere");
  rig = f.rig;
  rig.contact_offsets[3] = NAN;
  expect(rig, "contact_offsets[3]");
  rig = f.rig;
  rig.contact_offsets.pop_back();
  expect(rig, "contact offsets for");
  rig = f.rig;
  rig.contact_offset_grid = 8;  // 64 bins: the 256 per sphere no longer fit
  expect(rig, "contact offsets for");
  rig.contact_offset_grid = kMaxOffsetGrid + 1;
  expect(rig, "contact offset grid");
}

}  // namespace
}  // namespace spherig
