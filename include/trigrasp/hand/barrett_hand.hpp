// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The Barrett BH8-280, from Barrett's DH table (GraspIt! model): palm frame at the palm's
// centre, fingers 1 and 2 on a spread joint, finger 3 (the thumb) fixed opposite them.
// Four actuated joints, radians:
//   0 spread s [0, 180] deg (fingers 1 and 2 turn together, in opposite senses)
//   1, 2, 3 proximal flexion of fingers 1, 2, 3 [0, 140] deg; each distal link follows its
//   proximal at 1/3 (plus 42.46 deg), the hand's fixed transmission.
// The pad centre sits 50 mm along the distal link (which reaches 59 mm), on the link's axis;
// the pad pushes along the link frame's y axis (the sense in which the finger closes).
// The Barrett hand can set all three fingers facing each other (shape 3), which the iCub cannot.
// Numbers: ../shared/reference/robot-kinematics.md.
#pragma once

#include "hand_model.hpp"

#include <numbers>
#include <string>
#include <vector>

namespace trigrasp {

class BarrettHand {
 public:
  static constexpr int kActuatedJoints = 4;
  using Joints = Eigen::Matrix<double, kActuatedJoints, 1>;

  BarrettHand() {
    constexpr double pi = std::numbers::pi, deg = pi / 180.0, mm = 1e-3;
    auto translation = [](double x, double y, double z) {
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      t.translation() << x, y, z;
      return t;
    };
    auto rot = [](double angle, const Eigen::Vector3d& axis) {
      return Eigen::Isometry3d(Eigen::AngleAxisd(angle, axis));
    };
    for (int f = 0; f < 2; ++f) {
      auto& finger = fingers_[static_cast<std::size_t>(f)];
      finger.base = f == 0 ? translation(25 * mm, 0, -3.32 * mm) * rot(pi, Eigen::Vector3d::UnitY())
                           : translation(-25 * mm, 0, -3.32 * mm);
      finger.add_link({50 * mm, 0.0, (f == 0 ? -1.0 : 1.0) * pi / 2, 90 * deg}, {{0, 1.0}});
      finger.add_link({70 * mm, -0.8 * mm, 0.0, -2.46 * deg}, {{1 + f, 1.0}});
      finger.add_link({0.0, 0.2 * mm, 0.0, 42.46 * deg}, {{1 + f, 1.0 / 3.0}});
    }
    auto& thumb = fingers_[2];
    thumb.base = translation(0.8 * mm, -50 * mm, -3.05 * mm) * rot(-pi / 2, Eigen::Vector3d::UnitY()) *
                 rot(-pi / 2, Eigen::Vector3d::UnitZ());
    thumb.add_link({70 * mm, 0.0, 0.0, -2.46 * deg}, {{3, 1.0}});
    thumb.add_link({0.0, 0.2 * mm, 0.0, 42.46 * deg}, {{3, 1.0 / 3.0}});
    for (auto& f : fingers_) {
      f.pad_in_last = Eigen::Vector3d(50 * mm, 0, 0);
      f.push_in_last = Eigen::Vector3d::UnitY();
    }
    lower_.setZero();
    upper_ << pi, 140 * deg, 140 * deg, 140 * deg;
  }

  std::string name() const { return "barrett-bh8-280"; }
  std::array<const char*, 3> finger_names() const { return {"finger1", "finger2", "thumb"}; }
  /// The Barrett URDF's names of the joints that carry the four actuated ones (spread, and the
  /// proximal flexion of fingers 1, 2 and 3).
  std::vector<std::string> actuated_joint_names() const { return {"bh_j11_joint", "bh_j12_joint", "bh_j22_joint", "bh_j32_joint"}; }
  Joints lower_limits() const { return lower_; }
  Joints upper_limits() const { return upper_; }
  double fingertip_radius() const { return 0.008; }    ///< half the distal link's thickness
  double max_triangle_area() const { return 0.006; }   ///< m^2: a larger hand than the iCub's
  SpacingLimits spacing() const { return SpacingLimits{0.015, 0.16, 0.12}; }
  bool can_realise(int shape) const { return shape >= 1 && shape <= 3; }
  const DhFinger<kActuatedJoints>& finger(int i) const { return fingers_[static_cast<std::size_t>(i)]; }

  HandState<kActuatedJoints> fingertips(const Joints& q) const {
    return {fingers_[0].state(q), fingers_[1].state(q), fingers_[2].state(q)};
  }
  /// spread (finger 1), spread (finger 2), proximal and distal of fingers 1, 2, 3, radians.
  Eigen::VectorXd kinematic_joints(const Joints& q) const {
    constexpr double d0 = 42.46 * std::numbers::pi / 180.0;
    Eigen::VectorXd k(8);
    k << q[0], q[0], q[1], q[1] / 3 + d0, q[2], q[2] / 3 + d0, q[3], q[3] / 3 + d0;
    return k;
  }
  /// Palm: a capsule across the palm disc; phalanges: 10 mm capsules along the links.
  std::vector<Capsule> capsules(const Joints& q) const {
    std::vector<Capsule> out;
    out.push_back(Capsule{Eigen::Vector3d(0, 0.02, -0.04), Eigen::Vector3d(0, -0.02, -0.04), 0.04, "palm"});
    for (int i = 0; i < 3; ++i) append_finger_capsules(fingers_[static_cast<std::size_t>(i)], q, 0.01, finger_names()[static_cast<std::size_t>(i)], out);
    return out;
  }

  /// The Jacobians of capsules(q)'s ends (the palm's are zero), same order.
  std::vector<CapsuleJacobian<kActuatedJoints>> capsule_jacobians(const Joints& q) const {
    std::vector<CapsuleJacobian<kActuatedJoints>> out;
    out.push_back({Eigen::Matrix<double, 3, kActuatedJoints>::Zero(), Eigen::Matrix<double, 3, kActuatedJoints>::Zero()});
    for (const auto& finger : fingers_) append_finger_capsule_jacobians(finger, q, out);
    return out;
  }

 private:
  std::array<DhFinger<kActuatedJoints>, 3> fingers_{};
  Joints lower_, upper_;
};

}  // namespace trigrasp
