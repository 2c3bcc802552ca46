// Hand IK on triplets found on real data (paper Table II): for every single view of the YCB
// meshes (../shared/data/views) and each of --search-seeds swarm seeds (5; seeds 7, 8, ...), the
// swarm's best triplets for the iCub's shapes (1 and 2, K = 3 each, mu 0.6, voxel leaf 1 cm as
// the authors used, d(T) aimed at the planner's area_fraction of a_max: 0.5; --area-fraction 1 is
// the paper's), solved with the right and the left iCub hand
// against the view's ellipsoid. Prints, per object and overall: triplets, IK successes and
// failures, mean pad-to-target distance (mm), mean angle between each pad's force and the contact
// normal (rad; pi is ideal), and the median time per triplet and hand (all six finger assignments);
// then, as in the paper's Table II (the grasps carried out), the same for the chosen grasp of each
// view and seed: the lowest IK cost over its triplets and both hands.
//
//   ./build/benchmarks/trigrasp_bench_hand_ik [data_dir] [--area-fraction F] [--search-seeds S] [--repeat R] ...
//
// Paper (IPOPT): 500 ms per triplet; 3.1-4.4 mm; 2.13-2.36 rad. Targets: median under 2 ms per
// triplet, distance under 1 mm, angle above 2.8 rad. Where IPOPT was found at configure time
// (coinor-libipopt-dev), a third run solves the same problems with the same starts and IPOPT as
// the local solver (IpoptSolver), and the ratio of the median times is printed.
#include <trigrasp/hand/icub_hand.hpp>
#include <trigrasp/ik/hand_ik.hpp>
#if TRIGRASP_HAVE_IPOPT
#include <trigrasp/ik/ipopt_solver.hpp>
#endif
#include "shared_data.hpp"

#include <trigrasp/io/pcd.hpp>
#include <trigrasp/normals.hpp>
#include <trigrasp/pipeline.hpp>
#include <trigrasp/sampling.hpp>
#include <trigrasp/search/dpso.hpp>
#include <trigrasp/search/shapes.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

using namespace trigrasp;

namespace {

struct Tally {
  int triplets = 0, solved = 0, failed = 0;
  double distance_sum = 0.0, angle_sum = 0.0;
  int fingers = 0;
  std::vector<double> ms;
  std::map<std::string, int> reasons;

  template <class S>
  void add(const S& s) {
    ++triplets;
    ms.push_back(s.seconds * 1e3);
    if (!s.success()) {
      ++failed;
      ++reasons[to_string(s.status)];
      return;
    }
    ++solved;
    for (int f = 0; f < 3; ++f) {
      distance_sum += s.position_error[static_cast<std::size_t>(f)];
      angle_sum += s.force_normal_angle[static_cast<std::size_t>(f)];
      ++fingers;
    }
  }
  void merge(const Tally& o) {
    triplets += o.triplets;
    solved += o.solved;
    failed += o.failed;
    distance_sum += o.distance_sum;
    angle_sum += o.angle_sum;
    fingers += o.fingers;
    ms.insert(ms.end(), o.ms.begin(), o.ms.end());
    for (const auto& [r, n] : o.reasons) reasons[r] += n;
  }
  double median_ms() const {
    if (ms.empty()) return 0.0;
    auto v = ms;
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
  void print(const std::string& name) const {
    std::printf("| %s | %d | %d | %d | %.3f | %.3f | %.2f |\n", name.c_str(), triplets, solved, failed,
                fingers ? distance_sum / fingers * 1e3 : 0.0, fingers ? angle_sum / fingers : 0.0, median_ms());
  }
};

struct Problem {
  std::string object;
  std::size_t trial = 0;  // view x search seed
  Triplet triplet;
  Ellipsoid ellipsoid;
  bool has_triplet = true;  // false: a view where the swarm found none (counted, not solved)
};

// One configuration of the solver: its tallies over every IK problem and over the chosen grasp
// per trial (view and search seed).
struct Run {
  std::string label;
  HandIkOptions options;
  std::map<std::string, Tally> per_object, chosen_per_object;
  std::vector<double> evaluations;

