// Benchmarks of the grasp geometry: nanoseconds per exact force-closure test, per cost
// evaluation, and, in the same run, per wrench-space test (LP on 8-edge pyramids) and per
// qhull epsilon, on a fixed mix of random triplets on a sphere, a box and a cylinder.
//
//   ./build/benchmarks/trigrasp_bench_geometry --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <trigrasp/costs.hpp>
#include <trigrasp/force_closure.hpp>
#include <trigrasp/quality.hpp>
#include <trigrasp/random.hpp>
#include <trigrasp/wrench_space.hpp>

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace {

using trigrasp::Contact;
using trigrasp::Rng;
using trigrasp::Triplet;

Eigen::Vector3d unit(Rng& rng) {
  for (;;) {
    const Eigen::Vector3d v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (v.norm() > 1e-3 && v.norm() <= 1) return v.normalized();
  }
}

// 4096 triplets: a third each on a 4 cm sphere, a 8 x 6 x 4 cm box and a 3.5 x 10 cm cylinder.
const std::vector<Triplet>& triplets() {
  static const std::vector<Triplet> all = [] {
    Rng rng(2024);
    std::vector<Triplet> out;
    for (int k = 0; k < 4096; ++k) {
      Triplet t;
      for (auto& c : t) {
        const int shape = k % 3;
        if (shape == 0) {
          const Eigen::Vector3d n = unit(rng);
          c = {0.04 * n, n};
        } else if (shape == 1) {
          const int axis = static_cast<int>(rng.below(3));
          const double side = rng.uniform() < 0.5 ? -1 : 1;
          const Eigen::Vector3d half(0.04, 0.03, 0.02);
          Eigen::Vector3d p(rng.uniform(-0.04, 0.04), rng.uniform(-0.03, 0.03), rng.uniform(-0.02, 0.02));
          p[axis] = side * half[axis];
          Eigen::Vector3d n = Eigen::Vector3d::Zero();
          n[axis] = side;
          c = {p, n};
        } else {
          const double a = rng.uniform(0, 2 * std::numbers::pi);
          const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
          c = {0.035 * n + Eigen::Vector3d(0, 0, rng.uniform(0, 0.1)), n};
        }
      }
      out.push_back(t);
    }
    return out;
  }();
  return all;
}

constexpr double kMu = 0.6;

void exact_force_closure(benchmark::State& state) {
  const auto& ts = triplets();
  std::size_t k = 0, closure = 0;
  for (auto _ : state) {
    const bool fc = trigrasp::is_force_closure(ts[k++ & 4095], kMu);
    closure += fc ? 1 : 0;
    benchmark::DoNotOptimize(fc);
  }
  state.counters["closure_fraction"] = static_cast<double>(closure) / static_cast<double>(state.iterations());
}

void wrench_space_force_closure_lp8(benchmark::State& state) {
  const auto& ts = triplets();
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(trigrasp::wrench_space_force_closure(ts[k++ & 4095], kMu, 8));
}

void qhull_epsilon8(benchmark::State& state) {
  const auto& ts = triplets();
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(trigrasp::grasp_wrench_space(ts[k++ & 4095], kMu).epsilon);
}

void objective_evaluate(benchmark::State& state) {
  // The search's inner step: spacing, force closure, then d + w s.
  const auto& ts = triplets();
  trigrasp::GraspObjective<> objective;
  objective.mu = kMu;
  std::size_t k = 0;
  for (auto _ : state) benchmark::DoNotOptimize(objective.evaluate(ts[k++ & 4095]).cost);
}

void costs_only(benchmark::State& state) {
  const auto& ts = triplets();
  const trigrasp::HandSizeCost size;
  const trigrasp::HandShapeCost shape;
  std::size_t k = 0;
  for (auto _ : state) {
    const Triplet& t = ts[k++ & 4095];
    benchmark::DoNotOptimize(size(trigrasp::triangle_area(t)) + shape(t, kMu, 2));
  }
}

}  // namespace

BENCHMARK(exact_force_closure);
BENCHMARK(wrench_space_force_closure_lp8);
BENCHMARK(qhull_epsilon8)->Unit(benchmark::kMicrosecond);
BENCHMARK(objective_evaluate);
BENCHMARK(costs_only);

BENCHMARK_MAIN();
