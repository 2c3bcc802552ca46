// The planner end to end on single views of analytic objects in front of the iCub. Every grasp
// returned is checked independently of the planner: the contacts lie on the true surface and are
// force closure by the wrench-space LP (not the exact test the search used); forward kinematics of
// the returned hand joints at the returned palm pose puts each pad on its contact, pushing into
// it; the joints respect their limits; the arm's forward kinematics reaches the palm pose.
#include <trigrasp/pipeline.hpp>
#include <trigrasp/sensor/single_view.hpp>
#include <trigrasp/wrench_space.hpp>

#include "support/sanitized.hpp"
#include "support/untimed.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <limits>
#include <map>
#include <thread>

using namespace trigrasp;

namespace {

const Eigen::Vector3d kObject(-0.3, 0.0, -0.05);  // root frame: 30 cm in front of the waist

struct Scene {
  std::string name;
  sensor::Shape shape;
  double mu;
  std::function<double(const Eigen::Vector3d&)> surface_distance;
  std::function<Scene(const Eigen::Vector3d&)> at;  // the same object centred elsewhere
};

// The authors' friction cone (0.8 rad, mu = 1.03) for all three: a single view of a box shows
// faces at right angles, on which no triplet is force closure at mu = 0.6.
Scene sphere_at(const Eigen::Vector3d& c) {
  return {"sphere", sensor::Sphere{c, 0.035}, std::tan(0.8), [c](const Eigen::Vector3d& p) { return std::abs((p - c).norm() - 0.035); },
          sphere_at};
}
Scene box_at(const Eigen::Vector3d& c) {
  sensor::Box box;
  box.centre = c;
  box.rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  box.half_extents = {0.025, 0.03, 0.04};
  return {"box", box, std::tan(0.8),
          [box](const Eigen::Vector3d& p) {
            const Eigen::Vector3d d = (box.rotation.transpose() * (p - box.centre)).cwiseAbs() - box.half_extents;
            const double outside = d.cwiseMax(0.0).norm();
            return outside > 0.0 ? outside : -d.maxCoeff();
          },
          box_at};
}
Scene cylinder_at(const Eigen::Vector3d& c) {
  sensor::Cylinder can;
  can.base = c - Eigen::Vector3d(0, 0, 0.05);
  can.radius = 0.03;
  can.height = 0.1;
  return {"cylinder", can, std::tan(0.8),
          [can](const Eigen::Vector3d& p) {
            const Eigen::Vector3d l = p - can.base;
            const double radial = std::abs(std::hypot(l.x(), l.y()) - can.radius);
            const double cap = std::min(std::abs(l.z()), std::abs(l.z() - can.height));
            return std::min(radial, std::hypot(l.x(), l.y()) <= can.radius ? cap : 1.0);
          },
          cylinder_at};
}
std::vector<Scene> scenes() { return {sphere_at(kObject), box_at(kObject), cylinder_at(kObject)}; }

sensor::View view_of(const sensor::Shape& shape, const Eigen::Vector3d& at = kObject) {
  return sensor::render({shape}, sensor::icub_eyes_looking_at(at), sensor::NoiseModel{}, 3);
}

PlanOptions options_for(const Scene& s, const Eigen::Vector3d& at = kObject) {
  PlanOptions o;
  o.viewpoint = sensor::icub_eyes_looking_at(at).position;
  o.mu = s.mu;
  return o;
}

// The same with budgets no deadline can reach: for tests whose outcome must not depend on the
// machine's speed (a sanitizer build runs several times slower than the 1 s default allows).
PlanOptions untimed_options_for(const Scene& s, const Eigen::Vector3d& at = kObject) {
  PlanOptions o = options_for(s, at);
  test::lift_deadlines(o);
  return o;
}

template <class Hand, class Arm>
void check_grasp(const Grasp& g, const Hand& hand, const Arm& arm, const PlanOptions& o, const sensor::View& view,
                 const Scene& scene) {
  Triplet t;
  for (std::size_t f = 0; f < 3; ++f) {
    t[f] = g.contacts[f];
    if (!g.hidden[f]) {
      CHECK((g.contacts[f].position - view.points[g.cloud_indices[f]]).norm() < 1e-12);  // a cloud point
      CHECK(scene.surface_distance(g.contacts[f].position) < 2e-3);                      // on the true surface
    } else {
      // On the hidden back (the hidden_contacts fallback): a mirror of the seen point it names,
      // moved mirror_outset out along its normal on purpose.
      CHECK((g.contacts[f].position - view.points[g.cloud_indices[f]]).norm() > 1e-3);
      CHECK(scene.surface_distance(g.contacts[f].position) < 2e-3 + o.completion.mirror_outset);
    }
  }
  // Force closure by the wrench-space LP with pyramids circumscribing the true cones (64 edges,
  // mu / cos(pi / 64)): a necessary condition the exact test must not contradict. (An inscribed
  // pyramid would be sufficient only: it misses triplets near the boundary, as the box's are.)
  CHECK(wrench_space_force_closure(t, o.mu / std::cos(std::numbers::pi / 64), 64));
  CHECK(g.force_closure_margin > 0.0);
  const typename HandIk<Hand>::Joints q = g.hand_joints;
  CHECK((q.array() >= hand.lower_limits().array() - 1e-9).all());
  CHECK((q.array() <= hand.upper_limits().array() + 1e-9).all());
  const auto tips = hand.fingertips(q);
  for (std::size_t f = 0; f < 3; ++f) {
    const Contact& c = g.contacts[static_cast<std::size_t>(g.contact_of_finger[f])];
    CHECK((g.palm_in_root * tips[f].position - (c.position + (hand.fingertip_radius() + o.hand_ik.pad_standoff) * c.normal)).norm() < 1e-3);
    CHECK((g.palm_in_root.linear() * tips[f].push).dot(c.normal) < 0.0);
  }
  const typename ArmIk<Arm>::Joints a = g.arm_joints;
  CHECK((a.array() >= arm.lower_limits().array() - 1e-9).all());
  CHECK((a.array() <= arm.upper_limits().array() + 1e-9).all());
  const Eigen::Isometry3d reached = arm.end_effector(a);
  CHECK((reached.translation() - g.palm_in_root.translation()).norm() <= o.arm.ik.position_tolerance + 1e-9);
  CHECK(Eigen::AngleAxisd(reached.linear() * g.palm_in_root.linear().transpose()).angle() <= o.arm.ik.orientation_tolerance + 1e-9);
  CHECK(g.manipulability > 0.0);
}

// The sphere and the cylinder each at three places in reach, seen from the camera, planned with
// phalanx clearance and budgets no deadline can reach: f(scene, view, options).
template <class F>
void for_each_round_view_with_clearance(F&& f) {
  const std::vector<Eigen::Vector3d> places{{-0.25, -0.05, -0.05}, {-0.30, 0.0, -0.05}, {-0.25, 0.05, -0.05}};
  for (const bool cylinder : {false, true}) {
    for (const auto& place : places) {
      const Scene scene = cylinder ? cylinder_at(place) : sphere_at(place);
      PlanOptions o = options_for(scene, place);
      test::lift_deadlines(o);  // no deadline may decide anything here
      o.hand_ik.phalanx_clearance = true;  // "clear" measured from the completed surface
      f(scene, view_of(scene.shape, place), o);
    }
  }
}

// Metres: how far a grasp of the iCub's hands (manipulator 0 right, 1 left) goes into an object
// given by its exact signed distance (> 0 outside): the most any capsule of the hand, sampled
// at 21 points along its axis, comes within its radius of the surface (never below -1).
double deepest_capsule_point(const Grasp& g, const std::function<double(const Eigen::Vector3d&)>& signed_distance) {
  auto depth_of = [&](const auto& hand) {
    const typename HandIk<std::decay_t<decltype(hand)>>::Joints q = g.hand_joints;
    double worst = -1.0;
    for (const Capsule& cap : hand.capsules(q)) {
      for (int k = 0; k <= 20; ++k) worst = std::max(worst, cap.radius - signed_distance(g.palm_in_root * (cap.a + (cap.b - cap.a) * (k / 20.0))));
    }
    return worst;
  };
  return g.manipulator == 0 ? depth_of(IcubRightHand{}) : depth_of(IcubLeftHand{});
}

bool same_grasp(const Grasp& a, const Grasp& b) {
  return a.cloud_indices == b.cloud_indices && a.manipulator == b.manipulator && a.palm_in_root.matrix() == b.palm_in_root.matrix() &&
         a.hand_joints == b.hand_joints && a.arm_joints == b.arm_joints;
}

// A fallback search (hidden_contacts, near_top_search) runs only when the first grasps give none
// that stays clear (and, with `robust_too`, is robust): on spheres placed where the plain plan's
// best is such a grasp, switching the fallback on (`turn_on`) must leave the plan as it was.
// Returns on how many placements it compared.
template <class TurnOn>
int fallback_leaves_clear_plans_unchanged(TurnOn turn_on, bool robust_too) {
  int compared = 0;
  for (const Eigen::Vector3d& place : std::vector<Eigen::Vector3d>{{-0.25, -0.05, -0.05}, {-0.30, 0.0, -0.05}, {-0.25, 0.05, -0.05}}) {
    const Scene sphere = sphere_at(place);
    const auto sphere_view = view_of(sphere.shape, place);
    PlanOptions so = options_for(sphere, place);
    test::lift_deadlines(so);
    so.hand_ik.phalanx_clearance = true;
    so.fallbacks.turn_off();
    const PlanResult plain = plan(sphere_view.points, so);
    if (!plain.found() || !plain.best().clear || (robust_too && !plain.best().robust)) continue;
    ++compared;
    turn_on(so);
    const PlanResult with_fallback = plan(sphere_view.points, so);
    REQUIRE(with_fallback.found());
    CHECK(same_grasp(with_fallback.best(), plain.best()));
    CHECK(with_fallback.grasps.size() == plain.grasps.size());
  }
  return compared;
}

}  // namespace

