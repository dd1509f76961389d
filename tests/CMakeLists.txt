find_package(GTest REQUIRED)
include(GoogleTest)
# The ThreadSanitizer build's tests are run by tools/tsan.sh, which sets
# TSAN_OPTIONS with tests/tsan.supp: listing them at build time without it
# fails on OpenNI2's own reports at exit (tests/tsan.supp says which).
if(ADHUC_TSAN)
  macro(gtest_discover_tests)
  endmacro()
endif()

# Unit tests of the library, the CLI and the OpenCL runtime.
add_executable(adhuc_tests
  test_gaussian_taps.cpp
  test_spatial_filter_reference.cpp
  test_device_selection.cpp
  test_conformance_harness.cpp
  test_cli.cpp
  test_cli_outputs.cpp
  test_armi_dataset.cpp
  test_utd_mhad.cpp
  test_pcd_sources.cpp
  test_simulator.cpp
  test_openni2.cpp
  test_oni_check.cpp
  test_localization.cpp
  test_contact.cpp
  test_tracking.cpp
  test_hog_rejector.cpp
  test_window_training.cpp
  test_features.cpp
  test_recognition.cpp
  test_feature_cache.cpp
  test_fuzz_regressions.cpp
  test_faults.cpp
  test_frame_feed.cpp
  test_harris3d.cpp
  test_pipeline.cpp
  ${PROJECT_SOURCE_DIR}/fuzz/targets.cpp
  $<$<BOOL:${ADHUC_WITH_OPENCL}>:test_opencl_runtime.cpp>
  $<$<BOOL:${ADHUC_HAVE_ROS}>:test_rosbag.cpp>)
