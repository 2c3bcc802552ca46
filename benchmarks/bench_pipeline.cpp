// The whole planner on the shared single views of the YCB meshes (../shared/data/views, iCub root
// frame, 4,700-11,900 points each) and on the real milk.pcd: time per stage and in total (the
// median over `--repeat` runs per cloud), whether a grasp was found, and why not.
//
//   ./build/benchmarks/trigrasp_bench_pipeline [data_dir] [--repeat n] [--threads n] [--stagnation n]
//       [--area-fraction f] [--mid-range-ik-starts] [--start-samples n] [--clearance | --no-clearance] [--reserve r]
//
// --stagnation sets the swarm's stagnation limit (iterations without a better best), to weigh
// the search's time against the cost it reaches ("best cost": the lowest search cost over the
// shapes, median over the repeats; lower is better). --area-fraction sets CandidateSearchOptions::area_fraction
// (1: the paper's d(T); with --stagnation 400 these are the previous release's search settings).
// --mid-range-ik-starts: the hand IK's first pass starts from mid-range joints, not from the
// sampled configurations (HandIkOptions::start_samples 0, the previous default); --start-samples
// sets how many configurations the hand IK samples for its starts.
//
// The same plans also go through one Planner made before the first (the hands' sampled start
// configurations made once, as a perception loop would), alternating with plan(), and the two
// medians are compared.
//
// Paper: 4-5 s per plan. Target: under 50 ms median on 2 cores.
#include "shared_data.hpp"
#include "statistics.hpp"

#include <trigrasp/io/pcd.hpp>
#include <trigrasp/pipeline.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <limits>
#include <string>
#include <vector>

using namespace trigrasp;
using trigrasp::bench::median;

int main(int argc, char** argv) {
  std::string data_dir = TRIGRASP_BENCH_DATA_DIR;
  int repeat = 5;
  unsigned threads = 0;
  long stagnation = -1;
  double area_fraction = PlanOptions{}.search.area_fraction;
  bool mid_range_starts = false;
  int clearance = -1;  // -1: the planner's default
  int reserve = -1;    // -1: the planner's default
  int start_samples = -1;  // -1: the hand IK's default
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threads = static_cast<unsigned>(std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--stagnation") && i + 1 < argc) stagnation = std::atol(argv[++i]);
    else if (!std::strcmp(argv[i], "--area-fraction") && i + 1 < argc) area_fraction = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--mid-range-ik-starts")) mid_range_starts = true;
    else if (!std::strcmp(argv[i], "--clearance")) clearance = 1;
    else if (!std::strcmp(argv[i], "--reserve") && i + 1 < argc) reserve = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-clearance")) clearance = 0;
    else if (!std::strcmp(argv[i], "--start-samples") && i + 1 < argc) start_samples = std::atoi(argv[++i]);
    else data_dir = argv[i];
  }
  std::vector<std::filesystem::path> files = bench::view_files(data_dir);
  files.push_back(std::filesystem::path(data_dir) / "clouds/milk.pcd");

  std::printf("| cloud | points | contacts | sampling ms | normals ms | search ms | hand IK ms | arm IK ms | total ms | best cost | grasp |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> totals, stage[5], planner_totals;
  int found = 0;
  // The same plans through a Planner made once (the hands sampled at its construction, not in
  // every plan), timed in the same run, alternating with plan().
  std::optional<decltype(make_planner(icub_manipulators()))> planner;
  Dpso swarm;  // the searcher owns its settings: --stagnation changes this one
  if (stagnation > 0) swarm.parameters.stagnation_iterations = static_cast<std::size_t>(stagnation);
  for (const auto& path : files) {
    const io::CloudFile cloud = io::read_pcd(path.string());
    PlanOptions o;
    o.threads = threads;
    o.search.area_fraction = area_fraction;
    if (clearance >= 0) o.hand_ik.phalanx_clearance = clearance == 1;
    if (reserve >= 0) o.fallbacks.reserve_triplets_per_shape = static_cast<std::size_t>(reserve);
    if (start_samples >= 0) o.hand_ik.start_samples = start_samples;
    if (mid_range_starts) {  // the hand IK's previous first pass
      o.hand_ik.start_samples = 0;
      o.hand_ik.screening_starts = 1;
      o.hand_ik.screening_evaluations = 25;
    }
    if (cloud.viewpoint) o.viewpoint = cloud.viewpoint->position;
    if (path.filename() == "milk.pcd") {
      // Camera frame (z forward, 0.7-0.9 m): put the camera at the iCub's eyes looking down at
      // the table, so that the carton sits in front of the robot.
      Eigen::Isometry3d camera = Eigen::Isometry3d::Identity();
      camera.translation() << -0.06, 0.0, 0.36;
      const Eigen::Vector3d forward = Eigen::Vector3d(-0.8, 0.0, -0.6).normalized();
      const Eigen::Vector3d right = Eigen::Vector3d(0, 1, 0).cross(forward).normalized().cross(forward).normalized();
      camera.linear().col(2) = forward;
      camera.linear().col(0) = -right;
      camera.linear().col(1) = forward.cross(-right);
      o.cloud_to_root = camera;
      o.viewpoint = Eigen::Vector3d::Zero();
    }
    if (!planner) planner.emplace(make_planner(icub_manipulators(), o.hand_ik, swarm));
    std::vector<double> t[6], best_cost, reused;
    PlanResult last;
    for (int r = 0; r < repeat; ++r) {
      reused.push_back(planner->plan(cloud.points, o).seconds.total * 1e3);
      last = plan_with(cloud.points, o, icub_manipulators(), swarm);
      t[0].push_back(last.seconds.sampling * 1e3);
      t[1].push_back(last.seconds.normals * 1e3);
      t[2].push_back(last.seconds.search * 1e3);
      t[3].push_back(last.seconds.hand_ik * 1e3);
      t[4].push_back(last.seconds.arm_ik * 1e3);
      t[5].push_back(last.seconds.total * 1e3);
      double lowest = std::numeric_limits<double>::infinity();
      for (const auto& run : last.searches) {
        if (run.found()) lowest = std::min(lowest, run.best.front().evaluation.cost);
      }
      best_cost.push_back(lowest);
    }
    found += last.found();
    totals.push_back(median(t[5]));
    planner_totals.push_back(median(reused));
    for (int s = 0; s < 5; ++s) stage[s].push_back(median(t[s]));
    std::printf("| %s | %zu | %zu | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | %.4g | %s |\n", path.stem().c_str(), cloud.points.size(),
                last.contacts, median(t[0]), median(t[1]), median(t[2]), median(t[3]), median(t[4]), median(t[5]), median(best_cost),
                last.found() ? (last.best().manipulator_label + " hand").c_str() : (std::string("none: ") + to_string(last.failed_stage)).c_str());
    std::fflush(stdout);
  }
  std::printf("| **median** | | | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f | | %d of %zu |\n", median(stage[0]), median(stage[1]), median(stage[2]),
              median(stage[3]), median(stage[4]), median(totals), found, files.size());
  std::printf("\n(hand and arm IK times are summed over the IK tasks, which run on the worker threads; total is wall clock)\n");
  std::printf("\nThe same plans through one Planner made before the first (make_planner): median %.2f ms against plan()'s %.2f ms"
              " in the same run (ratio %.2f).\n",
              median(planner_totals), median(totals), median(totals) / median(planner_totals));
  return 0;
}
