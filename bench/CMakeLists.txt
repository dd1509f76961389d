find_package(benchmark REQUIRED)

add_executable(adhuc_bench_kernels bench_spatial_filter.cpp)
target_link_libraries(adhuc_bench_kernels PRIVATE adhuc::adhuc benchmark::benchmark)
# OpenCV's GaussianBlur rows: what users would pick instead (docs/benchmarks.md).
target_link_libraries(adhuc_bench_kernels PRIVATE opencv_core opencv_imgproc)
target_include_directories(adhuc_bench_kernels PRIVATE ${PROJECT_SOURCE_DIR}/host)
adhuc_project_options(adhuc_bench_kernels)
set_target_properties(adhuc_bench_kernels PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(adhuc_bench_sources bench_sources.cpp)
target_link_libraries(adhuc_bench_sources PRIVATE adhuc::adhuc benchmark::benchmark)
adhuc_project_options(adhuc_bench_sources)
set_target_properties(adhuc_bench_sources PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(adhuc_bench_localization bench_localization.cpp)
target_link_libraries(adhuc_bench_localization PRIVATE adhuc::adhuc benchmark::benchmark)
adhuc_project_options(adhuc_bench_localization)
set_target_properties(adhuc_bench_localization PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(adhuc_bench_features bench_features.cpp)
target_link_libraries(adhuc_bench_features PRIVATE adhuc::adhuc benchmark::benchmark)
target_include_directories(adhuc_bench_features PRIVATE ${PROJECT_SOURCE_DIR}/host)
target_compile_definitions(adhuc_bench_features PRIVATE
  ADHUC_DEFAULT_ACTIVITY_MODEL="${PROJECT_SOURCE_DIR}/models/activity_sim.json")
adhuc_project_options(adhuc_bench_features)
set_target_properties(adhuc_bench_features PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

if(ADHUC_BUILD_TESTS)
  # Only that it runs and its self-checks pass (a benchmark whose result
  # differs from the reference stops with SkipWithError, which Google
  # Benchmark prints as "ERROR OCCURRED" but does not turn into an exit
  # status); the figures are in docs/benchmarks.md. The features program's
  # stage rows each run a whole recorded pass, so its smoke runs every
  # benchmark function once, on the OpenCL device.
  add_test(NAME bench_kernels_smoke
    COMMAND adhuc_bench_kernels --benchmark_min_time=0.01)
  add_test(NAME bench_sources_smoke
    COMMAND adhuc_bench_sources --benchmark_min_time=0.01)
  add_test(NAME bench_features_smoke
    COMMAND adhuc_bench_features --benchmark_min_time=0.01
      "--benchmark_filter=^BM_(Features|DetectionOnly)_OpenCl|^BM_WholePipeline_OpenCl/threads:2/|^BM_Streams_OpenCl/streams:2/|^BM_Representation_OpenCl/0/|^BM_(Response|LocalMaxima|Hog3d|NearestWord)_OpenCl")
  add_test(NAME bench_localization_smoke
    COMMAND adhuc_bench_localization --benchmark_min_time=0.01)
  set_tests_properties(bench_kernels_smoke bench_sources_smoke bench_features_smoke
                       bench_localization_smoke PROPERTIES FAIL_REGULAR_EXPRESSION "ERROR OCCURRED")
endif()

# AdHuC's localizer against PCL's people detector (docs/localization.md).
add_executable(adhuc_compare_pcl_people compare_pcl_people.cpp)
target_link_libraries(adhuc_compare_pcl_people PRIVATE adhuc::adhuc ${PCL_LIBRARIES})
target_include_directories(adhuc_compare_pcl_people SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(adhuc_compare_pcl_people PRIVATE ${PCL_DEFINITIONS}
  ADHUC_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
adhuc_project_options(adhuc_compare_pcl_people)
set_target_properties(adhuc_compare_pcl_people PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
