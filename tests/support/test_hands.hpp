// The hands the hand and hand IK tests run on, as doctest TEST_CASE_TEMPLATE type lists.
#pragma once

#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/hand/icub_hand.hpp>

namespace trigrasp::test {

// The iCub 2.5 URDF's hand (fitted): its Jacobians and round trips too.
using IcubRightHandV2_5 = IcubHand<Side::Right, IcubHandVersion::V2_5>;
// The iCub's right hand without its capsule Jacobians: the clearance gradients fall back to
// central differences of the capsules (as for a hand from URDF).
struct NumericCapsulesHand : trigrasp::IcubRightHand {
  void capsule_jacobians() const = delete;
};
static_assert(trigrasp::HandModel<NumericCapsulesHand> && !trigrasp::HasCapsuleJacobians<NumericCapsulesHand>);

}  // namespace trigrasp::test

#define TRIGRASP_TEST_HANDS IcubRightHand, IcubLeftHand, trigrasp::test::IcubRightHandV2_5, BarrettHand
