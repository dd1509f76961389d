find_package(benchmark REQUIRED)

add_executable(adhuc_bench_kernels bench_saliency_spatial.cpp)
target_link_libraries(adhuc_bench_kernels PRIVATE adhuc::adhuc benchmark::benchmark)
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

if(ADHUC_BUILD_TESTS)
  # Only that it runs and its self-check passes; the figures are in docs/benchmarks.md.
  add_test(NAME bench_kernels_smoke
    COMMAND adhuc_bench_kernels --benchmark_min_time=0.01)
  add_test(NAME bench_sources_smoke
    COMMAND adhuc_bench_sources --benchmark_min_time=0.01)
  add_test(NAME bench_localization_smoke
    COMMAND adhuc_bench_localization --benchmark_min_time=0.01)
endif()
