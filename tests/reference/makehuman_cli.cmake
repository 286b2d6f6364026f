# spherig import-makehuman and author-clips on real files (issue 10): the classic MakeHuman files
# of ../shared/data, the MPFB2 rigs extracted by scripts/fetch_mpfb2.sh into build/mpfb2 (when
# present at configure time), the default character and CesiumMan. Each output is read back by
# `spherig info` and, when node is there, checked by the Khronos glTF-Validator (zero errors).
# Bad input must fail with one error line naming the file and key.
set(mh_out "${CMAKE_BINARY_DIR}/output")
file(MAKE_DIRECTORY "${mh_out}")
set(mh "${SPHERIG_SHARED_DATA_DIR}/makehuman")
set(mh_outputs "")
if(EXISTS "${mh}/base.obj")
  add_test(NAME cli_import_makehuman_classic
           COMMAND spherig import-makehuman --obj "${mh}/base.obj" --skeleton "${mh}/default.mhskel"
                   --weights "${mh}/default_weights.mhw" --bvh "${mh}/tpose.bvh" --bvh "${mh}/benchmark.bvh"
                   -o "${mh_out}/makehuman_classic.glb")
  list(APPEND mh_outputs makehuman_classic)
  if(Python3_Interpreter_FOUND)
    add_test(NAME cli_import_makehuman_bad_weights
             COMMAND ${expect_error} default.mhskel,weights -- $<TARGET_FILE:spherig> import-makehuman
                     --obj "${mh}/base.obj" --skeleton "${mh}/default.mhskel" --weights "${mh}/default.mhskel"
                     -o "${mh_out}/never.glb")
  endif()
endif()
set(mpfb2 "${CMAKE_BINARY_DIR}/mpfb2")
foreach(rig game_engine default)
  if(EXISTS "${mpfb2}/rig.${rig}.json" AND EXISTS "${mpfb2}/base.obj")
    add_test(NAME cli_import_makehuman_mpfb2_${rig}
             COMMAND spherig import-makehuman --obj "${mpfb2}/base.obj" --skeleton "${mpfb2}/rig.${rig}.json"
                     --weights "${mpfb2}/weights.${rig}.json" -o "${mh_out}/makehuman_mpfb2_${rig}.glb")
    list(APPEND mh_outputs makehuman_mpfb2_${rig})
  endif()
endforeach()
add_test(NAME cli_author_clips_humanoid
         COMMAND spherig author-clips "${SPHERIG_DATA_DIR}/humanoid.glb" --keep-clips -o "${mh_out}/humanoid_authored.glb")
list(APPEND mh_outputs humanoid_authored)
if(EXISTS "${SPHERIG_SHARED_DATA_DIR}/CesiumMan/CesiumMan.glb")
  add_test(NAME cli_author_clips_CesiumMan
           COMMAND spherig author-clips "${SPHERIG_SHARED_DATA_DIR}/CesiumMan/CesiumMan.glb" -o "${mh_out}/cesiumman_authored.glb")
  list(APPEND mh_outputs cesiumman_authored)
  add_test(NAME cli_author_clips_Fox_not_humanoid
           COMMAND spherig author-clips "${SPHERIG_SHARED_DATA_DIR}/Fox/Fox.glb" -o "${mh_out}/never.glb")
  set_tests_properties(cli_author_clips_Fox_not_humanoid PROPERTIES WILL_FAIL TRUE)
endif()
set_tests_properties(cli_author_clips_humanoid PROPERTIES FIXTURES_SETUP out_humanoid_authored)
if(TEST cli_author_clips_CesiumMan)
  set_tests_properties(cli_author_clips_CesiumMan PROPERTIES FIXTURES_SETUP out_cesiumman_authored)
endif()
foreach(name ${mh_outputs})
  if(TEST cli_import_${name})
    set_tests_properties(cli_import_${name} PROPERTIES FIXTURES_SETUP out_${name})
  endif()
  add_test(NAME cli_info_${name} COMMAND spherig info "${mh_out}/${name}.glb")
  set_tests_properties(cli_info_${name} PROPERTIES FIXTURES_REQUIRED out_${name})
  if(SPHERIG_NODE AND SPHERIG_NPM)
    add_test(NAME gltf_validator_${name} COMMAND "${SPHERIG_NODE}" "${CMAKE_BINARY_DIR}/gltf_validator/validate.mjs" "${mh_out}/${name}.glb")
    set_tests_properties(gltf_validator_${name} PROPERTIES FIXTURES_REQUIRED "gltf_validator;out_${name}")
  endif()
endforeach()
