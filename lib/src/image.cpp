#include "spherig/image.h"

#include <algorithm>
#include <cstring>
#include <string>

namespace spherig {

Image make_image(uint32_t width, uint32_t height, glm::u8vec3 colour) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgb.resize(3 * size_t(width) * height);
  for (size_t i = 0; i < image.rgb.size(); i += 3) {
    image.rgb[i] = colour.r;
    image.rgb[i + 1] = colour.g;
    image.rgb[i + 2] = colour.b;
  }
  return image;
}

Result<Image> tile_images(std::span<const Image> images, uint32_t columns, uint32_t gap, glm::u8vec3 background) {
  if (images.empty()) return Error{"tile_images: no image"};
  if (columns == 0) return Error{"tile_images: 0 columns"};
  const uint32_t w = images[0].width, h = images[0].height;
  for (size_t i = 0; i < images.size(); ++i)
    if (images[i].width != w || images[i].height != h || images[i].rgb.size() != 3 * size_t(w) * h)
      return Error{"tile_images: image " + std::to_string(i) + " is " + std::to_string(images[i].width) + "x" +
                   std::to_string(images[i].height) + ", image 0 is " + std::to_string(w) + "x" + std::to_string(h)};
  const uint64_t cols = std::min<uint64_t>(columns, images.size());
  const uint64_t rows = (images.size() + cols - 1) / cols;
  const uint64_t sheet_w = cols * w + (cols + 1) * uint64_t(gap);
  const uint64_t sheet_h = rows * h + (rows + 1) * uint64_t(gap);
  if (sheet_w > 65535 || sheet_h > 65535)
    return Error{"tile_images: sheet " + std::to_string(sheet_w) + "x" + std::to_string(sheet_h) +
                 " exceeds 65535 pixels"};
  Image sheet = make_image(uint32_t(sheet_w), uint32_t(sheet_h), background);
  for (size_t i = 0; i < images.size(); ++i) {
    const size_t x0 = gap + (i % cols) * (w + gap), y0 = gap + (i / cols) * (h + gap);
    for (uint32_t y = 0; y < h; ++y)
      std::memcpy(&sheet.rgb[3 * ((y0 + y) * sheet_w + x0)], &images[i].rgb[3 * size_t(y) * w], 3 * size_t(w));
  }
  return sheet;
}

}  // namespace spherig
