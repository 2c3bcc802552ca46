// Arm models and arm IK: the Jacobian and the IK objective's gradient against central finite
// differences; round trips (poses made by forward kinematics are reached, checked
// independently); an unreachable pose says so; manipulability against singular values.
#include <doctest/doctest.h>

#include <Eigen/SVD>
#include <trigrasp/arm/icub_arm.hpp>
#include <trigrasp/hand/icub_hand.hpp>
#include <trigrasp/ik/arm_ik.hpp>
#include <trigrasp/ik/hand_arm_ik.hpp>

#include "support/surfaces.hpp"

using namespace trigrasp;

#define TRIGRASP_TEST_ARMS IcubArm<Side::Right>, IcubArm<Side::Left>, IcubArm<Side::Right, IcubArmVersion::V2>, \
                           IcubArm<Side::Left, IcubArmVersion::V1_7>, IcubArm<Side::Right, IcubArmVersion::V2_5>, \
                           IcubArm<Side::Left, IcubArmVersion::V2_5>

namespace {
template <class A>
typename ArmIk<A>::Joints random_feasible_joints(const A& arm, Rng& rng) {
  const auto [a, b] = arm.linear_constraints();
  for (;;) {
    typename ArmIk<A>::Joints q;
    for (int j = 0; j < A::kJoints; ++j)
      q[j] = arm.lower_limits()[j] + (0.05 + 0.9 * rng.uniform()) * (arm.upper_limits()[j] - arm.lower_limits()[j]);
    if (a.rows() == 0 || (a * q - b).maxCoeff() <= 0.0) return q;
  }
}
// Arm and hand joints drawn at random, and the contacts under the pads in that pose, each
// (fingertip radius + standoff) along its normal, which faces the pad's pushing direction.
struct DrawnGrasp {
  IcubRightArm::Joints arm_joints;
  Eigen::Isometry3d palm;
  HandState<IcubRightHand::kActuatedJoints> tips;
  Triplet contacts;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
};
DrawnGrasp draw_grasp(const IcubRightArm& arm, const IcubRightHand& hand, double standoff, Rng& rng) {
  DrawnGrasp d;
  d.arm_joints = random_feasible_joints(arm, rng);
  IcubRightHand::Joints qh;
  for (int k = 0; k < IcubRightHand::kActuatedJoints; ++k)
    qh[k] = hand.lower_limits()[k] + (0.05 + 0.9 * rng.uniform()) * (hand.upper_limits()[k] - hand.lower_limits()[k]);
  d.palm = arm.end_effector(d.arm_joints);
  d.tips = hand.fingertips(qh);
  for (std::size_t f = 0; f < 3; ++f) {
    d.contacts[f].normal = -(d.palm.linear() * d.tips[f].push);
    d.contacts[f].position = d.palm * d.tips[f].position - (hand.fingertip_radius() + standoff) * d.contacts[f].normal;
    d.centroid += d.contacts[f].position / 3.0;
  }
  return d;
}
// A start away from the drawn pose: every arm joint 0.05 rad off, within the limits.
IcubRightArm::Joints start_near(const IcubRightArm& arm, const IcubRightArm::Joints& q, Rng& rng) {
  IcubRightArm::Joints start = q;
  for (int k = 0; k < IcubRightArm::kJoints; ++k) start[k] += 0.05 * (rng.uniform() < 0.5 ? -1.0 : 1.0);
  return start.cwiseMax(arm.lower_limits()).cwiseMin(arm.upper_limits());
}
}  // namespace

