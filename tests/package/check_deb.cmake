# Makes the Debian package from the build (cpack -G DEB), checks what it
# declares and holds, unpacks it into a scratch root (dpkg -x, no root
# needed) and runs the unpacked `adhuc devices` and `adhuc demo --frames 30`
# from there: the program must find the packaged library (RUNPATH) and the
# packaged model, not the build tree's.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
macro(run_step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                  WORKING_DIRECTORY "${WORK_DIR}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "step failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
endmacro()
run_step(${CPACK} -G DEB --config "${BUILD_DIR}/CPackConfig.cmake" -B "${WORK_DIR}/out")
file(GLOB debs "${WORK_DIR}/out/adhuc_*.deb")
list(LENGTH debs n)
if(NOT n EQUAL 1)
  message(FATAL_ERROR "expected one adhuc_*.deb in ${WORK_DIR}/out, found ${n}: ${debs}")
endif()
set(deb "${debs}")
message(STATUS "package: ${deb}")

# Its declared dependencies: those of the binaries (dpkg-shlibdeps).
run_step(dpkg-deb -f "${deb}" Package Depends Recommends)
message(STATUS "control:\n${out}")
foreach(need libopencv-core libpcl-common libstdc\\+\\+6 libc6 ocl-icd-libopencl1 libmatio libsvm libopenni2)
  if(NOT out MATCHES "Depends:[^\n]*${need}")
    message(FATAL_ERROR "the package does not declare a dependency on ${need}:\n${out}")
  endif()
endforeach()
if(NOT out MATCHES "Recommends:[^\n]*pocl-opencl-icd")
  message(FATAL_ERROR "the package does not recommend an OpenCL driver:\n${out}")
endif()

# What it holds.
run_step(dpkg-deb -c "${deb}")
foreach(f usr/bin/adhuc usr/lib/libadhuc.so usr/include/adhuc/pipeline.hpp
          usr/include/adhuc/kernel_abi.h usr/lib/cmake/adhuc/adhucConfig.cmake
          usr/lib/pkgconfig/adhuc.pc usr/share/adhuc/models/activity_sim.json)
  if(NOT out MATCHES " \\./${f}[ \n]")
    message(FATAL_ERROR "the package lacks /${f}:\n${out}")
  endif()
endforeach()

# Unpacked into a scratch root, run from there.
set(root "${WORK_DIR}/root")
run_step(dpkg -x "${deb}" "${root}")
set(adhuc "${root}/usr/bin/adhuc")
string(REGEX REPLACE "([][+.*()^$?|\\])" "\\\\\\1" root_re "${root}")
run_step(ldd "${adhuc}")
if(NOT out MATCHES "libadhuc\\.so\\.[0-9]+ => ${root_re}/usr/(bin/\\.\\./)?lib/libadhuc\\.so")
  message(FATAL_ERROR "the unpacked adhuc does not load the packaged library:\n${out}")
endif()
run_step(env -u LD_LIBRARY_PATH -u ADHUC_ACTIVITY_MODEL "${adhuc}" devices)
message(STATUS "adhuc devices:\n${out}")
if(NOT out MATCHES "cpu")
  message(FATAL_ERROR "adhuc devices did not list the CPU reference:\n${out}")
endif()
run_step(env -u LD_LIBRARY_PATH -u ADHUC_ACTIVITY_MODEL "${adhuc}" demo --frames 30
         --video "${WORK_DIR}/demo.avi" --json "${WORK_DIR}/demo.jsonl")
if(NOT err MATCHES "shipped model ${root_re}/usr/(bin/\\.\\./)?share/adhuc/models/activity_sim\\.json")
  message(FATAL_ERROR "the unpacked demo did not use the packaged model:\n${err}")
endif()
file(STRINGS "${WORK_DIR}/demo.jsonl" lines)
list(LENGTH lines n)
if(NOT n EQUAL 30 OR NOT EXISTS "${WORK_DIR}/demo.avi")
  message(FATAL_ERROR "the unpacked demo wrote ${n} lines (expected 30) or no video:\n${err}")
endif()
message(STATUS "the unpacked adhuc ran devices and demo --frames 30 (${n} lines, a video)")
