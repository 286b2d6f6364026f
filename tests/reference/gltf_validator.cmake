# spherig export checked by the Khronos glTF-Validator (issue 7: zero errors). The validator
# (pinned in scripts/gltf_validator/package.json + package-lock.json) is installed into
# ${CMAKE_BINARY_DIR}/gltf_validator by the fixture test gltf_validator_install; nothing of it is
# committed. The export runs themselves (cli_export_*) are registered without node.
set(export_out "${CMAKE_BINARY_DIR}/export")
file(MAKE_DIRECTORY "${export_out}")
set(spherig_validated "")
set(spherig_exports "humanoid|${SPHERIG_DATA_DIR}/humanoid.glb|--fps,10")
if(EXISTS "${SPHERIG_SHARED_DATA_DIR}")
  list(APPEND spherig_exports "CesiumMan|${SPHERIG_SHARED_DATA_DIR}/CesiumMan/CesiumMan.glb|--fps,10"
                              "Fox|${SPHERIG_SHARED_DATA_DIR}/Fox/Fox.glb|--fps,5")
endif()
foreach(entry ${spherig_exports})
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 file)
  list(GET parts 2 args)
  string(REPLACE "," ";" args "${args}")
  add_test(NAME cli_export_${name} COMMAND spherig export "${file}" ${args} -o "${export_out}/${name}.glb")
  set_tests_properties(cli_export_${name} PROPERTIES FIXTURES_SETUP export_${name})
endforeach()
# spherig play --export: the same code path (export_recorder.h), so the same bytes as spherig
# export on the same spheres and frames; validated below like the others.
add_test(NAME cli_play_export_humanoid
         COMMAND spherig play "${SPHERIG_DATA_DIR}/humanoid.glb" --fps 10 --volume-every 0
                 --spheres "${CMAKE_BINARY_DIR}/play/humanoid_spheres.json" -o "${export_out}/play_humanoid.csv"
                 --export "${export_out}/play_humanoid.glb" --dump-spheres "${export_out}/play_humanoid.jsonl")
set_tests_properties(cli_play_export_humanoid PROPERTIES FIXTURES_REQUIRED humanoid_spheres FIXTURES_SETUP export_play_humanoid)
add_test(NAME cli_play_export_same_as_export
         COMMAND ${CMAKE_COMMAND} -E compare_files "${export_out}/play_humanoid.glb" "${export_out}/humanoid.glb")
set_tests_properties(cli_play_export_same_as_export PROPERTIES FIXTURES_REQUIRED "export_play_humanoid;export_humanoid")
list(APPEND spherig_validated play_humanoid)
add_test(NAME cli_export_bad_fps COMMAND spherig export "${SPHERIG_DATA_DIR}/humanoid.glb" --fps 0 -o "${export_out}/never.glb")
set_tests_properties(cli_export_bad_fps PROPERTIES PASS_REGULAR_EXPRESSION "^spherig export: --fps [^\n]*: must be in [^\n]*\n$")

find_program(SPHERIG_NODE node)
find_program(SPHERIG_NPM npm)
if(NOT SPHERIG_NODE OR NOT SPHERIG_NPM)
  message(STATUS "glTF-Validator check off: needs node and npm")
  return()
endif()
set(spherig_validator_dir "${CMAKE_BINARY_DIR}/gltf_validator")
foreach(f package.json package-lock.json validate.mjs)
  configure_file("${PROJECT_SOURCE_DIR}/scripts/gltf_validator/${f}" "${spherig_validator_dir}/${f}" COPYONLY)
endforeach()
add_test(NAME gltf_validator_install
  COMMAND "${SPHERIG_NPM}" ci --prefix "${spherig_validator_dir}" --no-audit --no-fund --loglevel=error)
set_tests_properties(gltf_validator_install PROPERTIES FIXTURES_SETUP gltf_validator TIMEOUT 600)
foreach(entry ${spherig_exports} ${spherig_validated})
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  add_test(NAME gltf_validator_export_${name}
    COMMAND "${SPHERIG_NODE}" "${spherig_validator_dir}/validate.mjs" "${export_out}/${name}.glb")
  set_tests_properties(gltf_validator_export_${name} PROPERTIES FIXTURES_REQUIRED "gltf_validator;export_${name}")
endforeach()
