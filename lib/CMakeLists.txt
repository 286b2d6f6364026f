# Geometry core: no animation. Third-party headers (OpenMesh, Embree, Ceres) stay in src/.
add_library(spherig_core
  src/mesh_query.cpp
  src/mesh_topology.cpp
  src/region_axis.cpp
  src/ray_caster.cpp
  src/disk_traversal.cpp
  src/metrics.cpp
  src/surface_sampling.cpp
  src/min_ball.cpp
  src/sphere_fit.cpp
  src/float_sphere.cpp
  src/level_selection.cpp
  src/gap_fill.cpp
  src/outside_shell.cpp
  src/union_descent.cpp
  src/sphere_trim.cpp
  src/body_fit.cpp
  src/collision_filter.cpp
  src/contact.cpp
  src/sphere_collider.cpp
  src/sphere_binding.cpp
  src/sphere_refit.cpp
  src/ceres_refine.cpp
  src/triangle_tests.cpp
  src/exact_contact.cpp
  src/image.cpp
  src/png_file.cpp
  src/renderer.cpp
)
target_include_directories(spherig_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(spherig_core
  PUBLIC glm::glm
  PRIVATE OpenMeshCore embree Ceres::ceres)
