// IpoptSolver (optional: built when IPOPT is found): the hand IK with IPOPT as its local solver
// solves the round trip (contacts made by forward kinematics), checked independently by forward
// kinematics of the returned joints, as the SLSQP round trip in test_hand.cpp is.
#include <trigrasp/hand/icub_hand.hpp>
#include <trigrasp/ik/ipopt_solver.hpp>

#include "support/hand_triplets.hpp"

#include <doctest/doctest.h>

using namespace trigrasp;

TEST_CASE("IPOPT as the hand IK's local solver: the round trip is solved, checked by forward kinematics") {
  const IcubRightHand hand;
  HandIkOptions o;
  o.time_budget = 10.0;  // IPOPT takes about 200 times SLSQP's time (trigrasp_bench_hand_ik)
  const HandIk<IcubRightHand, IpoptSolver> ik(hand, o);
  const auto [tried, solved, worst_error] = test::round_trip(ik, hand, 20, 2024);
  MESSAGE("IPOPT: solved " << solved << " of " << tried << ", worst pad error " << worst_error * 1e3 << " mm");
  CHECK(solved >= 19);
}