TEST_CASE_TEMPLATE("arm Jacobian and arm IK gradient match central finite differences", A, TRIGRASP_TEST_ARMS) {
  static_assert(ArmModel<A>);
  const A arm;
  Rng rng(8);
  double worst_j = 0.0, worst_g = 0.0;
  for (int trial = 0; trial < 30; ++trial) {
    const auto q = random_feasible_joints(arm, rng);
    const auto j = arm.jacobian(q);
    const Eigen::Isometry3d t = arm.end_effector(q);
    for (int k = 0; k < A::kJoints; ++k) {
      auto qp = q, qm = q;
      qp[k] += 1e-6;
      qm[k] -= 1e-6;
      const Eigen::Isometry3d tp = arm.end_effector(qp), tm = arm.end_effector(qm);
      const Eigen::Vector3d v = (tp.translation() - tm.translation()) / 2e-6;
      // Angular velocity: the rotation from minus to plus, in the root frame.
      const Eigen::Vector3d w = detail::so3_log(tp.linear() * tm.linear().transpose()) / 2e-6;
      worst_j = std::max({worst_j, (v - j.template block<3, 1>(0, k)).norm(), (w - j.template block<3, 1>(3, k)).norm()});
    }
    (void)t;
    detail::ArmIkProblem<A> p;
    p.arm = &arm;
    p.n = A::kJoints;
    p.rest = arm.rest();
    p.target = arm.end_effector(random_feasible_joints(arm, rng));  // orientation error well away from 0
    std::array<double, A::kJoints> x{}, g{};
    for (int k = 0; k < A::kJoints; ++k) x[static_cast<std::size_t>(k)] = q[k];
    p.objective(x.data(), g.data());
    for (int k = 0; k < A::kJoints; ++k) {
      auto xp = x, xm = x;
      xp[static_cast<std::size_t>(k)] += 1e-6;
      xm[static_cast<std::size_t>(k)] -= 1e-6;
      const double fd = (p.objective(xp.data(), nullptr) - p.objective(xm.data(), nullptr)) / 2e-6;
      worst_g = std::max(worst_g, std::abs(fd - g[static_cast<std::size_t>(k)]));
    }
  }
  MESSAGE(arm.name() << ": worst Jacobian error " << worst_j << ", worst IK gradient error " << worst_g);
  CHECK(worst_j < 1e-8);
  CHECK(worst_g < 1e-7);
}

TEST_CASE_TEMPLATE("arm IK round trip: poses made by forward kinematics are reached, checked independently", A, TRIGRASP_TEST_ARMS) {
  const A arm;
  const ArmIk<A> ik(arm);
  Rng rng(21);
  int reached = 0;
  const int trials = 100;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::Isometry3d target = arm.end_effector(random_feasible_joints(arm, rng));
    const auto s = ik.solve(target);
    if (!s.reachable) continue;
    ++reached;
    const Eigen::Isometry3d got = arm.end_effector(s.joints);
    CHECK((got.translation() - target.translation()).norm() <= 0.01);
    CHECK(Eigen::AngleAxisd(got.linear() * target.linear().transpose()).angle() <= 0.05);
    CHECK((s.joints.array() >= arm.lower_limits().array()).all());
    CHECK((s.joints.array() <= arm.upper_limits().array()).all());
    const auto [a, b] = arm.linear_constraints();
    CHECK((a * s.joints - b).maxCoeff() <= 1e-6);
    // Manipulability: the product of the Jacobian's singular values.
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(arm.jacobian(s.joints));
    CHECK(s.manipulability == doctest::Approx(svd.singularValues().prod()).epsilon(1e-9));
  }
  MESSAGE(arm.name() << ": reached " << reached << " of " << trials);
  CHECK(reached >= 95);
}

TEST_CASE("arm IK: an unreachable pose is 'unreachable' with the distance, and bad input is an error") {
  const ArmIk<IcubRightArm> ik;
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() << -1.5, 0.3, 0.0;  // 1.5 m in front of the waist
  const auto s = ik.solve(far);
  CHECK_FALSE(s.reachable);
  CHECK(s.manipulability == 0.0);
  CHECK(s.position_error > 0.5);
  CHECK(s.reason.find("unreachable") != std::string::npos);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::nan("");
  CHECK_THROWS_AS((void)ik.solve(bad), std::invalid_argument);
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  CHECK_THROWS_AS((void)ik.solve(scaled), std::invalid_argument);
  ArmIkOptions o;
  o.position_tolerance = -1.0;
  CHECK_THROWS_AS(ArmIk<IcubRightArm>(IcubRightArm{}, o), std::invalid_argument);
}

