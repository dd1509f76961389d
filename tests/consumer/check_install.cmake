# Installs the built engine into a fresh prefix, then configures, builds and
# runs tests/consumer against it with find_package(adhuc).
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
macro(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endmacro()
run_step(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
# The shipped activity model, where an installed `adhuc run`/`demo` looks.
if(NOT EXISTS "${prefix}/share/adhuc/models/activity_sim.json")
  message(FATAL_ERROR "the activity model was not installed to share/adhuc/models")
endif()
run_step(${CMAKE_COMMAND} -S "${CONSUMER_SOURCE}" -B "${WORK_DIR}/build"
         "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_BUILD_TYPE=Release)
run_step(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run_step("${WORK_DIR}/build/consumer")
message(STATUS "consumer: ${out}")
