# Google Benchmark (Debian: libbenchmark-dev). Without it the benchmarks are skipped, loudly.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(WARNING "Google Benchmark not found (apt-get install libbenchmark-dev): benchmarks are not built")
  return()
endif()

add_executable(trigrasp_bench_front_end bench_front_end.cpp)
target_link_libraries(trigrasp_bench_front_end PRIVATE trigrasp::trigrasp benchmark::benchmark trigrasp_project_options)

add_executable(trigrasp_bench_geometry bench_geometry.cpp)
target_link_libraries(trigrasp_bench_geometry PRIVATE trigrasp::trigrasp trigrasp::quality benchmark::benchmark
  trigrasp_project_options)
