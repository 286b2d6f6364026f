# Tests mirror the modules: tests/lib/<module>_test.cpp <-> lib/, tests/skinning/ <-> skinning/.
find_package(GTest REQUIRED)
include(GoogleTest)

# Test code compiles at -O1 with line tables only: half the build time of -O2 -g, and the code
# under test (the libraries) keeps the build type's flags. Benchmarks keep them too.
set(SPHERIG_TEST_COMPILE_OPTIONS $<$<CONFIG:RelWithDebInfo>:-O1> $<$<CONFIG:RelWithDebInfo>:-g1>)

# spherig_test(NAME [ONE_PROCESS] SOURCES... LIBS ...): one gtest executable, its cases registered
# with ctest one by one, or as one test when ONE_PROCESS (cases share an expensive fixture).
function(spherig_test name)
  cmake_parse_arguments(ARG "ONE_PROCESS" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${SPHERIG_TEST_COMPILE_OPTIONS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SPHERIG_DATA_DIR="${SPHERIG_DATA_DIR}"
    SPHERIG_SHARED_DATA_DIR="${SPHERIG_SHARED_DATA_DIR}"
    SPHERIG_BINARY_DIR="${CMAKE_BINARY_DIR}")
  if(ARG_ONE_PROCESS)
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES TIMEOUT 900)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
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
      lib/union_descent_test.cpp
      lib/sphere_trim_test.cpp
      lib/collision_filter_test.cpp
      lib/sphere_collider_test.cpp
      lib/sphere_collider_alloc_test.cpp
      lib/sphere_binding_test.cpp
      lib/sphere_refit_test.cpp
      lib/ceres_refine_test.cpp
      lib/image_test.cpp
      lib/png_file_test.cpp
      lib/renderer_test.cpp
      support/allocation_counter.cpp
      lib/triangle_tests_test.cpp
      lib/exact_contact_test.cpp
    LIBS spherig_core)
  # An independent exact-geometry oracle for the triangle tests (CGAL, header-only and slow to
  # compile; the sanitizer pass skips it).
  option(SPHERIG_CGAL_ORACLE "Build the CGAL oracle test of the exact triangle tests" ON)
  if(SPHERIG_CGAL_ORACLE)
    find_package(CGAL QUIET)
  endif()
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
      skinning/character_test.cpp
      skinning/gltf_loader_test.cpp
      skinning/pose_sampler_test.cpp
      skinning/skinning_test.cpp
      skinning/character_refit_test.cpp
      skinning/sphere_file_test.cpp
      skinning/character_fit_test.cpp
      skinning/pose_aware_fit_test.cpp
      skinning/self_collision_test.cpp
      skinning/render_character_test.cpp
      skinning/gltf_export_test.cpp
      skinning/makehuman_import_test.cpp
      skinning/bvh_reader_test.cpp
      skinning/character_gltf_writer_test.cpp
      skinning/clip_author_test.cpp
      support/allocation_counter.cpp
    LIBS spherig_skinning spherig_core nlohmann_json::nlohmann_json TinyGLTF::TinyGLTF)
  # The tinygltf-free runtime (rig file, RigInstance, crowds) against the glTF path, on one fit.
  spherig_test(runtime_tests ONE_PROCESS
    SOURCES
      skinning/sphere_rig_test.cpp
      skinning/rig_instance_test.cpp
      skinning/crowd_test.cpp
      support/allocation_counter.cpp
    LIBS spherig_skinning spherig_runtime spherig_core)
  # Comparisons with other tools (three.js here; the glTF-Validator, the plots and the humanoid
  # generator below) check numbers and files, not memory safety: the plain pass runs them, the
  # sanitizer pass would only spend CI minutes on node, npm and python.
  if(NOT SPHERIG_SANITIZE)
    include(reference/threejs.cmake)
  endif()

  # Reliability (issue 8, docs/reliability.md): parameters at their limits, bit-identical output
  # across runs and thread counts, random-rotation stress (fewer frames under the sanitizers).
  spherig_test(reliability_tests
    SOURCES
      skinning/fit_limits_test.cpp
      skinning/determinism_test.cpp
      skinning/stress_test.cpp
    LIBS spherig_skinning spherig_core)
  if(SPHERIG_SANITIZE)
    target_compile_definitions(reliability_tests PRIVATE SPHERIG_STRESS_FRAMES=400)
  endif()
  # The fuzz targets' own checks replayed (no libFuzzer) over their seeds and every input a
  # fuzzer failed on (tests/fuzz/regressions/<target>/).
  foreach(target gltf_loader fit sphere_file)
    add_executable(fuzz_replay_${target} fuzz/${target}_fuzz.cpp fuzz/replay_main.cpp)
    target_compile_options(fuzz_replay_${target} PRIVATE ${SPHERIG_TEST_COMPILE_OPTIONS})
    target_include_directories(fuzz_replay_${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(fuzz_replay_${target} PRIVATE spherig_skinning spherig_core)
    add_test(NAME fuzz_replay_${target}
             COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target}
                     ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${target})
  endforeach()
endif()

if(SPHERIG_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# The CLI on real files: `spherig info` on every shared character and on broken files (which
# must fail with exit code 1), `spherig pose` on one. Registered only when the data exists.
if(SPHERIG_TESTS)
  if(EXISTS "${SPHERIG_SHARED_DATA_DIR}")
    foreach(file CesiumMan/CesiumMan.glb RiggedFigure/RiggedFigure.glb BrainStem/BrainStem.glb
                 Fox/Fox.glb SimpleSkin/SimpleSkin.gltf)
      get_filename_component(stem "${file}" NAME_WE)
      add_test(NAME cli_info_${stem} COMMAND spherig info "${SPHERIG_SHARED_DATA_DIR}/${file}")
    endforeach()
    add_test(NAME cli_pose_Fox_Walk
             COMMAND spherig pose "${SPHERIG_SHARED_DATA_DIR}/Fox/Fox.glb" --clip Walk --time 0.3
                     -o "${CMAKE_BINARY_DIR}/fox_walk_pose.json")
  else()
    message(STATUS "spherig: ${SPHERIG_SHARED_DATA_DIR} absent, CLI runs on shared data not registered")
  endif()
  add_test(NAME cli_info_missing_file COMMAND spherig info "${CMAKE_BINARY_DIR}/no_such_file.glb")
  set_tests_properties(cli_info_missing_file PROPERTIES WILL_FAIL TRUE)
  set(assimp_gltf2 /usr/share/assimp/models/glTF2)
  if(EXISTS "${assimp_gltf2}")
    foreach(file IndexOutOfRange/IndexOutOfRange.gltf MissingBin/BoxTextured.gltf
                 RecursiveNodes/RecursiveNodes.gltf BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb
                 IncorrectVertexArrays/Cube.gltf)
      get_filename_component(stem "${file}" NAME_WE)
      add_test(NAME cli_info_broken_${stem} COMMAND spherig info "${assimp_gltf2}/${file}")
      set_tests_properties(cli_info_broken_${stem} PROPERTIES WILL_FAIL TRUE)
    endforeach()
  endif()
  # spherig fit writes spheres.json + spheres.sphb; spherig play loads them (or fits) and plays
  # every clip at 10 fps (short), in each refit mode; bad inputs must fail with exit code 1.
  set(play_out "${CMAKE_BINARY_DIR}/play")
  file(MAKE_DIRECTORY "${play_out}")
  add_test(NAME cli_fit_humanoid
           COMMAND spherig fit "${SPHERIG_DATA_DIR}/humanoid.glb" --no-metrics -o "${play_out}/humanoid_spheres.json")
  set_tests_properties(cli_fit_humanoid PROPERTIES FIXTURES_SETUP humanoid_spheres)
  add_test(NAME cli_play_humanoid_closed
           COMMAND spherig play "${SPHERIG_DATA_DIR}/humanoid.glb" --fps 10 --volume-every 10
                   --spheres "${play_out}/humanoid_spheres.json" -o "${play_out}/humanoid_closed.csv"
                   --dump-spheres "${play_out}/humanoid_closed.jsonl")
  set_tests_properties(cli_play_humanoid_closed PROPERTIES FIXTURES_REQUIRED humanoid_spheres)
  foreach(mode ceres rigid)
    add_test(NAME cli_play_humanoid_${mode}
             COMMAND spherig play "${SPHERIG_DATA_DIR}/humanoid.glb" --fps 10 --volume-every 0 --refit ${mode}
                     --clip walk -o "${play_out}/humanoid_${mode}.csv")
  endforeach()
  # --blame names the spheres behind each clip's worst-Hausdorff frame.
  add_test(NAME cli_play_humanoid_blame
           COMMAND spherig play "${SPHERIG_DATA_DIR}/humanoid.glb" --fps 5 --volume-every 0 --clip walk --blame 3
                   --spheres "${play_out}/humanoid_spheres.json" -o "${play_out}/humanoid_blame.csv")
  set_tests_properties(cli_play_humanoid_blame PROPERTIES FIXTURES_REQUIRED humanoid_spheres
                       PASS_REGULAR_EXPRESSION "sphere [0-9]+ \\([a-z_]+ (m1|m2|affine|gap)\\): own overhang [0-9.]+, radius")
  add_test(NAME cli_play_bad_spheres_file
           COMMAND spherig play "${SPHERIG_DATA_DIR}/humanoid.glb" --spheres "${play_out}/no_such_spheres.json"
                   -o "${play_out}/never.csv")
  add_test(NAME cli_play_bad_clip
           COMMAND spherig play "${SPHERIG_DATA_DIR}/humanoid.glb" --clip no_such_clip -o "${play_out}/never.csv")
  add_test(NAME cli_play_bad_fps COMMAND spherig play "${SPHERIG_DATA_DIR}/humanoid.glb" --fps 0 -o "${play_out}/never.csv")
  set_tests_properties(cli_play_bad_spheres_file cli_play_bad_clip cli_play_bad_fps PROPERTIES WILL_FAIL TRUE)
  if(EXISTS "${SPHERIG_SHARED_DATA_DIR}")
    add_test(NAME cli_play_CesiumMan
             COMMAND spherig play "${SPHERIG_SHARED_DATA_DIR}/CesiumMan/CesiumMan.glb" --fps 10 --volume-every 0
                     -o "${play_out}/cesium_closed.csv")
    # A sphere file of another character must be refused.
    add_test(NAME cli_play_foreign_spheres
             COMMAND spherig play "${SPHERIG_SHARED_DATA_DIR}/CesiumMan/CesiumMan.glb"
                     --spheres "${play_out}/humanoid_spheres.json" -o "${play_out}/never.csv")
    set_tests_properties(cli_play_foreign_spheres PROPERTIES WILL_FAIL TRUE FIXTURES_REQUIRED humanoid_spheres)
  endif()

  # spherig regions / fit on the default character: the JSON follows docs/spheres.schema.json,
  # the budget holds; absurd parameters and bad files give one clear error line.
  find_package(Python3 COMPONENTS Interpreter)
  add_test(NAME cli_regions_humanoid COMMAND spherig regions ${SPHERIG_DATA_DIR}/humanoid.glb)
  add_test(NAME cli_fit_humanoid_budget
    COMMAND spherig fit ${SPHERIG_DATA_DIR}/humanoid.glb --max-spheres 64 -o ${CMAKE_BINARY_DIR}/fit_humanoid.json)
  set_tests_properties(cli_fit_humanoid_budget PROPERTIES FIXTURES_SETUP fit_humanoid)
  if(Python3_Interpreter_FOUND)
    add_test(NAME cli_fit_humanoid_json
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_spheres_json.py
              ${CMAKE_BINARY_DIR}/fit_humanoid.json --max-spheres 64)
    set_tests_properties(cli_fit_humanoid_json PROPERTIES FIXTURES_REQUIRED fit_humanoid)
    set(expect_error ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/support/expect_error.py)
    set(fit $<TARGET_FILE:spherig> fit ${SPHERIG_DATA_DIR}/humanoid.glb -o ${CMAKE_BINARY_DIR}/never.json)
    add_test(NAME cli_fit_refuses_two_rays COMMAND ${expect_error} --rays -- ${fit} --rays 2)
    add_test(NAME cli_fit_refuses_pd_one COMMAND ${expect_error} --pd -- ${fit} --pd 1)
    add_test(NAME cli_fit_refuses_p_not_dividing COMMAND ${expect_error} 3,80 -- ${fit} --per-level 3)
    add_test(NAME cli_fit_refuses_negative_delta COMMAND ${expect_error} --delta -- ${fit} --delta -0.1)
    add_test(NAME cli_fit_refuses_budget_below_regions COMMAND ${expect_error} max-spheres,14 -- ${fit} --max-spheres 5)
    add_test(NAME cli_fit_refuses_unknown_region COMMAND ${expect_error} tail -- ${fit} --max-spheres tail=2)
    add_test(NAME cli_fit_missing_file
      COMMAND ${expect_error} no_such.glb -- $<TARGET_FILE:spherig> fit ${CMAKE_BINARY_DIR}/no_such.glb -o ${CMAKE_BINARY_DIR}/never.json)
    # Limits (issue 8): refused with one line naming the parameter, or fitted.
    add_test(NAME cli_fit_limit_tiny_delta COMMAND ${expect_error} delta,levels -- ${fit} --delta 1e-7)
    add_test(NAME cli_fit_limit_nan_delta COMMAND ${expect_error} --delta -- ${fit} --delta nan)
    add_test(NAME cli_fit_limit_inf_pd COMMAND ${expect_error} --pd -- ${fit} --pd inf)
    add_test(NAME cli_fit_limit_nan_overhang COMMAND ${expect_error} --max-overhang -- ${fit} --max-overhang nan)
    add_test(NAME cli_fit_limit_too_many_rays COMMAND ${expect_error} --rays -- ${fit} --rays 70000)
    add_test(NAME cli_fit_limit_three_rays
      COMMAND spherig fit ${SPHERIG_DATA_DIR}/humanoid.glb --rays 3 --per-level 1 --no-metrics
              -o ${CMAKE_BINARY_DIR}/limit_three_rays.json)
    add_test(NAME cli_fit_limit_budget_of_regions
      COMMAND spherig fit ${SPHERIG_DATA_DIR}/humanoid.glb --max-spheres 14 --no-metrics
              -o ${CMAKE_BINARY_DIR}/limit_budget.json)
    set_tests_properties(cli_fit_limit_budget_of_regions PROPERTIES FIXTURES_SETUP limit_budget)
    add_test(NAME cli_fit_limit_budget_of_regions_json
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_spheres_json.py
              ${CMAKE_BINARY_DIR}/limit_budget.json --max-spheres 14)
    set_tests_properties(cli_fit_limit_budget_of_regions_json PROPERTIES FIXTURES_REQUIRED limit_budget)
    # The same fit twice gives the same files, byte for byte.
    file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/deterministic_1 ${CMAKE_BINARY_DIR}/deterministic_2)
    foreach(run 1 2)
      add_test(NAME cli_fit_deterministic_run${run}
        COMMAND spherig fit ${SPHERIG_DATA_DIR}/humanoid.glb --no-metrics -o ${CMAKE_BINARY_DIR}/deterministic_${run}/spheres.json)
      set_tests_properties(cli_fit_deterministic_run${run} PROPERTIES FIXTURES_SETUP deterministic_${run})
    endforeach()
    foreach(ext json sphb)
      add_test(NAME cli_fit_deterministic_${ext}
        COMMAND ${CMAKE_COMMAND} -E compare_files ${CMAKE_BINARY_DIR}/deterministic_1/spheres.${ext}
                ${CMAKE_BINARY_DIR}/deterministic_2/spheres.${ext})
      set_tests_properties(cli_fit_deterministic_${ext} PROPERTIES FIXTURES_REQUIRED "deterministic_1;deterministic_2")
    endforeach()
    add_test(NAME cli_info_missing_file_one_line
      COMMAND ${expect_error} no_such.glb -- $<TARGET_FILE:spherig> info ${CMAKE_BINARY_DIR}/no_such.glb)
  endif()
  # spherig bench self-collision, short form (10 fps) on the default character; bad inputs give
  # exit code 1 and one clear error line.
  add_test(NAME cli_bench_self_collision_humanoid
           COMMAND spherig bench self-collision "${SPHERIG_DATA_DIR}/humanoid.glb" --fps 10 --repeat 10
                   --csv "${play_out}/humanoid_self_collision.csv")
  add_test(NAME cli_bench_self_collision_json
           COMMAND spherig bench self-collision "${SPHERIG_DATA_DIR}/humanoid.glb" --fps 5 --repeat 1 --clip clap --json)
  set_tests_properties(cli_bench_self_collision_json PROPERTIES PASS_REGULAR_EXPRESSION "\"speed_ratio\"")
  add_test(NAME cli_bench_self_collision_bad_clip
           COMMAND spherig bench self-collision "${SPHERIG_DATA_DIR}/humanoid.glb" --clip no_such_clip)
  set_tests_properties(cli_bench_self_collision_bad_clip PROPERTIES WILL_FAIL TRUE)
  if(Python3_Interpreter_FOUND)
    add_test(NAME cli_bench_self_collision_bad_pair_one_line
             COMMAND ${expect_error} tail -- $<TARGET_FILE:spherig> bench self-collision
                     ${SPHERIG_DATA_DIR}/humanoid.glb --fps 5 --exclude left_hand:tail)
    add_test(NAME cli_bench_self_collision_missing_file_one_line
             COMMAND ${expect_error} no_such.glb -- $<TARGET_FILE:spherig> bench self-collision
                     ${CMAKE_BINARY_DIR}/no_such.glb)
  endif()
  # spherig render on the default character: each picture is decoded and checked for its size
  # and content (png_check), the same command twice gives the same bytes, bad options fail
  # with one line naming the option. Sphere pixels vs projections: png_check --cameras on each
  # picture the command writes, skinning/render_character_test on the renderer itself.
  add_executable(png_check examples/png_check.cpp)
  target_compile_options(png_check PRIVATE ${SPHERIG_TEST_COMPILE_OPTIONS})
  target_link_libraries(png_check PRIVATE nlohmann_json::nlohmann_json)
  set(render_out "${CMAKE_BINARY_DIR}/render")
  file(MAKE_DIRECTORY "${render_out}")
  set(humanoid "${SPHERIG_DATA_DIR}/humanoid.glb")
  set(render_cases
      "rest|--view,front"
      "rest_again|--view,front"
      "spheres_file|--spheres,${play_out}/humanoid_spheres.json,--translucent,--spp,2"
      "clip|--clip,hands_on_hips,--time,1.5,--view,side"
      "sheet|--clip,walk,--sheet,4"
      "turntable|--turntable,3,--translucent")
  foreach(entry ${render_cases})
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 name)
    list(GET parts 1 args)
    string(REPLACE "," ";" args "${args}")
    add_test(NAME cli_render_${name} COMMAND spherig render "${humanoid}" ${args} --size 128 -o "${render_out}/${name}.png"
                                             --cameras "${render_out}/${name}.json")
    set_tests_properties(cli_render_${name} PROPERTIES FIXTURES_SETUP render_${name})
  endforeach()
  set_tests_properties(cli_render_spheres_file PROPERTIES FIXTURES_REQUIRED humanoid_spheres)
  # Grids: 4 frames in 2 columns, 3 in 2 (128-pixel tiles, 4-pixel gaps).
  foreach(check "rest|128|128" "spheres_file|128|128" "clip|128|128" "sheet|268|268" "turntable|268|268")
    string(REPLACE "|" ";" parts "${check}")
    list(GET parts 0 name)
    list(GET parts 1 w)
    list(GET parts 2 h)
    add_test(NAME cli_render_${name}_png COMMAND png_check "${render_out}/${name}.png" ${w} ${h}
                                                   --cameras "${render_out}/${name}.json")
    set_tests_properties(cli_render_${name}_png PROPERTIES FIXTURES_REQUIRED render_${name})
  endforeach()
  # The sphere check is not vacuous: the front rest picture against the cameras of the side
  # view at a clip time must fail.
  add_test(NAME cli_render_wrong_cameras_fail
           COMMAND png_check "${render_out}/rest.png" 128 128 --cameras "${render_out}/clip.json")
  set_tests_properties(cli_render_wrong_cameras_fail PROPERTIES WILL_FAIL TRUE FIXTURES_REQUIRED "render_rest;render_clip")
  add_test(NAME cli_render_deterministic
           COMMAND ${CMAKE_COMMAND} -E compare_files "${render_out}/rest.png" "${render_out}/rest_again.png")
  set_tests_properties(cli_render_deterministic PROPERTIES FIXTURES_REQUIRED "render_rest;render_rest_again")
  foreach(bad "size|--size,0|--size 0: must be in 16..8192"
              "view|--view,top|--view top: expected front, side or threequarter"
              "sheet_without_clip|--sheet,4|--sheet needs --clip"
              "clip|--clip,no_such_clip|no clip named or numbered \"no_such_clip\"")
    string(REPLACE "|" ";" parts "${bad}")
    list(GET parts 0 name)
    list(GET parts 1 args)
    list(GET parts 2 message)
    string(REPLACE "," ";" args "${args}")
    add_test(NAME cli_render_bad_${name} COMMAND spherig render "${humanoid}" ${args} -o "${render_out}/never.png")
    set_tests_properties(cli_render_bad_${name} PROPERTIES PASS_REGULAR_EXPRESSION "^spherig render: [^\n]*${message}[^\n]*\n$")
  endforeach()

  if(NOT SPHERIG_SANITIZE)
    include(reference/gltf_validator.cmake)
  endif()
  include(reference/makehuman_cli.cmake)

  # spherig play --export into a directory that does not exist: one error line naming the file.
  if(Python3_Interpreter_FOUND)
    add_test(NAME cli_play_export_bad_path_one_line
             COMMAND ${expect_error} no_such_dir -- $<TARGET_FILE:spherig> play ${SPHERIG_DATA_DIR}/humanoid.glb
                     --clip walk --fps 2 --volume-every 0 -o ${CMAKE_BINARY_DIR}/never.csv
                     --export ${CMAKE_BINARY_DIR}/no_such_dir/out.glb)
  endif()

  # The exported file played in three.js (GLTFLoader + AnimationMixer, as a viewer does): every
  # sphere node at every played frame where spherig put the sphere (scripts/threejs_spheres.mjs).
  if(DEFINED spherig_threejs_dir)
    add_test(NAME threejs_plays_export_humanoid
             COMMAND "${SPHERIG_NODE}" "${PROJECT_SOURCE_DIR}/scripts/threejs_spheres.mjs" "${export_out}/play_humanoid.glb"
                     --dump "${export_out}/play_humanoid.jsonl" --node-modules "${spherig_threejs_dir}/node_modules")
    set_tests_properties(threejs_plays_export_humanoid PROPERTIES FIXTURES_REQUIRED "threejs;export_play_humanoid")
  endif()

  # scripts/plot.py on small CSVs cut from real outputs: every figure is a PNG / SVG of the
  # expected size. Debian's python3-matplotlib lives under /usr/bin/python3; skipped without it.
  find_program(SPHERIG_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(SPHERIG_SYSTEM_PYTHON AND NOT SPHERIG_SANITIZE)
    add_test(NAME plot_script
             COMMAND "${SPHERIG_SYSTEM_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/examples/plot_test.py"
                     "${PROJECT_SOURCE_DIR}/scripts/plot.py" "${CMAKE_CURRENT_SOURCE_DIR}/examples/plot_inputs"
                     "${CMAKE_BINARY_DIR}/plot")
    set_tests_properties(plot_script PROPERTIES SKIP_RETURN_CODE 77)
  endif()

  # The README's first command (scripts/demo.sh, set-up skipped: the binaries are this build's)
  # into build/demo, then what it wrote: the animated glTF validates (glTF-Validator: zero
  # errors), every picture has its size and its sphere pixels where its cameras project the
  # spheres, and report.md links only files that exist. Not under the sanitizers (the same
  # commands run there one by one above; the whole job would only cost time).
  find_program(SPHERIG_BASH bash)
  if(SPHERIG_BASH AND NOT SPHERIG_SANITIZE)
    set(demo_out "${CMAKE_BINARY_DIR}/demo")
    add_test(NAME demo_main_job COMMAND "${SPHERIG_BASH}" "${PROJECT_SOURCE_DIR}/scripts/demo.sh")
    set_tests_properties(demo_main_job PROPERTIES FIXTURES_SETUP demo TIMEOUT 900
      ENVIRONMENT "SPHERIG_DEMO_SETUP=0;SPHERIG_OUT=${demo_out};SPHERIG_BUILD_DIR=${CMAKE_BINARY_DIR};CI=true")
    # Sizes: 512² views; a 6-frame sheet in 3 columns and an 8-frame turntable in 3 (256² tiles,
    # 4-pixel gaps).
    foreach(check "front|512|512" "side|512|512" "threequarter|512|512" "sheet|784|524" "turntable|784|784")
      string(REPLACE "|" ";" parts "${check}")
      list(GET parts 0 name)
      list(GET parts 1 w)
      list(GET parts 2 h)
      add_test(NAME demo_render_${name}
               COMMAND png_check "${demo_out}/render_${name}.png" ${w} ${h} --cameras "${demo_out}/cameras/render_${name}.json")
      set_tests_properties(demo_render_${name} PROPERTIES FIXTURES_REQUIRED demo)
    endforeach()
    if(SPHERIG_SYSTEM_PYTHON)
      add_test(NAME demo_report_links
               COMMAND "${SPHERIG_SYSTEM_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/examples/report_links_test.py"
                       "${demo_out}/report.md")
      set_tests_properties(demo_report_links PROPERTIES FIXTURES_REQUIRED demo)
      add_test(NAME demo_experiment_fi_csv
               COMMAND "${SPHERIG_SYSTEM_PYTHON}" "${CMAKE_CURRENT_SOURCE_DIR}/examples/fi_csv_test.py" "${demo_out}/fi.csv")
      set_tests_properties(demo_experiment_fi_csv PROPERTIES FIXTURES_REQUIRED demo)
    endif()
    if(DEFINED spherig_validator_dir)
      add_test(NAME gltf_validator_demo
               COMMAND "${SPHERIG_NODE}" "${spherig_validator_dir}/validate.mjs" "${demo_out}/humanoid_spheres.glb")
      set_tests_properties(gltf_validator_demo PROPERTIES FIXTURES_REQUIRED "gltf_validator;demo")
    endif()
  endif()

  # The default character and its generator (examples/make_humanoid); plain pass only (above).
  # One process: every case reads the same generated character, made once (several seconds).
  if(NOT SPHERIG_SANITIZE)
    spherig_test(humanoid_tests ONE_PROCESS
      SOURCES
        examples/make_humanoid_test.cpp
      LIBS humanoid_generator spherig_core TinyGLTF::TinyGLTF)
    # The committed file is the plain RelWithDebInfo build's output: compare bytes there only.
    if(CMAKE_BUILD_TYPE STREQUAL "RelWithDebInfo")
      target_compile_definitions(humanoid_tests PRIVATE SPHERIG_HUMANOID_REFERENCE_BUILD)
    endif()
    add_test(NAME make_humanoid_runs
      COMMAND make_humanoid -o ${CMAKE_CURRENT_BINARY_DIR}/humanoid_generated.glb)
  endif()
endif()

# The public API (docs/api.md): the guide's example runs on the default character, fitting now
# and from the rig `spherig fit` wrote; the guide quotes the example verbatim; an outside project
# builds and runs against the installed package.
if(SPHERIG_TESTS)
  set(humanoid_rig "${CMAKE_BINARY_DIR}/play/humanoid_spheres.sphr")
  add_test(NAME api_example_fit COMMAND api_example "${SPHERIG_DATA_DIR}/humanoid.glb")
  add_test(NAME api_example_rig COMMAND api_example "${SPHERIG_DATA_DIR}/humanoid.glb" "${humanoid_rig}")
  add_test(NAME api_example_bad_rig COMMAND api_example "${SPHERIG_DATA_DIR}/humanoid.glb" "${SPHERIG_DATA_DIR}/humanoid.glb")
  set_tests_properties(api_example_bad_rig PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(api_example_rig PROPERTIES FIXTURES_REQUIRED humanoid_spheres)
  add_test(NAME api_doc_quotes_example
           COMMAND ${CMAKE_COMMAND} -DDOC=${PROJECT_SOURCE_DIR}/docs/api.md -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_doc_example.cmake)
  add_test(NAME package_consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${CMAKE_BINARY_DIR}/package/prefix
                   -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/package/consumer
                   -DCONSUMER_BUILD=${CMAKE_BINARY_DIR}/package/consumer -DCXX=${CMAKE_CXX_COMPILER}
                   "-DGENERATOR=${CMAKE_GENERATOR}" -DBUILD_TYPE=${CMAKE_BUILD_TYPE} "-DSANITIZE=${SPHERIG_SANITIZE}"
                   "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}" -DRIG=${humanoid_rig}
                   -DGLB=${SPHERIG_DATA_DIR}/humanoid.glb
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_consumer.cmake)
  set_tests_properties(package_consumer PROPERTIES FIXTURES_REQUIRED humanoid_spheres TIMEOUT 600)
endif()