TEST_CASE("plan: grasps on single views of a sphere, a box and a cylinder at six places, confirmed independently") {
  // Six places on a 5 cm grid in front of the robot. The planner succeeds at most of them, not
  // all: when the arm reaches none of the hand's palm poses the answer is "unreachable". The
  // required counts are what we measured, stated here: sphere and cylinder 6 of 6, box 3 of 6
  // (its faces meet at right angles, so force-closure triplets lie near the boundary and few of
  // them suit the arm).
  // Under the sanitizers two of the places, each grasp still confirmed, the counts not checked.
  std::vector<Eigen::Vector3d> places{{-0.25, -0.05, -0.05}, {-0.25, 0.0, -0.05}, {-0.25, 0.05, -0.05},
                                      {-0.30, -0.05, -0.05}, {-0.30, 0.0, -0.05}, {-0.30, 0.05, -0.05}};
  if (test::kSanitized) places = {places.front(), places.back()};
  const std::map<std::string, int> required{{"sphere", 5}, {"box", 2}, {"cylinder", 5}};
  for (const auto& scene : scenes()) {
    CAPTURE(scene.name);
    int found = 0;
    for (const auto& place : places) {
      const Scene moved = scene.at(place);
      const auto view = view_of(moved.shape, place);
      const PlanOptions o = untimed_options_for(moved, place);
      const PlanResult r = plan(view.points, o);
      if (!r.found()) {
        CHECK_FALSE(r.reason.empty());
        continue;
      }
      ++found;
      for (const auto& g : r.grasps) {
        if (!g.usable()) continue;
        if (g.manipulator == 0) check_grasp(g, IcubRightHand{}, IcubRightArm{}, o, view, moved);
        else check_grasp(g, IcubLeftHand{}, IcubLeftArm{}, o, view, moved);
      }
    }
    MESSAGE(scene.name << ": a grasp at " << found << " of " << places.size() << " places");
    if (!test::kSanitized) CHECK(found >= required.at(scene.name));
  }
}

TEST_CASE("plan: the same seed gives the same grasp, whatever the thread count, and four plans at once agree with one") {
  const Scene scene = scenes()[2];
  const auto view = view_of(scene.shape);
  // The defaults, and every fallback made to run (no grasp counts clear, edges too).
  for (const bool every_fallback : {false, true}) {
    CAPTURE(every_fallback);
    PlanOptions o = options_for(scene);
    if (every_fallback) {
      o.ranking.max_intrusion = -1.0;
      o.front_end.max_contact_curvature = 0.06;
    }
    // No deadline may cut a run short here, nor the IK's own budgets: four such plans at once
    // under the sanitizers, beside other tests, take over a minute on two cores.
    test::lift_deadlines(o);
    o.threads = 1;
    const PlanResult one = plan(view.points, o);
    REQUIRE(one.found());
    REQUIRE_FALSE(one.deadline_hit);
    o.threads = 3;
    const PlanResult three = plan(view.points, o);
    REQUIRE(three.grasps.size() == one.grasps.size());
    for (std::size_t k = 0; k < one.grasps.size(); ++k) CHECK(same_grasp(three.grasps[k], one.grasps[k]));
    o.threads = 1;
    std::vector<PlanResult> parallel(4);
    std::vector<std::thread> pool;
    for (auto& r : parallel) pool.emplace_back([&] { r = plan(view.points, o); });
    for (auto& t : pool) t.join();
    for (const auto& r : parallel) {
      REQUIRE(r.found());
      REQUIRE_FALSE(r.deadline_hit);  // else the test says nothing about determinism
      CHECK(same_grasp(r.best(), one.best()));
    }
  }
}

