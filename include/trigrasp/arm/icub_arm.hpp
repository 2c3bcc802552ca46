// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The iCub arm with its torso (iKin's iCubArm), left or right, 10 joints, standard DH:
//   0 torso pitch, 1 torso roll, 2 torso yaw, 3 shoulder pitch, 4 shoulder roll, 5 shoulder yaw,
//   6 elbow, 7 wrist pronosupination, 8 wrist pitch, 9 wrist yaw (radians).
// Base: root (waist) frame, x backwards, y to the robot's right, z up. The end effector is the
// hand frame of IcubHand (`r_hand_dh_frame`). The hardware version (1.0, iKin's default; 1.7; 2.0)
// changes rows 7 and 9. iKin's shoulder and elbow cable constraints are linear_constraints()
// (on by default; `with_cable_constraints = false` drops them).
// Numbers: ../shared/reference/robot-kinematics.md (robotology/icub-main, BSD-3).
//
// V2_5 is the robot of robotology/icub-models' iCubGazeboV2_5 URDF (CC BY-SA 4.0), whose arm is
// not iKin's v2: fitted to that URDF's chain from root_link to the hand frame over its joint
// space (residual below 1e-7 m and 1e-6 rad), it has a 6.8 mm longer upper arm (row 5
// d 0.15906), a shorter shoulder offset (row 3 d 0.106989), forearm 0.1423, and a hand frame
// at (0.059234, 0.0016948, 0.0250567) m from the wrist yaw axis where v2 has (0.0625, 0,
// 0.02598); its joint limits are the URDF's. That is why v2 differs from the URDF by up to
// 10 mm (mean 7 mm) rather than the reference's 6 mm (tests/test_data_urdf.cpp).
#pragma once

#include "../kinematics/dh.hpp"
#include "../kinematics/side.hpp"
#include "arm_model.hpp"

#include <array>
#include <numbers>
#include <string>
#include <vector>
#include <utility>

namespace trigrasp {

enum class IcubArmVersion : std::uint8_t {
  V1,    ///< iKin's default (hardware 1.0)
  V1_7,  ///< iKin v1.7: longer forearm (row 7)
  V2,    ///< iKin v2: rows 7 and 9
  V2_5,  ///< the iCubGazeboV2_5 URDF of robotology/icub-models (see the header comment)
};

/// The iCub arm of either side, the side chosen at construction: one type for both arms, so
/// that a planner with both compiles its arm machinery once. IcubArm<Side> below is the same arm
/// with its side in the type.
template <IcubArmVersion V = IcubArmVersion::V1>
class BasicIcubArm {
 public:
  static constexpr int kJoints = 10;
  using Joints = Eigen::Matrix<double, kJoints, 1>;

  explicit BasicIcubArm(Side side, bool with_cable_constraints = true) : side_(side), cables_(with_cable_constraints) {
    const bool right = side == Side::Right;
    constexpr double pi = std::numbers::pi, deg = pi / 180.0;
    const double d7 = V == IcubArmVersion::V1 ? 0.1373 : 0.1413;
    const double d9 = V == IcubArmVersion::V2 ? 0.02598 : 0.016;
    if constexpr (V == IcubArmVersion::V2_5) {
      // Fitted to the URDF (header comment); the left arm mirrors the right as in iKin, with
      // the URDF's 0.3 mm wrist offset (row 8) on the left only.
      const double sign = right ? 1.0 : -1.0;
      links_ = {{{0.032, 0, pi / 2, 0},
                 {0, -0.0054975, pi / 2, -pi / 2},
                 {-sign * 0.0233647, -0.1428, sign * pi / 2, -sign * 105 * deg},
                 {0, -sign * 0.1069891, sign * pi / 2, -sign * pi / 2},
                 {0, 0, -sign * pi / 2, -pi / 2},
                 {-sign * 0.015, -sign * 0.15906, -pi / 2, right ? -105 * deg : 75 * deg},
                 {sign * 0.015, 0, pi / 2, 0},
                 {-sign * 7e-6, -sign * 0.1423, pi / 2, -pi / 2},
                 {0, right ? 0.0 : -0.0003, pi / 2, pi / 2},
                 {0.059234, sign * 0.0250567, 0, right ? pi : 0.0}}};
      tool_.translation() << 0, 0.0016948, 0;
    } else if (right) {
      links_ = {{{0.032, 0, pi / 2, 0},
                 {0, -0.0055, pi / 2, -pi / 2},
                 {-0.0233647, -0.1433, pi / 2, -105 * deg},
                 {0, -0.10774, pi / 2, -pi / 2},
                 {0, 0, -pi / 2, -pi / 2},
                 {-0.015, -0.15228, -pi / 2, -105 * deg},
                 {0.015, 0, pi / 2, 0},
                 {0, -d7, pi / 2, -pi / 2},
                 {0, 0, pi / 2, pi / 2},
                 {0.0625, d9, 0, pi}}};
    } else {
      links_ = {{{0.032, 0, pi / 2, 0},
                 {0, -0.0055, pi / 2, -pi / 2},
                 {0.0233647, -0.1433, -pi / 2, 105 * deg},
                 {0, 0.10774, -pi / 2, pi / 2},
                 {0, 0, pi / 2, -pi / 2},
                 {0.015, 0.15228, -pi / 2, 75 * deg},
                 {-0.015, 0, pi / 2, 0},
                 {0, d7, pi / 2, -pi / 2},
                 {0, 0, pi / 2, pi / 2},
                 {0.0625, -d9, 0, 0}}};
    }
    base_.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;
    base_.translation().setZero();
    if constexpr (V == IcubArmVersion::V2_5) {
      lower_ << -20, -30, -50, -95.5, 0, -37, 15, -60, -80, -20;
      upper_ << 70, 30, 50, 10, 160.8, 80, 106, 60, 25, 25;
    } else {
      lower_ << -22, -39, -59, -95.5, 0, -37, 5.5, -50, -65, -25;
      upper_ << 84, 39, 59, 5, 160.8, 100, 106, 50, 10, 25;
    }
    lower_ *= deg;
    upper_ *= deg;
    rest_ << 0, 0, 0, -30, 30, 0, 45, 0, 0, 0;
    rest_ *= deg;
  }

