// libFuzzer target: the two sphere-file readers. First byte even: the rest is a spheres.json
// for parse_sphere_file; odd: a .sphb for deserialize_binding. What a reader accepts must
// survive its writer unchanged (JSON: write, parse, write gives the same text; .sphb: the
// same bytes), and an accepted binding must refit without reading out of range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz/fuzz_check.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_file.h"
#include "spherig/sphere_refit.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spherig;
  if (size == 0) return 0;
  const std::span<const uint8_t> rest(data + 1, size - 1);
  if (data[0] % 2 == 0) {
    const std::string_view text(reinterpret_cast<const char*>(rest.data()), rest.size());
    auto file = parse_sphere_file(text, "fuzz.json");
    if (!file.ok()) {
      SPHERIG_FUZZ_CHECK(file.error().message.rfind("fuzz.json", 0) == 0, "message does not name the file: %s",
                         file.error().message.c_str());
      return 0;
    }
    const std::string once = sphere_file_json(file.value());
    auto again = parse_sphere_file(once, "again.json");
    SPHERIG_FUZZ_CHECK(again.ok(), "written file does not parse: %s", again.error().message.c_str());
    SPHERIG_FUZZ_CHECK(sphere_file_json(again.value()) == once, "write-parse-write changed the file");
    return 0;
  }
  auto binding = deserialize_binding(rest);
  if (!binding.ok()) return 0;
  const SphereBinding& b = binding.value();
  SPHERIG_FUZZ_CHECK(serialize_binding(b) == std::vector<uint8_t>(rest.begin(), rest.end()),
                     "serialize(deserialize(bytes)) != bytes");
  std::vector<glm::vec3> skinned(b.vertices.size());
  for (size_t j = 0; j < skinned.size(); ++j) skinned[j] = glm::vec3(float(j % 7), float(j % 5), float(j % 3)) * 0.1f;
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  if (refit_spheres(b, skinned, buffers.state(), out).ok())
    for (const Sphere& s : out) SPHERIG_FUZZ_CHECK(!(s.radius < 0.0f), "negative refit radius %g", s.radius);
  return 0;
}
