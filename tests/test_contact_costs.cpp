// The costs against their formulas (paper eqs. 3 and 4) at chosen points, and the objective.
#include "support/surfaces.hpp"

#include <trigrasp/costs.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

using namespace trigrasp;

namespace {
constexpr double kPi = std::numbers::pi;
Triplet circle(double a0, double a1, double a2, double r = 0.03) { return test::circle_triplet(a0, a1, a2, r); }
}  // namespace

TEST_CASE("hand-size cost d(T), eq. 3, on both sides of a_max") {
  HandSizeCost d;
  d.a_max = 0.002;
  d.k1 = 2e5;
  d.k2 = 7e2;
  CHECK(d(0.0) == doctest::Approx(2e5 * 0.002 * 0.002));
  CHECK(d(0.0005) == doctest::Approx(2e5 * 0.0015 * 0.0015));
  CHECK(d(0.002) == doctest::Approx(0.0));  // a = a_max: the quadratic branch, zero
  CHECK(d(0.0020001) == doctest::Approx(7e2 * 0.0020001));
  CHECK(d(0.01) == doctest::Approx(7.0));
  // Larger areas are better up to a_max, and worse past it.
  CHECK(d(0.001) < d(0.0005));
  CHECK(d(0.003) > d(0.0019));
}

TEST_CASE("triangle area of a known triangle") {
  const Triplet t = {Contact{{0, 0, 0}, {0, 0, 1}}, Contact{{0.04, 0, 0}, {0, 0, 1}}, Contact{{0, 0.03, 0}, {0, 0, 1}}};
  CHECK(triangle_area(t) == doctest::Approx(0.5 * 0.04 * 0.03));
}

TEST_CASE("hand-shape cost s(T), eq. 4, against hand-computed gaps") {
  const HandShapeCost s;
  const double mu = 0.6;
  const double limit = 2 * std::atan(mu);  // 1.0808 rad
  // 0, 150, 210 degrees: thetas are 30, 30 and 120 degrees: c = 2.
  const Triplet t = circle(0, 150, 210);
  REQUIRE(counter_overlap_count(t, mu) == 2);
  const double th_small = 30 * kPi / 180, th_big = 120 * kPi / 180;
  CHECK(s(t, mu, 2) == 0.0);
  // Want 3: one more pair must overlap; its gap is theta - limit.
  CHECK(s(t, mu, 3) == doctest::Approx(th_big - limit));
  // Want 1: one overlapping pair too many; the smallest of limit - theta over the overlapping pairs.
  CHECK(s(t, mu, 1) == doctest::Approx(limit - th_small));
  // Want 0: both overlapping pairs must go.
  CHECK(s(t, mu, 0) == doctest::Approx(2 * (limit - th_small)));
  // 0, 90, 180: thetas 0 (antipodal), 90, 90 degrees: c = 1; want 3 sums both 90-degree gaps.
  const Triplet u = circle(0, 90, 180);
  REQUIRE(counter_overlap_count(u, mu) == 1);
  CHECK(s(u, mu, 3) == doctest::Approx(2 * (kPi / 2 - limit)));
  CHECK(s(u, mu, 0) == doctest::Approx(limit - 0.0));
}

