// png_check FILE WIDTH HEIGHT: exit 0 when FILE decodes (stb_image) to a WIDTH × HEIGHT RGB
// picture that is not empty: at least 1 % of its pixels differ from the top-left (background)
// pixel and at least 0.2 % are strongly coloured (channel spread > 80: spheres, not the grey
// mesh). Prints one line saying what it found. Used by the ctest runs of `spherig render`.
#include <cstdio>
#include <cstdlib>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb/stb_image.h>

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: png_check FILE WIDTH HEIGHT\n");
    return 2;
  }
  int w = 0, h = 0, channels = 0;
  unsigned char* p = stbi_load(argv[1], &w, &h, &channels, 3);
  if (!p) {
    std::fprintf(stderr, "png_check: %s: %s\n", argv[1], stbi_failure_reason());
    return 1;
  }
  const long want_w = std::strtol(argv[2], nullptr, 10), want_h = std::strtol(argv[3], nullptr, 10);
  long differ = 0, coloured = 0;
  const long n = long(w) * h;
  for (long i = 0; i < n; ++i) {
    const unsigned char* q = p + 3 * i;
    if (q[0] != p[0] || q[1] != p[1] || q[2] != p[2]) ++differ;
    int lo = q[0], hi = q[0];
    for (int c = 1; c < 3; ++c) {
      lo = q[c] < lo ? q[c] : lo;
      hi = q[c] > hi ? q[c] : hi;
    }
    if (hi - lo > 80) ++coloured;
  }
  stbi_image_free(p);
  const bool ok = w == want_w && h == want_h && differ * 100 >= n && coloured * 500 >= n;
  std::printf("png_check %s: %dx%d (want %ldx%ld), %.2f %% non-background, %.2f %% coloured: %s\n", argv[1], w, h,
              want_w, want_h, 100.0 * double(differ) / double(n), 100.0 * double(coloured) / double(n), ok ? "ok" : "FAIL");
  return ok ? 0 : 1;
}
