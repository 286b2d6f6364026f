#include "spherig/png_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <unistd.h>

#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#include <stb/stb_image_write.h>

namespace spherig {
namespace {

void append_bytes(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<uint8_t>*>(context);
  const auto* bytes = static_cast<const uint8_t*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

Result<std::vector<uint8_t>> encode_png(const Image& image) {
  if (image.width == 0 || image.height == 0) return Error{"encode_png: empty image"};
  if (image.width > 65535 || image.height > 65535) return Error{"encode_png: image larger than 65535 pixels"};
  if (image.rgb.size() != 3 * size_t(image.width) * image.height)
    return Error{"encode_png: " + std::to_string(image.rgb.size()) + " bytes for a " + std::to_string(image.width) +
                 "x" + std::to_string(image.height) + " RGB image"};
  std::vector<uint8_t> out;
  if (!stbi_write_png_to_func(append_bytes, &out, int(image.width), int(image.height), 3, image.rgb.data(),
                              int(3 * image.width)))
    return Error{"encode_png: stb_image_write failed"};
  return out;
}

Status write_png(const std::string& path, const Image& image) {
  auto png = encode_png(image);
  if (!png) return Error{path + ": " + png.error().message};
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (f == nullptr) return Error{temp + ": " + std::strerror(errno)};
  const std::vector<uint8_t>& bytes = png.value();
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed || std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temp.c_str());
    return Error{path + ": " + reason};
  }
  return {};
}

}  // namespace spherig
