// `spherig info FILE`: what a character file holds.
#include <cstdio>
#include <string>

#include "commands.h"

namespace spherig::cli {

void add_info_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("info", "Print meshes, skin, joints, clips and closedness of a glTF file");
  auto* file = new std::string;
  cmd->add_option("file", *file, "glTF 2.0 file (.gltf or .glb)")->required();
  cmd->callback([file, &exit_code] {
    std::fprintf(stderr, "spherig info: %s: not implemented yet\n", file->c_str());
    exit_code = 2;
  });
}

}  // namespace spherig::cli
