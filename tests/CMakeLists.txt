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
    SOURCES
      lib/mesh_topology_test.cpp
      lib/region_axis_test.cpp
      lib/ray_caster_test.cpp
      lib/disk_traversal_test.cpp
      lib/mesh_query_test.cpp
      lib/metrics_test.cpp
      lib/surface_sampling_test.cpp
      lib/min_ball_test.cpp
      lib/sphere_fit_test.cpp
      lib/level_selection_test.cpp
      lib/body_fit_test.cpp
      lib/triangle_tests_test.cpp
      lib/exact_contact_test.cpp
    LIBS spherig_core)
  # Independent oracle for the exact triangle tests (Debian libcgal-dev, header-only).
  find_package(CGAL QUIET)
  if(CGAL_FOUND)
    spherig_test(triangle_tests_cgal_test
      SOURCES lib/triangle_tests_cgal_test.cpp
      LIBS spherig_core CGAL::CGAL)
  else()
    message(STATUS "CGAL not found: triangle_tests_cgal_test is not built")
  endif()
  spherig_test(skinning_tests
    SOURCES
      skinning/regions_test.cpp
    LIBS spherig_skinning spherig_core)
  include(reference/threejs.cmake)
endif()

if(SPHERIG_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
