// make_humanoid -o data/humanoid.glb: writes the project's default character and checks it.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "make_humanoid/gltf_writer.h"
#include "make_humanoid/humanoid.h"
#include "spherig/mesh_topology.h"

int main(int argc, char** argv) {
  CLI::App app{"make_humanoid: generate spherig's default character (deterministic)"};
  std::string output;
  app.add_option("-o,--output", output, "output .glb path")->required();
  CLI11_PARSE(app, argc, argv);

  const spherig::humanoid::Humanoid h = spherig::humanoid::make_humanoid();
  const spherig::MeshTopology topo = spherig::analyze_topology(h.mesh);
  if (!topo.two_manifold() || topo.components != 1) {
    std::fprintf(stderr, "make_humanoid: mesh is not one closed 2-manifold (%u components, %u boundary, %u non-manifold edges)\n",
                 topo.components, topo.boundary_edges, topo.non_manifold_edges);
    return 1;
  }
  if (const spherig::Status s = spherig::humanoid::write_glb_file(h, output); !s) {
    std::fprintf(stderr, "make_humanoid: %s\n", s.message().c_str());
    return 1;
  }
  std::printf("%s: %zu vertices, %zu triangles, %u joints, %zu clips\n", output.c_str(), h.mesh.positions.size(),
              h.mesh.triangles.size(), h.skeleton.size(), h.clips.size());
  for (const auto& c : h.clips) std::printf("  %s: %.2f s, %zu frames\n", c.name.c_str(), c.duration(), c.frames.size());
  return 0;
}
