// Paper sec. V-A on real data: on single views of the YCB meshes (../shared/data/views) and the
// real milk.pcd, each sampled to about 500 contacts, the time for the swarm and for random search
// to first reach the exhaustive optimum c*, over 10 seeds; then, at a fixed deadline, the mean
// cost of each relative to c*. Prints Markdown tables; the numbers are medians over the seeds.
//
//   ./build/benchmarks/trigrasp_bench_search_paper [data_dir] [--shape m] [--deadline s] [--cap s]
//
// Paper (octopus, one cloud): swarm 0.65 s vs random search 4.71 s to reach c*; at a 1 s deadline
// random search averaged 180% above c*. Targets here: the swarm reaches c* in >= 9 of 10 seeds,
// median under 20 ms, and at least 5x sooner than random search.
#include "shared_data.hpp"
#include "statistics.hpp"

#include <trigrasp/io/pcd.hpp>
#include <trigrasp/normals.hpp>
#include <trigrasp/sampling.hpp>
#include <trigrasp/search/dpso.hpp>
#include <trigrasp/search/search.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

using namespace trigrasp;
using trigrasp::bench::median;

namespace {

struct Cloud {
  std::string name;
  io::CloudFile file;
};

// The voxel leaf (m) whose sample is closest to `target` points (bisection: counts fall as the leaf grows).
double leaf_for(const io::CloudFile& c, std::size_t target) {
  double lo = 0.0005, hi = 0.05;
  for (int i = 0; i < 30; ++i) {
    const double mid = std::sqrt(lo * hi);
    (voxel_sample(c.points, mid).indices.size() > target ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace

int main(int argc, char** argv) {
  std::string data_dir = TRIGRASP_BENCH_DATA_DIR;
  int shape = 2;             // the iCub's preferred shape (it realises 1 and 2)
  double deadline = 0.005;   // s, for the cost-at-deadline table
  double cap = 2.0;          // s, the longest any run may take to reach c*
  std::size_t target_points = 500;
  const int seeds = 10;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--shape") && i + 1 < argc) shape = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--deadline") && i + 1 < argc) deadline = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--cap") && i + 1 < argc) cap = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--points") && i + 1 < argc) target_points = std::strtoul(argv[++i], nullptr, 10);
    else data_dir = argv[i];
  }
  std::vector<Cloud> clouds;
  const std::vector<std::filesystem::path> files = bench::view_files(data_dir);
  for (const auto& f : files) clouds.push_back({f.stem().string(), io::read_pcd(f.string())});
  clouds.push_back({"milk (real)", io::read_pcd((std::filesystem::path(data_dir) / "clouds/milk.pcd").string())});

  GraspObjective<> objective;  // paper defaults: mu 0.6, w 1, the iCub's spacing and a_max
  objective.desired_shape = shape;

  std::printf("Desired shape %d, mu %.2f, %d seeds, contacts sampled to about %zu, cap %.1f s, deadline %.0f ms\n\n", shape,
              objective.mu, seeds, target_points, cap, deadline * 1e3);
  std::printf("| cloud | points | contacts | c* | exhaustive ms (triplets) | swarm reached | swarm median ms | random reached | random median ms | ratio | swarm cost/c* at deadline | random cost/c* at deadline |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<double> all_swarm, all_random, all_ratio;
  int total_reached = 0, total_runs = 0, clouds_meeting = 0, clouds_with_optimum = 0;
  for (const auto& c : clouds) {
    const double leaf = leaf_for(c.file, target_points);
    const auto sample = voxel_sample(c.file.points, leaf);
    const KdTree tree(c.file.points);
    NormalOptions no;
    if (c.file.viewpoint) no.viewpoint = c.file.viewpoint->position;
    const auto normals = estimate_normals(tree, std::span<const PointIndex>(sample.indices), no);
    const ContactSet contacts = ContactSet::from_sample(c.file.points, sample, normals);

    SearchOptions exhaustive_options;
    exhaustive_options.time_budget = 600.0;
    const SearchResult exact = ExhaustiveSearch{}.run(contacts, objective, exhaustive_options);
    if (!exact.found()) {
      std::printf("| %s | %zu | %zu | none | %.1f (%zu) | - | - | - | - | - | - | - |\n", c.name.c_str(), c.file.points.size(),
                  contacts.size(), exact.seconds * 1e3, exact.evaluations);
      continue;
    }
    ++clouds_with_optimum;
    const double c_star = exact.best[0].evaluation.cost;
    const double tolerance = 1e-12 * std::max(1.0, std::abs(c_star));
    std::vector<double> swarm_ms, random_ms, swarm_rel, random_rel;
    int swarm_reached = 0, random_reached = 0;
    for (int s = 0; s < seeds; ++s) {
      SearchOptions o;
      o.seed = 1000 + static_cast<std::uint64_t>(s);
      o.time_budget = cap;
      o.target_cost = c_star + tolerance;
      Dpso swarm;  // paper defaults, but like random search it keeps going (new epochs) until c* or the cap
      swarm.parameters.run_until_deadline = true;
      swarm.parameters.stagnation_iterations = 400;  // the epoch length this benchmark was written with
      const SearchResult a = swarm.run(contacts, objective, o);
      const bool a_ok = a.found() && a.best[0].evaluation.cost <= c_star + tolerance;
      swarm_reached += a_ok;
      swarm_ms.push_back(a_ok ? a.seconds * 1e3 : cap * 1e3);  // a miss counts as the cap
      const SearchResult b = RandomSearch{}.run(contacts, objective, o);
      const bool b_ok = b.found() && b.best[0].evaluation.cost <= c_star + tolerance;
      random_reached += b_ok;
      random_ms.push_back(b_ok ? b.seconds * 1e3 : cap * 1e3);

      SearchOptions d;
      d.seed = o.seed;
      d.time_budget = deadline;
      Dpso timed;  // paper defaults
      const SearchResult ad = timed.run(contacts, objective, d);
      const SearchResult bd = RandomSearch{}.run(contacts, objective, d);
      // Relative to c*: cost / c* (1 = optimum). Nothing found counts as missing (reported below).
      if (ad.found()) swarm_rel.push_back(ad.best[0].evaluation.cost / c_star);
      if (bd.found()) random_rel.push_back(bd.best[0].evaluation.cost / c_star);
    }
    auto mean = [](const std::vector<double>& v) {
      double s = 0;
      for (double x : v) s += x;
      return v.empty() ? std::nan("") : s / static_cast<double>(v.size());
    };
    const double ms = median(swarm_ms), mr = median(random_ms);
    all_swarm.push_back(ms);
    all_random.push_back(mr);
    all_ratio.push_back(mr / ms);
    total_reached += swarm_reached;
    total_runs += seeds;
    clouds_meeting += (swarm_reached >= 9 && ms < 20.0 && mr / ms >= 5.0);
    std::printf("| %s | %zu | %zu | %.4g | %.1f (%zu) | %d/%d | %.2f | %d/%d | %.1f%s | %.1fx | %.3f (%zu found) | %.3f (%zu found) |\n",
                c.name.c_str(), c.file.points.size(), contacts.size(), c_star, exact.seconds * 1e3, exact.evaluations,
                swarm_reached, seeds, ms, random_reached, seeds, mr, random_reached * 2 <= seeds ? " (cap)" : "", mr / ms,
                mean(swarm_rel), swarm_rel.size(), mean(random_rel), random_rel.size());
    std::fflush(stdout);
  }
  std::printf("\nOverall: swarm reached c* in %d of %d runs; median over clouds of the per-cloud medians: swarm %.2f ms, "
              "random %.2f ms, ratio %.1fx; %d of %d clouds meet all three targets (>= 9/10, < 20 ms, >= 5x).\n",
              total_reached, total_runs, median(all_swarm), median(all_random), median(all_ratio), clouds_meeting,
              clouds_with_optimum);
  return 0;
}
