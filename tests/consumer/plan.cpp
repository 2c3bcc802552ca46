// Uses the installed package's compiled-once iCub planner (trigrasp::icub_planner): plan() on
// the front half of a sphere in front of the robot, seen from its eyes.
#include <trigrasp/trigrasp.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  const Eigen::Vector3d centre(-0.30, 0.05, 0.05), eyes(-0.05, 0.0, 0.35);
  std::vector<Eigen::Vector3d> cloud;
  for (int i = 0; i < 120; ++i) {
    for (int j = 0; j < 60; ++j) {
      const double theta = 3.141592653589793 * (i + 0.5) / 120.0, phi = 3.141592653589793 * (j + 0.5) / 60.0;
      const Eigen::Vector3d n(std::sin(phi) * std::cos(2 * theta), std::sin(phi) * std::sin(2 * theta), std::cos(phi));
      if (n.dot(eyes - centre) > 0.0) cloud.push_back(centre + 0.035 * n);  // the side the eyes see
    }
  }
  trigrasp::PlanOptions options;
  options.viewpoint = eyes;
  const trigrasp::PlanResult result = trigrasp::plan(cloud, options);
  std::printf("plan on %zu points: %s%s\n", cloud.size(), result.found() ? "a grasp by the " : "no grasp: ",
              result.found() ? result.best().manipulator_label.c_str() : result.reason.c_str());
  // A Manipulator with a default arm, written as users write it (IcubArm's default constructor
  // is not explicit).
  const trigrasp::Manipulator<trigrasp::IcubRightHand, trigrasp::IcubRightArm> right{"r", trigrasp::IcubRightHand{}, {}, Eigen::Isometry3d::Identity()};
  const bool sane = result.contacts >= 3 && (result.found() ? result.best().palm_in_root.matrix().allFinite() : !result.reason.empty());
  return sane && right.arm.name() == "icub-arm-right-v1" ? 0 : 1;
}
