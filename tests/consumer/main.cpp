// Uses the installed headers: normals and sampling on a tiny synthetic plane.
#include <trigrasp/hand/icub_hand.hpp>
#include <trigrasp/ik/hand_ik.hpp>
#include <trigrasp/io/pcd.hpp>
#include <trigrasp/quality.hpp>
#include <trigrasp/core.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  std::vector<Eigen::Vector3f> plane;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) plane.emplace_back(0.001F * i, 0.001F * j, 0.5F);
  }
  const auto normals = trigrasp::estimate_normals(plane, {});
  const auto sample = trigrasp::voxel_sample(plane, 0.01);
  std::printf("trigrasp %s: %zu valid normals, %zu voxels\n", trigrasp::kVersion, normals.valid_count, sample.size());
  // Three fingers 120 degrees apart around a sphere: force closure, with a positive epsilon.
  trigrasp::Triplet t;
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0943951023931953 * i;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
    t[static_cast<std::size_t>(i)] = {0.04 * n, n};
  }
  const bool fc = trigrasp::is_force_closure(t, 0.5);
  const double epsilon = trigrasp::grasp_wrench_space(t, 0.5).epsilon;
  std::printf("force closure %d, epsilon %.3f\n", fc ? 1 : 0, epsilon);
  // The io component (liblzf): a compressed PCD round trip.
  trigrasp::io::CloudFile file;
  file.points = plane;
  const bool pcd_ok = trigrasp::io::parse_pcd(trigrasp::io::format_pcd(file)).points == plane;
  // The ik component (NLopt): the iCub hand on pads made by its own forward kinematics.
  const trigrasp::IcubRightHand hand;
  const auto q = ((hand.lower_limits() + hand.upper_limits()) / 2).eval();
  const auto tips = hand.fingertips(q);
  trigrasp::Triplet pads;
  for (std::size_t f = 0; f < 3; ++f) pads[f] = {tips[f].position + hand.fingertip_radius() * tips[f].push, -tips[f].push};
  const auto ik = trigrasp::HandIk<trigrasp::IcubRightHand>(hand).solve(pads, trigrasp::Ellipsoid::sphere(pads[0].position, 0.001));
  std::printf("pcd round trip %d, hand IK %s\n", pcd_ok ? 1 : 0, ik.success() ? "success" : ik.reason.c_str());
  // The plane z = 0.5 seen from the origin: every normal is -z.
  return normals.valid_count == plane.size() && normals.normal[0].z() < -0.999 && sample.size() == 16 && fc &&
                 epsilon > 0.0 && pcd_ok && ik.success()
             ? 0
             : 1;
}