TEST_CASE("planner: made once, it gives what plan gives, cloud after cloud, on two threads at once, and with other start samples") {
  const auto planner = make_planner(icub_manipulators());
  std::vector<sensor::View> views;
  std::vector<PlanOptions> options;
  std::vector<PlanResult> expected;
  for (const auto& scene : scenes()) {
    views.push_back(view_of(scene.shape));
    PlanOptions o = options_for(scene);
    // No deadline may cut a run short here, nor the IK's own budgets: with the fallbacks, two
    // plans at once under the sanitizers, beside other tests, took over 30 s.
    test::lift_deadlines(o);
    options.push_back(o);
    expected.push_back(plan(views.back().points, o));  // a Planner made for the call
  }
  auto agree = [](const PlanResult& a, const PlanResult& b) {
    REQUIRE(a.found() == b.found());
    CHECK(a.reason == b.reason);
    REQUIRE(a.grasps.size() == b.grasps.size());
    for (std::size_t k = 0; k < a.grasps.size(); ++k) CHECK(same_grasp(a.grasps[k], b.grasps[k]));
  };
  for (std::size_t k = 0; k < views.size(); ++k) agree(planner.plan(views[k].points, options[k]), expected[k]);
  // Two threads on one planner, each going through every cloud.
  std::vector<std::vector<PlanResult>> per_thread(2, std::vector<PlanResult>(views.size()));
  std::vector<std::thread> pool;
  for (auto& results : per_thread) {
    pool.emplace_back([&] {
      for (std::size_t k = 0; k < views.size(); ++k) results[k] = planner.plan(views[k].points, options[k]);
    });
  }
  for (auto& t : pool) t.join();
  for (const auto& results : per_thread) {
    for (std::size_t k = 0; k < views.size(); ++k) agree(results[k], expected[k]);
  }
  // Options that ask for another number of sampled hand configurations: sampled again, as a
  // fresh plan would.
  PlanOptions other = options[0];
  other.hand_ik.start_samples = 300;
  agree(planner.plan(views[0].points, other), plan(views[0].points, other));
}

TEST_CASE("plan: a dense cloud is read every k-th point, by a rule of the options alone, and indices stay the caller's") {
  // A million-point view: a narrow-angle high-resolution camera filled by the cylinder.
  const Scene scene = scenes()[2];
  sensor::Camera camera = sensor::icub_eyes_looking_at(kObject);
  camera.width = 1600;
  camera.height = 1200;
  camera.horizontal_fov = 12.0 * std::numbers::pi / 180.0;
  const auto view = sensor::render({scene.shape}, camera);
  REQUIRE(view.points.size() > 500000);
  PlanOptions o = options_for(scene);
  o.time_budget = 30.0;  // no deadline here: the rule alone decides the thinning
  o.hand_ik.time_budget = 30.0;
  o.arm.ik.time_budget = 30.0;
  o.front_end.points_per_second = 1000.0;
  const std::size_t allowed = std::max<std::size_t>(o.front_end.min_points, 30000);
  const std::size_t step = (view.points.size() + allowed - 1) / allowed;
  CHECK(o.front_end.thinning_step(view.points.size(), o.time_budget) == step);
  CHECK(o.front_end.thinning_step(allowed, o.time_budget) == 1);
  const PlanResult r = plan(view.points, o);
  CHECK(r.thinning_step == step);
  CHECK(r.cloud_points == view.points.size());
  CHECK(r.finite_points == (view.points.size() + step - 1) / step);
  REQUIRE(r.found());
  for (const auto& g : r.grasps) {
    for (std::size_t i : g.cloud_indices) CHECK(i % step == 0);
  }
  const Grasp& g = r.best();
  if (g.manipulator == 0) check_grasp(g, IcubRightHand{}, IcubRightArm{}, o, view, scene);
  else check_grasp(g, IcubLeftHand{}, IcubLeftArm{}, o, view, scene);
  // The same call again gives the same grasp: nothing depends on timing.
  CHECK(same_grasp(plan(view.points, o).best(), g));
  // Thinning off reads every point.
  o.front_end.points_per_second.reset();
  CHECK(o.front_end.thinning_step(view.points.size(), o.time_budget) == 1);
}

TEST_CASE("plan: a cloud in the camera frame, with the camera's pose, plans in the root frame") {
  const Scene scene = scenes()[0];
  const auto view = view_of(scene.shape);
  const auto camera = sensor::icub_eyes_looking_at(kObject);
  Eigen::Isometry3d camera_in_root = Eigen::Isometry3d::Identity();
  camera_in_root.linear() = camera.rotation;
  camera_in_root.translation() = camera.position;
  std::vector<Eigen::Vector3f> in_camera;
  for (const auto& p : view.points) in_camera.push_back((camera_in_root.inverse() * p).cast<float>());
  PlanOptions o = options_for(scene);
  o.cloud_to_root = camera_in_root;
  o.viewpoint = Eigen::Vector3d::Zero();  // the camera, in its own frame
  const PlanResult r = plan(in_camera, o);
  REQUIRE(r.found());
  for (const auto& c : r.best().contacts) CHECK(scene.surface_distance(c.position) < 2e-3);
}

TEST_CASE("plan: no grasp is a result with a stage and a reason") {
  SUBCASE("out of reach: 1.2 m in front of the robot") {
    const Eigen::Vector3d far(-1.2, 0.0, 0.0);
    const auto view = view_of(sensor::Sphere{far, 0.035}, far);
    PlanOptions o;
    o.viewpoint = sensor::icub_eyes_looking_at(far).position;
    const PlanResult r = plan(view.points, o);
    CHECK_FALSE(r.found());
    CHECK(r.failed_stage == PlanStage::ArmIk);
    CHECK(r.reason.find("unreachable") != std::string::npos);
    MESSAGE(r.reason);
  }
  SUBCASE("a flat patch: no force-closure triplet") {
    sensor::Rectangle patch;
    patch.centre = kObject;
    patch.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
    patch.half_size = {0.04, 0.04};
    const auto view = view_of(patch);
    PlanOptions o;
    o.viewpoint = sensor::icub_eyes_looking_at(kObject).position;
    const PlanResult r = plan(view.points, o);
    CHECK_FALSE(r.found());
    CHECK(r.failed_stage == PlanStage::Search);
    CHECK(r.reason.find("no force-closure triplet") != std::string::npos);
  }
}

