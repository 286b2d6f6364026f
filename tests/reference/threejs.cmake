# Skinning checked against three.js (issue 3): for every character, every clip at several times
# and the rest pose, `spherig pose` must match scripts/threejs_pose.mjs to 1e-4 x the bbox
# diagonal. three.js (pinned in scripts/package.json + package-lock.json) is installed into
# ${CMAKE_BINARY_DIR}/threejs by the fixture test threejs_install; nothing of it is committed.
# The threejs_selfcheck_* tests check the reference itself against tests/reference/lbs_pose_check.py.
find_program(SPHERIG_NODE node)
find_program(SPHERIG_NPM npm)
find_package(Python3 COMPONENTS Interpreter)
if(NOT SPHERIG_NODE OR NOT SPHERIG_NPM OR NOT Python3_Interpreter_FOUND)
  message(STATUS "three.js reference check off: needs node, npm and python3")
  return()
endif()

set(spherig_threejs_dir "${CMAKE_BINARY_DIR}/threejs")
configure_file("${PROJECT_SOURCE_DIR}/scripts/package.json" "${spherig_threejs_dir}/package.json" COPYONLY)
configure_file("${PROJECT_SOURCE_DIR}/scripts/package-lock.json" "${spherig_threejs_dir}/package-lock.json" COPYONLY)
add_test(NAME threejs_install
  COMMAND "${SPHERIG_NPM}" ci --prefix "${spherig_threejs_dir}" --no-audit --no-fund --loglevel=error)
set_tests_properties(threejs_install PROPERTIES FIXTURES_SETUP threejs TIMEOUT 600)

set(spherig_threejs_driver
  "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/scripts/threejs_reference.py"
  --node "${SPHERIG_NODE}" --node-modules "${spherig_threejs_dir}/node_modules")

set(spherig_threejs_characters
  "${SPHERIG_SHARED_DATA_DIR}/CesiumMan/CesiumMan.glb"
  "${SPHERIG_SHARED_DATA_DIR}/RiggedFigure/RiggedFigure.glb"
  "${SPHERIG_SHARED_DATA_DIR}/BrainStem/BrainStem.glb"
  "${SPHERIG_SHARED_DATA_DIR}/Fox/Fox.glb"
  "${SPHERIG_SHARED_DATA_DIR}/SimpleSkin/SimpleSkin.gltf"
  "${SPHERIG_DATA_DIR}/humanoid.glb")
foreach(file IN LISTS spherig_threejs_characters)
  get_filename_component(character "${file}" NAME_WE)
  add_test(NAME threejs_reference_${character}
    COMMAND ${spherig_threejs_driver} "${file}" --work "${spherig_threejs_dir}/out/${character}"
            --candidate "$<TARGET_FILE:spherig>" pose)
  set_tests_properties(threejs_reference_${character} PROPERTIES
    FIXTURES_REQUIRED threejs SKIP_RETURN_CODE 77 TIMEOUT 900)
endforeach()

# The reference's own check: a direct Python reading of the spec on the two smallest characters.
foreach(file "${SPHERIG_SHARED_DATA_DIR}/SimpleSkin/SimpleSkin.gltf" "${SPHERIG_SHARED_DATA_DIR}/CesiumMan/CesiumMan.glb")
  get_filename_component(character "${file}" NAME_WE)
  add_test(NAME threejs_selfcheck_${character}
    COMMAND ${spherig_threejs_driver} "${file}" --work "${spherig_threejs_dir}/selfcheck/${character}"
            --candidate "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/reference/lbs_pose_check.py"
                        --tools "${SPHERIG_SHARED_DATA_DIR}/tools")
  set_tests_properties(threejs_selfcheck_${character} PROPERTIES
    FIXTURES_REQUIRED threejs SKIP_RETURN_CODE 77 TIMEOUT 600)
endforeach()