  void print() const {
    std::printf("\n### %s\n\n", label.c_str());
    std::printf("| object | IK problems (triplet x hand) | solved | failed | mean distance mm | mean angle rad | median ms per triplet |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    Tally all;
    for (const auto& [name, t] : per_object) {
      t.print(name);
      all.merge(t);
    }
    all.print("**all**");
    std::printf("\nFailures by reason:");
    for (const auto& [r, n] : all.reasons) std::printf(" %s: %d;", r.c_str(), n);
    std::printf("\nMean objective evaluations per triplet: %.0f\n", evaluations.empty() ? 0.0 : std::accumulate(evaluations.begin(), evaluations.end(), 0.0) / static_cast<double>(evaluations.size()));
    std::printf("\nThe chosen grasp per view and search seed (lowest IK cost among the successes), as in the paper's Table II:\n\n");
    std::printf("| object | trials with a grasp | trials without | mean distance mm | mean angle rad | median ms of the chosen solve |\n");
    std::printf("|---|---|---|---|---|---|\n");
    Tally chosen_all;
    for (const auto& [name, t] : chosen_per_object) {
      std::printf("| %s | %d | %d | %.3f | %.3f | %.2f |\n", name.c_str(), t.solved, t.failed, t.fingers ? t.distance_sum / t.fingers * 1e3 : 0.0,
                  t.fingers ? t.angle_sum / t.fingers : 0.0, t.median_ms());
      chosen_all.merge(t);
    }
    std::printf("| **all** | %d | %d | %.3f | %.3f | %.2f |\n", chosen_all.solved, chosen_all.failed,
                chosen_all.fingers ? chosen_all.distance_sum / chosen_all.fingers * 1e3 : 0.0,
                chosen_all.fingers ? chosen_all.angle_sum / chosen_all.fingers : 0.0, chosen_all.median_ms());
  }
  double median_ms() const {
    Tally all;
    for (const auto& [name, t] : per_object) all.merge(t);
    return all.median_ms();
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string data_dir = TRIGRASP_BENCH_DATA_DIR;
  double area_fraction = PlanOptions{}.search.area_fraction;
  int repeat = 3;
  int search_seeds = 5;
  HandIkOptions ik_options;
  auto usage = [&]() {
    std::fprintf(stderr,
                 "usage: trigrasp_bench_hand_ik [data_dir] [--area-fraction F] [--repeat R] [--search-seeds S] [--start-samples N]\n"
                 "         [--screening-starts S] [--screening-evaluations E] [--passes P] [--screened-keep K]\n"
                 "         [--position-tolerance M]\n"
                 "         [--pads-within-tolerance]\n"
                 "Solves the swarm's triplets on every view with the given solver options and, in the same run,\n"
                 "with the baseline (the first pass from mid-range joints: --start-samples 0 --screening-starts 1\n"
                 "--screening-evaluations 25). Each solve is timed R times (median).\n");
    std::exit(2);
  };
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--area-fraction") && has_value) area_fraction = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && has_value) repeat = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--search-seeds") && has_value) search_seeds = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--start-samples") && has_value) ik_options.start_samples = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--screening-starts") && has_value) ik_options.screening_starts = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--screening-evaluations") && has_value) ik_options.screening_evaluations = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--position-tolerance") && has_value) ik_options.position_tolerance = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--pads-within-tolerance")) ik_options.pads_as_equalities = false;
    else if (!std::strcmp(argv[i], "--screened-keep") && has_value) ik_options.screened_keep = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--passes") && has_value) ik_options.min_passes = ik_options.starts = std::atoi(argv[++i]);
    else if (argv[i][0] == '-') usage();
    else data_dir = argv[i];
  }
  std::vector<std::filesystem::path> files = bench::view_files(data_dir);

  // The triplets: the swarm's best for each shape on every view, as the planner finds them.
  std::vector<Problem> problems;
  for (std::size_t v = 0; v < files.size(); ++v) {
    const auto& path = files[v];
    const io::CloudFile view = io::read_pcd(path.string());
    const std::string object = path.stem().string().substr(0, path.stem().string().find('_'));
    const KdTree tree(view.points);
    const auto sample = voxel_sample(view.points, 0.01);
    NormalOptions no;
    no.viewpoint = view.viewpoint->position;
    const auto normals = estimate_normals(tree, std::span<const PointIndex>(sample.indices), no);
    const ContactSet contacts = ContactSet::from_sample(view.points, sample, normals);
    // The object's ellipsoid from the view's points (what the planner knows).
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : view.points) mean += p.cast<double>();
    mean /= static_cast<double>(view.points.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : view.points) cov += (p.cast<double>() - mean) * (p.cast<double>() - mean).transpose();
    cov /= static_cast<double>(view.points.size());
    const Ellipsoid ellipsoid = Ellipsoid::from_covariance(mean, cov);

    // One trial per search seed: the swarm's best triplets differ from seed to seed, and the
    // chosen grasp of a single seed's 18 views moves the mean angle by a few hundredths.
    for (int seed = 0; seed < search_seeds; ++seed) {
      SearchOptions so;
      so.keep = 3;
      so.seed = 7 + static_cast<std::uint64_t>(seed);
      auto objective = objective_for(IcubRightHand{}, 0.6, 2);
      objective.size_cost.a_max *= area_fraction;
      const auto results = search_shapes(Dpso{}, contacts, objective, realisable_shapes(IcubRightHand{}), so);
      const std::size_t trial = v * static_cast<std::size_t>(search_seeds) + static_cast<std::size_t>(seed);
      bool any = false;
      for (const auto& r : results) {
        for (const auto& t : r.best) {
          problems.push_back({object, trial, contacts.triplet(t.indices), ellipsoid, true});
          any = true;
        }
      }
      if (!any) problems.push_back({object, trial, {}, ellipsoid, false});
    }
  }

  HandIkOptions baseline = ik_options;
  baseline.start_samples = 0;
  baseline.screening_starts = 1;
  baseline.screening_evaluations = 25;
  std::vector<Run> runs{{"these options", ik_options, {}, {}, {}}, {"baseline: first pass from mid-range joints", baseline, {}, {}, {}}};
