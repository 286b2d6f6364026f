// `spherig regions FILE`: the body regions found from the skeleton, their joints and triangles.
#include <memory>
#include <cstdio>
#include <string>
#include <vector>

#include "commands.h"
#include "spherig/character_fit.h"
#include "spherig/gltf_loader.h"

namespace spherig::cli {
namespace {

int run_regions(const std::string& file) {
  auto loaded = load_character(file);
  if (!loaded) {
    std::fprintf(stderr, "spherig regions: %s\n", loaded.error().message.c_str());
    return 1;
  }
  const Character& c = loaded.value();
  RegionMap map;
  std::vector<uint32_t> labels;
  character_regions(c, map, labels);
  std::vector<uint32_t> triangles(map.regions.size(), 0);
  for (uint32_t r : labels) ++triangles[r];
  std::printf("%s: %zu regions (%s)\n", file.c_str(), map.regions.size(),
              map.humanoid ? "humanoid rig recognised" : "not a recognised humanoid: bone chains where names are unknown");
  for (size_t r = 0; r < map.regions.size(); ++r) {
    const Region& region = map.regions[r];
    std::printf("  %2zu %-18s %6u triangles  parent %-16s joints:", r, region.name.c_str(), triangles[r],
                region.parent < 0 ? "-" : map.regions[region.parent].name.c_str());
    for (size_t j = 0; j < c.skeleton.nodes.size(); ++j)
      if (map.joint_region[j] == r) std::printf(" %s", c.skeleton.nodes[j].name.c_str());
    std::printf("\n");
  }
  return 0;
}

}  // namespace

void add_regions_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("regions", "Print the body regions found from the skeleton");
  auto file = std::make_shared<std::string>();  // owned by the callback below
  cmd->add_option("file", *file, "glTF 2.0 file (.gltf or .glb)")->required();
  cmd->callback([file, &exit_code] { exit_code = run_regions(*file); });
}

}  // namespace spherig::cli
