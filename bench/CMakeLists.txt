# Google Benchmark micro-benchmarks, one file per stage: bench_<stage>.cpp.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(bench_sources)
  add_executable(probeless_microbench ${bench_sources})
  target_link_libraries(probeless_microbench PRIVATE probeless_core benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(probeless_microbench PRIVATE ${PROJECT_SOURCE_DIR}/src)
  # For the benchmarks that replay the shared recordings beside the repository.
  target_compile_definitions(probeless_microbench PRIVATE PROBELESS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

# k_decompose: the k error of a recording with truth, one estimated quantity
# at a time replaced by the truth (a diagnostic, docs/estimator.md).
add_executable(k_decompose k_decompose.cpp)
target_link_libraries(k_decompose PRIVATE probeless_core)
target_include_directories(k_decompose PRIVATE ${PROJECT_SOURCE_DIR}/src)
