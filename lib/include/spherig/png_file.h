// PNG files of images (stb_image_write stays in png_file.cpp). Same image, same bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "spherig/image.h"
#include "spherig/result.h"

namespace spherig {

// The PNG encoding of `image` (8-bit RGB). Errors: an empty image or rgb of the wrong size.
Result<std::vector<uint8_t>> encode_png(const Image& image);

// Encodes `image` and writes it to a temporary file beside `path`, then renames it over `path`:
// readers never see a partial file. Errors name the file and the reason.
Status write_png(const std::string& path, const Image& image);

}  // namespace spherig