target_link_libraries(adhuc_tests PRIVATE adhuc::adhuc GTest::gtest GTest::gtest_main)
target_include_directories(adhuc_tests PRIVATE ${PROJECT_SOURCE_DIR}/host)
# PCL's own PCD reader and writer: the reference our PCD reader is held to
# (test_pcd_sources.cpp). pcl_io and pcl_common only: all of PCL brings
# pcl_ml, whose own LIBSVM copy then stands in for the engine's (see
# requireTheLibsvmWeWereBuiltWith in host/recognition/activity_model.cpp).
target_include_directories(adhuc_tests SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(adhuc_tests PRIVATE pcl_io pcl_common pcl_sample_consensus)
target_compile_definitions(adhuc_tests PRIVATE ${PCL_DEFINITIONS})
# OpenCV's JPEG encoder makes the JPEG frames the .oni check walks (test_oni_check.cpp);
# matio writes the MAT variants the UTD-MHAD reader must refuse (test_utd_mhad.cpp).
target_link_libraries(adhuc_tests PRIVATE opencv_core opencv_imgcodecs PkgConfig::MATIO ZLIB::ZLIB)
target_compile_definitions(adhuc_tests PRIVATE
  ADHUC_CLI_PATH="$<TARGET_FILE:adhuc_cli>"
  ADHUC_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  ADHUC_FUZZ_DIR="${PROJECT_SOURCE_DIR}/fuzz"
  ADHUC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  $<$<BOOL:${ADHUC_WITH_OPENCL}>:ADHUC_HAVE_OPENCL=1 CL_TARGET_OPENCL_VERSION=120>)
if(ADHUC_WITH_OPENCL)
  target_link_libraries(adhuc_tests PRIVATE OpenCL::OpenCL)
endif()
add_dependencies(adhuc_tests adhuc_cli)
adhuc_project_options(adhuc_tests)
adhuc_precompile(adhuc_tests <gtest/gtest.h>)
gtest_discover_tests(adhuc_tests TEST_FILTER "-*Long.*:OpenNi2.*" DISCOVERY_TIMEOUT 60)
# OpenNI2's file player (Debian's 2.2.0.33) misses frames on a loaded
# machine (then seeks, upstream OpenNI/OpenNI2 issue 51) and crashes now and
# then in its thread when it is closed (the one test that plays a file reads
# it in a child process that never closes it): its tests run alone, so that
# a loaded CI machine does not make it miss frames. docs/formats.md, OpenNI2.
gtest_discover_tests(adhuc_tests TEST_FILTER "OpenNi2.*" PROPERTIES RUN_SERIAL TRUE
                     DISCOVERY_TIMEOUT 60)
# Tests named *Long.* take minutes: labelled so a quick run can leave them out
# (ctest -LE long); tools/test.sh runs them in the Release tree only.
gtest_discover_tests(adhuc_tests TEST_FILTER "*Long.*" TEST_PREFIX "long." PROPERTIES LABELS long
                     DISCOVERY_TIMEOUT 60)

# CPU-vs-OpenCL conformance, once per PoCL work-group method: each compiles
# the kernels differently (docs/bit-exact.md). POCL_KERNEL_CACHE=0 makes every
# run compile afresh. Debian 12's PoCL 3.1 has two methods, loopvec and
# workitemrepl ("cbs" arrived in PoCL 4 and 3.1 silently runs "auto" for it);
# workitemrepl only replicates work-groups up to POCL_FULL_REPLICATION_THRESHOLD
# work-items (default 128) and loops beyond, so the threshold is raised to
# our 16x16 groups. Full replication compiles slowly (about 80 s here), so that
# run is labelled "long". Other OpenCL drivers ignore these variables.
add_executable(adhuc_conformance_tests test_conformance.cpp)
target_link_libraries(adhuc_conformance_tests PRIVATE adhuc::adhuc GTest::gtest GTest::gtest_main)
adhuc_project_options(adhuc_conformance_tests)
gtest_discover_tests(adhuc_conformance_tests
  TEST_PREFIX "pocl_loopvec."
  NO_PRETTY_VALUES
  PROPERTIES ENVIRONMENT "POCL_WORK_GROUP_METHOD=loopvec;POCL_KERNEL_CACHE=0"
  DISCOVERY_TIMEOUT 60)
# Under the sanitizers the host code is what is checked, and it is the same
# whatever PoCL makes of the kernels (PoCL's compiled kernels are not
# instrumented): there the suite runs once, under loopvec.
if(NOT ADHUC_SANITIZE AND NOT ADHUC_TSAN)
gtest_discover_tests(adhuc_conformance_tests
  TEST_PREFIX "pocl_loopvec_width1."
  NO_PRETTY_VALUES
  PROPERTIES ENVIRONMENT "POCL_WORK_GROUP_METHOD=loopvec;POCL_VECTORIZER_FORCE_VECTOR_WIDTH=1;POCL_KERNEL_CACHE=0"
  DISCOVERY_TIMEOUT 60)
gtest_discover_tests(adhuc_conformance_tests
  TEST_PREFIX "pocl_workitemrepl."
  NO_PRETTY_VALUES
  TEST_FILTER "*ConformanceOf.ByteForByte/saliency_spatial_filter_seed20260613"
  PROPERTIES ENVIRONMENT "POCL_WORK_GROUP_METHOD=workitemrepl;POCL_FULL_REPLICATION_THRESHOLD=256;POCL_KERNEL_CACHE=0"
             LABELS long
  DISCOVERY_TIMEOUT 60)
endif()

# Feature extraction as a Slurm job array on a real one-node cluster on
# loopback (tools/slurm/, docs/cluster.md): the model from the cache must be
# the one-process model byte for byte. Skipped (77) only where Slurm or the
# shared data is absent; tools/setup.sh installs slurm-wlm and munge.
add_test(NAME slurm_job_array
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/check_job_array.sh $<TARGET_FILE:adhuc_cli>
          ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/../shared/data)
# COST: ctest starts the costliest tests first; on a fresh clone (no
# Testing/Temporary/CTestCostData.txt yet) only this tells it which they are,
# so a 30-100 s test does not start last and run alone on one core.
set_tests_properties(slurm_job_array PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600
                                                COST 60)

# The installed package works for a project outside this tree. Not in the
# sanitizer builds, whose library needs the sanitizer runtime to link.
if(NOT ADHUC_SANITIZE AND NOT ADHUC_TSAN AND NOT ADHUC_FUZZ)
  add_test(NAME install_and_consume_package
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DCONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_check
      -DSHARED_DATA=${PROJECT_SOURCE_DIR}/../shared/data
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_install.cmake)
  # The Debian package (cmake/AdhucPackage.cmake): made, unpacked, run.
  add_test(NAME debian_package
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${PROJECT_BINARY_DIR}
      -DCPACK=${CMAKE_CPACK_COMMAND}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_check
      -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_deb.cmake)
  set_tests_properties(install_and_consume_package debian_package PROPERTIES COST 30)
endif()
