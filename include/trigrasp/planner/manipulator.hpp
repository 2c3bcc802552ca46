// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// What the planner plans for: hands on arms (or on no arm model at all).
#pragma once

#include "../arm/icub_arm.hpp"
#include "../hand/icub_hand.hpp"

#include <Eigen/Geometry>

#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

namespace trigrasp {

/// A hand on an arm. `palm_in_end_effector`: the hand's palm frame in the arm's end-effector
/// frame (identity for the iCub, whose arm ends at the hand frame). No default member
/// initialisers for the hand and the arm: the iCub's have no default constructor (the side is a
/// value), and an aggregate initialiser that leaves one out value-initialises it anyway.
template <class Hand, class Arm>
struct Manipulator {
  std::string label;
  Hand hand;
  Arm arm;
  Eigen::Isometry3d palm_in_end_effector = Eigen::Isometry3d::Identity();
};

/// A hand without an arm model (a Barrett hand on an arm of your own, a researcher comparing
/// hands): the arm stage is skipped, every palm pose counts as reachable, manipulability 1.
struct NoArm {};

/// The iCub's right and left hand and arm (arm hardware version V). With V2_5 the hands are the
/// iCub 2.5 URDF's too (IcubHandVersion::V2_5); otherwise iKin's 2014 hand. Both manipulators
/// have one type (the side is a value), so the planner's machinery is compiled once for both.
template <IcubArmVersion V = IcubArmVersion::V1>
auto icub_manipulators() {
  constexpr IcubHandVersion hv = V == IcubArmVersion::V2_5 ? IcubHandVersion::V2_5 : IcubHandVersion::Ikin;
  using Hand = BasicIcubHand<hv>;
  using Arm = BasicIcubArm<V>;
  return std::make_tuple(Manipulator<Hand, Arm>{"right", Hand(Side::Right), Arm(Side::Right), Eigen::Isometry3d::Identity()},
                         Manipulator<Hand, Arm>{"left", Hand(Side::Left), Arm(Side::Left), Eigen::Isometry3d::Identity()});
}

namespace detail {

template <class M>
concept HasArm = !std::is_same_v<decltype(std::declval<M>().arm), NoArm>;

template <class M>
using manipulator_hand_t = std::decay_t<decltype(std::declval<M>().hand)>;

}  // namespace detail
}  // namespace trigrasp