  std::string name() const {
    constexpr const char* version = V == IcubArmVersion::V1     ? "-v1"
                                    : V == IcubArmVersion::V1_7 ? "-v1.7"
                                    : V == IcubArmVersion::V2   ? "-v2"
                                                                : "-v2.5";
    return std::string("icub-arm-") + to_string(side_) + version;
  }
  /// The iCub URDF's (and the robot's control boards') names of the ten joints, in order.
  std::vector<std::string> joint_names() const {
    const std::string p = side_ == Side::Right ? "r_" : "l_";
    return {"torso_pitch",       "torso_roll",    "torso_yaw",         p + "shoulder_pitch", p + "shoulder_roll",
            p + "shoulder_yaw",  p + "elbow",     p + "wrist_prosup",  p + "wrist_pitch",    p + "wrist_yaw"};
  }
  Side side() const { return side_;
  }
  Joints lower_limits() const { return lower_; }
  Joints upper_limits() const { return upper_; }
  /// A comfortable posture (torso straight, elbow at 45 deg): the IK's first start.
  Joints rest() const { return rest_; }

  Eigen::Isometry3d end_effector(const Joints& q) const {
    Eigen::Isometry3d t = base_;
    for (int k = 0; k < kJoints; ++k) t = t * dh_transform(links_[static_cast<std::size_t>(k)], q[k] + links_[static_cast<std::size_t>(k)].offset);
    return t * tool_;
  }
  /// The forearm as one capsule, root frame: from the elbow's frame (after row 6) to the wrist's
  /// (after row 7, the forearm's length along it), radius 0.028 m (the iCub's forearm is about
  /// 5.5 cm across); its round end covers the wrist.
  std::vector<Capsule> capsules(const Joints& q) const {
    Eigen::Isometry3d t = base_;
    Eigen::Vector3d elbow = Eigen::Vector3d::Zero();
    for (int k = 0; k < 8; ++k) {
      if (k == 7) elbow = t.translation();
      t = t * dh_transform(links_[static_cast<std::size_t>(k)], q[k] + links_[static_cast<std::size_t>(k)].offset);
    }
    return {Capsule{elbow, t.translation(), 0.028, "forearm"}};
  }
  /// d(end a)/dq and d(end b)/dq of each capsule of capsules(q), root frame (a joint turns a
  /// point p about its axis z through o: z x (p - o)).
  std::vector<std::pair<Eigen::Matrix<double, 3, kJoints>, Eigen::Matrix<double, 3, kJoints>>> capsule_jacobians(const Joints& q) const {
    std::array<Eigen::Vector3d, 9> o, z;
    Eigen::Isometry3d t = base_;
    for (int k = 0; k < 9; ++k) {
      o[static_cast<std::size_t>(k)] = t.translation();
      z[static_cast<std::size_t>(k)] = t.linear().col(2);
      if (k < 8) t = t * dh_transform(links_[static_cast<std::size_t>(k)], q[k] + links_[static_cast<std::size_t>(k)].offset);
    }
    Eigen::Matrix<double, 3, kJoints> ja = Eigen::Matrix<double, 3, kJoints>::Zero(), jb = ja;
    for (std::size_t j = 0; j < 8; ++j) {
      if (j < 7) ja.col(static_cast<Eigen::Index>(j)) = z[j].cross(o[7] - o[j]);
      jb.col(static_cast<Eigen::Index>(j)) = z[j].cross(o[8] - o[j]);
    }
    return {{ja, jb}};
  }
  /// Geometric Jacobian in the root frame: rows 0-2 linear, 3-5 angular.
  Eigen::Matrix<double, 6, kJoints> jacobian(const Joints& q) const {
    std::array<Eigen::Vector3d, kJoints> z, o;
    Eigen::Isometry3d t = base_;
    for (int k = 0; k < kJoints; ++k) {
      z[static_cast<std::size_t>(k)] = t.linear().col(2);
      o[static_cast<std::size_t>(k)] = t.translation();
      t = t * dh_transform(links_[static_cast<std::size_t>(k)], q[k] + links_[static_cast<std::size_t>(k)].offset);
    }
    t = t * tool_;
    Eigen::Matrix<double, 6, kJoints> j;
    for (int k = 0; k < kJoints; ++k) {
      j.template block<3, 1>(0, k) = z[static_cast<std::size_t>(k)].cross(t.translation() - o[static_cast<std::size_t>(k)]);
      j.template block<3, 1>(3, k) = z[static_cast<std::size_t>(k)];
    }
    return j;
  }

