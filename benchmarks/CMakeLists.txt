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

# Plain executables that print tables; those on the shared data get its folder compiled in.
# trigrasp_plain_benchmark(<target> <source> <data: ON|OFF> <targets it links>...)
function(trigrasp_plain_benchmark name source uses_data)
  foreach(dependency IN LISTS ARGN)
    if(NOT TARGET ${dependency})
      return()  # an optional component is missing: this benchmark is not built
    endif()
  endforeach()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} trigrasp_project_options)
  if(uses_data)
    target_compile_definitions(${name} PRIVATE TRIGRASP_BENCH_DATA_DIR="${TRIGRASP_DATA_DIR}")
  endif()
endfunction()

trigrasp_plain_benchmark(trigrasp_bench_search_paper bench_search_paper.cpp ON trigrasp::io)              # paper sec. V-A
trigrasp_plain_benchmark(trigrasp_bench_hand_ik bench_hand_ik.cpp ON trigrasp::io trigrasp::ik)           # paper Table II
# Optional: with IPOPT (Debian: coinor-libipopt-dev; never required) the hand IK benchmark also
# solves every triplet with IpoptSolver (trigrasp/ik/ipopt_solver.hpp) and reports the ratio.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(TRIGRASP_IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
if(TARGET trigrasp_bench_hand_ik)
  if(TRIGRASP_IPOPT_FOUND)
    target_include_directories(trigrasp_bench_hand_ik SYSTEM PRIVATE ${TRIGRASP_IPOPT_INCLUDE_DIRS})
    target_link_libraries(trigrasp_bench_hand_ik PRIVATE PkgConfig::TRIGRASP_IPOPT)
    target_compile_definitions(trigrasp_bench_hand_ik PRIVATE TRIGRASP_HAVE_IPOPT=1)
  else()
    message(STATUS "IPOPT not found (coinor-libipopt-dev): trigrasp_bench_hand_ik runs without its IPOPT comparison")
  endif()
endif()
trigrasp_plain_benchmark(trigrasp_bench_pipeline bench_pipeline.cpp ON trigrasp::io trigrasp::ik trigrasp_icub_planner_once)         # the whole planner
trigrasp_plain_benchmark(trigrasp_bench_budget bench_budget.cpp OFF trigrasp::ik trigrasp_icub_planner_once)                         # the budget under load
trigrasp_plain_benchmark(trigrasp_eval eval_harness.cpp ON trigrasp::io trigrasp::ik trigrasp::urdf trigrasp::quality trigrasp_icub_planner_once)                  # judged on complete meshes
