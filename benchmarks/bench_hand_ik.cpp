// Hand IK on triplets found on real data (paper Table II): for every single view of the YCB
// meshes (../shared/data/views), the swarm's best triplets for the iCub's shapes (1 and 2, K = 3
// each, mu 0.6, voxel leaf 1 cm as the authors used, d(T) aimed at the planner's area_fraction of
// a_max: 0.5; --area-fraction 1 is the paper's), solved with the right and the left iCub hand
// against the view's ellipsoid. Prints, per object and overall: triplets, IK successes and
// failures, mean pad-to-target distance (mm), mean angle between each pad's force and the contact
// normal (rad; pi is ideal), and the median time per triplet and hand (all six finger assignments).
//
//   ./build/benchmarks/trigrasp_bench_hand_ik [data_dir] [--area-fraction F]
//
// Paper (IPOPT): 500 ms per triplet; 3.1-4.4 mm; 2.13-2.36 rad. Targets: median under 2 ms per
// triplet, distance under 1 mm, angle above 2.8 rad.
#include <trigrasp/hand/icub_hand.hpp>
#include <trigrasp/ik/hand_ik.hpp>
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

}  // namespace

int main(int argc, char** argv) {
  std::string data_dir = TRIGRASP_BENCH_DATA_DIR;
  double area_fraction = PlanOptions{}.area_fraction;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--area-fraction") && i + 1 < argc) area_fraction = std::atof(argv[++i]);
    else data_dir = argv[i];
  }
  std::vector<std::filesystem::path> files = bench::view_files(data_dir);

  HandIkOptions ik_options;
  if (const char* passes = std::getenv("TRIGRASP_IK_PASSES")) ik_options.min_passes = ik_options.starts = std::atoi(passes);
  const HandIk<IcubRightHand> right(IcubRightHand{}, ik_options);
  const HandIk<IcubLeftHand> left(IcubLeftHand{}, ik_options);
  std::map<std::string, Tally> per_object, chosen_per_object;
  for (const auto& path : files) {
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

    SearchOptions so;
    so.keep = 3;
    so.seed = 7;
    auto objective = objective_for(IcubRightHand{}, 0.6, 2);
    objective.size_cost.a_max *= area_fraction;
    const auto results = search_shapes(Dpso{}, contacts, objective, realisable_shapes(IcubRightHand{}), so);
    // Every IK problem counts in the first table; the view's chosen grasp (the successful
    // solution of lowest cost, as the planner chooses) in the second, like the paper's Table II.
    std::optional<HandIkSolution<8>> chosen;
    auto consider = [&](const HandIkSolution<8>& s) {
      per_object[object].add(s);
      if (s.success() && (!chosen || s.cost < chosen->cost)) chosen = s;
    };
    for (const auto& r : results) {
      for (const auto& t : r.best) {
        const Triplet triplet = contacts.triplet(t.indices);
        consider(right.solve(triplet, ellipsoid));
        consider(left.solve(triplet, ellipsoid));
      }
    }
    if (chosen) chosen_per_object[object].add(*chosen);
    else ++chosen_per_object[object].failed;
  }
  std::printf("d(T) aimed at %.2f of a_max (%.6f m^2)\n\n", area_fraction, area_fraction * IcubRightHand{}.max_triangle_area());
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
  std::printf("\n\nThe chosen grasp per view (lowest IK cost among the successes), as in the paper's Table II:\n\n");
  std::printf("| object | views with a grasp | views without | mean distance mm | mean angle rad | median ms of the chosen solve |\n");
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
  return 0;
}