TEST_CASE("plan: require_clear refuses the grasps that go into the object, and says how deep the shallowest went") {
  const Scene sphere = sphere_at(kObject);
  const auto view = view_of(sphere.shape);
  PlanOptions o = options_for(sphere);
  o.search.triplets_per_shape = 2;
  o.fallbacks.reserve_triplets_per_shape = 4;  // the robust triplets first (normal_error), a clear one among the reserve
  test::lift_deadlines(o);  // the two plans compared must not differ by where a deadline fell
  SUBCASE("the sphere's best grasp is clear: require_clear changes nothing") {
    const PlanResult free = plan(view.points, o);
    o.ranking.require_clear = true;
    const PlanResult strict = plan(view.points, o);
    REQUIRE(free.found());
    REQUIRE(strict.found());
    CHECK(free.best().clear);
    CHECK(free.best().intrusion <= o.ranking.max_intrusion);
    CHECK(same_grasp(free.best(), strict.best()));
  }
  SUBCASE("nothing counts as clear (max_intrusion -1 m): no grasp, with the shallowest in the reason") {
    o.ranking.max_intrusion = -1.0;
    const PlanResult free = plan(view.points, o);
    o.ranking.require_clear = true;
    const PlanResult strict = plan(view.points, o);
    REQUIRE_FALSE(free.deadline_hit);
    REQUIRE_FALSE(strict.deadline_hit);
    REQUIRE(free.found());  // without require_clear the shallowest intruding grasp is returned
    CHECK_FALSE(free.best().clear);
    CHECK_FALSE(strict.found());
    CHECK(strict.failed_stage == PlanStage::HandIk);
    CHECK(strict.reason.find("no grasp stays clear") != std::string::npos);
    MESSAGE(strict.reason);
    // The refused grasps are kept for diagnosis, the shallowest reachable first: brute force.
    double shallowest = std::numeric_limits<double>::infinity();
    for (const auto& g : strict.grasps) {
      CHECK_FALSE(g.usable());
      if (g.hand_ik_success && g.reachable) shallowest = std::min(shallowest, g.intrusion);
    }
    REQUIRE(!strict.grasps.empty());
    // Among those whose approach is clear when there are any (the ranking's key before depth).
    double shallowest_open = std::numeric_limits<double>::infinity();
    for (const auto& g : strict.grasps) {
      if (g.hand_ik_success && g.reachable && !g.approach_blocked()) shallowest_open = std::min(shallowest_open, g.intrusion);
    }
    CHECK(strict.grasps.front().intrusion == (std::isfinite(shallowest_open) ? shallowest_open : shallowest));
    CHECK(same_grasp(free.best(), strict.grasps.front()));
  }
}

TEST_CASE("plan: degenerate clouds are a clear empty result, never a crash or a hang") {
  const PlanOptions o;
  auto check_empty = [&](const std::vector<Eigen::Vector3d>& cloud, PlanStage stage, const char* words) {
    const PlanResult r = plan(cloud, o);
    CHECK_FALSE(r.found());
    CHECK(r.failed_stage == stage);
    CHECK(r.reason.find(words) != std::string::npos);
    MESSAGE(std::string(to_string(r.failed_stage)) << ": " << r.reason);
  };
  // One point repeated a thousand times: no neighbourhood has a plane.
  check_empty(std::vector<Eigen::Vector3d>(1000, kObject), PlanStage::Normals, "without a surface (coincident or collinear points)");
  // Points on a line: no plane either.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 500; ++i) line.push_back(kObject + Eigen::Vector3d(0, 0.0002 * i, 0));
  check_empty(line, PlanStage::Normals, "without a surface (coincident or collinear points)");
  // Three points: too sparse for any normal.
  check_empty({kObject, kObject + Eigen::Vector3d(0.01, 0, 0), kObject + Eigen::Vector3d(0, 0.01, 0)}, PlanStage::Normals, "too sparse");
  // NaN and Inf among good points are skipped and counted; the rest is planned as without them.
  const Scene scene = scenes()[0];
  const auto view = view_of(scene.shape);
  std::vector<Eigen::Vector3d> dirty = view.points;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 50; ++i) dirty.push_back(i % 2 ? Eigen::Vector3d(nan, 0, 0) : Eigen::Vector3d(0, inf, -inf));
  PlanOptions so = options_for(scene);
  // No deadline may decide the answer (a sanitizer build runs the IK ten times slower than its
  // own per-triplet budgets assume).
  test::lift_deadlines(so);
  const PlanResult clean = plan(view.points, so), with_bad = plan(dirty, so);
  CHECK(with_bad.cloud_points == dirty.size());
  CHECK(with_bad.finite_points == view.points.size());
  REQUIRE(clean.found());
  REQUIRE(with_bad.found());
  CHECK(same_grasp(clean.best(), with_bad.best()));
  // A budget that is over before it starts: a prompt result with a reason, not a hang.
  so.time_budget = 1e-9;
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult late = plan(view.points, so);
  CHECK(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < 2.0);
  CHECK_FALSE(late.found());
  CHECK(late.deadline_hit);
  CHECK_FALSE(late.reason.empty());
  MESSAGE("1 ns budget: " << std::string(to_string(late.failed_stage)) << ": " << late.reason);
}

TEST_CASE("plan: bad input is an error before any work") {
  const auto view = view_of(sensor::Sphere{kObject, 0.035});
  auto with = [](auto change) {
    PlanOptions o;
    change(o);
    return o;
  };
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.mu = 0.0; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.front_end.voxel_leaf = -0.01; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.time_budget = 0.0; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.search.shapes = {4}; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.search.area_fraction = 0.0; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.front_end.pad_fit_tolerance = std::numeric_limits<double>::quiet_NaN(); })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.search.keep_separation = -0.01; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.search.keep_separation = std::numeric_limits<double>::quiet_NaN(); })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.search.area_fraction = 1.5; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.front_end.normal_radius = std::nan(""); })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.cloud_to_root.linear() *= 2.0; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.hand_ik.starts = 0; })), std::invalid_argument);
  CHECK_THROWS_AS(plan(view.points, with([](PlanOptions& o) { o.up = Eigen::Vector3d(0, 0, 2); })), std::invalid_argument);
  CHECK_THROWS_AS(plan(std::vector<Eigen::Vector3d>{}, PlanOptions{}), std::invalid_argument);
  std::vector<Eigen::Vector3d> millimetres;
  for (const auto& p : view.points) millimetres.push_back(1000.0 * p);
  try {
    (void)plan(millimetres, PlanOptions{});
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("millimetres") != std::string::npos);
  }
}