TEST_CASE("spacing limits and the objective d + w s under force closure") {
  SpacingLimits limits;  // iCub: 0.01 .. 0.08 m, one pair closer than 0.06 m
  CHECK(limits.admits(circle(0, 120, 240, 0.03)));    // sides 0.052 m
  CHECK_FALSE(limits.admits(circle(0, 120, 240, 0.05)));  // sides 0.087 m: too wide
  CHECK_FALSE(limits.admits(circle(0, 1, 180, 0.03)));    // a pair 0.5 mm apart
  CHECK_FALSE(limits.admits(circle(0, 120, 240, 0.036)));  // sides 0.062 m: no close pair
  GraspObjective<> objective;
  objective.mu = 0.6;
  objective.weight = 0.5;
  objective.desired_shape = 3;
  const Triplet t = circle(0, 150, 210, 0.03);
  const auto e = objective.evaluate(t);
  REQUIRE(e.feasible());
  CHECK(e.shape == 2);
  CHECK(e.cost == doctest::Approx(HandSizeCost{}(triangle_area(t)) + 0.5 * HandShapeCost{}(t, 0.6, 3)));
  CHECK(objective.evaluate(circle(0, 120, 240, 0.05)).verdict == TripletVerdict::OutsideSpacing);
  const Eigen::Vector3d up(0, 0, 1);
  const Triplet flat = {Contact{{0, 0, 0}, up}, Contact{{0.03, 0, 0}, up}, Contact{{0, 0.03, 0}, up}};
  CHECK(objective.evaluate(flat).verdict == TripletVerdict::NotForceClosure);
  CHECK(std::isinf(objective.evaluate(flat).cost));

  objective.mu = 0;
  CHECK_THROWS_WITH_AS(objective.validate(), doctest::Contains("mu"), std::invalid_argument);
  objective.mu = 0.6;
  objective.desired_shape = 4;
  CHECK_THROWS_WITH_AS(objective.validate(), doctest::Contains("desired_shape"), std::invalid_argument);
  objective.desired_shape = 1;
  objective.spacing.min_pair = 0.1;
  CHECK_THROWS_AS(objective.validate(), std::invalid_argument);
}

TEST_CASE("normal_error: a robust triplet stays force closure with every normal tilted that far, a fragile one pays the penalty") {
  GraspObjective<> objective;
  objective.mu = 0.6;
  objective.normal_error = 0.08;
  Rng rng(21);
  // Each normal turned by exactly `angle` about a random axis across it.
  auto tilted = [&](Triplet t, double angle) {
    for (auto& c : t) {
      const Eigen::Vector3d axis = c.normal.cross(test::random_unit(rng)).normalized();
      c.normal = Eigen::AngleAxisd(angle, axis) * c.normal;
    }
    return t;
  };
  int robust = 0, fragile = 0, fragile_broken = 0;
  for (int k = 0; k < 4000; ++k) {
    const Triplet t = {test::sphere_contact(rng, 0.03), test::sphere_contact(rng, 0.03), test::sphere_contact(rng, 0.03)};
    const auto e = objective.evaluate(t);
    if (!e.feasible()) continue;
    const double base = e.size_cost + objective.weight * e.shape_cost;
    if (e.robust) {
      ++robust;
      CHECK(e.cost == doctest::Approx(base));
      bool all = true;
      for (int s = 0; s < 20; ++s) all = all && is_force_closure(tilted(t, objective.normal_error), objective.mu);
      CHECK(all);
    } else {
      ++fragile;
      CHECK(e.cost == doctest::Approx(base + objective.fragile_penalty));
      bool all = true;
      for (int s = 0; s < 20; ++s) all = all && is_force_closure(tilted(t, objective.normal_error), objective.mu);
      fragile_broken += !all;
    }
  }
  MESSAGE(robust << " robust and " << fragile << " fragile feasible triplets, " << fragile_broken << " of these broken by some tilt");
  REQUIRE(robust > 50);
  REQUIRE(fragile > 50);
  CHECK(fragile_broken > fragile / 4);  // the tilts do break what the narrowed cones leave out
  objective.normal_error = std::atan(objective.mu);
  CHECK_THROWS_WITH_AS(objective.validate(), doctest::Contains("normal_error"), std::invalid_argument);
}

// A user's own policy: any callable of the right shape.
struct FlatSizeCost {
  double operator()(double) const { return 1.0; }
};
TEST_CASE("a user-supplied cost policy replaces the default") {
  GraspObjective<FlatSizeCost> objective;
  objective.mu = 0.6;
  objective.desired_shape = 2;
  const auto e = objective.evaluate(circle(0, 150, 210, 0.03));
  REQUIRE(e.feasible());
  CHECK(e.cost == doctest::Approx(1.0));
}

