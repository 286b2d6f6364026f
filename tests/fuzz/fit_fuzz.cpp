// libFuzzer target: the body fit on arbitrary small meshes. The bytes decode (fit_input.h) into
// up to 32 vertices, 48 triangles, 3 regions and small fit parameters; fit_body must give a
// clear error or valid spheres (finite, radius >= 0), and when those bind, the closed-form
// refit at the bind pose keeps every defining point inside its sphere (within its slack).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "fuzz/fit_input.h"
#include "fuzz/fuzz_check.h"
#include "spherig/body_fit.h"
#include "spherig/sphere_binding.h"
#include "spherig/sphere_refit.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace spherig;
  const fuzz::FitInput in = fuzz::decode_fit_input(std::span(data, size));
  auto fit = fit_body(in.mesh, in.labels, in.specs, in.options);
  if (!fit.ok()) {
    SPHERIG_FUZZ_CHECK(!fit.error().message.empty(), "empty error message");
    return 0;
  }
  const SphereSet& set = fit.value().set;
  for (const FittedSphere& s : set.spheres) {
    const Sphere& q = s.sphere;
    SPHERIG_FUZZ_CHECK(std::isfinite(q.center.x) && std::isfinite(q.center.y) && std::isfinite(q.center.z) &&
                           std::isfinite(q.radius) && q.radius >= 0.0f,
                       "invalid sphere (%g %g %g) r %g", q.center.x, q.center.y, q.center.z, q.radius);
    SPHERIG_FUZZ_CHECK(s.contact_count > 0 && s.first_contact + s.contact_count <= set.contacts.size(),
                       "contact range");
  }
  if (in.options.max_spheres > 0)
    SPHERIG_FUZZ_CHECK(set.spheres.size() <= in.options.max_spheres, "%zu spheres over the budget %u",
                       set.spheres.size(), in.options.max_spheres);
  auto binding = bind_spheres(in.mesh, set);
  if (!binding.ok()) return 0;
  const SphereBinding& b = binding.value();
  SPHERIG_FUZZ_CHECK(validate_binding(b).ok(), "bind_spheres made an invalid binding");
  std::vector<glm::vec3> skinned(b.vertices.size());
  for (size_t j = 0; j < b.vertices.size(); ++j) skinned[j] = in.mesh.positions[b.vertices[j]];
  RefitBuffers buffers(b);
  std::vector<Sphere> out(b.sphere_count());
  const Status refit = refit_spheres(b, skinned, buffers.state(), out);
  SPHERIG_FUZZ_CHECK(refit.ok(), "refit at the bind pose failed: %s", refit.message().c_str());
  for (uint32_t k = 0; k < b.sphere_count(); ++k) {
    SPHERIG_FUZZ_CHECK(std::isfinite(out[k].radius) && out[k].radius >= 0.0f, "refit radius %g", out[k].radius);
    for (uint32_t i = b.first_point(k); i < b.first_point(k) + b.point_count(k); ++i) {
      const float d = glm::length(buffers.points[i] - out[k].center);
      SPHERIG_FUZZ_CHECK(d <= out[k].radius + b.point_slack[i] + 1e-6f * (1.0f + out[k].radius),
                         "sphere %u point %u at %g, radius %g + slack %g", k, i, d, out[k].radius, b.point_slack[i]);
    }
  }
  return 0;
}
