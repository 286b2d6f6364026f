# Animation half: glTF loading (tinygltf stays in src/), skeleton, clips, skinning, binding.
add_library(spherig_skinning
  src/regions.cpp
  src/gltf_loader.cpp
  src/pose_sampler.cpp
  src/skinning.cpp
  src/transform.cpp
  src/character_fit.cpp
  src/character_refit.cpp
  src/sphere_file.cpp
  src/self_collision.cpp
  src/gltf_export.cpp
  src/makehuman_import.cpp
  src/bvh_reader.cpp
  src/character_gltf_writer.cpp
  src/clip_author.cpp
)
target_include_directories(spherig_skinning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(spherig_skinning
  PUBLIC spherig_core glm::glm
  PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
