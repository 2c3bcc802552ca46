// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The pre-grasp and the approach of a planned grasp: a robot cannot jump to the grasp, it moves
// the open hand to a pose backed off along the approach and then straight in. The pre-grasp is
// the grasp's palm moved back by ApproachOptions::distance along the direction from the palm's
// centre to the contacts, with the hand opened part of the way to the limits that spread its
// fingertips; the arm's joints for it are solved from the grasp's; the straight path (palm moved
// linearly, joints interpolated) is sampled with the capsule test of the ranking
// (capsule_depths: palm and phalanges, the pads left out) against the completed object.
#pragma once

#include "../arm/arm_model.hpp"
#include "../geometry/ellipsoid.hpp"
#include "../ik/arm_ik.hpp"
#include "../ik/hand_ik.hpp"
#include "../ik/surface.hpp"
#include "intrusion.hpp"
#include "manipulator.hpp"
#include "options.hpp"
#include "result.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace trigrasp::detail {

/// The fingertips' spread: their mean distance from their centroid (palm frame, metres).
template <class Hand>
double fingertip_spread(const Hand& hand, const typename HandIk<Hand>::Joints& q) {
  const auto tips = hand.fingertips(q);
  const Eigen::Vector3d mean = (tips[0].position + tips[1].position + tips[2].position) / 3.0;
  double s = 0.0;
  for (const auto& t : tips) s += (t.position - mean).norm();
  return s / 3.0;
}

/// The pre-shape: each joint moved `opening` of the way from q to whichever of its limits spreads
/// the fingertips more (that joint moved alone). Within the limits by construction.
template <class Hand>
typename HandIk<Hand>::Joints pre_shape(const Hand& hand, const typename HandIk<Hand>::Joints& q, double opening) {
  using Joints = typename HandIk<Hand>::Joints;
  const Joints lo = hand.lower_limits(), hi = hand.upper_limits();
  Joints open = q;
  for (Eigen::Index j = 0; j < q.size(); ++j) {
    Joints to_lo = q, to_hi = q;
    to_lo[j] = lo[j];
    to_hi[j] = hi[j];
    open[j] = fingertip_spread(hand, to_lo) >= fingertip_spread(hand, to_hi) ? lo[j] : hi[j];
  }
  const Joints pre = (q + opening * (open - q)).cwiseMax(lo).cwiseMin(hi);
  // Joints moved alone may close the hand together: then the grasp's own shape is the pre-shape.
  return fingertip_spread(hand, pre) >= fingertip_spread(hand, q) ? pre : q;
}

