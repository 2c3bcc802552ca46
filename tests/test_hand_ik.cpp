// Hand IK (trigrasp/ik/hand_ik.hpp): objective and constraint gradients against central finite
// differences; round trips (contacts made by forward kinematics are solved); triplets wider
// than the hand; bad input; determinism.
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


TEST_CASE_TEMPLATE("hand IK: objective and constraint gradients match central finite differences", H, TRIGRASP_TEST_HANDS,
                   NumericCapsulesHand) {
  const H hand;
  Rng rng(11);
  double worst = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    detail::HandIkProblem<H> p;
    p.hand = &hand;
    p.joints = static_cast<int>(hand.lower_limits().size());
    p.object = Ellipsoid::from_covariance(Eigen::Vector3d(-0.3, 0.0, 0.0), Eigen::Vector3d(4e-4, 2e-4, 1e-4).asDiagonal());
    p.palm_centre = detail::palm_centre_of(hand);
    p.r0 = random_rotation(rng);
    for (std::size_t f = 0; f < 3; ++f) {
      p.target[f] = Eigen::Vector3d(-0.3 + 0.05 * rng.normal(), 0.05 * rng.normal(), 0.05 * rng.normal());
      p.normal[f] = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    }
    const int n = p.variables();
    std::vector<double> x(static_cast<std::size_t>(n));
    for (int k = 0; k < 3; ++k) x[static_cast<std::size_t>(k)] = -0.3 + 0.1 * rng.normal();
    for (int k = 3; k < 6; ++k) x[static_cast<std::size_t>(k)] = 1.0 * rng.normal();  // far from the identity: tests Jr
    const auto q = random_joints(hand, rng);
    for (int j = 0; j < p.joints; ++j) x[6 + static_cast<std::size_t>(j)] = q[j];

    p.clearance = HandIk<H>(hand).clearance_for(p.object);
    REQUIRE(!p.clearance.empty());
    // Every other trial keeps the phalanges from a sampled surface instead of the ellipsoid.
    static const SurfaceModel surface = sampled_sphere(Eigen::Vector3d(-0.3, 0.0, 0.0), 0.05, 2000);
    if (trial % 2 == 1) p.surface = &surface;
    // And a few points kept above a tilted support plane.
    p.table = Eigen::Hyperplane<double, 3>(Eigen::Vector3d(rng.normal(), rng.normal(), 3.0).normalized(), 0.02 * rng.normal());
    for (std::size_t k = 0; k < 3; ++k) {
      auto above = p.clearance[k];
      above.above_table = true;
      p.clearance.push_back(above);
    }
    const std::size_t m = p.clearance.size();
    std::vector<double> g(x.size()), gc(4 * x.size()), ge(9 * x.size()), gk(m * x.size()), k0(m);
    std::array<double, 4> c{};
    std::array<double, 9> e{};
    p.objective(x.data(), g.data());
    p.constraints(c.data(), x.data(), gc.data());
    p.pad_equalities(e.data(), x.data(), ge.data());
    p.phalanges_outside(k0.data(), x.data(), gk.data());
    // The one-vector layout a solver like IPOPT takes: the same values and gradient rows as the
    // pieces (checked against differences below), in the documented order.
    for (const bool pads_as_equalities : {true, false}) {
      const int rows = p.equality_count(pads_as_equalities) + p.inequality_count(pads_as_equalities);
      std::vector<double> all(static_cast<std::size_t>(rows)), all_grad(static_cast<std::size_t>(rows * n));
      p.all_constraints(all.data(), x.data(), all_grad.data(), pads_as_equalities);
      std::vector<double> expected, expected_grad;
      auto append = [&](const double* v, const double* gr, std::size_t count) {
        expected.insert(expected.end(), v, v + count);
        expected_grad.insert(expected_grad.end(), gr, gr + count * x.size());
      };
      if (pads_as_equalities) {
        append(e.data(), ge.data(), 9);
        append(&c[3], &gc[3 * x.size()], 1);
      } else {
        append(c.data(), gc.data(), 4);
      }
      append(k0.data(), gk.data(), m);
      REQUIRE(expected.size() == all.size());
      for (std::size_t i = 0; i < all.size(); ++i) CHECK(all[i] == doctest::Approx(expected[i]).epsilon(1e-12));
      for (std::size_t i = 0; i < all_grad.size(); ++i) CHECK(all_grad[i] == doctest::Approx(expected_grad[i]).epsilon(1e-12));
    }
    const double h = 1e-6;
    for (int k = 0; k < n; ++k) {
      auto xp = x, xm = x;
      xp[static_cast<std::size_t>(k)] += h;
      xm[static_cast<std::size_t>(k)] -= h;
      const double fd = (p.objective(xp.data(), nullptr) - p.objective(xm.data(), nullptr)) / (2 * h);
      worst = std::max(worst, std::abs(fd - g[static_cast<std::size_t>(k)]));
      std::array<double, 4> cp{}, cm{};
      p.constraints(cp.data(), xp.data(), nullptr);
      p.constraints(cm.data(), xm.data(), nullptr);
      for (int i = 0; i < 4; ++i) {
        const double fdc = (cp[static_cast<std::size_t>(i)] - cm[static_cast<std::size_t>(i)]) / (2 * h);
        const double an = gc[static_cast<std::size_t>(i * n + k)];
        worst = std::max(worst, std::abs(fdc - an) / (1.0 + std::abs(an)));
      }
      // The clearance constraints (their joint columns from the capsule Jacobians, or central
      // differences inside for NumericCapsulesHand; the palm-pose columns analytic): both
      // against differences of the whole constraint.
      std::vector<double> kp(m), km(m);
      p.phalanges_outside(kp.data(), xp.data(), nullptr);
      p.phalanges_outside(km.data(), xm.data(), nullptr);
      for (std::size_t i = 0; i < m; ++i) {
        const double fdk = (kp[i] - km[i]) / (2 * h);
        const double an = gk[i * static_cast<std::size_t>(n) + static_cast<std::size_t>(k)];
        worst = std::max(worst, std::abs(fdk - an) / (1.0 + std::abs(an)));
      }
      std::array<double, 9> ep{}, em{};
      p.pad_equalities(ep.data(), xp.data(), nullptr);
      p.pad_equalities(em.data(), xm.data(), nullptr);
      for (int i = 0; i < 9; ++i) {
        const double fde = (ep[static_cast<std::size_t>(i)] - em[static_cast<std::size_t>(i)]) / (2 * h);
        const double an = ge[static_cast<std::size_t>(i * n + k)];
        worst = std::max(worst, std::abs(fde - an) / (1.0 + std::abs(an)));
      }
    }
  }
  MESSAGE(hand.name() << ": worst gradient error (relative) " << worst);
  CHECK(worst < 1e-5);
}

