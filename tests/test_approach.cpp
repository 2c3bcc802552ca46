// Pre-grasps and approaches (trigrasp/planner/approach.hpp), checked against the models' own
// kinematics and an analytic object: the pre-grasp is the grasp's palm backed off along the
// approach, its hand open and within the joint limits, its arm joints reaching it; a clear
// approach stays out of the true sphere all the way in (sampled finer than the planner does); an
// obstacle on the approach is found and the blocked grasp ranks after the clear one.
#include <trigrasp/pipeline.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include "support/untimed.hpp"

#include <doctest/doctest.h>

using namespace trigrasp;

namespace {

const Eigen::Vector3d kCentre(-0.3, 0.0, -0.05);  // root frame
constexpr double kRadius = 0.035;

const sensor::View& sphere_view() {
  static const sensor::View view =
      sensor::render({sensor::Sphere{kCentre, kRadius}}, sensor::icub_eyes_looking_at(kCentre), sensor::NoiseModel{}, 3);
  return view;
}

PlanOptions sphere_options() {
  PlanOptions o;
  o.viewpoint = sensor::icub_eyes_looking_at(kCentre).position;
  o.mu = std::tan(0.8);
  // Generous: the pre-grasps come last in a plan, and a sanitizer build spends the default 1 s
  // before them (then none is planned, "the time budget ran out").
  test::lift_deadlines(o);
  return o;
}

PlanResult plan_sphere() { return plan(sphere_view().points, sphere_options()); }

// The sphere's best grasp, whose approach is clear; planned once for the tests that only read it.
const Grasp& best_with_clear_approach() {
  static const PlanResult r = plan_sphere();
  REQUIRE(r.found());
  REQUIRE(r.best().pre_grasp.clear);
  return r.best();
}

// How far a capsule (segment a-b, radius r) goes into a sphere: r + R - distance(centre, segment).
double capsule_into_sphere(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r, const Eigen::Vector3d& centre, double radius) {
  const Eigen::Vector3d ab = b - a;
  const double t = ab.squaredNorm() > 0.0 ? std::clamp((centre - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  return r + radius - (a + t * ab - centre).norm();
}

}  // namespace

TEST_CASE("pre-grasp: backed off along the approach, the hand open within its limits, the arm reaching it") {
  const PlanResult r = plan_sphere();
  REQUIRE(r.found());
  const PlanOptions defaults;
  int checked = 0, clear = 0;
  for (const Grasp& g : r.grasps) {
    if (!g.usable()) continue;
    CAPTURE(checked);
    const PreGrasp& pre = g.pre_grasp;
    if (!pre.planned) {  // ranked after one whose approach is clear: not needed
      CHECK(r.best().pre_grasp.clear);
      continue;
    }
    ++checked;
    const Side side = g.manipulator == 0 ? Side::Right : Side::Left;
    const BasicIcubHand<> hand(side);
    const BasicIcubArm<> arm(side);
    // The palm moved back by the distance along a unit direction, its rotation kept.
    CHECK(pre.approach_direction.norm() == doctest::Approx(1.0));
    CHECK((pre.palm_in_root.translation() - (g.palm_in_root.translation() - defaults.approach.distance * pre.approach_direction)).norm() < 1e-9);
    CHECK((pre.palm_in_root.linear() - g.palm_in_root.linear()).norm() < 1e-9);
    // The direction points from the palm toward the contacts.
    const Eigen::Vector3d centroid = (g.contacts[0].position + g.contacts[1].position + g.contacts[2].position) / 3.0;
    CHECK((centroid - g.palm_in_root.translation()).dot(pre.approach_direction) > 0.0);
    // The pre-shape within the limits, and open: its pads farther apart than the grasp's.
    const BasicIcubHand<>::Joints q_pre = pre.hand_joints, q = g.hand_joints;
    CHECK((q_pre - hand.lower_limits()).minCoeff() >= 0.0);
    CHECK((hand.upper_limits() - q_pre).minCoeff() >= 0.0);
    const auto spread = [&](const BasicIcubHand<>::Joints& joints) {
      const auto tips = hand.fingertips(joints);
      return (tips[0].position - tips[1].position).norm() + (tips[0].position - tips[2].position).norm() +
             (tips[1].position - tips[2].position).norm();
    };
    CHECK(spread(q_pre) >= spread(q) - 1e-12);
    // The arm's forward kinematics at the pre-grasp joints: on the pre-grasp within the tolerances.
    REQUIRE(pre.arm_joints.size() == 10);
    const Eigen::Isometry3d reached = arm.end_effector(BasicIcubArm<>::Joints(pre.arm_joints));
    if (pre.reachable) {
      CHECK((reached.translation() - pre.palm_in_root.translation()).norm() <= defaults.arm.ik.position_tolerance + 1e-9);
      CHECK(Eigen::AngleAxisd(reached.linear() * pre.palm_in_root.linear().transpose()).angle() <= defaults.arm.ik.orientation_tolerance + 1e-9);
      CHECK((BasicIcubArm<>::Joints(pre.arm_joints) - arm.lower_limits()).minCoeff() >= 0.0);
      CHECK((arm.upper_limits() - BasicIcubArm<>::Joints(pre.arm_joints)).minCoeff() >= 0.0);
    }
    if (!pre.clear) {
      CHECK_FALSE(pre.reason.empty());
      continue;
    }
    ++clear;
    // A clear approach, sampled every millimetre against the true sphere (the palm and the
    // phalanges, the pads left out, as the planner does), within the 2 mm by which the completed
    // view may differ from the truth.
    double deepest = -1.0, at_grasp = -1.0;
    for (int k = 0; k <= 50; ++k) {
      const double s = k / 50.0;
      const Eigen::Isometry3d palm = Eigen::Translation3d(-(1.0 - s) * defaults.approach.distance * pre.approach_direction) * g.palm_in_root;
      const BasicIcubHand<>::Joints qs = q_pre + s * (q - q_pre);
      const auto tips = hand.fingertips(qs);
      for (const Capsule& c : hand.capsules(qs)) {
        if (is_pad_centre(c.a, tips) || is_pad_centre(c.b, tips)) continue;
        const double d = capsule_into_sphere(palm * c.a, palm * c.b, c.radius, kCentre, kRadius);
        deepest = std::max(deepest, d);
        if (k == 50) at_grasp = std::max(at_grasp, d);
      }
    }
    CAPTURE(pre.path_depth);
    CAPTURE(g.intrusion);
    // A clear grasp's approach stays out of the truth; an intruding grasp's (usable without
    // require_clear) goes no deeper on the way in than the grasp itself.
    if (g.clear) CHECK(deepest < 0.002);
    else CHECK(deepest <= at_grasp + 0.002);
  }
  // Planned in ranking order, four at a time, until the first clear approach: every reached
  // grasp ranked before it has its pre-grasp, and at least four (or all) are planned.
  std::size_t planned = 0, reached = 0;
  bool seen_clear = false;
  for (const Grasp& g : r.grasps) {
    if (!(g.hand_ik_success && g.reachable)) continue;
    ++reached;
    if (g.pre_grasp.planned) ++planned;
    if (!seen_clear) CHECK(g.pre_grasp.planned);
    seen_clear = seen_clear || (g.pre_grasp.planned && g.pre_grasp.clear);
  }
  CHECK(planned >= std::min<std::size_t>(defaults.approach.grasps, reached));
  MESSAGE(clear << " of " << checked << " planned pre-grasps have a clear approach; " << planned << " of " << reached << " reached grasps planned");
  CHECK(checked >= 1);
  CHECK(clear >= 1);
  CHECK(r.best().pre_grasp.clear);  // the ranking puts a clear approach first when there is one
}

TEST_CASE("pre-grasp: an obstacle on the approach blocks it, with the reason, and the grasp ranks after a clear one") {
  const Grasp& best = best_with_clear_approach();
  const auto manipulators = icub_manipulators();
  const auto& man = best.manipulator == 0 ? std::get<0>(manipulators) : std::get<1>(manipulators);
  // A 3 cm sphere around the pre-grasp's palm: far from the grasp, in the way of the approach.
  const Ellipsoid blocker = Ellipsoid::sphere(best.pre_grasp.palm_in_root.translation(), 0.03);
  const PlanOptions o;
  const PreGrasp blocked = detail::plan_pre_grasp(man, best, o.approach, o.arm.ik, o.ranking, blocker, nullptr, std::nullopt);
  CHECK(blocked.planned);
  CHECK_FALSE(blocked.path_clear);
  CHECK_FALSE(blocked.clear);
  CHECK(blocked.path_depth > 0.01);
  CHECK(blocked.reason.find("approach goes") != std::string::npos);
  // The same grasp against a far-away object: clear.
  const PreGrasp free = detail::plan_pre_grasp(man, best, o.approach, o.arm.ik, o.ranking,
                                               Ellipsoid::sphere(Eigen::Vector3d(1.0, 1.0, 1.0), 0.01), nullptr, std::nullopt);
  CHECK(free.path_clear);
  // Ranked: the blocked copy, given first, goes after the clear one.
  Grasp a = best, b = best;
  a.pre_grasp = blocked;
  b.pre_grasp = free;
  CHECK(a.approach_blocked());
  CHECK_FALSE(b.approach_blocked());
  std::vector<Grasp> grasps{a, b};
  detail::rank_grasps(grasps, o.ranking);
  CHECK_FALSE(grasps[0].approach_blocked());
  CHECK(grasps[1].approach_blocked());
  // Not planned is not blocked.
  Grasp c = best;
  c.pre_grasp = PreGrasp{};
  CHECK_FALSE(c.approach_blocked());
}

TEST_CASE("support plane: a table across the approach blocks it, with the reason, and the grasp itself stays clear") {
  const Grasp& best = best_with_clear_approach();
  const auto manipulators = icub_manipulators();
  const auto& man = best.manipulator == 0 ? std::get<0>(manipulators) : std::get<1>(manipulators);
  const PlanOptions o;
  // A plane facing along the approach, 1 cm behind the grasp's hindmost capsule: the grasp is
  // above it, the pre-grasp (5 cm back) below.
  const Eigen::Vector3d n = best.pre_grasp.approach_direction;
  double lowest = std::numeric_limits<double>::infinity();
  for (const PlacedCapsule& c : best.hand_capsules) lowest = std::min({lowest, n.dot(c.a) - c.radius, n.dot(c.b) - c.radius});
  const Eigen::Hyperplane<double, 3> table(n, -(lowest - 0.01));
  const Ellipsoid far_away = Ellipsoid::sphere(Eigen::Vector3d(1.0, 1.0, 1.0), 0.01);
  const PreGrasp blocked = detail::plan_pre_grasp(man, best, o.approach, o.arm.ik, o.ranking, far_away, nullptr, table);
  CHECK(blocked.planned);
  CHECK_FALSE(blocked.path_clear);
  CHECK(blocked.path_table_depth > 0.02);
  CHECK(blocked.reason.find("below the table") != std::string::npos);
  // The grasp's own capsules, at the hand's forward kinematics: 1 cm above it.
  const BasicIcubHand<> hand(best.manipulator == 0 ? Side::Right : Side::Left);
  const double depth = detail::table_depth(hand, best.hand_joints, best.reached_palm_in_root, table);
  CHECK(depth == doctest::Approx(-0.01).epsilon(1e-6));
  // Moved 6 cm further back, the table is behind the whole approach: clear.
  const Eigen::Hyperplane<double, 3> behind(n, -(lowest - 0.06));
  CHECK(detail::plan_pre_grasp(man, best, o.approach, o.arm.ik, o.ranking, far_away, nullptr, behind).path_clear);
}

TEST_CASE("support plane: no usable grasp puts any part of the hand or forearm below the table, and without it some would") {
  // The sphere cut by a table 1.5 cm below its centre (the rendered view does not know it): high
  // enough that a plan without the table puts a grasp under it (with the pads aimed 1 mm short,
  // none went under a table 2 cm below).
  const Eigen::Hyperplane<double, 3> table(Eigen::Vector3d::UnitZ(), -(kCentre.z() - 0.015));
  const sensor::View& view = sphere_view();
  PlanOptions o = sphere_options();
  o.search.triplets_per_shape = 4;
  // The capsules' lowest point above the table, from the hand's own kinematics at the reached palm.
  // The forearm's (the arm's own capsules at its joints) counts too.
  auto height = [&](const Grasp& g) {
    const Side side = g.manipulator == 0 ? Side::Right : Side::Left;
    const BasicIcubHand<> hand(side);
    double h = std::numeric_limits<double>::infinity();
    for (const Capsule& c : hand.capsules(BasicIcubHand<>::Joints(g.hand_joints)))
      h = std::min({h, table.signedDistance(g.reached_palm_in_root * c.a) - c.radius, table.signedDistance(g.reached_palm_in_root * c.b) - c.radius});
    if (g.arm_joints.size() == 10)
      for (const Capsule& c : BasicIcubArm<>(side).capsules(BasicIcubArm<>::Joints(g.arm_joints)))
        h = std::min({h, table.signedDistance(c.a) - c.radius, table.signedDistance(c.b) - c.radius});
    return h;
  };
  const PlanResult free = plan(view.points, o);
  int below = 0;
  for (const Grasp& g : free.grasps) below += g.hand_ik_success && g.reachable && height(g) < -o.ranking.max_below_table;
  MESSAGE(below << " of " << free.grasps.size() << " grasps planned without the table go below it");
  CHECK(below >= 1);

  o.support_plane = table;
  const PlanResult r = plan(view.points, o);
  // The view's points within a fingertip of the table (and under it) are no contacts.
  CHECK(r.table_misfits > 0);
  int usable = 0;
  for (const Grasp& g : r.grasps) {
    for (const Contact& c : g.contacts) CHECK(table.signedDistance(c.position) > 0.0);
    if (!g.hand_ik_success) continue;
    CHECK(g.table_depth == doctest::Approx(-height(g)).epsilon(1e-6));
    CHECK(g.above_table == (height(g) >= -o.ranking.max_below_table));
    if (!g.usable()) continue;
    ++usable;
    CHECK(height(g) >= -o.ranking.max_below_table);
    if (g.pre_grasp.planned && g.pre_grasp.clear) CHECK(g.pre_grasp.path_table_depth <= o.ranking.max_below_table);
  }
  if (!r.found()) {
    CHECK(r.reason.find("below the table") != std::string::npos);
  } else {
    CHECK(usable >= 1);
    CHECK(r.best().above_table);
  }
}

TEST_CASE("support plane: a grasp below the table is not usable and ranks after one above it") {
  Grasp above, under;
  for (Grasp* g : {&above, &under}) {
    g->hand_ik_success = true;
    g->reachable = true;
  }
  under.table_depth = 0.004;
  under.above_table = false;
  under.hand_ik_cost = -1.0;  // cheaper, still after
  CHECK(above.usable());
  CHECK_FALSE(under.usable());
  std::vector<Grasp> grasps{under, above};
  detail::rank_grasps(grasps, RankingOptions{});
  CHECK(grasps[0].above_table);
  std::vector<Grasp> only_under{under};
  const auto why = detail::no_grasp_reason(only_under, RankingOptions{});
  REQUIRE(why);
  CHECK(why->second.find("below the table") != std::string::npos);
  CHECK(why->second.find("4.0") != std::string::npos);
}