// The documented ranking, checked pair by pair on real results: usable first, then those whose
// approach is clear; within each, with every grasp counted clear (max_intrusion +inf) the robust ones first, then the fragile, each by hand IK cost, the first
// within cost_tie of the cheapest having the highest manipulability there (the tie-break is
// the first group's); with none counted clear (-inf) the shallowest first.
TEST_CASE("plan: grasps are ranked by the documented rule") {
  for (const Scene& scene : scenes()) {
    CAPTURE(scene.name);
    const sensor::View view = view_of(scene.shape);
    for (const double max_intrusion : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
      PlanOptions o = untimed_options_for(scene);
      o.ranking.max_intrusion = max_intrusion;
      const PlanResult r = plan(view.points, o);
      REQUIRE(r.found());
      std::size_t usable = 0;
      while (usable < r.grasps.size() && r.grasps[usable].usable()) ++usable;
      for (std::size_t k = usable; k < r.grasps.size(); ++k) CHECK_FALSE(r.grasps[k].usable());  // usable first
      // Then those whose approach is clear (with max_intrusion +inf only an unreachable pre-grasp blocks one).
      std::size_t open = 0;
      while (open < usable && !r.grasps[open].approach_blocked()) ++open;
      for (std::size_t k = open; k < usable; ++k) CHECK(r.grasps[k].approach_blocked());
      // Within each part: robust first, then fragile, each by cost, the first part's first grasp
      // the most manipulable of its band; with none clear, the shallowest first.
      const auto check_part = [&](std::size_t begin, std::size_t end, bool first_part) {
        if (max_intrusion < 0.0) {
          for (std::size_t k = begin; k + 1 < end; ++k) CHECK(r.grasps[k].intrusion <= r.grasps[k + 1].intrusion);
          return;
        }
        for (std::size_t k = begin; k < end; ++k) {
          CHECK(r.grasps[k].robust == is_force_closure(r.grasps[k].contacts, std::tan(std::atan(o.mu) - o.search.normal_error)));
        }
        std::size_t robust = begin;
        while (robust < end && r.grasps[robust].robust) ++robust;
        for (std::size_t k = robust; k < end; ++k) CHECK_FALSE(r.grasps[k].robust);
        const std::size_t group_end = robust > begin ? robust : end;
        double cheapest = std::numeric_limits<double>::infinity();
        for (std::size_t k = begin; k < group_end; ++k) cheapest = std::min(cheapest, r.grasps[k].hand_ik_cost);
        for (std::size_t k = begin; k < group_end; ++k) {
          const Grasp& g = r.grasps[k];
          const bool in_band = g.hand_ik_cost <= cheapest + o.ranking.cost_tie;
          if (first_part && in_band) CHECK(r.grasps[begin].manipulability >= g.manipulability);  // the band's best first
          if (k + 1 < group_end && (!first_part || !in_band)) CHECK(g.hand_ik_cost <= r.grasps[k + 1].hand_ik_cost);
        }
        if (first_part && group_end > begin) CHECK(r.grasps[begin].hand_ik_cost <= cheapest + o.ranking.cost_tie);
        for (std::size_t k = robust; robust > begin && k + 1 < end; ++k) CHECK(r.grasps[k].hand_ik_cost <= r.grasps[k + 1].hand_ik_cost);
      };
      check_part(0, open, true);
      check_part(open, usable, open == 0);
    }
  }
}

TEST_CASE("plan with phalanx clearance: the grasps it counts clear stay out of the true sphere and cylinder") {
  // The planner keeps the phalanges from the view completed by symmetry; its verdict ("clear":
  // intrusion within max_intrusion) is checked against the exact signed distance (m, > 0
  // outside) of the true object, sampled along every capsule of the hand, the distal ones too.
  // (With the ellipsoid instead, clearance_surface = false, the cylinder's "clear" grasps went
  // 9.3 mm into it: the ellipsoid does not cover a can's rims.)
  const auto sphere_sd = [](const Eigen::Vector3d& c) {
    return std::function<double(const Eigen::Vector3d&)>([c](const Eigen::Vector3d& p) { return (p - c).norm() - 0.035; });
  };
  const auto cylinder_sd = [](const Eigen::Vector3d& c) {
    const Eigen::Vector3d base = c - Eigen::Vector3d(0, 0, 0.05);
    return std::function<double(const Eigen::Vector3d&)>([base](const Eigen::Vector3d& p) {
      const Eigen::Vector3d l = p - base;
      const Eigen::Vector2d d(std::hypot(l.x(), l.y()) - 0.03, std::abs(l.z() - 0.05) - 0.05);
      return std::min(std::max(d.x(), d.y()), 0.0) + d.cwiseMax(0.0).norm();
    });
  };
  const std::vector<Eigen::Vector3d> places{{-0.25, -0.05, -0.05}, {-0.30, 0.0, -0.05}, {-0.25, 0.05, -0.05}};
  for (const bool cylinder : {false, true}) {
    int clear = 0;
    double deepest = -1.0;
    for (const auto& place : places) {
      const Scene scene = cylinder ? cylinder_at(place) : sphere_at(place);
      const auto signed_distance = cylinder ? cylinder_sd(place) : sphere_sd(place);
      const auto view = view_of(scene.shape, place);
      PlanOptions o = options_for(scene, place);
      o.hand_ik.phalanx_clearance = true;
      o.fallbacks.reserve_triplets_per_shape = 4;  // the robust triplets first (normal_error), a clear one among the reserve
      test::lift_deadlines(o);  // no deadline may decide anything here (a sanitizer build is 10x slower)
      const PlanResult r = plan(view.points, o);
      for (const auto& g : r.grasps) {
        if (!g.usable() || g.intrusion > o.ranking.max_intrusion) continue;
        ++clear;
        deepest = std::max(deepest, deepest_capsule_point(g, signed_distance));
      }
    }
    const std::string name = cylinder ? "cylinder" : "sphere";
    MESSAGE(name << ": " << clear << " usable grasps counted clear, the deepest " << deepest * 1e3 << " mm into the true object");
    CHECK(clear >= 1);
    CHECK(deepest < 0.003);  // the judge's 2 mm, plus the view's noise and the completion's error
  }
}

