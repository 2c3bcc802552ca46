// The planner's extension points (trigrasp/planner/planner.hpp): policies that are objects with
// their own settings (searcher, costs, local solver) and each hand searched with its own limits,
// each checked against the same plan made another way or against the cost recomputed.
#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/pipeline.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <stdexcept>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

using namespace trigrasp;

namespace {

const Eigen::Vector3d kObject(-0.3, 0.0, -0.05);  // root frame: 30 cm in front of the waist

sensor::View sphere_view(double radius = 0.035) {
  return sensor::render({sensor::Sphere{kObject, radius}}, sensor::icub_eyes_looking_at(kObject), sensor::NoiseModel{}, 3);
}

PlanOptions long_budgets() {
  PlanOptions o;
  o.viewpoint = sensor::icub_eyes_looking_at(kObject).position;
  o.mu = std::tan(0.8);
  o.search.triplets_per_shape = 2;
  o.time_budget = 60.0;  // no deadline may decide anything here
  o.hand_ik.time_budget = 60.0;
  o.arm.ik.time_budget = 60.0;
  o.threads = 2;
  return o;
}

// The grasps as a comparable record: what each hand did, whatever the order of the hands.
std::vector<std::string> described(const PlanResult& r) {
  std::vector<std::string> out;
  for (const Grasp& g : r.grasps) {
    std::ostringstream s;
    s << g.hand_name << (g.usable() ? " usable" : " not usable");
    for (std::size_t f = 0; f < 3; ++f) s << ' ' << g.cloud_indices[f];
    s << " cost " << g.hand_ik_cost << " shape " << g.desired_shape;
    out.push_back(s.str());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// A local solver that counts its calls and otherwise is SLSQP.
struct CountingSolver {
  std::shared_ptr<std::atomic<int>> calls = std::make_shared<std::atomic<int>>(0);
  template <class... Args>
  auto operator()(Args&&... args) const {
    ++*calls;
    return SlsqpSolver{}(std::forward<Args>(args)...);
  }
};

// A size cost with a member named a_max of its own: the planner must leave it alone.
struct FixedAreaCost {
  double a_max = 1e-4;  // m^2: a tiny triangle is best
  double operator()(double area) const { return std::abs(area - a_max) * 1e3; }
};

}  // namespace

TEST_CASE("planner policies: a searcher object carries its settings into the plan") {
  const sensor::View view = sphere_view();
  const PlanOptions o = long_budgets();
  const PlanResult by_default = plan(view.points, o);
  REQUIRE(by_default.found());
  // Its parameters are used: a swarm stopped after 5 idle iterations evaluates fewer triplets.
  Dpso impatient;
  impatient.parameters.stagnation_iterations = 5;
  impatient.parameters.restart_iterations = 5;
  const PlanResult quick = make_planner(icub_manipulators(), PlannerPolicies{impatient}).plan(view.points, o);
  REQUIRE(!quick.searches.empty());
  CHECK(quick.searches.front().iterations < by_default.searches.front().iterations);
  CHECK(quick.searches.front().iterations <= 2 * 5 + 5);
  static_assert(TripletSearcher<Dpso> && TripletSearcher<ExhaustiveSearch> && TripletSearcher<RandomSearch>);
  static_assert(!TripletSearcher<int> && !TripletSearcher<HandSizeCost>);
  // Bad settings of the searcher are refused when the planner is made, before any plan.
  Dpso broken;
  broken.parameters.particles = 0;
  CHECK_THROWS_AS(make_planner(icub_manipulators(), PlannerPolicies{broken}), std::invalid_argument);
}

TEST_CASE("planner policies: the hand IK's local solver is reachable through the planner and gives SLSQP's answer") {
  const sensor::View view = sphere_view();
  const PlanOptions o = long_budgets();
  const CountingSolver counting;
  const auto planner = make_planner(icub_manipulators(), PlannerPolicies<Dpso, HandSizeCost, HandShapeCost, CountingSolver>{{}, {}, {}, counting});
  const PlanResult counted = planner.plan(view.points, o);
  CHECK(*counting.calls > 0);
  CHECK(described(counted) == described(plan(view.points, o)));
}

TEST_CASE("planner policies: a cost with its own a_max keeps it, and HandSizeCost gets each hand's limit") {
  HandSizeCost size;
  CHECK(size.with_area_limit(0.001).a_max == 0.001);
  CHECK(detail::size_cost_for(FixedAreaCost{}, 0.5).a_max == 1e-4);  // left as the caller made it
  CHECK(detail::size_cost_for(HandSizeCost{}, 0.5).a_max == 0.5);
  // Through the planner: the tiny-triangle cost is what ranks the search's triplets.
  const sensor::View view = sphere_view();
  PlanOptions o = long_budgets();
  o.search.triplets_per_shape = 1;
  const auto planner = make_planner(icub_manipulators(), PlannerPolicies<Dpso, FixedAreaCost, HandShapeCost>{});
  const PlanResult r = planner.plan(view.points, o);
  const PlanResult d = plan(view.points, o);
  REQUIRE((!r.searches.empty() && !d.searches.empty() && r.searches[0].found() && d.searches[0].found()));
  CHECK(r.searches[0].best[0].evaluation.area < d.searches[0].best[0].evaluation.area);
}

TEST_CASE("planner: each hand is searched with its own area limit and spacing, so the order of the hands changes nothing") {
  const sensor::View view = sphere_view(0.04);
  PlanOptions o = long_budgets();
  const Manipulator<IcubRightHand, NoArm> icub{"icub", {}, {}, Eigen::Isometry3d::Identity()};
  const Manipulator<BarrettHand, NoArm> barrett{"barrett", {}, {}, Eigen::Isometry3d::Identity()};
  REQUIRE(icub.hand.max_triangle_area() != barrett.hand.max_triangle_area());
  const PlanResult icub_first = plan_with(view.points, o, std::make_tuple(icub, barrett));
  const PlanResult barrett_first = plan_with(view.points, o, std::make_tuple(barrett, icub));
  REQUIRE(icub_first.found());
  CHECK(described(icub_first) == described(barrett_first));
  CHECK(icub_first.best().hand_name == barrett_first.best().hand_name);
  // Each hand's searches scored triangles against its own limit: d(T) recomputed with the iCub's
  // area for its runs (the first group) and the Barrett's for the others.
  const std::size_t icub_runs = realisable_shapes(icub.hand).size();
  REQUIRE(icub_first.searches.size() == icub_runs + realisable_shapes(barrett.hand).size());
  for (std::size_t i = 0; i < icub_first.searches.size(); ++i) {
    const double a_max = (i < icub_runs ? icub.hand.max_triangle_area() : barrett.hand.max_triangle_area()) * o.search.area_fraction;
    for (const ScoredTriplet& t : icub_first.searches[i].best) {
      CAPTURE(i);
      CHECK(t.evaluation.size_cost == doctest::Approx(HandSizeCost{}.with_area_limit(a_max)(t.evaluation.area)));
    }
  }
  // Alike hands are one group: the iCub's two hands search each shape once.
  CHECK(plan(view.points, o).searches.size() == realisable_shapes(icub.hand).size());
}
