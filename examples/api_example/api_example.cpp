// The API guide's example (docs/api.md quotes this file; a test keeps the two equal): load a
// character, fit spheres or load the rig `spherig fit` wrote, play a clip, refit, read contacts.
// Usage: api_example CHARACTER.glb [RIG.sphr]
#include <cstdio>

#include <spherig/character_rig.h>
#include <spherig/gltf_loader.h>
#include <spherig/pose_sampler.h>
#include <spherig/rig_instance.h>

int fail(const std::string& message) { return std::fprintf(stderr, "api_example: %s\n", message.c_str()), 1; }

int main(int argc, char** argv) {
  if (argc < 2) return fail("usage: api_example CHARACTER.glb [RIG.sphr]");
  auto character = spherig::load_character(argv[1]);  // glTF via tinygltf (spherig::skinning)
  if (!character) return fail(character.error().message);
  const spherig::Character& c = character.value();
  if (c.clips.empty()) return fail(c.source_path + ": no clips");
  // Spheres: fitted now (under a second), or the NAME.sphr that `spherig fit` wrote.
  auto rig = argc > 2 ? spherig::read_rig_file(argv[2]) : spherig::fit_sphere_rig(c);
  if (!rig) return fail(rig.error().message);
  auto instance = spherig::RigInstance::create(rig.value());  // one per character on screen
  if (!instance) return fail(instance.error().message);
  spherig::RigInstance& body = instance.value();

  spherig::Pose pose = spherig::make_pose(c);  // stands in for the engine's animation system
  const spherig::Clip& clip = c.clips.back();
  for (int frame = 0; frame <= clip.duration * 10.0f; ++frame) {  // the whole clip at 10 fps
    spherig::sample_pose(c, &clip, clip.start + frame / 10.0f, spherig::TimeWrap::kClamp, pose);
    // One skinning matrix per rig joint (world * inverse bind); no allocation from here on.
    if (spherig::Status s = body.update(pose.skinning); !s) return fail(s.message());
    for (const spherig::RegionPairContact& pair : body.summary())
      std::printf("%s t=%.3f: %s touches %s (%u sphere pairs, deepest %.4f)\n", clip.name.c_str(), frame / 10.0,
                  rig.value().region_names[pair.region_a].c_str(), rig.value().region_names[pair.region_b].c_str(),
                  pair.count, pair.max_depth);
    if (!body.contacts().empty()) {
      const spherig::Contact& first = body.contacts().front();  // spheres a < b, normal from a to b
      std::printf("  first contact: spheres %u-%u, depth %.4f at (%.3f %.3f %.3f)\n", first.a, first.b, first.depth,
                  first.point.x, first.point.y, first.point.z);
    }
  }
  return 0;
}
