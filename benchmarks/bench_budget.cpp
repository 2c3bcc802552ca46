// Does plan()'s wall-clock budget hold on a dense cloud, with the machine busy? Single views of a
// soup-can-sized cylinder 30 cm in front of the iCub, made dense by a narrow-angle high-resolution
// camera (1M and 5M points), planned with a 20 ms budget while `--load` threads spin on the same
// cores. Reports, per cloud, the median time of each stage (as plan() reports it), the median and
// worst elapsed time, how often a grasp was found and
// the worst overrun of the budget; and the same plan with the front end's thinning off (the
// baseline: every point sampled, indexed and searched for neighbours). Then the settings that
// once broke the budget in the front end (a 0.5 mm leaf, a 0.1 m or 0.3 m normal radius, a
// 1 mm leaf with a 3 s budget), each with its budget, on the 1M-point cloud: the plan must return
// within its budget plus a small slack, saying deadline_hit when the budget cut it short.
//
//   ./build/benchmarks/trigrasp_bench_budget [--runs n] [--load n] [--budget seconds]
#include "statistics.hpp"

#include <trigrasp/pipeline.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

using namespace trigrasp;
using trigrasp::bench::maximum;
using trigrasp::bench::median;

namespace {

const Eigen::Vector3d kObject(-0.3, 0.0, -0.05);  // root frame

struct Dense {
  const char* name;
  int width, height;
  double fov_deg;
};

sensor::View dense_view(const Dense& d) {
  sensor::Cylinder can;
  can.base = kObject - Eigen::Vector3d(0, 0, 0.05);
  can.radius = 0.03;
  can.height = 0.1;
  sensor::Camera camera = sensor::icub_eyes_looking_at(kObject);
  camera.width = d.width;
  camera.height = d.height;
  camera.horizontal_fov = d.fov_deg * std::numbers::pi / 180.0;
  sensor::NoiseModel noise;
  noise.disparity_sigma_px = 0.3 * d.width / 640.0;  // the same depth noise as the shared views
  noise.max_incidence = 78.0 * std::numbers::pi / 180.0;
  return sensor::render({can}, camera, noise, 7);
}

struct Runs {
  std::vector<double> elapsed;  // seconds, measured outside plan()
  std::vector<double> stage[5];  // seconds per stage, as plan() reports them
  int found = 0;
  std::size_t step = 1;
};

Runs run(const sensor::View& view, PlanOptions o, int runs) {
  Runs r;
  for (int i = 0; i < runs; ++i) {
    o.seed = static_cast<std::uint64_t>(i + 1);
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult result = plan(view.points, o);
    r.elapsed.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    r.found += result.found() ? 1 : 0;
    r.step = result.thinning_step;
    const double st[5] = {result.seconds.sampling, result.seconds.normals, result.seconds.search, result.seconds.hand_ik,
                          result.seconds.arm_ik};
    for (int k = 0; k < 5; ++k) r.stage[k].push_back(st[k]);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 20, load = 2;
  double budget = 0.02;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--runs")) runs = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--load")) load = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--budget")) budget = std::atof(argv[i + 1]);
  }
  std::atomic<bool> stop{false};
  std::vector<std::thread> spinners;
  for (int i = 0; i < load; ++i) {
    spinners.emplace_back([&stop] {
      volatile double x = 1.0;
      while (!stop.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
    });
  }
  std::printf("plan() with a %.0f ms budget, %d runs per cloud, %d busy threads on %u cores\n\n", budget * 1e3, runs, load,
              std::thread::hardware_concurrency());
  std::printf("| cloud | points | front end | k | sampling | normals | search | hand IK | arm IK | median ms | worst ms | worst overrun ms | found |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Dense& d : {Dense{"1M", 1600, 1200, 12.0}, Dense{"5M", 3600, 2700, 12.0}}) {
    const sensor::View view = dense_view(d);
    PlanOptions o;
    o.viewpoint = sensor::icub_eyes_looking_at(kObject).position;
    o.mu = std::tan(0.8);
    o.time_budget = budget;
    const Runs thin = run(view, o, runs);
    o.front_end.points_per_second.reset();  // baseline: every point
    const Runs all = run(view, o, std::max(1, runs / 5));
    for (const auto& [label, r] : {std::pair{"thinned", &thin}, std::pair{"every point", &all}}) {
      std::printf("| %s | %zu | %s | %zu | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %d of %zu |\n", d.name,
                  view.points.size(), label, r->step, median(r->stage[0]) * 1e3, median(r->stage[1]) * 1e3, median(r->stage[2]) * 1e3,
                  median(r->stage[3]) * 1e3, median(r->stage[4]) * 1e3, median(r->elapsed) * 1e3, maximum(r->elapsed) * 1e3, std::max(0.0, maximum(r->elapsed) - budget) * 1e3, r->found,
                  r->elapsed.size());
    }
    std::printf("| %s | | ratio of medians (every point / thinned) | | | | | | | %.1fx | | | |\n", d.name, median(all.elapsed) / median(thin.elapsed));
  }

  std::printf("\n1M points, settings that stress the front end (%d busy threads)\n\n", load);
  std::printf("| settings | budget s | median ms | worst ms | worst overrun ms | deadline hit | found |\n|---|---|---|---|---|---|---|\n");
  const sensor::View dense = dense_view(Dense{"1M", 1600, 1200, 12.0});
  struct Stress {
    const char* label;
    double leaf, radius, budget;
  };
  for (const Stress& st : {Stress{"--leaf 0.0005", 0.0005, 0.0, 1.0}, Stress{"--radius 0.1", 0.0, 0.1, 1.0},
                           Stress{"--radius 0.3 --budget 0.1", 0.0, 0.3, 0.1}, Stress{"--leaf 0.001 --budget 3", 0.001, 0.0, 3.0}}) {
    PlanOptions o;
    o.viewpoint = sensor::icub_eyes_looking_at(kObject).position;
    o.time_budget = st.budget;
    if (st.leaf > 0.0) o.front_end.voxel_leaf = st.leaf;
    if (st.radius > 0.0) o.front_end.normal_radius = st.radius;
    std::vector<double> elapsed;
    int hit = 0, found = 0;
    const int stress_runs = std::max(1, runs / 4);
    for (int i = 0; i < stress_runs; ++i) {
      o.seed = static_cast<std::uint64_t>(i + 1);
      const auto t0 = std::chrono::steady_clock::now();
      const PlanResult result = plan(dense.points, o);
      elapsed.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      hit += result.deadline_hit ? 1 : 0;
      found += result.found() ? 1 : 0;
    }
    std::printf("| %s | %.1f | %.0f | %.0f | %.1f | %d of %d | %d of %d |\n", st.label, st.budget, median(elapsed) * 1e3,
                maximum(elapsed) * 1e3, std::max(0.0, maximum(elapsed) - st.budget) * 1e3, hit, stress_runs, found, stress_runs);
  }
  stop = true;
  for (auto& t : spinners) t.join();
}
