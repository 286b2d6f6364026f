#include "make_humanoid/humanoid.h"

#include "make_humanoid/decimate.h"
#include "make_humanoid/iso_mesher.h"
#include "make_humanoid/surface_relax.h"

namespace spherig::humanoid {

Humanoid make_humanoid() {
  Humanoid h;
  h.skeleton = make_skeleton();
  const BodyShape shape(h.skeleton);
  // A fine grid resolves the thin hands; decimation then brings the count down, and a few
  // relaxation sweeps even out the triangles and put the vertices back on the skin.
  h.mesh = decimate(mesh_isosurface([&shape](const glm::dvec3& p) { return shape.value(p); }, shape.bounds_min(),
                                    shape.bounds_max(), kGridSpacing),
                    kVertexCount);
  relax_on_surface(h.mesh, shape, kRelaxIterations);
  h.normals.reserve(h.mesh.positions.size());
  for (const glm::vec3& p : h.mesh.positions) h.normals.push_back(glm::vec3(shape.normal(glm::dvec3(p))));
  h.weights = compute_skin_weights(h.mesh, shape);
  h.clips = make_clips(h.skeleton, shape);
  return h;
}

}  // namespace spherig::humanoid
