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

#include "../icub_constants.hpp"
#include "../kinematics/side.hpp"
#include "hand_model.hpp"

#include <Eigen/SVD>

#include <numbers>
#include <string>
#include <vector>

namespace trigrasp {


/// Which iCub hand: iKin's 2014 hand (the reference kinematics; the paper's robot), or the hand
/// of the iCub 2.5 URDF in ../shared/data/urdf (the same chains, lengths and bases fitted to it;
/// iKin's hand is 2 mm from it on average, 4.7 mm at worst).
enum class IcubHandVersion : std::uint8_t { Ikin, V2_5 };

/// The iCub hand of either side, the side chosen at construction: one type for both hands, so
/// that a planner with the right and the left hand compiles its hand machinery once.
/// IcubHand<Side> below is the same hand with its side in the type.
template <IcubHandVersion V = IcubHandVersion::Ikin>
class BasicIcubHand {
 public:
  static constexpr int kActuatedJoints = 8;
  using Joints = Eigen::Matrix<double, kActuatedJoints, 1>;
  static constexpr IcubHandVersion kVersion = V;

  explicit BasicIcubHand(Side side) : side_(side) {
    constexpr double pi = std::numbers::pi;
    const double sgn = side == Side::Right ? 1.0 : -1.0;
    // Thumb.
    Eigen::Matrix4d h;
    h << 0.478469, 0.063689, -0.875792, -0.024029759, -0.878095, 0.039246, -0.476873, -0.01193433, 0.004, 0.997198,
        0.074703, -0.00168926, 0, 0, 0, 1;
    if (side == Side::Left) negate(h, {{2, 1}, {0, 2}, {1, 2}, {2, 3}});
    fingers_[0].base = as_isometry(h);
    fingers_[0].add_link({0.0, 0.0, -sgn * pi / 2, 0.0}, {{0, 1.0}});
    fingers_[0].add_link({0.021, sgn * 0.0056, 0.0, 0.0});
    fingers_[0].add_link({0.026, 0.0, 0.0, 0.0}, {{1, 1.0}});
    fingers_[0].add_link({0.022, 0.0, 0.0, 0.0}, {{2, 0.5}});
    fingers_[0].add_link({0.0168, 0.0, -pi / 2, 0.0}, {{2, 0.5}});
    // Index.
    h << 0.898138, 0.439714, 0, 0.00245549, -0.43804, 0.89472, 0.087156, -0.025320433, 0.038324, -0.078278, 0.996195,
        -0.010973325, 0, 0, 0, 1;
    if (side == Side::Left) negate(h, {{2, 0}, {2, 1}, {1, 2}, {2, 3}});
    fingers_[1].base = as_isometry(h);
    fingers_[1].add_link({0.0148, 0.0, sgn * pi / 2, 0.0}, {{3, 1.0}});
    fingers_[1].add_link({0.0259, 0.0, 0.0, 0.0}, {{4, 1.0}});
    fingers_[1].add_link({0.022, 0.0, 0.0, 0.0}, {{5, 0.5}});
    fingers_[1].add_link({0.0168, 0.0, -pi / 2, 0.0}, {{5, 0.5}});
    // Middle.
    h << 1, 0, 0, 0.0178, 0, 0, -1, -0.00830233, 0, 1, 0, -0.0118, 0, 0, 0, 1;
    if (side == Side::Left) negate(h, {{2, 1}, {1, 2}, {2, 3}});
    fingers_[2].base = as_isometry(h);
    fingers_[2].add_link({0.0285, 0.0, 0.0, 0.0}, {{6, 1.0}});
    fingers_[2].add_link({0.024, 0.0, 0.0, 0.0}, {{7, 0.5}});
    fingers_[2].add_link({0.0168, 0.0, -pi / 2, 0.0}, {{7, 0.5}});
    for (auto& f : fingers_) {
      f.pad_in_last = Eigen::Vector3d::Zero();
      f.push_in_last = Eigen::Vector3d::UnitZ();
    }
    if constexpr (V == IcubHandVersion::V2_5) use_urdf_fit();
    const double deg = pi / 180.0;
    lower_ << 10 * deg, 0, 0, 0, 0, 0, 0, 0;
    upper_ << 90 * deg, 90 * deg, 180 * deg, 20 * deg, 90 * deg, 180 * deg, 90 * deg, 180 * deg;
  }

  std::string name() const { return std::string(V == IcubHandVersion::V2_5 ? "icub-v2.5-" : "icub-") + to_string(side_); }
  Side side() const { return side_; }
  std::array<const char*, 3> finger_names() const { return {"thumb", "index", "middle"}; }
  /// The robot's names of the eight motors, in the order of the joint vector (the iCub's arm
  /// control board calls the index abduction, which spreads all the fingers, "hand_finger").
  std::vector<std::string> actuated_joint_names() const {
    const std::string p = side_ == Side::Right ? "r_" : "l_";
    return {p + "thumb_oppose", p + "thumb_proximal", p + "thumb_distal",  p + "hand_finger",
            p + "index_proximal", p + "index_distal", p + "middle_proximal", p + "middle_distal"};
  }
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

  /// The Jacobians of capsules(q)'s ends (the palm's are zero), same order.
  std::vector<CapsuleJacobian<kActuatedJoints>> capsule_jacobians(const Joints& q) const {
    std::vector<CapsuleJacobian<kActuatedJoints>> out;
    out.push_back({Eigen::Matrix<double, 3, kActuatedJoints>::Zero(), Eigen::Matrix<double, 3, kActuatedJoints>::Zero()});
    for (const auto& finger : fingers_) append_finger_capsule_jacobians(finger, q, out);
    return out;
  }

