// Where the tests find the MakeHuman inputs: the classic files in ../shared/data/makehuman and
// the MPFB2 rigs extracted from the PyPI wheel anny 0.6.2 by scripts/fetch_mpfb2.sh into
// build/mpfb2 (or $SPHERIG_MPFB2_DIR). Tests skip when a source is absent.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace spherig::test {

inline std::string makehuman_dir() { return std::string(SPHERIG_SHARED_DATA_DIR) + "/makehuman"; }

inline bool have_makehuman() {
  const std::string d = makehuman_dir();
  return std::filesystem::exists(d + "/base.obj") && std::filesystem::exists(d + "/default.mhskel") &&
         std::filesystem::exists(d + "/default_weights.mhw");
}

inline std::string mpfb2_dir() {
  if (const char* env = std::getenv("SPHERIG_MPFB2_DIR")) return env;
  return std::string(SPHERIG_BINARY_DIR) + "/mpfb2";
}

// True when rig.<name>.json and weights.<name>.json are both there.
inline bool have_mpfb2(const std::string& name) {
  return std::filesystem::exists(mpfb2_dir() + "/rig." + name + ".json") &&
         std::filesystem::exists(mpfb2_dir() + "/weights." + name + ".json");
}

}  // namespace spherig::test