TEST_CASE("the joint-limit factor is 0 at a limit and grows toward the middle") {
  const IcubRightArm arm;
  const auto lo = arm.lower_limits(), hi = arm.upper_limits();
  CHECK(joint_limit_factor(lo, lo, hi) == 0.0);
  const IcubRightArm::Joints mid = (lo + hi) / 2;
  const IcubRightArm::Joints near_lo = lo + 0.1 * (hi - lo);
  CHECK(joint_limit_factor(mid, lo, hi) > joint_limit_factor(near_lo, lo, hi));
  CHECK(joint_limit_factor(mid, lo, hi) == doctest::Approx(1.0 - std::exp(-10 * 0.25)));
}

// The clearance rows (phalanx clearance) are checked too: every third trial none, then kept out
// of the grown ellipsoids, then out of a sampled sphere's surface.
TEST_CASE("hand and arm IK together: objective, pad and inequality gradients match central finite differences") {
  const IcubRightHand hand;
  const IcubRightArm arm;
  detail::HandArmProblem<IcubRightHand, IcubRightArm> p;
  p.hand = &hand;
  p.arm = &arm;
  p.na = 10;
  p.nh = 8;
  Rng rng(1);
  for (auto& t : p.target) t = Eigen::Vector3d(-0.3 + 0.05 * rng.normal(), 0.05 * rng.normal(), 0.05 * rng.normal());
  for (auto& n : p.normal) n = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
  p.object = Ellipsoid::sphere(Eigen::Vector3d(-0.3, 0, 0), 0.03);
  std::tie(p.a, p.b) = arm.linear_constraints();
  p.palm_centre = detail::palm_centre_of(hand);
  p.palm_in_ee.translation() << 0.01, -0.02, 0.005;  // a non-trivial mounting, to test the Jacobian shift
  const auto clearance = HandIk<IcubRightHand>(hand).clearance_for(p.object);
  REQUIRE(!clearance.empty());
  // Near the palm at the arm's rest, so that the capsules are within its bandwidth.
  const SurfaceModel surface = test::sampled_sphere(arm.end_effector(arm.rest()).translation(), 0.06, 2000);
  const int n = 18;
  double worst = 0.0;
  for (int trial = 0; trial < 15; ++trial) {
    p.clearance = trial % 3 == 0 ? decltype(clearance){} : clearance;
    p.surface = trial % 3 == 2 ? &surface : nullptr;
    const int m = p.inequality_count();
    CHECK(m == 1 + static_cast<int>(p.a.rows()) + static_cast<int>(p.clearance.size()));
    std::vector<double> x(n);
    for (int k = 0; k < 10; ++k) x[static_cast<std::size_t>(k)] = arm.rest()[k] + 0.2 * rng.normal();
    for (int k = 0; k < 8; ++k) x[10 + static_cast<std::size_t>(k)] = hand.lower_limits()[k] + rng.uniform() * (hand.upper_limits()[k] - hand.lower_limits()[k]);
    std::vector<double> g(n), ge(9 * n), gi(static_cast<std::size_t>(m * n)), r9(9), ri(static_cast<std::size_t>(m));
    p.objective(x.data(), g.data());
    p.pads(r9.data(), x.data(), ge.data());
    p.inequalities(static_cast<unsigned>(m), ri.data(), x.data(), gi.data());
    for (int k = 0; k < n; ++k) {
      auto xp = x, xm = x;
      xp[static_cast<std::size_t>(k)] += 1e-6;
      xm[static_cast<std::size_t>(k)] -= 1e-6;
      worst = std::max(worst, std::abs((p.objective(xp.data(), nullptr) - p.objective(xm.data(), nullptr)) / 2e-6 - g[static_cast<std::size_t>(k)]));
      std::vector<double> ep(9), em(9), ip(static_cast<std::size_t>(m)), im(static_cast<std::size_t>(m));
      p.pads(ep.data(), xp.data(), nullptr);
      p.pads(em.data(), xm.data(), nullptr);
      for (int i = 0; i < 9; ++i) {
        const double an = ge[static_cast<std::size_t>(i * n + k)];
        worst = std::max(worst, std::abs((ep[static_cast<std::size_t>(i)] - em[static_cast<std::size_t>(i)]) / 2e-6 - an) / (1.0 + std::abs(an)));
      }
      p.inequalities(static_cast<unsigned>(m), ip.data(), xp.data(), nullptr);
      p.inequalities(static_cast<unsigned>(m), im.data(), xm.data(), nullptr);
      for (int i = 0; i < m; ++i) {
        const double an = gi[static_cast<std::size_t>(i * n + k)];
        worst = std::max(worst, std::abs((ip[static_cast<std::size_t>(i)] - im[static_cast<std::size_t>(i)]) / 2e-6 - an) / (1.0 + std::abs(an)));
      }
    }
  }
  MESSAGE("worst gradient error " << worst);
  CHECK(worst < 1e-6);
}

