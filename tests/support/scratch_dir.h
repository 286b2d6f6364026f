// A scratch directory of the running test case, so that test processes run in parallel by
// ctest never write the same file.
#pragma once

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace spherig::test {

// build/test_scratch/<area>/<Suite>.<Test>, created.
inline std::filesystem::path scratch_dir(const std::string& area) {
  const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "global";
  const std::filesystem::path dir = std::filesystem::path(SPHERIG_BINARY_DIR) / "test_scratch" / area / name;
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace spherig::test
