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
    LIBS spherig_core)
endif()

if(SPHERIG_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(SPHERIG_TESTS)
  # The default character and its generator (examples/make_humanoid).
  spherig_test(humanoid_tests
    SOURCES examples/make_humanoid_test.cpp examples/triangle_geometry.cpp examples/triangle_geometry_test.cpp
    LIBS humanoid_generator spherig_core TinyGLTF::TinyGLTF)
  add_test(NAME make_humanoid_runs
    COMMAND make_humanoid -o ${CMAKE_CURRENT_BINARY_DIR}/humanoid_generated.glb)
endif()
