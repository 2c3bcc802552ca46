// Optional: trigrasp's normals against PCL's NormalEstimation on the same cloud and radius, in
// one run. Built only with -DTRIGRASP_BENCHMARK_AGAINST_PCL=ON and PCL installed (libpcl-dev);
// PCL is never a dependency of trigrasp, its tests or its CI.
//
//   ./build/benchmarks/trigrasp_bench_normals_vs_pcl --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include "bumpy_surface.hpp"

#include <trigrasp/core.hpp>

#include <benchmark/benchmark.h>
#include <pcl/features/normal_3d.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>

#include <map>

namespace {

// The very points of bench_front_end, as a pcl::PointCloud.
pcl::PointCloud<pcl::PointXYZ>::Ptr surface(std::size_t n) {
  static std::map<std::size_t, pcl::PointCloud<pcl::PointXYZ>::Ptr> cache;
  auto& c = cache[n];
  if (c) return c;
  c.reset(new pcl::PointCloud<pcl::PointXYZ>);
  for (const auto& p : trigrasp::bench::bumpy_surface(n)) c->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  return c;
}

void pcl_normal_estimation(benchmark::State& state) {
  const auto cloud = surface(static_cast<std::size_t>(state.range(0)));
  for (auto _ : state) {
    // Tree build included, as trigrasp's estimate_normals(cloud) builds its own.
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud);
    ne.setSearchMethod(pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    ne.setRadiusSearch(0.01);
    const Eigen::Vector3f eye = trigrasp::bench::bumpy_surface_viewpoint().cast<float>();
    ne.setViewPoint(eye.x(), eye.y(), eye.z());
    pcl::PointCloud<pcl::Normal> normals;
    ne.compute(normals);
    benchmark::DoNotOptimize(normals.points.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud->size()));
}

void trigrasp_normals_on_pcl_cloud(benchmark::State& state) {
  const auto cloud = surface(static_cast<std::size_t>(state.range(0)));
  trigrasp::NormalOptions o;
  o.radius = 0.01;
  o.viewpoint = trigrasp::bench::bumpy_surface_viewpoint();
  o.threads = static_cast<unsigned>(state.range(1));
  for (auto _ : state) {
    const auto normals = trigrasp::estimate_normals(*cloud, o);  // pcl::PointCloud read in place
    benchmark::DoNotOptimize(normals.normal.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(cloud->size()));
}

}  // namespace

BENCHMARK(pcl_normal_estimation)->Arg(12'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(trigrasp_normals_on_pcl_cloud)
    ->ArgsProduct({{12'000, 100'000, 1'000'000}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

BENCHMARK_MAIN();