/// The pre-grasp of `g` (a grasp of manipulator `man` the arm reaches): see the top of this file.
/// `object` and `surface`: the completed view, as the ranking measures intrusion; `table`: the
/// support plane, which no capsule (pads included) may go below by more than
/// ranking.max_below_table; the path may go into the object as deep as ranking.max_intrusion.
template <class M>
PreGrasp plan_pre_grasp(const M& man, const Grasp& g, const ApproachOptions& options, const ArmIkOptions& arm_options, const RankingOptions& ranking,
                        const Ellipsoid& object, const SurfaceModel* surface, const std::optional<Eigen::Hyperplane<double, 3>>& table) {
  using Hand = manipulator_hand_t<M>;
  using HandJoints = typename HandIk<Hand>::Joints;
  PreGrasp pre;
  if (g.hand_joints.size() == 0 || !g.hand_joints.allFinite() || !g.palm_in_root.matrix().allFinite()) {
    pre.reason = "no hand solution to approach";
    return pre;
  }
  const HandJoints q = g.hand_joints;
  // The approach: from the palm's centre toward the contacts' centroid.
  const Eigen::Vector3d centroid = (g.contacts[0].position + g.contacts[1].position + g.contacts[2].position) / 3.0;
  Eigen::Vector3d along = centroid - g.palm_in_root * palm_centre_of(man.hand);
  if (!(along.norm() > 1e-6)) along = centroid - g.palm_in_root.translation();
  if (!(along.norm() > 1e-6)) {
    pre.reason = "no approach direction: the palm is at the contacts' centroid";
    return pre;
  }
  pre.approach_direction = along.normalized();
  pre.palm_in_root = Eigen::Translation3d(-options.distance * pre.approach_direction) * g.palm_in_root;
  const HandJoints open = pre_shape(man.hand, q, options.opening);
  pre.hand_joints = open;
  pre.planned = true;

  // The arm, from the grasp's joints.
  pre.reachable = true;
  if constexpr (HasArm<M>) {
    using Arm = std::decay_t<decltype(man.arm)>;
    const ArmIk<Arm> arm_ik(man.arm, arm_options);
    std::optional<typename ArmIk<Arm>::Joints> start;
    if (g.arm_joints.size() == Arm::kJoints && g.arm_joints.allFinite()) start = typename ArmIk<Arm>::Joints(g.arm_joints);
    const auto a = arm_ik.solve(pre.palm_in_root * man.palm_in_end_effector.inverse(), start, table);
    pre.arm_joints = a.joints;
    pre.reachable = a.reachable;
    pre.arm_position_error = a.position_error;
    pre.arm_orientation_error = a.orientation_error;
    if (!a.reachable) pre.reason = "the arm does not reach the pre-grasp: " + a.reason;
  }

  // The path, sampled every path_step of the palm's travel; the grasp's own pose (s = 1) is the
  // ranking's intrusion, so the path counts as clear when it goes no deeper than that or max_intrusion.
  const int steps = std::max(2, static_cast<int>(std::ceil(options.distance / options.path_step)));
  pre.path_depth = -std::numeric_limits<double>::infinity();
  double worst_at = 0.0, worst_table_at = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double s = static_cast<double>(k) / steps;
    const double back = (1.0 - s) * options.distance;
    const Eigen::Isometry3d palm = Eigen::Translation3d(-back * pre.approach_direction) * g.palm_in_root;
    const Eigen::VectorXd qs = open + s * (q - open);
    for (const double d : capsule_depths(man.hand, qs, palm, object, surface)) {
      if (!std::isnan(d) && d > pre.path_depth) {
        pre.path_depth = d;
        worst_at = back;
      }
    }
    if (!table) continue;
    for (const double d : capsule_table_depths(man.hand, qs, palm, *table)) {
      if (d > pre.path_table_depth) {
        pre.path_table_depth = d;
        worst_table_at = back;
      }
    }
  }
  const bool into_object = pre.path_depth > std::max(ranking.max_intrusion, g.intrusion);
  const bool under_table = pre.path_table_depth > ranking.max_below_table;
  pre.path_clear = !into_object && !under_table;
  auto mm = [](double metres) { return std::to_string(metres * 1e3); };
  std::string blocked;
  if (into_object) blocked = "the approach goes " + mm(pre.path_depth) + " mm into the object " + mm(worst_at) + " mm before the grasp";
  if (under_table)
    blocked += (blocked.empty() ? "the approach goes " : "; and ") + mm(pre.path_table_depth) + " mm below the table " + mm(worst_table_at) +
               " mm before the grasp";
  if (!blocked.empty()) pre.reason = pre.reason.empty() ? blocked : blocked + "; " + pre.reason;
  pre.clear = pre.path_clear && pre.reachable;

  // The hand at the pre-grasp, where the arm's joints put it.
  Eigen::Isometry3d reached = pre.palm_in_root;
  if constexpr (HasArm<M>) {
    using Arm = std::decay_t<decltype(man.arm)>;
    if (pre.arm_joints.size() == Arm::kJoints) reached = man.arm.end_effector(typename ArmIk<Arm>::Joints(pre.arm_joints)) * man.palm_in_end_effector;
  }
  pre.hand_capsules = placed_capsules(man.hand, Eigen::VectorXd(open), reached, object, surface, table);
  return pre;
}

}  // namespace trigrasp::detail
