// Hand models and hand IK: every analytic Jacobian and IK gradient against central finite
// differences; the iCub's fingertips against the published straight-finger positions; round
// trips (contacts made by forward kinematics are solved); triplets wider than the hand; bad input.
#include <doctest/doctest.h>

#include <numbers>
#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/hand/icub_hand.hpp>
#include <trigrasp/ik/hand_ik.hpp>

#include "support/hand_triplets.hpp"
#include "support/test_hands.hpp"
#include "support/surfaces.hpp"

using namespace trigrasp;
using trigrasp::test::random_joints;
using trigrasp::test::random_rotation;
using trigrasp::test::triplet_from_fk;

using test::IcubRightHandV2_5;
using test::NumericCapsulesHand;
using test::sampled_sphere;

TEST_CASE_TEMPLATE("fingertip Jacobians match central finite differences", H, TRIGRASP_TEST_HANDS) {
  static_assert(HandModel<H>);
  const H hand;
  Rng rng(7);
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const auto q = random_joints(hand, rng);
    const auto tips = hand.fingertips(q);
    for (int j = 0; j < static_cast<int>(q.size()); ++j) {
      auto qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const auto tp = hand.fingertips(qp), tm = hand.fingertips(qm);
      for (std::size_t f = 0; f < 3; ++f) {
        const Eigen::Vector3d dp = (tp[f].position - tm[f].position) / (2 * h);
        const Eigen::Vector3d dz = (tp[f].push - tm[f].push) / (2 * h);
        worst = std::max({worst, (dp - tips[f].d_position.col(j)).norm(), (dz - tips[f].d_push.col(j)).norm()});
      }
    }
    for (const auto& t : tips) CHECK(t.push.norm() == doctest::Approx(1.0).epsilon(1e-12));
  }
  MESSAGE(hand.name() << ": worst Jacobian error " << worst);
  CHECK(worst < 1e-8);
}

TEST_CASE_TEMPLATE("capsule Jacobians match central finite differences of the capsules", H, TRIGRASP_TEST_HANDS) {
  static_assert(HasCapsuleJacobians<H>);
  const H hand;
  Rng rng(8);
  const double h = 1e-6;
  double worst = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    const auto q = random_joints(hand, rng);
    const auto caps = hand.capsules(q);
    const auto jac = hand.capsule_jacobians(q);
    REQUIRE(jac.size() == caps.size());
    for (int j = 0; j < static_cast<int>(q.size()); ++j) {
      auto qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const auto cp = hand.capsules(qp), cm = hand.capsules(qm);
      for (std::size_t c = 0; c < caps.size(); ++c) {
        worst = std::max({worst, ((cp[c].a - cm[c].a) / (2 * h) - jac[c].a.col(j)).norm(), ((cp[c].b - cm[c].b) / (2 * h) - jac[c].b.col(j)).norm()});
      }
    }
  }
  MESSAGE(hand.name() << ": worst capsule Jacobian error " << worst);
  CHECK(worst < 1e-8);
}

TEST_CASE("iCub straight fingers: the published fingertip positions (robot-kinematics.md), and left mirrors right") {
  const IcubRightHand right;
  const IcubLeftHand left;
  IcubRightHand::Joints q = IcubRightHand::Joints::Zero();
  q[0] = 10.0 * std::numbers::pi / 180.0;  // thumb opposition at its lower limit
  const std::array<Eigen::Vector3d, 3> published{Eigen::Vector3d(0.017, -0.085, 0.019), Eigen::Vector3d(0.074, -0.060, -0.008),
                                                 Eigen::Vector3d(0.087, -0.008, -0.012)};
  const auto r = right.fingertips(q);
  const auto l = left.fingertips(q);
  for (std::size_t f = 0; f < 3; ++f) {
    CAPTURE(f);
    CHECK((r[f].position - published[f]).norm() < 1e-3);  // the table gives millimetres
    const Eigen::Vector3d mirrored(r[f].position.x(), r[f].position.y(), -r[f].position.z());
    CHECK((l[f].position - mirrored).norm() < 1e-3);
  }
  CHECK(right.can_realise(1));
  CHECK(right.can_realise(2));
  CHECK_FALSE(right.can_realise(3));
  CHECK(BarrettHand{}.can_realise(3));
}

TEST_CASE("Barrett: fingers 1 and 2 mirror each other, and closing brings every pad toward the others") {
  const BarrettHand hand;
  for (double spread : {0.0, 0.5, 1.0}) {
    BarrettHand::Joints open, closed;
    open << spread, 0.3, 0.3, 0.3;
    closed << spread, 1.2, 1.2, 1.2;
    const auto a = hand.fingertips(open), b = hand.fingertips(closed);
    // Mirror images about x = 0, up to the table's sub-millimetre joint offsets (d = -0.8 and
    // 0.2 mm), which point opposite ways in the two fingers.
    CHECK(std::abs(a[0].position.y() - a[1].position.y()) < 2e-3);
    CHECK(std::abs(a[0].position.x() + a[1].position.x()) < 2e-3);
    CHECK(std::abs(a[0].position.z() - a[1].position.z()) < 2e-3);
    auto spread_of = [](const HandState<4>& s) {
      return (s[0].position - s[2].position).norm() + (s[1].position - s[2].position).norm();
    };
    CHECK(spread_of(b) < spread_of(a));
    // Each pad pushes toward the thumb's side (fingers 1, 2) or the fingers' side (thumb).
    CHECK(b[0].push.dot(b[2].position - b[0].position) > 0.0);
    CHECK(b[2].push.dot(b[0].position - b[2].position) > 0.0);
  }
}
