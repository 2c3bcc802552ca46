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

# Optional comparison with PCL (never required; off by default and in CI).
option(TRIGRASP_BENCHMARK_AGAINST_PCL "Build the normals benchmark against PCL's NormalEstimation (needs libpcl-dev)" OFF)
if(TRIGRASP_BENCHMARK_AGAINST_PCL)
  # PCL's own package config drags in all of VTK; the four libraries used here are enough.
  find_path(PCL_INCLUDE_DIR pcl/point_types.h PATH_SUFFIXES pcl-1.13 pcl-1.12 REQUIRED)
  foreach(lib pcl_common pcl_features pcl_search pcl_kdtree)
    find_library(${lib}_LIBRARY ${lib} REQUIRED)
    list(APPEND TRIGRASP_PCL_LIBRARIES ${${lib}_LIBRARY})
  endforeach()
  find_package(FLANN QUIET)
  add_executable(trigrasp_bench_normals_vs_pcl bench_normals_vs_pcl.cpp)
  target_include_directories(trigrasp_bench_normals_vs_pcl PRIVATE ${PCL_INCLUDE_DIR})
  target_link_libraries(trigrasp_bench_normals_vs_pcl PRIVATE trigrasp::trigrasp benchmark::benchmark
    ${TRIGRASP_PCL_LIBRARIES})
endif()

# Paper sec. V-A on the shared views and milk.pcd: a plain executable that prints tables.
if(TARGET trigrasp::io)
  add_executable(trigrasp_bench_search_paper bench_search_paper.cpp)
  target_link_libraries(trigrasp_bench_search_paper PRIVATE trigrasp::io trigrasp_project_options)
  target_compile_definitions(trigrasp_bench_search_paper PRIVATE TRIGRASP_BENCH_DATA_DIR="${TRIGRASP_DATA_DIR}")
endif()

# Hand IK on triplets found on the shared views (paper Table II): a plain executable.
if(TARGET trigrasp::io AND TARGET trigrasp::ik)
  add_executable(trigrasp_bench_hand_ik bench_hand_ik.cpp)
  target_link_libraries(trigrasp_bench_hand_ik PRIVATE trigrasp::io trigrasp::ik trigrasp_project_options)
  target_compile_definitions(trigrasp_bench_hand_ik PRIVATE TRIGRASP_BENCH_DATA_DIR="${TRIGRASP_DATA_DIR}")
endif()

# The whole planner on the shared views and milk.pcd: a plain executable.
if(TARGET trigrasp::io AND TARGET trigrasp::ik)
  add_executable(trigrasp_bench_pipeline bench_pipeline.cpp)
  target_link_libraries(trigrasp_bench_pipeline PRIVATE trigrasp::io trigrasp::ik trigrasp_project_options)
  target_compile_definitions(trigrasp_bench_pipeline PRIVATE TRIGRASP_BENCH_DATA_DIR="${TRIGRASP_DATA_DIR}")
endif()

# plan()'s budget on dense clouds under load: a plain executable.
if(TARGET trigrasp::ik)
  add_executable(trigrasp_bench_budget bench_budget.cpp)
  target_link_libraries(trigrasp_bench_budget PRIVATE trigrasp::ik trigrasp_project_options)
endif()

# The evaluation harness: plan on single views of the YCB meshes, judge on the complete meshes.
if(TARGET trigrasp::io AND TARGET trigrasp::ik)
  add_executable(trigrasp_eval eval_harness.cpp)
  target_link_libraries(trigrasp_eval PRIVATE trigrasp::io trigrasp::ik trigrasp_project_options)
  target_compile_definitions(trigrasp_eval PRIVATE TRIGRASP_BENCH_DATA_DIR="${TRIGRASP_DATA_DIR}")
endif()