  /// iKin's shoulder and elbow constraints as A q <= b (radians; rows in the order of the
  /// reference). Empty when constructed without them.
  std::pair<Eigen::MatrixXd, Eigen::VectorXd> linear_constraints() const {
    if (!cables_) return {Eigen::MatrixXd(0, kJoints), Eigen::VectorXd(0)};
    constexpr double deg = std::numbers::pi / 180.0;
    const double ms = (23.0 - 28.0) / (80.0 + 37.0);
    const double ns = 28.0 * deg - ms * (-37.0 * deg);
    const double me = (40.0 - 90.0) / (105.0 - 85.0);
    const double ne = 90.0 * deg - me * 85.0 * deg;
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(9, kJoints);
    Eigen::VectorXd b(9);
    const int s0 = 3, s1 = 4, s2 = 5, el = 6, ps = 7;  // shoulder pitch, roll, yaw, elbow, wrist prosup
    // 1.71 q3 - 1.71 q4 >= -347 deg
    a(0, s0) = -1.71, a(0, s1) = 1.71, b[0] = 347 * deg;
    // -366.57 deg <= 1.71 q3 - 1.71 q4 - 1.71 q5 <= 112.42 deg
    a(1, s0) = 1.71, a(1, s1) = -1.71, a(1, s2) = -1.71, b[1] = 112.42 * deg;
    a(2, s0) = -1.71, a(2, s1) = 1.71, a(2, s2) = 1.71, b[2] = 366.57 * deg;
    // -66.6 deg <= q4 + q5 <= 213.3 deg
    a(3, s1) = 1, a(3, s2) = 1, b[3] = 213.3 * deg;
    a(4, s1) = -1, a(4, s2) = -1, b[4] = 66.6 * deg;
    // q4 - ms q5 >= ns
    a(5, s1) = -1, a(5, s2) = ms, b[5] = -ns;
    // q4 <= 100 deg
    a(6, s1) = 1, b[6] = 100 * deg;
    // -me q6 + q7 <= ne ; me q6 + q7 >= -ne (q6 elbow, q7 wrist prosup): the prosup range
    // narrows to +-37.5 deg with the elbow fully bent
    a(7, el) = -me, a(7, ps) = 1, b[7] = ne;
    a(8, el) = -me, a(8, ps) = -1, b[8] = ne;
    return {a, b};
  }

 private:
  std::array<DhLink, kJoints> links_{};
  Eigen::Isometry3d base_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d tool_ = Eigen::Isometry3d::Identity();  ///< iKin's HN: last DH frame to the hand frame
  Joints lower_, upper_, rest_;
  Side side_;
  bool cables_;
};

/// The iCub arm of side S. Default-constructible without `explicit`, so that `{}` makes one in
/// a Manipulator's aggregate initialisation.
template <Side S = Side::Right, IcubArmVersion V = IcubArmVersion::V1>
class IcubArm : public BasicIcubArm<V> {
 public:
  static constexpr Side kSide = S;
  IcubArm() : BasicIcubArm<V>(S) {}
  explicit IcubArm(bool with_cable_constraints) : BasicIcubArm<V>(S, with_cable_constraints) {}
};

using IcubRightArm = IcubArm<Side::Right>;
using IcubLeftArm = IcubArm<Side::Left>;

}  // namespace trigrasp
