// Image: an 8-bit RGB picture in memory (what the renderer produces and png_file.h writes),
// and contact-sheet tiling.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "spherig/result.h"

namespace spherig {

// Row-major pixels, top row first, 3 bytes (R, G, B) per pixel: rgb.size() == 3·width·height.
struct Image {
  uint32_t width = 0;
  uint32_t height = 0;
  std::vector<uint8_t> rgb;

  // Pixel (x, y), x < width and y < height (x to the right, y down).
  glm::u8vec3 at(uint32_t x, uint32_t y) const {
    const size_t i = 3 * (size_t(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// A width × height image filled with `colour`.
Image make_image(uint32_t width, uint32_t height, glm::u8vec3 colour);

// Tiles `images` (all of one size) row by row into a grid of `columns` columns separated by
// `gap` pixels of `background`; the last row may be partial. Errors: no image, columns == 0,
// images of different sizes, or a sheet wider or taller than 65535 pixels.
Result<Image> tile_images(std::span<const Image> images, uint32_t columns, uint32_t gap, glm::u8vec3 background);

}  // namespace spherig
