// Loads a rig that `spherig fit` wrote and runs a few frames from engine-made matrices (the bind
// pose, then every joint moved up by one unit): the spheres must follow exactly, the contacts
// stay the same. Exits 0 on success.
#include <cmath>
#include <cstdio>
#include <vector>

#include <spherig/crowd.h>
#include <spherig/rig_instance.h>
#include <spherig/sphere_rig.h>

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: consumer_runtime RIG.sphr\n"), 2;
  auto rig = spherig::read_rig_file(argv[1]);
  if (!rig) return std::fprintf(stderr, "%s\n", rig.error().message.c_str()), 1;
  std::vector<spherig::RigInstance> crowd;
  for (int i = 0; i < 4; ++i) {
    auto instance = spherig::RigInstance::create(rig.value());
    if (!instance) return std::fprintf(stderr, "%s\n", instance.error().message.c_str()), 1;
    crowd.push_back(std::move(instance).value());
  }
  spherig::CrowdUpdater pool(2);
  if (spherig::Status s = pool.update(crowd); !s) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  const std::vector<spherig::Sphere> rest(crowd[0].spheres().begin(), crowd[0].spheres().end());
  const size_t contacts = crowd[0].contacts().size();
  // Every joint of character 1 moved up by one unit: its spheres move up by one (to rounding).
  for (glm::mat4& m : crowd[1].joint_matrices()) m[3][1] += 1.0f;
  if (spherig::Status s = pool.update(crowd); !s) return std::fprintf(stderr, "%s\n", s.message().c_str()), 1;
  for (size_t k = 0; k < rest.size(); ++k) {
    const glm::vec3 d = crowd[1].spheres()[k].center - rest[k].center;
    if (std::abs(d.x) > 1e-4f || std::abs(d.y - 1.0f) > 1e-4f || std::abs(d.z) > 1e-4f)
      return std::fprintf(stderr, "sphere %zu did not follow the joints\n", k), 1;
  }
  if (crowd[1].contacts().size() != contacts || crowd[0].contacts().size() != contacts)
    return std::fprintf(stderr, "contacts changed under a rigid move\n"), 1;
  std::printf("consumer_runtime: %u spheres, %u joints, %zu contacts at the bind pose\n", rig.value().sphere_count(),
              rig.value().joint_count(), contacts);
  return 0;
}
