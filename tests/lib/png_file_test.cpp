#include "spherig/png_file.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>

namespace spherig {
namespace {

Image gradient(uint32_t w, uint32_t h) {
  Image image = make_image(w, h, {0, 0, 0});
  for (uint32_t y = 0; y < h; ++y)
    for (uint32_t x = 0; x < w; ++x) {
      uint8_t* p = &image.rgb[3 * (size_t(y) * w + x)];
      p[0] = uint8_t(x * 7);
      p[1] = uint8_t(y * 13);
      p[2] = uint8_t((x ^ y) * 3);
    }
  return image;
}

Image decode(const std::vector<uint8_t>& bytes) {
  int w = 0, h = 0, channels = 0;
  unsigned char* pixels = stbi_load_from_memory(bytes.data(), int(bytes.size()), &w, &h, &channels, 3);
  Image image;
  if (!pixels) return image;
  image.width = uint32_t(w);
  image.height = uint32_t(h);
  image.rgb.assign(pixels, pixels + 3 * size_t(w) * h);
  stbi_image_free(pixels);
  return image;
}

TEST(PngFile, DecodesToTheSamePixels) {
  const Image image = gradient(37, 21);
  auto png = encode_png(image);
  ASSERT_TRUE(png.ok()) << png.error().message;
  const Image back = decode(png.value());
  EXPECT_EQ(back.width, 37u);
  EXPECT_EQ(back.height, 21u);
  EXPECT_EQ(back.rgb, image.rgb);
  EXPECT_EQ(encode_png(image).value(), png.value());  // same image, same bytes
}

TEST(PngFile, WritesTheFileAtomically) {
  const std::string path = std::string(SPHERIG_BINARY_DIR) + "/png_file_test.png";
  std::remove(path.c_str());
  const Image image = gradient(16, 9);
  ASSERT_TRUE(write_png(path, image).ok());
  std::ifstream in(path, std::ios::binary);
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, encode_png(image).value());
  for (const auto& entry : std::filesystem::directory_iterator(SPHERIG_BINARY_DIR))
    EXPECT_EQ(entry.path().filename().string().find("png_file_test.png.tmp"), std::string::npos);
}

TEST(PngFile, ErrorsNameTheFileOrTheImage) {
  const Status s = write_png("/no/such/dir/out.png", gradient(4, 4));
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/no/such/dir/out.png"), std::string::npos);
  Image broken = gradient(4, 4);
  broken.rgb.pop_back();
  EXPECT_FALSE(encode_png(broken).ok());
  EXPECT_FALSE(encode_png(Image{}).ok());
}

}  // namespace
}  // namespace spherig
