# libFuzzer programs, one per reader (targets.hpp), and the seed writer.
# Built only with -DADHUC_FUZZ=ON and clang (tools/fuzz.sh, or the ASan tree
# of tools/test.sh, which builds the tests beside them); the readers are then
# compiled with coverage instrumentation, everything with ASan + UBSan
# (cmake/AdhucCompileOptions.cmake).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ADHUC_FUZZ needs clang (libFuzzer): CC=clang CXX=clang++, "
                      "or run tools/fuzz.sh")
endif()

# The targets, compiled once for every program.
add_library(adhuc_fuzz_targets OBJECT targets.cpp)
target_link_libraries(adhuc_fuzz_targets PRIVATE adhuc::adhuc)
target_include_directories(adhuc_fuzz_targets PRIVATE ${PROJECT_SOURCE_DIR}/host)
adhuc_project_options(adhuc_fuzz_targets)
adhuc_fuzz_coverage(targets.cpp)

set(ADHUC_FUZZ_TARGETS armi_dataset armi_camera armi_labels armi_frame_png pcd utd_mat
    oni oni_frame activity_model hog_model feature_cache)
if(ADHUC_HAVE_ROS)
  list(APPEND ADHUC_FUZZ_TARGETS rosbag)
endif()
foreach(t IN LISTS ADHUC_FUZZ_TARGETS)
  add_executable(adhuc_fuzz_${t} fuzz_main.cpp $<TARGET_OBJECTS:adhuc_fuzz_targets>)
  target_compile_definitions(adhuc_fuzz_${t} PRIVATE ADHUC_FUZZ_TARGET="${t}")
  target_link_libraries(adhuc_fuzz_${t} PRIVATE adhuc::adhuc)
  target_link_options(adhuc_fuzz_${t} PRIVATE -fsanitize=fuzzer)
  adhuc_project_options(adhuc_fuzz_${t})
  set_target_properties(adhuc_fuzz_${t} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()
# MAT files get a structure-aware mutator (the complex flag lies inside a zlib
# stream, out of reach of byte mutation).
target_sources(adhuc_fuzz_utd_mat PRIVATE mat_mutator.cpp)
target_link_libraries(adhuc_fuzz_utd_mat PRIVATE ZLIB::ZLIB)
# PNG frames: chunk-level mutations with every CRC made right again (libpng
# stops a byte-mutated chunk at its CRC).
target_sources(adhuc_fuzz_armi_frame_png PRIVATE png_mutator.cpp)
target_link_libraries(adhuc_fuzz_armi_frame_png PRIVATE ZLIB::ZLIB)

add_executable(adhuc_fuzz_seeds seeds.cpp)
# pcl_io and pcl_common only: pcl_ml carries its own LIBSVM (tests/CMakeLists.txt).
target_link_libraries(adhuc_fuzz_seeds PRIVATE adhuc::adhuc PkgConfig::MATIO pcl_io pcl_common
                      opencv_core opencv_imgcodecs)
target_include_directories(adhuc_fuzz_seeds SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(adhuc_fuzz_seeds PRIVATE ${PCL_DEFINITIONS})
adhuc_project_options(adhuc_fuzz_seeds)
set_target_properties(adhuc_fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
