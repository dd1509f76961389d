cmake_minimum_required(VERSION 3.20)
# C too: VTK (pulled in by PCL's CMake package) finds MPI::MPI_C only with C enabled.
project(adhuc VERSION 0.1.0 LANGUAGES C CXX)

# ---- options -----------------------------------------------------------------
option(ADHUC_WITH_OPENCL  "Build the OpenCL backend (the CPU reference is always built)" ON)
option(ADHUC_BUILD_TOOLS  "Build the adhuc command-line program" ON)
option(ADHUC_BUILD_TESTS  "Build the GoogleTest suite" ON)
option(ADHUC_BUILD_BENCH  "Build the Google Benchmark programs" ON)
option(ADHUC_WERROR       "Treat warnings in the project's own code as errors" ON)
option(ADHUC_SANITIZE     "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ADHUC_TSAN         "Build everything with ThreadSanitizer (tools/tsan.sh)" OFF)
option(ADHUC_FUZZ         "Build the libFuzzer programs of fuzz/ (clang; tools/fuzz.sh)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/AdhucCompileOptions.cmake)
include(cmake/EmbedKernels.cmake)

if(ADHUC_WITH_OPENCL)
  find_package(OpenCL 1.2 REQUIRED)
endif()
find_package(OpenCV 4 REQUIRED COMPONENTS core imgcodecs imgproc objdetect videoio)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET matio)
find_package(PCL 1.12 REQUIRED COMPONENTS common io sample_consensus people)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
pkg_check_modules(OPENNI2 REQUIRED IMPORTED_TARGET libopenni2)
# LIBSVM (Debian's libsvm-dev ships no CMake or pkg-config file): the SVM
# solver of recognition (docs/recognition.md says what it replaces).
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)
include(cmake/AdhucRos.cmake)

# ---- the library ---------------------------------------------------------------
set(ADHUC_KERNEL_ABI_HEADER ${CMAKE_CURRENT_SOURCE_DIR}/include/adhuc/kernel_abi.h)
file(GLOB ADHUC_KERNEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl)
adhuc_embed_kernels(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_kernels.cpp
  SOURCES ${ADHUC_KERNEL_SOURCES}
  SHARED_HEADER ${ADHUC_KERNEL_ABI_HEADER})
adhuc_embed_text(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_models.cpp
  INPUT ${CMAKE_CURRENT_SOURCE_DIR}/models/hog_rejector_sim.json
  FUNCTION embeddedSimRejectorModel)
adhuc_embed_text(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_window_model.cpp
  INPUT ${CMAKE_CURRENT_SOURCE_DIR}/models/baseline_windows_sim.json
  FUNCTION embeddedSimWindowModel)
adhuc_embed_text(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_depth_model.cpp
  INPUT ${CMAKE_CURRENT_SOURCE_DIR}/models/hog_rejector_depth_sim.json
  FUNCTION embeddedSimDepthRejectorModel)

