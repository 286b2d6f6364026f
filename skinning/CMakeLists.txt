# Runtime half, no tinygltf: the rig file, skinning of the bound vertices, per-character update
# and the crowd update (oneTBB). What a game links (spherig::spherig, docs/api.md).
find_package(TBB REQUIRED)
add_library(spherig_runtime
  src/skinning.cpp
  src/sphere_rig.cpp
  src/rig_instance.cpp
  src/crowd.cpp
)
target_include_directories(spherig_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(spherig_runtime
  PUBLIC spherig_core glm::glm
  PRIVATE TBB::tbb)

# Animation half: glTF loading (tinygltf stays in src/), skeleton, clips, skinning, binding.
add_library(spherig_skinning
  src/regions.cpp
  src/gltf_loader.cpp
  src/pose_sampler.cpp
  src/transform.cpp
  src/character_fit.cpp
  src/pose_aware_fit.cpp
  src/character_refit.cpp
  src/character_rig.cpp
  src/sphere_file.cpp
  src/self_collision.cpp
  src/gltf_export.cpp
  src/makehuman_import.cpp
  src/bvh_reader.cpp
  src/character_gltf_writer.cpp
  src/clip_author.cpp
)
target_include_directories(spherig_skinning PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(spherig_skinning
  PUBLIC spherig_runtime spherig_core glm::glm
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
