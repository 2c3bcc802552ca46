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
  o.time_budget = 10.0;  // IPOPT takes a hundred times SLSQP's time (trigrasp_bench_hand_ik)
  const HandIk<IcubRightHand, IpoptSolver> ik(hand, o);
  Rng rng(2024);
  int tried = 0, solved = 0;
  double worst_error = 0.0;
  while (tried < 20) {
    const auto made = test::triplet_from_fk(hand, rng);
    if (!made.palm_outside) continue;
    ++tried;
    const auto s = ik.solve(made.contacts, made.object);
    if (!s.success()) continue;
    ++solved;
    const auto tips = hand.fingertips(s.joints);
    for (std::size_t f = 0; f < 3; ++f) {
      const auto& c = made.contacts[static_cast<std::size_t>(s.contact_of_finger[f])];
      const double error = (s.palm * tips[f].position - (c.position + hand.fingertip_radius() * c.normal)).norm();
      worst_error = std::max(worst_error, error);
      CHECK(error < 1e-3);
      CHECK((s.palm.linear() * tips[f].push).dot(c.normal) < 0.0);
    }
    CHECK((s.joints.array() >= hand.lower_limits().array()).all());
    CHECK((s.joints.array() <= hand.upper_limits().array()).all());
  }
  MESSAGE("IPOPT: solved " << solved << " of " << tried << ", worst pad error " << worst_error * 1e3 << " mm");
  CHECK(solved >= 19);
}