TEST_CASE_TEMPLATE("hand IK round trip: contacts made by forward kinematics are solved, checked independently", H, TRIGRASP_TEST_HANDS) {
  const H hand;
  const HandIk<H> ik(hand);
  const auto [tried, solved, worst_error] = trigrasp::test::round_trip(ik, hand, 100, 2024);
  MESSAGE(hand.name() << ": solved " << solved << " of " << tried << ", worst pad error " << worst_error * 1e3 << " mm");
  CHECK(solved >= 95);
}

TEST_CASE_TEMPLATE("hand IK pad_standoff: each pad stops the standoff short of its contact, along the normal", H,
                   TRIGRASP_TEST_HANDS) {
  const H hand;
  HandIkOptions o;
  o.pad_standoff = 0.003;  // three times the position tolerance: pads aimed at the contacts would fail
  const HandIk<H> ik(hand, o);
  const auto [tried, solved, worst_error] = trigrasp::test::round_trip(ik, hand, 40, 77, o.pad_standoff);
  MESSAGE(hand.name() << ": solved " << solved << " of " << tried << ", worst pad error " << worst_error * 1e3
                      << " mm");
  CHECK(solved >= 30);
  o.pad_standoff = -1e-3;
  CHECK_THROWS_AS(o.validate(), std::invalid_argument);
}

// A LocalSolver policy that counts its calls and hands them to SLSQP.
struct CountingSolver {
  std::shared_ptr<int> calls = std::make_shared<int>(0);
  template <class Problem>
  LocalSolveOutcome operator()(Problem& problem, std::vector<double>& x, const std::vector<double>& lower, const std::vector<double>& upper,
                               const LocalSolveLimits& limits) const {
    ++*calls;
    CHECK(x.size() == lower.size());
    CHECK(limits.max_evaluations > 0);
    return SlsqpSolver{}(problem, x, lower, upper, limits);
  }
};

TEST_CASE("hand IK: the local solver is a policy: every start goes through it, and SLSQP through it gives the default answer") {
  const IcubRightHand hand;
  Rng rng(77);
  const HandIk<IcubRightHand> plain(hand);
  CountingSolver counting;
  const HandIk<IcubRightHand, CountingSolver> wrapped(hand, HandIkOptions{}, counting);
  int compared = 0;
  while (compared < 10) {
    const auto made = triplet_from_fk(hand, rng);
    if (!made.palm_outside) continue;
    ++compared;
    const int before = *counting.calls;
    const auto a = plain.solve(made.contacts, made.object, 10.0);
    const auto b = wrapped.solve(made.contacts, made.object, 10.0);
    CHECK(*counting.calls - before >= b.starts_run);  // screening and finishing: one call or two per start
    CHECK(a.success() == b.success());
    CHECK(a.cost == doctest::Approx(b.cost).epsilon(1e-12));
    CHECK(a.contact_of_finger == b.contact_of_finger);
    CHECK((a.joints - b.joints).norm() < 1e-12);
  }
}

