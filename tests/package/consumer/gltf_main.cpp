// Loads a glTF character through the installed spherig::skinning. Exits 0 on success.
#include <cstdio>

#include <spherig/gltf_loader.h>

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: consumer_gltf CHARACTER.glb\n"), 2;
  auto character = spherig::load_character(argv[1]);
  if (!character) return std::fprintf(stderr, "%s\n", character.error().message.c_str()), 1;
  std::printf("consumer_gltf: %u vertices, %zu joints, %zu clips\n", character.value().vertex_count(),
              character.value().slots.size(), character.value().clips.size());
  return 0;
}
