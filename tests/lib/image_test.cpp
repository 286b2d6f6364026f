#include "spherig/image.h"

#include <gtest/gtest.h>

namespace spherig {
namespace {

TEST(Image, TilesAreLaidOutRowByRowWithGaps) {
  std::vector<Image> images;
  for (uint8_t i = 0; i < 5; ++i) images.push_back(make_image(4, 3, {i, uint8_t(10 * i), 7}));
  auto sheet = tile_images(images, 2, 1, {255, 255, 255});
  ASSERT_TRUE(sheet.ok()) << sheet.error().message;
  const Image& s = sheet.value();
  EXPECT_EQ(s.width, 2u * 4 + 3);
  EXPECT_EQ(s.height, 3u * 3 + 4);
  EXPECT_EQ(s.at(0, 0), glm::u8vec3(255));
  for (uint32_t i = 0; i < 5; ++i) {
    const uint32_t x = 1 + (i % 2) * 5, y = 1 + (i / 2) * 4;
    EXPECT_EQ(s.at(x, y), images[i].at(0, 0)) << i;
    EXPECT_EQ(s.at(x + 3, y + 2), images[i].at(3, 2)) << i;
  }
  EXPECT_EQ(s.at(6 + 3, 9 + 2), glm::u8vec3(255));  // the missing sixth tile
}

TEST(Image, TilingRejectsMixedSizesAndNothing) {
  const Image images[2] = {make_image(4, 3, {0, 0, 0}), make_image(3, 3, {0, 0, 0})};
  auto r = tile_images(images, 2, 0, {0, 0, 0});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("image 1 is 3x3"), std::string::npos);
  EXPECT_FALSE(tile_images({}, 2, 0, {0, 0, 0}).ok());
  EXPECT_FALSE(tile_images(std::span(images, 1), 0, 0, {0, 0, 0}).ok());
}

}  // namespace
}  // namespace spherig
