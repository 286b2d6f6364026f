# cmake -P script: installs the build into a scratch prefix, configures and builds the outside
# project tests/package/consumer against the installed package, and runs it.
# -D: BUILD_DIR, PREFIX, CONSUMER_SOURCE, CONSUMER_BUILD, CXX, GENERATOR, BUILD_TYPE, SANITIZE,
#     LAUNCHER, RIG, GLB.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    string(REPLACE ";" " " cmd "${ARGN}")
    message(FATAL_ERROR "failed (${rc}): ${cmd}")
  endif()
endfunction()

file(REMOVE_RECURSE "${PREFIX}" "${CONSUMER_BUILD}")
run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${PREFIX}")
set(flags "")
if(SANITIZE)
  # The installed static libraries are instrumented: the consumer must link the runtimes.
  set(flags "-fsanitize=${SANITIZE}")
endif()
run(${CMAKE_COMMAND} -S "${CONSUMER_SOURCE}" -B "${CONSUMER_BUILD}" -G "${GENERATOR}"
    "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}" "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_PREFIX_PATH=${PREFIX}"
    "-DCMAKE_CXX_FLAGS=${flags}" "-DCMAKE_EXE_LINKER_FLAGS=${flags}" "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
run(${CMAKE_COMMAND} --build "${CONSUMER_BUILD}")
run("${CONSUMER_BUILD}/consumer_runtime" "${RIG}")
run("${CONSUMER_BUILD}/consumer_gltf" "${GLB}")
