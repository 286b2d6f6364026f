# The spherig command line: one file per subcommand, registered in main.cpp.
add_executable(spherig
  spherig/main.cpp
  spherig/cmd_info.cpp
  spherig/cmd_pose.cpp
  spherig/cmd_fit.cpp
  spherig/cmd_regions.cpp
  spherig/fit_options.cpp
  spherig/cli_util.cpp
)
target_link_libraries(spherig PRIVATE spherig_skinning spherig_core CLI11::CLI11 nlohmann_json::nlohmann_json)
