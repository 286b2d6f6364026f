# libFuzzer targets (option SPHERIG_FUZZ, clang only; scripts/fuzz.sh builds them into
# build-fuzz/ and runs each for a bounded time). The whole project is compiled with
# -fsanitize=fuzzer-no-link,address,undefined by the top-level CMakeLists.txt.
foreach(target gltf_loader fit sphere_file)
  add_executable(fuzz_${target} ${target}_fuzz.cpp)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(fuzz_${target} PRIVATE spherig_skinning spherig_core)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(make_fuzz_seeds make_seeds.cpp)
target_include_directories(make_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(make_fuzz_seeds PRIVATE spherig_skinning spherig_core nlohmann_json::nlohmann_json)
