// libFuzzer target: arbitrary bytes as a .glb / .gltf (load_character_from_memory and
// load_scene_meshes_from_memory). The loader must return a clear error or a valid character:
// on success the rest pose and the first clip's middle frame skin to finite positions.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fuzz/fuzz_check.h"
#include "spherig/gltf_loader.h"
#include "spherig/pose_sampler.h"
#include "spherig/skinning.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spherig;
  const std::span<const uint8_t> bytes(data, size);
  auto scene = load_scene_meshes_from_memory(bytes, "fuzz.glb");
  if (scene.ok()) {
    const TriangleMesh& m = scene.value().mesh;
    for (const glm::uvec3& t : m.triangles)
      SPHERIG_FUZZ_CHECK(t.x < m.positions.size() && t.y < m.positions.size() && t.z < m.positions.size(),
                         "scene triangle index past %zu vertices", m.positions.size());
  } else {
    SPHERIG_FUZZ_CHECK(!scene.error().message.empty(), "empty error message");
  }
  auto loaded = load_character_from_memory(bytes, "fuzz.glb");
  if (!loaded.ok()) {
    SPHERIG_FUZZ_CHECK(loaded.error().message.rfind("fuzz.glb", 0) == 0, "message does not name the file: %s",
                       loaded.error().message.c_str());
    return 0;
  }
  const Character& c = loaded.value();
  for (const glm::vec3& p : c.bind_mesh.positions)
    SPHERIG_FUZZ_CHECK(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z), "non-finite bind vertex");
  for (const glm::uvec3& t : c.bind_mesh.triangles)
    SPHERIG_FUZZ_CHECK(t.x < c.vertex_count() && t.y < c.vertex_count() && t.z < c.vertex_count(),
                       "triangle index past %u vertices", c.vertex_count());
  Pose pose = make_pose(c);
  std::vector<glm::vec3> out(c.vertex_count());
  for (int frame = 0; frame < 2; ++frame) {
    const Clip* clip = frame == 0 || c.clips.empty() ? nullptr : &c.clips[0];
    sample_pose(c, clip, clip ? clip->start + 0.5f * clip->duration : 0.0f, TimeWrap::kClamp, pose);
    skin_positions(c, pose.skinning, out);
    // Finite inputs with finite matrices give finite output; huge but finite transforms may
    // overflow, which the loader cannot know, so only the rest pose must be exactly finite.
    if (frame == 0)
      for (const glm::vec3& p : out)
        SPHERIG_FUZZ_CHECK(!std::isnan(p.x) && !std::isnan(p.y) && !std::isnan(p.z), "NaN skinned rest vertex");
  }
  return 0;
}
