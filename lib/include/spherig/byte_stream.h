// Little-endian byte streams of the binary files (.sphb binding blobs, .sphr rigs): a writer
// that appends to a byte vector, a bounds-checked reader and the FNV-1a 64 checksum both
// formats end with. Header-only; the formats themselves live in their modules.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace spherig {

class ByteWriter {
 public:
  void u8(uint8_t v) { bytes.push_back(v); }
  void u16(uint16_t v) { u8(uint8_t(v)), u8(uint8_t(v >> 8)); }
  void u32(uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(uint8_t(v >> (8 * i)));
  }
  void u64(uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(uint8_t(v >> (8 * i)));
  }
  void f32(float v) { u32(std::bit_cast<uint32_t>(v)); }
  void vec3(const glm::vec3& v) { f32(v.x), f32(v.y), f32(v.z); }
  void mat4(const glm::mat4& m) {  // column by column
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) f32(m[c][r]);
  }
  void str(const std::string& s) {  // u32 length, then the bytes
    u32(uint32_t(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  std::vector<uint8_t> bytes;
};

// Reading past the end sets failed() and yields zeros from then on, so a parser can read a
// whole record and check failed() once. The span must outlive the reader.
class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> b) : bytes_(b) {}
  // True when n more bytes are there; otherwise sets failed().
  bool take(size_t n) {
    if (failed_ || bytes_.size() - at_ < n) return failed_ = true, false;
    return true;
  }
  uint8_t u8() { return take(1) ? bytes_[at_++] : 0; }
  uint16_t u16() {
    const uint16_t lo = u8();
    return uint16_t(lo | (uint16_t(u8()) << 8));
  }
  uint32_t u32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(u8()) << (8 * i);
    return v;
  }
  uint64_t u64() {
    uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= uint64_t(u8()) << (8 * i);
    return v;
  }
  float f32() { return std::bit_cast<float>(u32()); }
  glm::vec3 vec3() {
    const float x = f32(), y = f32();
    return {x, y, f32()};
  }
  glm::mat4 mat4() {
    glm::mat4 m;
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m[c][r] = f32();
    return m;
  }
  std::string str() {
    const uint32_t n = u32();
    if (!take(n)) return {};
    std::string s(reinterpret_cast<const char*>(bytes_.data() + at_), n);
    at_ += n;
    return s;
  }
  // The next n bytes as a view (empty and failed() when fewer are left).
  std::span<const uint8_t> blob(size_t n) {
    if (!take(n)) return {};
    const auto out = bytes_.subspan(at_, n);
    at_ += n;
    return out;
  }
  // True when `count` items of at least `bytes_each` (> 0) bytes can still be there; guards a
  // resize by an untrusted count. Otherwise sets failed().
  bool fits(uint64_t count, uint64_t bytes_each) {
    if (failed_ || count > (bytes_.size() - at_) / bytes_each) return failed_ = true, false;
    return true;
  }
  bool failed() const { return failed_; }
  size_t at() const { return at_; }
  size_t remaining() const { return bytes_.size() - at_; }

 private:
  std::span<const uint8_t> bytes_;
  size_t at_ = 0;
  bool failed_ = false;
};

// FNV-1a 64 of `b`.
inline uint64_t fnv1a64(std::span<const uint8_t> b) {
  uint64_t h = 0xCBF29CE484222325ull;
  for (uint8_t c : b) h = (h ^ c) * 0x100000001B3ull;
  return h;
}

}  // namespace spherig
