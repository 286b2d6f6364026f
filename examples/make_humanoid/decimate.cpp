// Edge collapse with error quadrics as a veto (Garland & Heckbert, "Surface simplification
// using quadric error metrics", SIGGRAPH 1997),
// through OpenMesh's decimater; its collapse test keeps the link condition, so the result
// stays 2-manifold.
#include "make_humanoid/decimate.h"

#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModEdgeLengthT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

namespace spherig::humanoid {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::Normal);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status);
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

constexpr double kMaxEdge = 0.05;              // metres: no collapse of longer edges
constexpr double kMaxQuadricError = 1e-6;      // squared metres (1 mm)
constexpr double kMaxNormalDeviation = 60.0;   // degrees

}  // namespace

TriangleMesh decimate(const TriangleMesh& mesh, size_t target_vertices) {
  OmMesh om;
  std::vector<OmMesh::VertexHandle> vh;
  vh.reserve(mesh.positions.size());
  for (const glm::vec3& p : mesh.positions) vh.push_back(om.add_vertex(OmMesh::Point(p.x, p.y, p.z)));
  for (const auto& t : mesh.triangles) om.add_face(vh[t.x], vh[t.y], vh[t.z]);
  om.update_face_normals();

  OpenMesh::Decimater::DecimaterT<OmMesh> decimater(om);
  OpenMesh::Decimater::ModEdgeLengthT<OmMesh>::Handle length;
  OpenMesh::Decimater::ModQuadricT<OmMesh>::Handle quadric;
  OpenMesh::Decimater::ModNormalFlippingT<OmMesh>::Handle flipping;
  decimater.add(length);
  decimater.add(quadric);
  decimater.add(flipping);
  // Shortest edge first keeps the triangles even; the quadric and normal checks veto
  // collapses that would move the surface or fold it.
  decimater.module(length).set_binary(false);
  decimater.module(length).set_edge_length(kMaxEdge);
  decimater.module(quadric).set_max_err(kMaxQuadricError, true);
  decimater.module(flipping).set_max_normal_deviation(kMaxNormalDeviation);
  decimater.initialize();
  decimater.decimate_to(target_vertices);
  om.garbage_collection();

  TriangleMesh out;
  out.positions.reserve(om.n_vertices());
  for (const auto v : om.vertices()) {
    const auto& p = om.point(v);
    out.positions.push_back(glm::vec3(float(p[0]), float(p[1]), float(p[2])));
  }
  for (const auto f : om.faces()) {
    auto it = om.cfv_iter(f);
    const uint32_t a = uint32_t(it->idx());
    ++it;
    const uint32_t b = uint32_t(it->idx());
    ++it;
    out.triangles.push_back({a, b, uint32_t(it->idx())});
  }
  return out;
}

}  // namespace spherig::humanoid
