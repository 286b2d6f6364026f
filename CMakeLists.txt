# spherig: sphere sets glued to skinned characters, refitted per frame, queried for self-collision.
cmake_minimum_required(VERSION 3.22)
project(spherig VERSION 0.1.0 LANGUAGES CXX)

# Unit and integration tests (GoogleTest, ctest).
option(SPHERIG_TESTS "Build the tests" ON)
# Google Benchmark programs under tests/benchmarks (print figures and side-by-side ratios).
option(SPHERIG_BENCHMARKS "Build the benchmarks" OFF)
# Treat warnings as errors.
option(SPHERIG_WERROR "Warnings are errors" OFF)
# Sanitizers, e.g. "address,undefined".
set(SPHERIG_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list (e.g. address,undefined)")
# libFuzzer targets in tests/fuzz (clang only; a build dir of its own, see scripts/fuzz.sh).
option(SPHERIG_FUZZ "Build the libFuzzer targets (clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

add_compile_options(-Wall -Wextra -Wshadow)
if(SPHERIG_WERROR)
  add_compile_options(-Werror)
endif()
if(SPHERIG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPHERIG_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14)")
  endif()
  # Coverage feedback on every library (the fuzz executables add -fsanitize=fuzzer), always with
  # ASan + UBSan; the same build can then also run the whole test suite under the sanitizers.
  add_compile_options(-fsanitize=fuzzer-no-link)
  if(NOT SPHERIG_SANITIZE)
    set(SPHERIG_SANITIZE "address,undefined")
  endif()
endif()
if(SPHERIG_SANITIZE)
  add_compile_options(-fsanitize=${SPHERIG_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${SPHERIG_SANITIZE})
  # gcc 12 reports false maybe-uninitialized warnings inside OpenMesh/Eigen under sanitizers.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  # -O1 with line tables: ASan's advice, and a third of the compile time of -O2 -g under gcc 12.
  add_compile_options(-O1 -g1)
endif()

find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Where the project's own characters and the shared third-party characters live.
set(SPHERIG_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
# A cache variable so that a checkout elsewhere (e.g. a git worktree) can point at the data.
get_filename_component(_spherig_shared "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(SPHERIG_SHARED_DATA_DIR "${_spherig_shared}" CACHE PATH "Shared third-party characters")

add_subdirectory(lib)
add_subdirectory(skinning)
include(cmake/spherig_package.cmake)
add_subdirectory(examples)

if(SPHERIG_TESTS OR SPHERIG_BENCHMARKS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SPHERIG_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
