// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The iCub hand (2014 hand, iKin's iCubFinger; thumb mechanical version "b"), left or right:
// thumb, index and middle finger as standard DH chains from the hand frame (the arm's end
// effector, `r_hand_dh_frame` / `l_hand_dh_frame` in the URDF). Eight actuated joints, as in
// the paper, radians:
//   0 thumb opposition [10, 90] deg   1 thumb proximal [0, 90]   2 thumb distal motor [0, 180]
//   3 index abduction [0, 20]          4 index proximal [0, 90]   5 index distal motor [0, 180]
//   6 middle proximal [0, 90]          7 middle distal motor [0, 180]
// A distal motor drives the medial and distal links equally (d/2 each). The pad centre is the
// end of the 16.8 mm distal link; its z axis is the direction the pad pushes.
// Numbers: ../shared/reference/robot-kinematics.md (robotology/icub-main, BSD-3).
#pragma once

#include "../normals.hpp"
#include "hand_model.hpp"

#include <Eigen/SVD>

#include <numbers>

namespace trigrasp {

enum class Side : std::uint8_t { Right, Left };

inline const char* to_string(Side s) { return s == Side::Right ? "right" : "left"; }

template <Side S = Side::Right>
class IcubHand {
 public:
  static constexpr int kActuatedJoints = 8;
  using Joints = Eigen::Matrix<double, kActuatedJoints, 1>;
  static constexpr Side kSide = S;

  IcubHand() {
    constexpr double pi = std::numbers::pi;
    const double sgn = S == Side::Right ? 1.0 : -1.0;
    // Thumb.
    Eigen::Matrix4d h;
    h << 0.478469, 0.063689, -0.875792, -0.024029759, -0.878095, 0.039246, -0.476873, -0.01193433, 0.004, 0.997198,
        0.074703, -0.00168926, 0, 0, 0, 1;
    if (S == Side::Left) negate(h, {{2, 1}, {0, 2}, {1, 2}, {2, 3}});
    fingers_[0].base = as_isometry(h);
    fingers_[0].add_link({0.0, 0.0, -sgn * pi / 2, 0.0}, {{0, 1.0}});
    fingers_[0].add_link({0.021, sgn * 0.0056, 0.0, 0.0});
    fingers_[0].add_link({0.026, 0.0, 0.0, 0.0}, {{1, 1.0}});
    fingers_[0].add_link({0.022, 0.0, 0.0, 0.0}, {{2, 0.5}});
    fingers_[0].add_link({0.0168, 0.0, -pi / 2, 0.0}, {{2, 0.5}});
    // Index.
    h << 0.898138, 0.439714, 0, 0.00245549, -0.43804, 0.89472, 0.087156, -0.025320433, 0.038324, -0.078278, 0.996195,
        -0.010973325, 0, 0, 0, 1;
    if (S == Side::Left) negate(h, {{2, 0}, {2, 1}, {1, 2}, {2, 3}});
    fingers_[1].base = as_isometry(h);
    fingers_[1].add_link({0.0148, 0.0, sgn * pi / 2, 0.0}, {{3, 1.0}});
    fingers_[1].add_link({0.0259, 0.0, 0.0, 0.0}, {{4, 1.0}});
    fingers_[1].add_link({0.022, 0.0, 0.0, 0.0}, {{5, 0.5}});
    fingers_[1].add_link({0.0168, 0.0, -pi / 2, 0.0}, {{5, 0.5}});
    // Middle.
    h << 1, 0, 0, 0.0178, 0, 0, -1, -0.00830233, 0, 1, 0, -0.0118, 0, 0, 0, 1;
    if (S == Side::Left) negate(h, {{2, 1}, {1, 2}, {2, 3}});
    fingers_[2].base = as_isometry(h);
    fingers_[2].add_link({0.0285, 0.0, 0.0, 0.0}, {{6, 1.0}});
    fingers_[2].add_link({0.024, 0.0, 0.0, 0.0}, {{7, 0.5}});
    fingers_[2].add_link({0.0168, 0.0, -pi / 2, 0.0}, {{7, 0.5}});
    for (auto& f : fingers_) {
      f.pad_in_last = Eigen::Vector3d::Zero();
      f.push_in_last = Eigen::Vector3d::UnitZ();
    }
    const double deg = pi / 180.0;
    lower_ << 10 * deg, 0, 0, 0, 0, 0, 0, 0;
    upper_ << 90 * deg, 90 * deg, 180 * deg, 20 * deg, 90 * deg, 180 * deg, 90 * deg, 180 * deg;
  }

  std::string name() const { return std::string("icub-") + to_string(S); }
  std::array<const char*, 3> finger_names() const { return {"thumb", "index", "middle"}; }
  Joints lower_limits() const { return lower_; }
  Joints upper_limits() const { return upper_; }
  double fingertip_radius() const { return kIcubFingertipRadius; }
  double max_triangle_area() const { return kIcubMaxTriangleArea; }
  SpacingLimits spacing() const { return SpacingLimits{}; }
  /// The thumb opposes the two fingers: one or two counter-overlapping pairs, never three.
  bool can_realise(int shape) const { return shape == 1 || shape == 2; }
  const DhFinger<kActuatedJoints>& finger(int i) const { return fingers_[static_cast<std::size_t>(i)]; }

  HandState<kActuatedJoints> fingertips(const Joints& q) const {
    return {fingers_[0].state(q), fingers_[1].state(q), fingers_[2].state(q)};
  }

  /// Every kinematic joint after coupling, radians, in the order of kinematic_joint_names().
  Eigen::VectorXd kinematic_joints(const Joints& q) const {
    Eigen::VectorXd k(11);
    k << q[0], q[1], q[2] / 2, q[2] / 2, q[3], q[4], q[5] / 2, q[5] / 2, q[6], q[7] / 2, q[7] / 2;
    return k;
  }
  static std::array<const char*, 11> kinematic_joint_names() {
    return {"thumb_oppose", "thumb_proximal", "thumb_medial", "thumb_distal", "index_abduction", "index_proximal",
            "index_medial",  "index_distal",  "middle_proximal", "middle_medial", "middle_distal"};
  }

  /// Palm: one capsule behind the finger bases; phalanges: 7 mm capsules along the links.
  std::vector<Capsule> capsules(const Joints& q) const {
    std::vector<Capsule> out;
    // The palm lies behind the pads (the pads face +z) and reaches back toward the wrist (-x):
    // its inner surface near z = -5 mm, level with the straight fingers' pads.
    out.push_back(Capsule{Eigen::Vector3d(-0.05, -0.005, -0.02), Eigen::Vector3d(0.01, -0.005, -0.02), 0.015, "palm"});
    for (int i = 0; i < 3; ++i) append_finger_capsules(fingers_[static_cast<std::size_t>(i)], q, 0.007, finger_names()[static_cast<std::size_t>(i)], out);
    return out;
  }

 private:
  static Eigen::Isometry3d as_isometry(const Eigen::Matrix4d& h) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    // Orthonormalise: the published rotations carry 6 digits.
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
    t.linear() = svd.matrixU() * svd.matrixV().transpose();
    t.translation() = h.topRightCorner<3, 1>();
    return t;
  }
  static void negate(Eigen::Matrix4d& h, std::initializer_list<std::pair<int, int>> entries) {
    for (const auto& [r, c] : entries) h(r, c) = -h(r, c);
  }

  std::array<DhFinger<kActuatedJoints>, 3> fingers_{};
  Joints lower_, upper_;
};

using IcubRightHand = IcubHand<Side::Right>;
using IcubLeftHand = IcubHand<Side::Left>;

}  // namespace trigrasp