TEST_CASE("plan: the reserve triplets are solved only when no grasp of the first ones is clear and usable") {
  int used = 0, unused = 0;
  for_each_round_view_with_clearance([&](const Scene& scene, const sensor::View& view, PlanOptions o) {
    o.fallbacks.turn_off();
    const PlanResult first = plan(view.points, o);
    o.fallbacks.reserve_triplets_per_shape = 2;
    const PlanResult with_reserve = plan(view.points, o);
    // Of the first search's own grasps: those with an edge contact come from the edges' search, after the reserve.
    const bool clear_first = std::any_of(first.grasps.begin(), first.grasps.end(), [&](const Grasp& g) {
      return g.usable() && g.intrusion <= o.ranking.max_intrusion && !(g.on_edge[0] || g.on_edge[1] || g.on_edge[2]);
    });
    CAPTURE(scene.name);
    if (clear_first) {
      // Nothing more solved: the same grasps, the same answer.
      ++unused;
      CHECK(with_reserve.grasps.size() == first.grasps.size());
      REQUIRE(with_reserve.found());
      CHECK(same_grasp(with_reserve.best(), first.best()));
    } else {
      // The reserve solved too: more grasps, and the answer no worse by the ranking.
      ++used;
      CHECK(with_reserve.grasps.size() > first.grasps.size());
      if (first.found()) {
        REQUIRE(with_reserve.found());
        const Grasp& a = with_reserve.best();
        const Grasp& b = first.best();
        CHECK((a.intrusion <= o.ranking.max_intrusion || a.intrusion <= b.intrusion));
      }
    }
  });
  MESSAGE("reserve solved on " << used << " of " << used + unused << " views");
  CHECK(used >= 1);
  CHECK(unused >= 1);
  PlanOptions bad;
  bad.fallbacks.reserve_triplets_per_shape = 101;
  CHECK_THROWS_AS(bad.validate(), std::invalid_argument);
}

// The soup can of the main example: the hand takes most of the first triplets nowhere clear of
// the completed can, and the hidden back or the top gives a clear grasp. Solving those triplets
// again without the clearance waits until the plan has no usable clear grasp.
TEST_CASE("plan with phalanx clearance: a triplet the hand takes nowhere clear is solved without the clearance only when no usable grasp is clear") {
  const auto view = sensor::default_object_view(1);
  PlanOptions o;
  o.viewpoint = sensor::default_object_camera().position;
  test::lift_deadlines(o);
  REQUIRE(o.hand_ik.phalanx_clearance);
  const auto waiting = [](const Grasp& g) { return g.hand_ik_reason.find("not solved without that") != std::string::npos; };
  const PlanResult with_clear = plan(view.points, o);
  REQUIRE(with_clear.found());
  REQUIRE(with_clear.best().clear);
  std::vector<const Grasp*> waited;
  for (const Grasp& g : with_clear.grasps) {
    if (!waiting(g)) continue;
    waited.push_back(&g);
    CHECK_FALSE(g.hand_ik_success);
    CHECK_FALSE(g.usable());
  }
  MESSAGE(waited.size() << " of " << with_clear.grasps.size() << " grasps not solved without the clearance");
  CHECK(!waited.empty());

  // Nothing counts as clear: every such triplet is solved without the clearance, and most then
  // have a hand configuration (that intrudes).
  o.ranking.max_intrusion = -1.0;
  const PlanResult none_clear = plan(view.points, o);
  REQUIRE(none_clear.found());
  CHECK(std::none_of(none_clear.grasps.begin(), none_clear.grasps.end(), waiting));
  std::size_t matched = 0, solved = 0;
  for (const Grasp* w : waited) {
    // The same seed searches the same first triplets: the ladder with nothing clear runs every rung.
    const auto same = std::find_if(none_clear.grasps.begin(), none_clear.grasps.end(), [&](const Grasp& g) {
      return g.cloud_indices == w->cloud_indices && g.hidden == w->hidden && g.manipulator == w->manipulator;
    });
    if (same == none_clear.grasps.end()) continue;
    ++matched;
    if (same->hand_ik_success) ++solved;
  }
  CHECK(matched == waited.size());
  CHECK(2 * solved > matched);
}

// A box turned square to the camera shows only its front and its top: at mu = 0.6 no triplet on
// faces at right angles is force closure. Completed by the half turn about the vertical, its
// front stands for its back, and a grasp across the box is found, its hidden contact on the true
// back face.
TEST_CASE("plan with hidden_contacts: a box showing no two opposite faces is grasped across it, on its true back") {
  sensor::Box box;
  box.centre = kObject;
  box.half_extents = {0.02, 0.03, 0.04};  // 4 cm deep along the view, 6 cm wide, 8 cm tall
  const Scene scene = box_at(kObject);
  auto box_distance = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d d = (p - box.centre).cwiseAbs() - box.half_extents;
    const double outside = d.cwiseMax(0.0).norm();
    return outside > 0.0 ? outside : -d.maxCoeff();
  };
  const auto view = view_of(box);
  PlanOptions o = options_for(scene);
  o.mu = 0.6;
  test::lift_deadlines(o);
  o.fallbacks.turn_off();
  const PlanResult seen_only = plan(view.points, o);
  REQUIRE_FALSE(seen_only.found());
  CHECK(seen_only.failed_stage == PlanStage::Search);
  o.fallbacks.hidden_contacts = true;
  const PlanResult r = plan(view.points, o);
  REQUIRE(r.found());
  const Grasp& g = r.best();
  int hidden = 0;
  for (std::size_t f = 0; f < 3; ++f) {
    const Contact& c = g.contacts[f];
    CAPTURE(f);
    if (!g.hidden[f]) {
      CHECK((c.position - view.points[g.cloud_indices[f]]).norm() < 1e-12);
      continue;
    }
    ++hidden;
    // On the back face (x = centre - 2 cm), normal backwards (-x), mirroring a seen point.
    CHECK(std::abs(box_distance(c.position)) < 0.004);
    CHECK(c.position.x() < box.centre.x() - 0.01);
    CHECK(c.normal.dot(-Eigen::Vector3d::UnitX()) > std::cos(0.3));
    CHECK(view.points[g.cloud_indices[f]].x() > box.centre.x() + 0.01);
  }
  CHECK(hidden >= 1);
  // Force closure on the true box's normals at the contacts, by the exact test.
  Triplet truth;
  for (std::size_t f = 0; f < 3; ++f) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    const Eigen::Vector3d d = (g.contacts[f].position - box.centre).cwiseQuotient(box.half_extents);
    int axis = 0;
    d.cwiseAbs().maxCoeff(&axis);
    n[axis] = d[axis] > 0.0 ? 1.0 : -1.0;
    truth[f] = Contact{g.contacts[f].position, n};
  }
  CHECK(is_force_closure(truth, o.mu));

  // Where the view's own triplets give a clear grasp, hidden_contacts changes nothing.
  CHECK(fallback_leaves_clear_plans_unchanged([](PlanOptions& po) { po.fallbacks.hidden_contacts = true; }, false) >= 1);
}

