# The spherig command line: one file per subcommand, registered in main.cpp.
add_executable(spherig
  spherig/main.cpp
  spherig/cmd_info.cpp
  spherig/cmd_pose.cpp
  spherig/cmd_fit.cpp
  spherig/cmd_regions.cpp
  spherig/cmd_play.cpp
  spherig/cmd_experiment.cpp
  spherig/cmd_bench.cpp
  spherig/cmd_render.cpp
  spherig/cmd_export.cpp
  spherig/cmd_import_makehuman.cpp
  spherig/cmd_author_clips.cpp
  spherig/sphere_setup.cpp
  spherig/export_recorder.cpp
  spherig/fit_options.cpp
  spherig/cli_util.cpp
)
target_link_libraries(spherig PRIVATE spherig_skinning spherig_core CLI11::CLI11 nlohmann_json::nlohmann_json)

# make_humanoid: the deterministic generator of data/humanoid.glb (library for the tests).
add_library(humanoid_generator
  make_humanoid/body_shape.cpp
  make_humanoid/clips.cpp
  make_humanoid/decimate.cpp
  make_humanoid/gltf_writer.cpp
  make_humanoid/humanoid.cpp
  make_humanoid/iso_mesher.cpp
  make_humanoid/pose.cpp
  make_humanoid/skeleton.cpp
  make_humanoid/skin_weights.cpp
  make_humanoid/surface_relax.cpp
  make_humanoid/two_bone_ik.cpp
)
target_include_directories(humanoid_generator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(humanoid_generator PUBLIC spherig_core glm::glm PRIVATE TinyGLTF::TinyGLTF OpenMeshCore OpenMeshTools)
add_executable(make_humanoid make_humanoid/main.cpp)
target_link_libraries(make_humanoid PRIVATE humanoid_generator spherig_core CLI11::CLI11)

# The API guide's example (docs/api.md), built against the targets an outside project links.
add_executable(api_example api_example/api_example.cpp)
target_link_libraries(api_example PRIVATE spherig::spherig spherig::skinning)
