// The runtime rig file (.sphr): the binding plus the skin, joints and regions it needs.
#include "spherig/sphere_rig.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>

#include "spherig/byte_stream.h"
#include "spherig/collision_filter.h"
#include "spherig/sphere_collider.h"

namespace spherig {
namespace {

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

constexpr uint8_t kMagic[4] = {'S', 'P', 'H', 'R'};

}  // namespace

Status validate_rig(const SphereRig& rig) {
  if (Status s = validate_binding(rig.binding); !s) return Error{"rig: " + s.message()};
  const size_t vertices = rig.binding.vertices.size(), spheres = rig.binding.sphere_count();
  const uint32_t k = rig.influences;
  if (k != 4 && k != 8) return Error{"rig: " + std::to_string(k) + " influences per vertex (4 or 8)"};
  if (rig.bind_positions.size() != vertices || rig.joints.size() != vertices * k || rig.weights.size() != vertices * k)
    return Error{"rig: skin arrays do not match the binding's " + std::to_string(vertices) + " vertices"};
  if (rig.joint_names.empty()) return Error{"rig: no joints"};
  if (rig.inverse_binds.size() != rig.joint_names.size())
    return Error{"rig: " + std::to_string(rig.inverse_binds.size()) + " inverse binds for " +
                 std::to_string(rig.joint_names.size()) + " joints"};
  for (size_t j = 0; j < rig.inverse_binds.size(); ++j)
    if (!finite(rig.inverse_binds[j])) return Error{"rig: inverse_binds[" + std::to_string(j) + "] is not finite"};
  for (size_t v = 0; v < vertices; ++v) {
    if (!finite(rig.bind_positions[v])) return Error{"rig: bind_positions[" + std::to_string(v) + "] is not finite"};
    for (uint32_t i = 0; i < k; ++i) {
      const float w = rig.weights[v * k + i];
      if (rig.joints[v * k + i] >= rig.joint_names.size())
        return Error{"rig: vertex " + std::to_string(v) + ": joint " + std::to_string(rig.joints[v * k + i]) +
                     " out of range (" + std::to_string(rig.joint_names.size()) + " joints)"};
      if (!(w >= 0.0f) || !std::isfinite(w))
        return Error{"rig: vertex " + std::to_string(v) + ": weight " + std::to_string(i) + " negative or not finite"};
    }
  }
  if (rig.region_names.empty() || rig.region_parents.size() != rig.region_names.size())
    return Error{"rig: " + std::to_string(rig.region_parents.size()) + " region parents for " +
                 std::to_string(rig.region_names.size()) + " regions"};
  if (auto filter = CollisionFilter::create(rig.region_parents); !filter)
    return Error{"rig: regions: " + filter.error().message};
  if (rig.sphere_regions.size() != spheres || rig.sphere_joints.size() != spheres)
    return Error{"rig: per-sphere regions or joints do not match the " + std::to_string(spheres) + " spheres"};
  for (size_t s = 0; s < spheres; ++s) {
    if (rig.sphere_regions[s] >= rig.region_names.size())
      return Error{"rig: spheres[" + std::to_string(s) + "]: region " + std::to_string(rig.sphere_regions[s]) +
                   " out of range"};
    if (rig.sphere_joints[s] >= rig.joint_names.size())
      return Error{"rig: spheres[" + std::to_string(s) + "]: joint " + std::to_string(rig.sphere_joints[s]) +
                   " out of range"};
  }
  if (!(rig.diagonal > 0.0f) || !std::isfinite(rig.diagonal)) return Error{"rig: diagonal must be finite and > 0"};
  if (rig.contact_offset_grid > kMaxOffsetGrid)
    return Error{"rig: contact offset grid " + std::to_string(rig.contact_offset_grid) + " (at most " +
                 std::to_string(kMaxOffsetGrid) + ")"};
  const size_t bins = rig.contact_offset_grid ? size_t(rig.contact_offset_grid) * rig.contact_offset_grid : 1;
  if (!rig.contact_offsets.empty() && rig.contact_offsets.size() != spheres * bins)
    return Error{"rig: " + std::to_string(rig.contact_offsets.size()) + " contact offsets for " +
                 std::to_string(spheres) + " spheres of " + std::to_string(bins) + " bins"};
  for (size_t s = 0; s < rig.contact_offsets.size(); ++s)
    if (!std::isfinite(rig.contact_offsets[s]))
      return Error{"rig: contact_offsets[" + std::to_string(s) + "] is not finite"};
  return {};
}

std::vector<uint8_t> serialize_rig(const SphereRig& rig) {
  ByteWriter w;
  for (uint8_t c : kMagic) w.u8(c);
  w.u32(kRigFormatVersion);
  w.u32(rig.influences);
  w.u32(uint32_t(rig.bind_positions.size()));
  w.u32(uint32_t(rig.joint_names.size()));
  w.u32(uint32_t(rig.region_names.size()));
  w.u32(uint32_t(rig.sphere_regions.size()));
  w.f32(rig.diagonal);
  for (const glm::vec3& p : rig.bind_positions) w.vec3(p);
  for (uint16_t j : rig.joints) w.u16(j);
  for (float x : rig.weights) w.f32(x);
  for (const std::string& n : rig.joint_names) w.str(n);
  for (const glm::mat4& m : rig.inverse_binds) w.mat4(m);
  for (const std::string& n : rig.region_names) w.str(n);
  for (int32_t p : rig.region_parents) w.u32(uint32_t(p));
  for (uint32_t r : rig.sphere_regions) w.u32(r);
  for (uint32_t j : rig.sphere_joints) w.u32(j);
  w.u32(rig.contact_offset_grid);
  w.u32(uint32_t(rig.contact_offsets.size()));
  for (float o : rig.contact_offsets) w.f32(o);
  const std::vector<uint8_t> binding = serialize_binding(rig.binding);
  w.u64(binding.size());
  w.bytes.insert(w.bytes.end(), binding.begin(), binding.end());
  w.u64(fnv1a64(w.bytes));
  return std::move(w.bytes);
}

Result<SphereRig> deserialize_rig(std::span<const uint8_t> bytes) {
  if (bytes.size() < 4 + 4 + 8) return Error{"rig file: " + std::to_string(bytes.size()) + " bytes, too short"};
  if (std::memcmp(bytes.data(), kMagic, 4) != 0) return Error{"rig file: bad magic (not an SPHR file)"};
  ByteReader r(bytes.subspan(4));
  const uint32_t version = r.u32();
  if (version != kRigFormatVersion)
    return Error{"rig file: format version " + std::to_string(version) + ", this build reads " +
                 std::to_string(kRigFormatVersion) +
                 (version < 3                  ? " (written before the direction contact offsets: re-run spherig fit)"
                  : version < kRigFormatVersion ? " (its binding predates SPHB format 4: re-run spherig fit)"
                                                : "")};
  const auto body = bytes.first(bytes.size() - 8);
  if (ByteReader(bytes.subspan(bytes.size() - 8)).u64() != fnv1a64(body))
    return Error{"rig file: checksum mismatch (truncated or corrupt)"};
  ByteReader b(body.subspan(8));
  SphereRig rig;
  rig.influences = b.u32();
  const uint32_t vertices = b.u32(), joints = b.u32(), regions = b.u32(), spheres = b.u32();
  rig.diagonal = b.f32();
  if (rig.influences != 4 && rig.influences != 8)
    return Error{"rig file: " + std::to_string(rig.influences) + " influences per vertex (4 or 8)"};
  const uint64_t k = rig.influences;
  if (!b.fits(vertices, 12 + 6 * k) || !b.fits(joints, 4 + 64) || !b.fits(regions, 8) || !b.fits(spheres, 8))
    return Error{"rig file: counts larger than the file"};
  rig.bind_positions.resize(vertices);
  for (auto& p : rig.bind_positions) p = b.vec3();
  rig.joints.resize(vertices * k);
  for (auto& j : rig.joints) j = b.u16();
  rig.weights.resize(vertices * k);
  for (auto& x : rig.weights) x = b.f32();
  rig.joint_names.resize(joints);
  for (auto& n : rig.joint_names) n = b.str();
  rig.inverse_binds.resize(joints);
  for (auto& m : rig.inverse_binds) m = b.mat4();
  rig.region_names.resize(regions);
  for (auto& n : rig.region_names) n = b.str();
  rig.region_parents.resize(regions);
  for (auto& p : rig.region_parents) p = int32_t(b.u32());
  rig.sphere_regions.resize(spheres);
  for (auto& x : rig.sphere_regions) x = b.u32();
  rig.sphere_joints.resize(spheres);
  for (auto& x : rig.sphere_joints) x = b.u32();
  rig.contact_offset_grid = b.u32();
  if (rig.contact_offset_grid > kMaxOffsetGrid)
    return Error{"rig file: contact offset grid " + std::to_string(rig.contact_offset_grid) + " (at most " +
                 std::to_string(kMaxOffsetGrid) + ")"};
  const uint64_t bins = rig.contact_offset_grid ? uint64_t(rig.contact_offset_grid) * rig.contact_offset_grid : 1;
  const uint32_t offsets = b.u32();
  if (offsets != 0 && offsets != spheres * bins)
    return Error{"rig file: " + std::to_string(offsets) + " contact offsets for " + std::to_string(spheres) +
                 " spheres of " + std::to_string(bins) + " bins"};
  rig.contact_offsets.resize(offsets);
  for (auto& o : rig.contact_offsets) o = b.f32();
  const uint64_t blob_size = b.u64();
  if (b.failed() || blob_size != b.remaining())
    return Error{"rig file: sizes do not add up (" + std::to_string(b.remaining()) + " bytes left for the binding)"};
  auto binding = deserialize_binding(b.blob(blob_size));
  if (!binding) return Error{"rig file: " + binding.error().message};
  rig.binding = std::move(binding).value();
  if (Status s = validate_rig(rig); !s) return Error{"rig file: " + s.message()};
  return rig;
}

Result<SphereRig> read_rig_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open"};
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Error{path + ": read error"};
  auto rig = deserialize_rig(bytes);
  if (!rig) return Error{path + ": " + rig.error().message};
  return rig;
}

}  // namespace spherig