TEST_CASE("hand IK: a triplet wider than the hand fails with a reason, never a false success") {
  const HandIk<IcubRightHand> ik;
  Triplet wide;
  wide[0] = {Eigen::Vector3d(-0.3, -0.15, 0.0), Eigen::Vector3d(0, -1, 0)};
  wide[1] = {Eigen::Vector3d(-0.3, 0.15, 0.0), Eigen::Vector3d(0, 1, 0)};
  wide[2] = {Eigen::Vector3d(-0.3, 0.0, 0.15), Eigen::Vector3d(0, 0, 1)};
  const auto s = ik.solve(wide, Ellipsoid::sphere(Eigen::Vector3d(-0.3, 0, 0.05), 0.1));
  CHECK_FALSE(s.success());
  CHECK(s.status == HandIkStatus::OutsideHandSpan);
  CHECK(s.reason.find("farther apart") != std::string::npos);
  MESSAGE(s.reason);
  // Just beyond reach but not pruned: the solver runs and says so.
  Triplet apart;
  apart[0] = {Eigen::Vector3d(-0.3, -0.05, 0.0), Eigen::Vector3d(0, -1, 0)};
  apart[1] = {Eigen::Vector3d(-0.3, 0.05, 0.0), Eigen::Vector3d(0, 1, 0)};
  apart[2] = {Eigen::Vector3d(-0.3, 0.0, 0.07), Eigen::Vector3d(0, 0, 1)};
  const auto t = ik.solve(apart, Ellipsoid::sphere(Eigen::Vector3d(-0.3, 0, 0.02), 0.04));
  if (!t.success()) {
    CHECK_FALSE(t.reason.empty());
  } else {
    for (double e : t.position_error) CHECK(e <= 1e-3 * 1.001);
  }
}

TEST_CASE("hand IK: bad input is a clear error") {
  const HandIk<IcubRightHand> ik;
  Triplet t;
  t[0] = {Eigen::Vector3d(-0.3, -0.02, 0.0), Eigen::Vector3d(0, -1, 0)};
  t[1] = {Eigen::Vector3d(-0.3, 0.02, 0.0), Eigen::Vector3d(0, 1, 0)};
  t[2] = {Eigen::Vector3d(-0.3, 0.0, 0.02), Eigen::Vector3d(0, 0, 1)};
  const auto object = Ellipsoid::sphere(Eigen::Vector3d(-0.3, 0, 0), 0.02);
  CHECK_NOTHROW((void)ik.solve(t, object));
  auto bad = t;
  bad[1].normal = Eigen::Vector3d(0, 2, 0);
  CHECK_THROWS_AS((void)ik.solve(bad, object), std::invalid_argument);
  bad[1].normal = Eigen::Vector3d::Zero();
  CHECK_THROWS_AS((void)ik.solve(bad, object), std::invalid_argument);
  bad = t;
  bad[2].position.x() = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_AS((void)ik.solve(bad, object), std::invalid_argument);
  CHECK_THROWS_AS(Ellipsoid::from_covariance(Eigen::Vector3d::Zero(), Eigen::Vector3d(1e-4, 1e-4, 0.0).asDiagonal()),
                  std::invalid_argument);
  CHECK_THROWS_AS(Ellipsoid::from_covariance(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Constant(std::nan(""))),
                  std::invalid_argument);
  CHECK_THROWS_AS(Ellipsoid::sphere(Eigen::Vector3d::Zero(), 0.0), std::invalid_argument);
  HandIkOptions o;
  o.position_tolerance = 0.0;
  CHECK_THROWS_AS(HandIk<IcubRightHand>(IcubRightHand{}, o), std::invalid_argument);
  o = HandIkOptions{};
  o.time_budget = -1.0;
  CHECK_THROWS_AS(HandIk<IcubRightHand>(IcubRightHand{}, o), std::invalid_argument);
  o = HandIkOptions{};
  o.starts = 0;
  CHECK_THROWS_AS(HandIk<IcubRightHand>(IcubRightHand{}, o), std::invalid_argument);
  for (auto spoil : std::initializer_list<void (*)(HandIkOptions&)>{
           [](HandIkOptions& x) { x.start_samples = -1; }, [](HandIkOptions& x) { x.screening_starts = 0; },
           [](HandIkOptions& x) { x.screened_keep = 0; }, [](HandIkOptions& x) { x.screening_evaluations = -1; },
           [](HandIkOptions& x) { x.min_passes = 0; }}) {
    o = HandIkOptions{};
    spoil(o);
    CHECK_THROWS_AS(HandIk<IcubRightHand>(IcubRightHand{}, o), std::invalid_argument);
  }
}