// The defaults on a box showing two faces at right angles: the first search finds no grasp, and the
// fallbacks must find one across the box that stays out of the true box.
TEST_CASE("plan, defaults: a box showing two faces grasped across it clear of the true box, by the fallbacks") {
  sensor::Box box;
  box.centre = kObject;
  box.half_extents = {0.02, 0.03, 0.04};
  const Scene scene = box_at(kObject);
  auto box_distance = [&](const Eigen::Vector3d& p) {  // exact signed distance, > 0 outside
    const Eigen::Vector3d d = (p - box.centre).cwiseAbs() - box.half_extents;
    const double outside = d.cwiseMax(0.0).norm();
    return outside > 0.0 ? outside : d.maxCoeff();
  };
  PlanOptions o = options_for(scene);
  o.mu = 0.7;
  o.seed = 42;
  test::lift_deadlines(o);  // no deadline may decide anything here
  const PlanResult r = plan(view_of(box).points, o);
  REQUIRE(r.found());
  const Grasp& g = r.best();
  CHECK(g.usable());
  CHECK(std::any_of(g.hidden.begin(), g.hidden.end(), [](bool h) { return h; }));
  for (const auto& pad : g.pad_positions) CHECK(std::abs(box_distance(pad) - kIcubFingertipRadius) < 0.005);
  const double deepest = deepest_capsule_point(g, box_distance);
  // The planner's own measure, from the completed view (counted clear up to max_intrusion, 3.5 mm), is only
  // reported: the judge here is the true box.
  MESSAGE("grasp on the box: " << deepest * 1e3 << " mm into the true box at its deepest capsule point, "
                                         << g.intrusion * 1e3 << " mm by the planner's completed view");
  CHECK(deepest < 0.003);  // the judge's 2 mm, plus the view's noise and the completion's error
}

// near_top_search runs only when nothing solved so far stays clear; max_intrusion = -1 m makes
// every grasp count as intruding, so that it runs on every scene. Its triplets are then searched
// with NearTopPreference: the grasps it adds must sit higher than those found before it, and
// those must be the plain plan's, unchanged.
TEST_CASE("plan with near_top_search: when no grasp stays clear, a search favouring the top adds higher grasps") {
  int scenes_with_new = 0;
  for (const Scene& scene : scenes()) {
    CAPTURE(scene.name);
    const auto view = view_of(scene.shape);
    PlanOptions o = options_for(scene);
    test::lift_deadlines(o);
    o.ranking.max_intrusion = -1.0;
    o.fallbacks.turn_off();
    o.front_end.max_contact_curvature.reset();  // no edge search after it: the near-top search's own are counted
    const PlanResult plain = plan(view.points, o);
    REQUIRE(plain.found());
    o.fallbacks.near_top_search = true;
    const PlanResult r = plan(view.points, o);
    REQUIRE(r.found());
    CHECK(r.searches.size() == 2 * plain.searches.size());
    std::vector<const Grasp*> before, added;
    for (const Grasp& g : r.grasps) (g.near_top ? added : before).push_back(&g);
    CHECK(before.size() == plain.grasps.size());
    for (const Grasp* g : before) {
      CHECK(std::any_of(plain.grasps.begin(), plain.grasps.end(), [&](const Grasp& p) { return same_grasp(p, *g); }));
    }
    auto mean_height = [](const std::vector<const Grasp*>& gs) {
      double z = 0.0;
      for (const Grasp* g : gs) {
        for (const Contact& c : g->contacts) z += c.position.z() / (3.0 * static_cast<double>(gs.size()));
      }
      return z;
    };
    if (added.empty()) continue;
    ++scenes_with_new;
    MESSAGE(scene.name << ": mean contact height " << 1e3 * mean_height(before) << " mm before, " << 1e3 * mean_height(added)
                       << " mm near the top");
    CHECK(mean_height(added) > mean_height(before));
  }
  CHECK(scenes_with_new >= 2);

  // With a clear, robust grasp among the first, near_top_search changes nothing.
  CHECK(fallback_leaves_clear_plans_unchanged([](PlanOptions& po) { po.fallbacks.near_top_search = true; }, true) >= 1);

  for (const double bad : {-0.01, std::numeric_limits<double>::infinity()}) {
    PlanOptions o;
    o.fallbacks.near_top_band = bad;
    CHECK_THROWS_AS(o.validate(), std::invalid_argument);
    o = PlanOptions{};
    o.fallbacks.near_top_weight = bad;
    CHECK_THROWS_AS(o.validate(), std::invalid_argument);
  }
}