 private:
  // The iCub 2.5 URDF's hand (iCubGazeboV2_5_visuomanip: r_/l_hand_dh_frame to the *_tip
  // frames): iKin's chains with every base, link and pad fitted to the URDF by least squares
  // (400 random configurations, ridge-regularised so that the free DH parameters stay at iKin's),
  // residual below 1e-7 mm. The differences are real: the middle finger's first link is 25.8 mm
  // long, not 28.5; the thumb's fixed link d is 5.46 mm, not 5.6; the index and thumb bases
  // turn by about a degree. Per finger: base (3 x 4, row-major), links {a, d, alpha, offset},
  // pad centre in the last frame.
  struct FittedFinger {
    std::array<double, 12> base;
    std::array<DhLink, 5> links;
    std::array<double, 3> pad;
  };
  void use_urdf_fit() {
    static constexpr std::array<FittedFinger, 3> kRight{{
      {{0.485443228, 0.0724502604, -0.871261058, -0.0236826679, -0.874072089, 0.0191130694, -0.4854201, -0.0121017727, -0.0185163396, 0.997188874, 0.0726050606, -0.00148477775},
       {{{4.99998238e-05, -0.000209609354, -1.57079692, -0.021863212}, {0.0210500003, 0.00546000007, 5.97346504e-07, 2.2139128e-06}, {0.026, -0.000140000057, 0, -2.21142301e-06}, {0.022, -0.000140000056, 0, 0}, {0.0168, -0.000140000057, -1.57079633, 0}}},
       {0, 0.000140000056, 0}},
      {{0.90561567, 0.42409935, 0, 0.00175000001, -0.422485524, 0.902169529, 0.0871557428, -0.0262284493, 0.0369626946, -0.0789296061, 0.996194698, -0.010796576},
       {{{0.0148, 9.69448618e-05, 1.57079633, 0.0173427862}, {0.0259, -0.00043750002, 0, 0}, {0.022, -0.000437500021, 0, 0}, {0.0168, -0.00043750002, -1.57079633, 0}}},
       {0, 0.00043750002, 0}},
      {{1, -1.77959413e-06, 0, 0.0178, 0, 0, -1, -0.008155864, 1.77959413e-06, 1, 0, -0.0116},
       {{{0.0258, -0.000146466, 0, -1.77959126e-06}, {0.024, -0.000146466, 0, 0}, {0.0168, -0.000146466, -1.57079633, 0}}},
       {0, 0.000146466, 0}}}};
    static constexpr std::array<FittedFinger, 3> kLeft{{
      {{0.485297756, 0.0734183625, 0.871261058, -0.0236825349, -0.874108473, 0.0173696414, 0.4854201, -0.0121016986, 0.0205052567, -0.997149958, 0.0726050607, 0.00148478883},
       {{{4.99998231e-05, 0.000209456781, 1.57079692, -0.0198686499}, {0.0210500003, -0.00546000007, -5.9463621e-07, 2.21163159e-06}, {0.026, 0.000140000053, 0, -2.20924877e-06}, {0.022, 0.000140000056, 0, 0}, {0.0168, 0.000140000055, -1.57079632, 0}}},
       {0, -0.000140000052, 0}},
      {{0.90561567, 0.42409935, 0, 0.00175000001, -0.422485524, 0.902169529, -0.0871557428, -0.0262284493, -0.0369626946, 0.0789296061, 0.996194698, 0.010796576},
       {{{0.0148, -9.69448615e-05, -1.57079633, 0.0173427861}, {0.0259, 0.00043750002, 0, 0}, {0.022, 0.00043750002, 0, 0}, {0.0168, 0.00043750002, -1.57079632, 0}}},
       {0, -0.00043750002, 0}},
      {{1, -1.77959778e-06, 0, 0.0178, 0, 0, 1, -0.008155864, -1.77959778e-06, -1, 0, 0.0116},
       {{{0.0258, 0.000146466, 0, -1.77959491e-06}, {0.024, 0.000146466, 0, 0}, {0.0168, 0.000146466, -1.57079633, 0}}},
       {0, -0.000146466, 0}}}};
    const auto& fit = side_ == Side::Right ? kRight : kLeft;
    for (std::size_t f = 0; f < 3; ++f) {
      Eigen::Matrix4d h = Eigen::Matrix4d::Identity();
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) h(r, c) = fit[f].base[static_cast<std::size_t>(4 * r + c)];
      fingers_[f].base = as_isometry(h);
      for (int k = 0; k < fingers_[f].link_count; ++k) fingers_[f].links[static_cast<std::size_t>(k)] = fit[f].links[static_cast<std::size_t>(k)];
      fingers_[f].pad_in_last = Eigen::Vector3d(fit[f].pad[0], fit[f].pad[1], fit[f].pad[2]);
    }
  }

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

  Side side_;
  std::array<DhFinger<kActuatedJoints>, 3> fingers_{};
  Joints lower_, upper_;
};

/// The iCub hand of side S (iKin's 2014 kinematics, or the iCub 2.5 URDF's with V2_5).
template <Side S = Side::Right, IcubHandVersion V = IcubHandVersion::Ikin>
class IcubHand : public BasicIcubHand<V> {
 public:
  static constexpr Side kSide = S;
  IcubHand() : BasicIcubHand<V>(S) {}
};

using IcubRightHand = IcubHand<Side::Right>;
using IcubLeftHand = IcubHand<Side::Left>;

}  // namespace trigrasp
