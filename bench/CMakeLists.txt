# Google Benchmark micro-benchmarks, one file per stage: bench_<stage>.cpp.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(bench_sources)
  add_executable(probeless_microbench ${bench_sources})
  # probeless_build_paths: source_dir(), for the benchmarks that replay the
  # shared recordings beside the repository.
  target_link_libraries(probeless_microbench PRIVATE probeless_core probeless_build_paths benchmark::benchmark
                                                     benchmark::benchmark_main)
  target_include_directories(probeless_microbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
endif()

# k_decompose: the k error of a recording with truth, one estimated quantity
# at a time replaced by the truth (a diagnostic, docs/estimator.md).
add_executable(k_decompose k_decompose.cpp)
target_link_libraries(k_decompose PRIVATE probeless_core)
target_include_directories(k_decompose PRIVATE ${PROJECT_SOURCE_DIR}/src)
