# cmake -DMODE=find_package|add_subdirectory -DSOURCE=<dynroute src> -DBUILD=<dynroute build>
#       -DWORK=<scratch dir> -DLLM=ON|OFF -P run.cmake
# Builds and runs the consumer project of MODE from scratch.
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()
set(consumer "${SOURCE}/tests/consumer/${MODE}")
if(MODE STREQUAL "find_package")
  step(${CMAKE_COMMAND} --install "${BUILD}" --prefix "${WORK}/prefix")
  step(${CMAKE_COMMAND} -S "${consumer}" -B "${WORK}/build" -DCMAKE_PREFIX_PATH=${WORK}/prefix
       -DCMAKE_BUILD_TYPE=Release -DLLM=${LLM})
else()
  step(${CMAKE_COMMAND} -S "${consumer}" -B "${WORK}/build" -DDYNROUTE_SOURCE_DIR=${SOURCE}
       -DCMAKE_BUILD_TYPE=Release -DLLM=${LLM})
endif()
step(${CMAKE_COMMAND} --build "${WORK}/build")
step("${WORK}/build/consumer")