TEST_CASE("hand and arm IK together: poses made by forward kinematics reached, pads a standoff short of contacts") {
  const IcubRightHand hand;
  const IcubRightArm arm;
  HandIkOptions o;
  o.pad_standoff = 0.003;  // three times the position tolerance: pads aimed at the contacts would fail
  Rng rng(31);
  int tried = 0, solved = 0;
  while (tried < 20) {
    const DrawnGrasp d = draw_grasp(arm, hand, o.pad_standoff, rng);
    const Triplet& contacts = d.contacts;
    const Ellipsoid object = Ellipsoid::sphere(d.centroid, 0.01);
    if (detail::inflated(object, detail::palm_radius_of(hand)).level(d.palm * detail::palm_centre_of(hand)) <= 1.0)
      continue;
    ++tried;
    // Started away from the pose, the hand at mid-range.
    const IcubRightArm::Joints start = start_near(arm, d.arm_joints, rng);
    const IcubRightHand::Joints mid = (hand.lower_limits() + hand.upper_limits()) / 2;
    const auto r =
        solve_hand_arm(hand, arm, Eigen::Isometry3d::Identity(), contacts, {0, 1, 2}, object, start, mid, o, 0.5);
    if (!r.success()) continue;
    ++solved;
    const auto got = hand.fingertips(r.joints);
    const Eigen::Isometry3d reached = arm.end_effector(r.arm_joints);
    for (std::size_t f = 0; f < 3; ++f)
      CHECK((reached * got[f].position -
             (contacts[f].position + (hand.fingertip_radius() + o.pad_standoff) * contacts[f].normal))
                .norm() < 1e-3);
  }
  MESSAGE("solved " << solved << " of " << tried);
  CHECK(solved >= 10);
}

// With the hand IK's clearance points, the joint solve keeps the phalanges out of the object: a
// sphere inside the grasp, which the capsules of the drawn configuration often cross. Checked by
// the exact distance to the sphere at every clearance point (capsule radius minus its distance
// from the sphere's surface), against the same solves without clearance (13 of 20 intruding;
// with it 20 solved, 1 intruding).
TEST_CASE("hand and arm IK together with phalanx clearance: the capsules kept out of a sphere inside the grasp") {
  const IcubRightHand hand;
  const IcubRightArm arm;
  const HandIkOptions o;
  const HandIk<IcubRightHand> hand_ik(hand, o);
  Rng rng(37);
  int tried = 0, intruding_without = 0, solved_with = 0, intruding_with = 0;
  double worst_with = -1.0;
  while (tried < 20) {
    const DrawnGrasp d = draw_grasp(arm, hand, 0.0, rng);
    const Triplet& contacts = d.contacts;
    const Eigen::Vector3d& centroid = d.centroid;
    double nearest_pad = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < 3; ++f)
      nearest_pad = std::min(nearest_pad, (d.palm * d.tips[f].position - centroid).norm());
    const double radius = 0.5 * (nearest_pad - hand.fingertip_radius());
    if (radius < 0.005) continue;
    const Ellipsoid object = Ellipsoid::sphere(centroid, radius);
    if (detail::inflated(object, detail::palm_radius_of(hand)).level(d.palm * detail::palm_centre_of(hand)) <= 1.0)
      continue;
    ++tried;
    // Deepest clearance point of a solution, metres (> 0: into the sphere).
    auto intrusion = [&](const auto& r) {
      const auto caps = hand.capsules(r.joints);
      double worst = -1.0;
      for (const auto& k : hand_ik.clearance_for(object)) {
        const Eigen::Vector3d p = r.palm * (caps[k.capsule].a + k.along * (caps[k.capsule].b - caps[k.capsule].a));
        worst = std::max(worst, k.radius - ((p - centroid).norm() - radius));
      }
      return worst;
    };
    const IcubRightArm::Joints start = start_near(arm, d.arm_joints, rng);
    const IcubRightHand::Joints mid = (hand.lower_limits() + hand.upper_limits()) / 2;
    const auto free =
        solve_hand_arm(hand, arm, Eigen::Isometry3d::Identity(), contacts, {0, 1, 2}, object, start, mid, o, 0.5);
    if (free.success() && intrusion(free) > 1e-3) ++intruding_without;
    const auto kept = solve_hand_arm(hand, arm, Eigen::Isometry3d::Identity(), contacts, {0, 1, 2}, object, start, mid,
                                     o, 0.5, hand_ik.clearance_for(object));
    if (!kept.success()) continue;
    ++solved_with;
    worst_with = std::max(worst_with, intrusion(kept));
    intruding_with += intrusion(kept) > 1e-4;
  }
  MESSAGE("without clearance " << intruding_without << " of 20 solved intruding; with it " << solved_with << " solved, "
                               << intruding_with << " intruding, deepest " << worst_with * 1e3 << " mm");
  // SLSQP may end on a violated inequality (the result's success is about the pads): rarely.
  CHECK(intruding_without >= 5);
  CHECK(solved_with >= 10);
  CHECK(intruding_with <= intruding_without / 4);
}