// The edges a PCA normal straddles, counted again by brute force: each sampled point's
// neighbours by a scan of the whole cloud, the surface variation from Eigen's eigenvalues of
// their covariance. On the analytic box every point so counted lies within a normal radius of one
// of the box's edges; the plan leaves them out of its first search and, when nothing else stays
// clear, searches them too.
TEST_CASE(
    "plan with max_contact_curvature: edge contacts counted as a brute-force PCA counts them, and searched only as a "
    "fallback") {
  const Scene scene = box_at(kObject);
  const auto view = view_of(scene.shape);
  const sensor::Box& box = std::get<sensor::Box>(scene.shape);
  PlanOptions o = options_for(scene);
  o.front_end.pad_fit_tolerance.reset();  // every sampled point with a normal is a contact
  o.front_end.max_contact_curvature = 0.06;
  o.fallbacks.reserve_triplets_per_shape = 4;
  test::lift_deadlines(o);  // no deadline may decide anything here

  const VoxelSample sample = voxel_sample(view.points, o.front_end.voxel_leaf);
  std::map<PointIndex, bool> edge_of;
  std::size_t edges = 0;
  for (const PointIndex i : sample.indices) {
    const Eigen::Vector3d p = view.points[i];
    std::vector<Eigen::Vector3d> near;
    for (const Eigen::Vector3d& q : view.points)
      if ((q - p).norm() <= o.front_end.normal_radius) near.push_back(q);
    if (near.size() < static_cast<std::size_t>(o.front_end.normal_min_neighbours)) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& q : near) mean += q / static_cast<double>(near.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& q : near) cov += (q - mean) * (q - mean).transpose();
    const Eigen::Vector3d lambda = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvalues();  // ascending
    if (!(lambda(1) > 1e-12 * lambda.sum())) continue;  // no plane: no normal
    const bool edge = lambda(0) / lambda.sum() > *o.front_end.max_contact_curvature;
    edge_of[i] = edge;
    edges += edge;
    if (!edge) continue;
    // Distance to the nearest edge of the face the point is on (box frame).
    const Eigen::Vector3d l = (box.rotation.transpose() * (p - box.centre)).cwiseAbs();
    Eigen::Index face = 0;
    (l - box.half_extents).maxCoeff(&face);
    double to_edge = std::numeric_limits<double>::infinity();
    for (Eigen::Index a = 0; a < 3; ++a)
      if (a != face) to_edge = std::min(to_edge, box.half_extents(a) - l(a));
    CHECK(to_edge < o.front_end.normal_radius + 0.002);
  }
  REQUIRE(edges > 0);  // a view of a box shows its edges
  CHECK(edges < edge_of.size() / 2);

  // 5 cm: every grasp counts clear, so the edges are never searched; -1 m: none does, so they are.
  for (const double max_intrusion : {0.05, -1.0}) {
    CAPTURE(max_intrusion);
    PlanOptions run = o;
    run.ranking.max_intrusion = max_intrusion;
    const PlanResult r = plan(view.points, run);
    CHECK(r.edge_points == edges);
    REQUIRE(r.found());
    bool any_edge = false;
    for (const Grasp& g : r.grasps) {
      for (std::size_t f = 0; f < 3; ++f) {
        REQUIRE(edge_of.count(g.cloud_indices[f]) == 1);
        CHECK(g.on_edge[f] == edge_of.at(g.cloud_indices[f]));
        any_edge = any_edge || g.on_edge[f];
      }
    }
    const bool clear_without_edges = r.best().clear && r.best().robust && r.best().usable();
    if (max_intrusion < 0.0)
      CHECK(any_edge);
    else
      CHECK((clear_without_edges && !any_edge));
  }
}

// Every point of a sphere's view is curved, so with max_contact_curvature = 0 every contact counts
// as an edge: with fewer than 3 off the edges, the plan searches all of them at once, the hidden
// back's mirrors included, just as with no edge threshold at all. The two plans must then be the
// same grasps, differing only in on_edge. max_intrusion = -1 m makes no grasp count clear, so
// that the hidden back is searched.
TEST_CASE("plan with max_contact_curvature: a view that is all edges is searched whole, its hidden back included") {
  const Scene scene = sphere_at(kObject);
  const auto view = view_of(scene.shape);
  PlanOptions o = options_for(scene);
  o.fallbacks.hidden_contacts = true;
  o.ranking.max_intrusion = -1.0;
  test::lift_deadlines(o);  // no deadline may decide anything here
  o.front_end.max_contact_curvature.reset();
  const PlanResult plain = plan(view.points, o);
  o.front_end.max_contact_curvature = 0.0;
  const PlanResult edges = plan(view.points, o);
  REQUIRE(plain.found());
  REQUIRE(edges.found());
  CHECK(plain.edge_points == 0);
  CHECK(edges.edge_points == edges.contacts);
  REQUIRE(edges.grasps.size() == plain.grasps.size());
  bool any_hidden = false;
  for (std::size_t i = 0; i < plain.grasps.size(); ++i) {
    const Grasp& a = plain.grasps[i];
    const Grasp& b = edges.grasps[i];
    CAPTURE(i);
    for (std::size_t f = 0; f < 3; ++f) {
      CHECK(b.cloud_indices[f] == a.cloud_indices[f]);
      CHECK(b.hidden[f] == a.hidden[f]);
      CHECK((b.contacts[f].position - a.contacts[f].position).norm() < 1e-12);
      CHECK_FALSE(a.on_edge[f]);
      CHECK(b.on_edge[f]);
      any_hidden = any_hidden || b.hidden[f];
    }
  }
  CHECK(any_hidden);
}

// A plate 8 mm thick, seen from above: the faces off the edges all face up, so that no triplet
// of them is force closure (brute force over every triplet says so; their half-turn mirrors face
// up too). Then nothing off the edges can give a candidate, and the plan with the defaults must
// still search the edges: more searches than the same plan with no contact counted an edge,
// which searches the same contacts all at once.
TEST_CASE("plan: the edges are searched even when nothing off them is force closure (a thin plate)") {
  sensor::Box plate;
  plate.centre = kObject;
  plate.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  plate.half_extents = {0.035, 0.03, 0.004};
  const auto view = view_of(plate);
  PlanOptions o = options_for(box_at(kObject));
  REQUIRE(o.front_end.max_contact_curvature.has_value());  // the defaults have edges
  test::lift_deadlines(o);

  const KdTree tree(view.points);
  const VoxelSample sample = voxel_sample(view.points, o.front_end.voxel_leaf);
  NormalOptions no;
  no.radius = o.front_end.normal_radius;
  no.viewpoint = o.viewpoint;
  const Normals normals = estimate_normals(tree, std::span<const PointIndex>(sample.indices), no);
  std::vector<Contact> off_edges;
  for (std::size_t k = 0; k < normals.size(); ++k)
    if (normals.valid(k) && normals.curvature[k] <= *o.front_end.max_contact_curvature)
      off_edges.push_back({view.points[sample.indices[k]], normals.normal[k]});
  REQUIRE(off_edges.size() >= 3);
  std::size_t force_closure = 0;
  for (std::size_t a = 0; a < off_edges.size(); ++a)
    for (std::size_t b = a + 1; b < off_edges.size(); ++b)
      for (std::size_t c = b + 1; c < off_edges.size(); ++c)
        force_closure += is_force_closure(Triplet{off_edges[a], off_edges[b], off_edges[c]}, o.mu);
  REQUIRE(force_closure == 0);

  const PlanResult with_edges = plan(view.points, o);
  PlanOptions none = o;
  none.front_end.max_contact_curvature.reset();
  const PlanResult without = plan(view.points, none);
  CHECK(with_edges.edge_points > 0);
  CHECK(without.edge_points == 0);
  CHECK(with_edges.searches.size() > without.searches.size());
}