#if TRIGRASP_HAVE_IPOPT
  runs.push_back({"IPOPT: these options, IPOPT as the local solver", ik_options, {}, {}, {}});
#endif
  auto solve_every = [&](Run& run, const auto& right, const auto& left, int repeats) {
    std::optional<HandIkSolution<8>> chosen;
    for (std::size_t k = 0; k < problems.size(); ++k) {
      const Problem& pr = problems[k];
      if (pr.has_triplet) {
        for (int hand = 0; hand < 2; ++hand) {
          std::vector<double> seconds;
          HandIkSolution<8> s;
          for (int r = 0; r < repeats; ++r) {
            s = hand == 0 ? right.solve(pr.triplet, pr.ellipsoid) : left.solve(pr.triplet, pr.ellipsoid);
            seconds.push_back(s.seconds);
          }
          std::nth_element(seconds.begin(), seconds.begin() + static_cast<std::ptrdiff_t>(seconds.size() / 2), seconds.end());
          s.seconds = seconds[seconds.size() / 2];
          run.per_object[pr.object].add(s);
          run.evaluations.push_back(s.evaluations);
          if (s.success() && (!chosen || s.cost < chosen->cost)) chosen = s;
        }
      }
      // The trial's last problem: its chosen grasp.
      if (k + 1 == problems.size() || problems[k + 1].trial != pr.trial) {
        if (chosen) run.chosen_per_object[pr.object].add(*chosen);
        else ++run.chosen_per_object[pr.object].failed;
        chosen.reset();
      }
    }
  };
  for (std::size_t r = 0; r < 2; ++r) {  // these options, then the baseline
    solve_every(runs[r], HandIk<IcubRightHand>(IcubRightHand{}, runs[r].options), HandIk<IcubLeftHand>(IcubLeftHand{}, runs[r].options), repeat);
  }
#if TRIGRASP_HAVE_IPOPT
  // The same formulation and starts; IPOPT gets 100x SLSQP's time budget per triplet, so that
  // the comparison is of where each converges, not of who hits the budget first. Timed once
  // per solve (a hundred times slower, its spread matters less).
  HandIkOptions ipopt_options = runs[2].options;
  ipopt_options.time_budget *= 100.0;
  solve_every(runs[2], HandIk<IcubRightHand, IpoptSolver>(IcubRightHand{}, ipopt_options),
              HandIk<IcubLeftHand, IpoptSolver>(IcubLeftHand{}, ipopt_options), 1);
#endif
  std::printf("d(T) aimed at %.2f of a_max (%.6f m^2); each solve timed %d times (median)\n", area_fraction,
              area_fraction * IcubRightHand{}.max_triangle_area(), repeat);
  for (const auto& run : runs) run.print();
  std::printf("\nMedian time per triplet: %.2f ms against the baseline's %.2f ms (ratio %.2f).\n", runs[0].median_ms(), runs[1].median_ms(),
              runs[1].median_ms() / runs[0].median_ms());
#if TRIGRASP_HAVE_IPOPT
  std::printf("IPOPT on the same formulation and starts: %.2f ms per triplet, %.1f times SLSQP's %.2f ms.\n", runs[2].median_ms(),
              runs[2].median_ms() / runs[0].median_ms(), runs[0].median_ms());
#else
  std::printf("(IPOPT not found at configure time: no IPOPT comparison; install coinor-libipopt-dev and reconfigure.)\n");
#endif
  return 0;
}