// NearTopPreference adds weight x (how far the contacts' mean height, along `up`, lies below
// top - band) to w s: checked against heights worked out by hand, with `up` tilted off z so
// that a policy measuring plain z would fail.
TEST_CASE("near-top preference: w s plus the weighted depth of the mean contact height below the band") {
  const double mu = 0.6;
  const Eigen::Vector3d up = Eigen::Vector3d(0.0, 0.6, 0.8);  // unit
  const Triplet flat = circle(0, 150, 210, 0.03);             // centred on the origin in the z = 0 plane
  NearTopPreference<> p;
  p.up = up;
  p.shape_weight = 0.5;
  p.band = 0.015;
  p.weight = 10.0;
  const double s = HandShapeCost{}(flat, mu, 3);
  REQUIRE(s > 0.0);
  // The circle's mean is the origin: height 0 along any `up`.
  p.top = 0.05;  // 5 cm above it: 3.5 cm below the band
  CHECK(p.depth_below_band(flat) == doctest::Approx(0.035));
  CHECK(p(flat, mu, 3) == doctest::Approx(0.5 * s + 10.0 * 0.035));
  p.top = 0.01;  // within the band: no penalty
  CHECK(p.depth_below_band(flat) == 0.0);
  CHECK(p(flat, mu, 3) == doctest::Approx(0.5 * s));
  // Moving the triplet by d changes its height by d . up: (0, 0.05, 0) is 3 cm up.
  Triplet moved = flat;
  for (auto& c : moved) c.position += Eigen::Vector3d(0.0, 0.05, 0.0);
  p.top = 0.08;
  CHECK(p.depth_below_band(flat) == doctest::Approx(0.065));
  CHECK(p.depth_below_band(moved) == doctest::Approx(0.035));
  // In an objective it is one more shape policy: cost = d + w s' with s' the policy's value.
  GraspObjective<HandSizeCost, NearTopPreference<>> objective;
  objective.mu = mu;
  objective.desired_shape = 3;
  objective.shape_cost = p;
  const auto e = objective.evaluate(moved);
  REQUIRE(e.feasible());
  CHECK(e.shape_cost == doctest::Approx(0.5 * s + 10.0 * 0.035));
  CHECK(e.cost == doctest::Approx(HandSizeCost{}(triangle_area(moved)) + e.shape_cost));
}

// EdgePreference adds its penalty to w s when none of the triplet's contacts is at one of its
// edge positions, and nothing when one is: a triplet whose contact sits a micrometre off an
// edge position is not on it. In an objective the penalty puts every edge triplet, robust or
// fragile, before every other.
TEST_CASE("edge preference: w s, plus the penalty unless a contact is one of the edges") {
  const double mu = 0.6;
  const Triplet flat = circle(0, 150, 210, 0.03);
  EdgePreference<> p;
  p.shape_weight = 0.5;
  const double s = HandShapeCost{}(flat, mu, 3);
  CHECK(p(flat, mu, 3) == doctest::Approx(0.5 * s + p.penalty));  // no edges at all
  p.edges = {Eigen::Vector3d(1.0, 1.0, 1.0), flat[2].position};
  CHECK(p.has_edge(flat));
  CHECK(p(flat, mu, 3) == doctest::Approx(0.5 * s));
  p.edges = {flat[2].position + Eigen::Vector3d(1e-6, 0.0, 0.0)};
  CHECK_FALSE(p.has_edge(flat));
  CHECK(p(flat, mu, 3) == doctest::Approx(0.5 * s + p.penalty));

  GraspObjective<HandSizeCost, EdgePreference<>> objective;
  objective.mu = mu;
  objective.desired_shape = 3;
  objective.shape_cost = p;
  REQUIRE(objective.shape_cost.penalty > objective.fragile_penalty + 1.0);
  const auto off = objective.evaluate(flat);
  objective.shape_cost.edges = {flat[0].position};
  const auto on = objective.evaluate(flat);
  REQUIRE(off.feasible());
  REQUIRE(on.feasible());
  CHECK(off.cost - on.cost == doctest::Approx(p.penalty));
}
