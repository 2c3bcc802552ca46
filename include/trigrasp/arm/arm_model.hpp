// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// What an arm is to the arm IK and the planner (paper sec. IV, second half): N joints with
// limits, the end-effector pose in the robot's root frame (the frame the cloud is planned in),
// the geometric Jacobian (rows: linear velocity, then angular velocity, both in the root frame),
// and optional linear joint constraints A q <= b (the iCub's shoulder and elbow cable limits).
// `ArmModel` is the concept; IcubArm<Side, Version> and UrdfArm satisfy it.
#pragma once

#include "../detail/check.hpp"
#include "../detail/joint_names.hpp"
#include "../detail/zero_or_empty.hpp"
#include "../kinematics/capsule.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <concepts>
#include <string>
#include <vector>

namespace trigrasp {

template <class A>
concept ArmModel = requires(const A& arm, const Eigen::Matrix<double, A::kJoints, 1>& q) {
  { A::kJoints } -> std::convertible_to<int>;
  { arm.name() } -> std::convertible_to<std::string>;
  { arm.lower_limits() } -> std::convertible_to<Eigen::Matrix<double, A::kJoints, 1>>;
  { arm.upper_limits() } -> std::convertible_to<Eigen::Matrix<double, A::kJoints, 1>>;
  { arm.end_effector(q) } -> std::convertible_to<Eigen::Isometry3d>;
  { arm.jacobian(q) } -> std::convertible_to<Eigen::Matrix<double, 6, A::kJoints>>;
  { arm.rest() } -> std::convertible_to<Eigen::Matrix<double, A::kJoints, 1>>;
  { arm.linear_constraints() } -> std::convertible_to<std::pair<Eigen::MatrixXd, Eigen::VectorXd>>;
};

/// Optional: an arm that gives its own collision capsules at joints q, root frame (the iCub's
/// forearm). The planner keeps them above the support plane and the judge checks them.
template <class A>
concept HasArmCapsules = ArmModel<A> && requires(const A& arm, const Eigen::Matrix<double, A::kJoints, 1>& q) {
  { arm.capsules(q) } -> std::convertible_to<std::vector<Capsule>>;
};

/// An arm's capsules at q (root frame), or none when it has no model of them.
template <class A>
std::vector<Capsule> arm_capsules_of(const A& arm, const Eigen::Matrix<double, A::kJoints, 1>& q) {
  if constexpr (HasArmCapsules<A>) return arm.capsules(q);
  else return {};
}

template <class A>
constexpr void require_arm_model() {
  static_assert(ArmModel<A>,
                "trigrasp: this type is not an arm model. Provide: static constexpr int kJoints; name(); "
                "lower_limits(), upper_limits(), rest() -> Eigen::Matrix<double, kJoints, 1> (radians); "
                "end_effector(q) -> Eigen::Isometry3d (root frame); jacobian(q) -> Eigen::Matrix<double, 6, kJoints> "
                "(linear; angular, root frame); linear_constraints() -> std::pair<Eigen::MatrixXd, Eigen::VectorXd> "
                "(A q <= b; empty for none). See trigrasp/arm/icub_arm.hpp.");
}

/// The names of an arm's joints, in the order of its joint vector: the arm's own (optional member
/// joint_names()) or "joint_0", "joint_1", ...
template <class A>
std::vector<std::string> joint_names_of(const A& arm, Eigen::Index joints) {
  if constexpr (requires { arm.joint_names(); }) return detail::as_strings(arm.joint_names());
  else return detail::numbered_joint_names(joints);
}

/// Yoshikawa's manipulability sqrt(det(J J^T)) of a 6 x N Jacobian.
template <class Derived>
double manipulability(const Eigen::MatrixBase<Derived>& jacobian) {
  const Eigen::MatrixXd jj = jacobian * jacobian.transpose();
  return std::sqrt(std::max(0.0, jj.determinant()));
}

/// The joint-limit factor of method-notes.md: 1 - exp(-sum (q - lo)(hi - q) / (hi - lo)^2),
/// 0 at a limit, near 1 in the middle of every range.
template <class V>
double joint_limit_factor(const V& q, const V& lo, const V& hi) {
  double s = 0.0;
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    const double range = hi[j] - lo[j];
    if (range > 0.0) s += (q[j] - lo[j]) * (hi[j] - q[j]) / (range * range);
  }
  return 1.0 - std::exp(-std::max(0.0, s));
}

}  // namespace trigrasp