# The engine's fingerprint (recognition/feature_cache.hpp): a digest of every
# file that decides what the library computes, remade when any of them changes.
file(GLOB_RECURSE ADHUC_FINGERPRINTED CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/host/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/host/*.hpp
  ${CMAKE_CURRENT_SOURCE_DIR}/include/adhuc/*.hpp ${CMAKE_CURRENT_SOURCE_DIR}/include/adhuc/*.h
  ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl ${CMAKE_CURRENT_SOURCE_DIR}/models/*.json)
list(SORT ADHUC_FINGERPRINTED)
string(REPLACE ";" "\n" ADHUC_FINGERPRINT_LIST "${CMAKE_CURRENT_SOURCE_DIR};${ADHUC_FINGERPRINTED}")
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint_files.txt
     CONTENT "${ADHUC_FINGERPRINT_LIST}\n")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint.cpp
          -DLIST=${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint_files.txt
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/engine_fingerprint_script.cmake
  DEPENDS ${ADHUC_FINGERPRINTED} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/engine_fingerprint_script.cmake
          ${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint_files.txt
  COMMENT "Fingerprinting the engine's sources"
  VERBATIM)

# A shared library: its dependencies (OpenCL, OpenCV, PCL, ...) stay private,
# so a user's project needs none of their packages to link against it.
add_library(adhuc SHARED
  host/error.cpp
  host/opencl/error_names.cpp
  host/device.cpp
  host/backend/backend.cpp
  host/backend/cpu_backend.cpp
  host/backend/fallback_backend.cpp
  host/saliency/spatial_filter.cpp
  host/conformance/conformance.cpp
  host/saliency/spatial_filter_op.cpp
  host/saliency/frame_history.cpp
  host/saliency/saliency_response.cpp
  host/saliency/local_maxima.cpp
  host/description/support_depth.cpp
  host/description/hog3d.cpp
  host/features/feature_extractor.cpp
  host/features/whole_frame.cpp
  host/features/dlmc_stip.cpp
  host/features/harris3d.cpp
  host/features/dstip.cpp
  host/features/representation.cpp
  host/recognition/codebook.cpp
  host/recognition/chi_squared.cpp
  host/recognition/nearest_word_op.cpp
  host/recognition/activity_model.cpp
  host/recognition/instances.cpp
  host/recognition/training.cpp
  host/recognition/feature_cache.cpp
  host/pipeline/pipeline.cpp
  host/saliency/saliency_response_op.cpp
  host/saliency/local_maxima_op.cpp
  host/saliency/response_maxima_op.cpp
  host/description/hog3d_binning_op.cpp
  host/sources/files.cpp
  host/sources/staging.cpp
  host/sources/frame_source.cpp
  host/sources/frame_feed.cpp
  host/sources/armi_dataset.cpp
  host/sources/utd_mhad.cpp
  host/sources/pcd_file.cpp
  host/sources/pcd_sequence.cpp
  host/sources/simulator/body.cpp
  host/sources/simulator/render.cpp
  host/sources/simulator/simulator.cpp
  host/sources/oni_file.cpp
  host/sources/openni2.cpp
  host/sources/open.cpp
  host/sources/bag_spec.cpp
  host/localization/plane_removal.cpp
  host/localization/localizer.cpp
  host/localization/hog_rejector.cpp
  host/localization/rejector_training.cpp
  host/localization/window_training.cpp
  host/localization/baseline_localizer.cpp
  host/tracking/online_boosting.cpp
  host/tracking/tracker.cpp
  host/evaluation/tracking_metrics.cpp
  host/evaluation/paired_comparison.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_models.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_window_model.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_depth_model.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint.cpp)
add_library(adhuc::adhuc ALIAS adhuc)
# What the fuzz programs reach (fuzz/targets.cpp): the file readers and the
# model loaders, instrumented for libFuzzer's coverage when ADHUC_FUZZ is on.
file(GLOB ADHUC_FUZZED_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/host/sources/*.cpp)
list(APPEND ADHUC_FUZZED_SOURCES host/error.cpp host/recognition/activity_model.cpp
                                 host/recognition/feature_cache.cpp
                                 host/recognition/codebook.cpp host/localization/hog_rejector.cpp)
adhuc_fuzz_coverage(${ADHUC_FUZZED_SOURCES})
target_include_directories(adhuc
  PUBLIC  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/host)
adhuc_project_options(adhuc)
adhuc_precompile(adhuc <opencv2/core.hpp>)
# The embedded files need none of it (and GCC 12 sees false bounds errors in
# their long string literals when it is there).
set_source_files_properties(
  ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_models.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_window_model.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_depth_model.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_kernels.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/engine_fingerprint.cpp
  PROPERTIES SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(adhuc PRIVATE opencv_core opencv_imgcodecs opencv_imgproc opencv_objdetect nlohmann_json::nlohmann_json
                                    PkgConfig::MATIO PkgConfig::OPENNI2 ${PCL_LIBRARIES} Threads::Threads ZLIB::ZLIB
                                    ${LIBSVM_LIBRARY})
target_include_directories(adhuc SYSTEM PRIVATE ${PCL_INCLUDE_DIRS} ${LIBSVM_INCLUDE_DIR})
target_compile_definitions(adhuc PRIVATE ${PCL_DEFINITIONS})
set_target_properties(adhuc PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})

if(ADHUC_WITH_OPENCL)
  target_sources(adhuc PRIVATE
    host/opencl/runtime.cpp
    host/backend/opencl_backend.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_kernels.cpp)
  target_compile_definitions(adhuc PRIVATE ADHUC_HAVE_OPENCL=1
                                           CL_TARGET_OPENCL_VERSION=120)
  target_link_libraries(adhuc PRIVATE OpenCL::OpenCL)
endif()

# ROS 1 bags (include/adhuc/sources/rosbag.hpp): the bag file itself in a
# C++17 object (cmake/AdhucRos.cmake says why), linked into the library.
if(ADHUC_HAVE_ROS)
  add_library(adhuc_ros1_bag OBJECT host/ros1/bag_file.cpp)
  adhuc_ros1_unit(adhuc_ros1_bag)
  target_sources(adhuc PRIVATE host/sources/bag_source.cpp $<TARGET_OBJECTS:adhuc_ros1_bag>)
  target_link_libraries(adhuc PRIVATE ${ADHUC_ROSBAG_LIBRARIES})
  target_compile_definitions(adhuc PRIVATE ADHUC_HAVE_ROS=1)
else()
  target_sources(adhuc PRIVATE host/sources/bag_unavailable.cpp)
endif()

# ---- programs, tests, benchmarks ---------------------------------------------
if(ADHUC_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(ADHUC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ADHUC_HAVE_ROS AND ADHUC_BUILD_TOOLS)
  add_subdirectory(ros)
endif()
if(ADHUC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(ADHUC_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- install + CMake package -----------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS adhuc EXPORT adhucTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/adhuc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT adhucTargets NAMESPACE adhuc::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/adhuc)
configure_package_config_file(cmake/adhucConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/adhucConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/adhuc)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/adhucConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
# pkg-config beside the CMake package, relocatable: its prefix is found from
# where the .pc file lies (${pcfiledir}), so any --prefix works.
file(RELATIVE_PATH ADHUC_PC_TO_PREFIX "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
configure_file(cmake/adhuc.pc.in ${CMAKE_CURRENT_BINARY_DIR}/adhuc.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/adhuc.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/adhucConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/adhucConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/adhuc)

# ---- the Debian package (cpack -G DEB) -------------------------------------------
include(cmake/AdhucPackage.cmake)
