// Benchmarks of the perception front end: normals and voxel sampling on single-view clouds of
// 10k, 100k and 1M points at a typical single-view density (one point every 1.2 mm, as in the
// shared iCub views), 1 and 2 threads.
//
//   ./build/benchmarks/trigrasp_bench_front_end --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include "bumpy_surface.hpp"

#include <trigrasp/core.hpp>

#include <benchmark/benchmark.h>

namespace {

using trigrasp::bench::bumpy_surface;

void normals_all_points(benchmark::State& state) {
  const auto& cloud = bumpy_surface(static_cast<std::size_t>(state.range(0)));
  const trigrasp::KdTree tree(cloud);
  trigrasp::NormalOptions o;
  o.radius = 0.01;
  o.viewpoint = trigrasp::bench::bumpy_surface_viewpoint();
  o.threads = static_cast<unsigned>(state.range(1));
  std::size_t neighbours = 0;
  for (auto _ : state) {
    const auto normals = trigrasp::estimate_normals(tree, o);
    benchmark::DoNotOptimize(normals.normal.data());
    neighbours = 0;
    for (auto k : normals.neighbours) neighbours += k;
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud.size()));
  state.counters["mean_neighbours"] = static_cast<double>(neighbours) / static_cast<double>(cloud.size());
  state.counters["s_per_Mpoint"] = benchmark::Counter(static_cast<double>(cloud.size()) / 1e6,
                                                      benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
}

void kdtree_build(benchmark::State& state) {
  const auto& cloud = bumpy_surface(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    const trigrasp::KdTree tree(cloud);
    benchmark::DoNotOptimize(&tree);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud.size()));
}

void voxel_sampling(benchmark::State& state) {
  const auto& cloud = bumpy_surface(static_cast<std::size_t>(state.range(0)));
  std::size_t voxels = 0;
  for (auto _ : state) {
    const auto s = trigrasp::voxel_sample(cloud, 0.01);
    voxels = s.size();
    benchmark::DoNotOptimize(s.indices.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud.size()));
  state.counters["voxels"] = static_cast<double>(voxels);
}

// What the planner does: normals only at the voxel representatives, from the full cloud.
void normals_at_sampled_points(benchmark::State& state) {
  const auto& cloud = bumpy_surface(static_cast<std::size_t>(state.range(0)));
  const trigrasp::KdTree tree(cloud);
  const auto sample = trigrasp::voxel_sample(cloud, 0.01);
  trigrasp::NormalOptions o;
  o.radius = 0.01;
  o.threads = static_cast<unsigned>(state.range(1));
  for (auto _ : state) {
    const auto normals = trigrasp::estimate_normals(tree, std::span<const trigrasp::PointIndex>(sample.indices), o);
    benchmark::DoNotOptimize(normals.normal.data());
  }
  state.counters["sampled_points"] = static_cast<double>(sample.size());
}

}  // namespace

BENCHMARK(normals_all_points)
    ->ArgsProduct({{10'000, 100'000, 1'000'000}, {1, 2}})
    ->ArgNames({"points", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(kdtree_build)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->ArgName("points")->Unit(benchmark::kMillisecond);
BENCHMARK(voxel_sampling)->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->ArgName("points")->Unit(benchmark::kMillisecond);
BENCHMARK(normals_at_sampled_points)
    ->ArgsProduct({{10'000, 100'000, 1'000'000}, {1, 2}})
    ->ArgNames({"points", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