TEST_CASE("the iCub forearm: capsule Jacobians match central differences, and the arm IK keeps it above a table") {
  const IcubRightArm arm;
  Rng rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    IcubRightArm::Joints q;
    for (int k = 0; k < 10; ++k) q[k] = rng.uniform(arm.lower_limits()[k], arm.upper_limits()[k]);
    const auto jac = arm.capsule_jacobians(q);
    REQUIRE(jac.size() == arm.capsules(q).size());
    for (int k = 0; k < 10; ++k) {
      IcubRightArm::Joints qp = q, qm = q;
      qp[k] += 1e-6;
      qm[k] -= 1e-6;
      const Capsule p = arm.capsules(qp)[0], m = arm.capsules(qm)[0];
      CHECK(((p.a - m.a) / 2e-6 - jac[0].first.col(k)).norm() < 1e-7);
      CHECK(((p.b - m.b) / 2e-6 - jac[0].second.col(k)).norm() < 1e-7);
    }
  }
  // A pose reached with the forearm low: given a table just under the hand, the IK finds joints
  // that reach it with the forearm a radius above (checked on the arm's own capsules).
  const ArmIk<IcubRightArm> ik(arm);
  const IcubRightArm::Joints low = (IcubRightArm::Joints() << 0, 0, 0, -0.3, 0.3, 0.0, 1.3, 0, 0, 0).finished();
  const Eigen::Isometry3d pose = arm.end_effector(low);
  const Capsule forearm = arm.capsules(low)[0];
  const double hand_z = pose.translation().z();
  const double forearm_low = std::min(forearm.a.z(), forearm.b.z()) - forearm.radius;
  MESSAGE("palm at z " << hand_z << ", forearm down to " << forearm_low);
  const Eigen::Hyperplane<double, 3> table(Eigen::Vector3d::UnitZ(), -(std::min(hand_z, forearm_low + 0.02) - 0.01));
  const auto free = ik.solve(pose);
  REQUIRE(free.reachable);
  const auto above = ik.solve(pose, std::nullopt, table);
  CHECK(above.below_support <= 5e-4);
  for (const Capsule& c : arm.capsules(above.joints)) {
    CHECK(table.signedDistance(c.a) - c.radius >= -5e-4);
    CHECK(table.signedDistance(c.b) - c.radius >= -5e-4);
  }
  if (above.reachable) CHECK((arm.end_effector(above.joints).translation() - pose.translation()).norm() <= 0.002 + 1e-9);
  else CHECK(above.reason.find("below the table") != std::string::npos);
}
