# Tests mirror the modules: tests/lib/<module>_test.cpp <-> lib/, tests/skinning/ <-> skinning/.
find_package(GTest REQUIRED)
include(GoogleTest)

# spherig_test(NAME SOURCES... LIBS ...): one gtest executable, its cases registered with ctest.
function(spherig_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SPHERIG_DATA_DIR="${SPHERIG_DATA_DIR}"
    SPHERIG_SHARED_DATA_DIR="${SPHERIG_SHARED_DATA_DIR}"
    SPHERIG_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

if(SPHERIG_TESTS)
  spherig_test(lib_tests
    SOURCES lib/mesh_topology_test.cpp
            lib/min_ball_test.cpp
            lib/sphere_fit_test.cpp
            lib/level_selection_test.cpp
    LIBS spherig_core)
endif()

if(SPHERIG_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