TEST_CASE_TEMPLATE("hand IK: starts chosen from sampled configurations find the known optimum more often", H, TRIGRASP_TEST_HANDS) {
  // Round-trip triplets have a known optimum: the configuration that made them pushes every pad
  // exactly against its normal (cost 0). The default solver, whose first starts come from the
  // table of sampled configurations, must reach it at least as often, and on average end no
  // higher, than the same solver started from mid-range joints.
  const H hand;
  HandIkOptions mid_range;
  mid_range.start_samples = 0;
  mid_range.screening_starts = 1;
  mid_range.screening_evaluations = 25;
  const HandIk<H> sampled(hand), plain(hand, mid_range);
  Rng rng(77);
  int tried = 0, optimum_sampled = 0, optimum_plain = 0;
  double cost_sampled = 0.0, cost_plain = 0.0;
  while (tried < 60) {
    const auto made = triplet_from_fk(hand, rng);
    if (!made.palm_outside) continue;
    ++tried;
    const auto a = sampled.solve(made.contacts, made.object, 10.0);
    const auto b = plain.solve(made.contacts, made.object, 10.0);
    const double ca = a.success() ? a.cost : 6.0, cb = b.success() ? b.cost : 6.0;
    cost_sampled += ca / 60.0;
    cost_plain += cb / 60.0;
    optimum_sampled += ca < 1e-3 ? 1 : 0;
    optimum_plain += cb < 1e-3 ? 1 : 0;
  }
  MESSAGE(hand.name() << ": optimum reached " << optimum_sampled << " (sampled starts) vs " << optimum_plain << " (mid-range) of " << tried
                      << "; mean cost " << cost_sampled << " vs " << cost_plain);
  CHECK(optimum_sampled >= optimum_plain);
  CHECK(cost_sampled <= cost_plain + 1e-9);
}

TEST_CASE("hand IK: the same input gives the same answer") {
  const HandIk<IcubLeftHand> ik;
  Rng rng(5);
  const auto made = triplet_from_fk(IcubLeftHand{}, rng);
  const auto a = ik.solve(made.contacts, made.object), b = ik.solve(made.contacts, made.object);
  CHECK(a.status == b.status);
  CHECK(a.joints == b.joints);
  CHECK(a.palm.matrix() == b.palm.matrix());
}

TEST_CASE_TEMPLATE("hand IK with a support plane: the hand is kept above it, where without one it goes under", H, TRIGRASP_TEST_HANDS) {
  const H hand;
  const HandIk<H> ik(hand);
  Rng rng(21);
  int under_without = 0, solved_with = 0, solved_without = 0;
  double worst_with = -1.0;
  for (int trial = 0; trial < 16; ++trial) {
    const auto made = triplet_from_fk(hand, rng);
    // A table under the contacts, along a random up, 2 mm under the lowest pad (its centre off
    // the contact by the fingertip radius, its capsule as thick as the hand's thickest).
    const Eigen::Vector3d up = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    double lowest = std::numeric_limits<double>::infinity(), thickest = 0.0;
    for (const auto& c : made.contacts) lowest = std::min(lowest, up.dot(c.position + hand.fingertip_radius() * c.normal));
    for (const Capsule& c : hand.capsules(0.5 * (hand.lower_limits() + hand.upper_limits()))) thickest = std::max(thickest, c.radius);
    const Eigen::Hyperplane<double, 3> table(up, -(lowest - thickest - 0.002));
    // The deepest capsule below it (metres; pads included), as the planner measures it.
    auto depth = [&](const auto& s) {
      double worst = -std::numeric_limits<double>::infinity();
      for (const Capsule& c : hand.capsules(s.joints))
        worst = std::max(worst, c.radius - std::min(table.signedDistance(s.palm * c.a), table.signedDistance(s.palm * c.b)));
      return worst;
    };
    const auto without = ik.solve_all(made.contacts, made.object, 1.0).front();
    const auto with = ik.solve_all(made.contacts, made.object, 1.0, std::nullopt, nullptr, table).front();
    if (without.success()) {
      ++solved_without;
      under_without += depth(without) > 0.005;
    }
    if (with.success()) {
      ++solved_with;
      worst_with = std::max(worst_with, depth(with));
    }
  }
  MESSAGE(hand.name() << ": without the table " << solved_without << " solved, " << under_without << " of them more than 5 mm under it; with it "
                      << solved_with << " solved, the deepest " << 1e3 * worst_with << " mm");
  CHECK(under_without >= 3);             // the case arises
  CHECK(worst_with < 1e-4);              // every solution with the table is above it
  CHECK(solved_with > solved_without - under_without);  // some of those that went under are lifted, not refused
}
