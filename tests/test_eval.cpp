// The mesh sensor, the judge's mesh queries and the judge itself, checked against analytic
// shapes: a box is exactly a 12-triangle mesh, so rendering and distances must agree with the
// analytic box to rounding; the judge's penetration depth is known in closed form when a box
// sits on the palm capsule's axis.
#include <trigrasp/eval/harness.hpp>
#include <trigrasp/eval/mesh_judge.hpp>
#include <trigrasp/sensor/mesh_view.hpp>
#include <trigrasp/normals.hpp>
#include <trigrasp/sampling.hpp>
#include <trigrasp/cloud/kdtree.hpp>

#include <doctest/doctest.h>

#include <numbers>
#include <numeric>

using namespace trigrasp;

namespace {

struct Mesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

// An axis-aligned box mesh of half extents h, centred at the origin, wound counter-clockwise
// seen from outside (or the other way round when `inward`).
Mesh box_mesh(const Eigen::Vector3d& h, bool inward = false) {
  Mesh m;
  for (int i = 0; i < 8; ++i) m.vertices.emplace_back((i & 1 ? 1 : -1) * h.x(), (i & 2 ? 1 : -1) * h.y(), (i & 4 ? 1 : -1) * h.z());
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  if (inward) {
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  }
  return m;
}

double box_sdf(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  const Eigen::Vector3d d = p.cwiseAbs() - h;
  return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
}

// Three 1 cm cubes, one under each pad of `hand` at joints q and palm pose `palm`: each cube's
// face a fingertip radius and 3 mm from its pad centre, square to the pad's push. The judge then
// finds every pad on the surface (within its 5 mm) and no capsule in the cubes.
template <class Hand>
Mesh cubes_under_pads(const Hand& hand, const typename Hand::Joints& q, const Eigen::Isometry3d& palm) {
  Mesh m;
  const auto tips = hand.fingertips(q);
  for (const auto& t : tips) {
    const Eigen::Vector3d push = (palm.linear() * t.push).normalized();
    const Eigen::Vector3d centre = palm * t.position + (hand.fingertip_radius() + 0.008) * push;  // 3 mm gap
    const Eigen::Matrix3d r = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), push).toRotationMatrix();
    const Mesh cube = box_mesh(Eigen::Vector3d::Constant(0.005));
    const int base = static_cast<int>(m.vertices.size());
    for (const auto& v : cube.vertices) m.vertices.push_back(centre + r * v);
    for (const auto& tri : cube.triangles) m.triangles.push_back(tri + Eigen::Vector3i::Constant(base));
  }
  return m;
}

// The lowest point of `capsules` along `up` (their radius included).
double lowest_along(const std::vector<Capsule>& capsules, const Eigen::Vector3d& up, const Eigen::Isometry3d& place = Eigen::Isometry3d::Identity()) {
  double low = std::numeric_limits<double>::infinity();
  for (const Capsule& c : capsules) low = std::min({low, up.dot(place * c.a) - c.radius, up.dot(place * c.b) - c.radius});
  return low;
}

}  // namespace

TEST_CASE("the judge fails a hand below the table with the reason, and passes it lifted 1 cm") {
  const IcubRightHand hand;
  // Nearly open: the cubes under the pads then touch no other phalanx.
  const IcubRightHand::Joints q = hand.lower_limits() + 0.1 * (hand.upper_limits() - hand.lower_limits());
  Grasp g;
  g.hand_joints = q;
  g.palm_in_root = Eigen::Isometry3d(Eigen::Translation3d(-0.3, 0.1, 0.0));
  const Mesh m = cubes_under_pads(hand, q, g.palm_in_root);
  const eval::MeshDistance mesh(m.vertices, m.triangles, Eigen::Isometry3d::Identity());
  const Manipulator<IcubRightHand, NoArm> manipulator{"right", hand, NoArm{}, Eigen::Isometry3d::Identity()};
  const double lowest = lowest_along(hand.capsules(q), Eigen::Vector3d::UnitZ(), g.palm_in_root);
  eval::JudgeOptions o;
  const eval::Judgement free = eval::judge(g, manipulator, mesh, o);
  REQUIRE(free.pads_on_surface);
  REQUIRE(free.no_penetration);
  CHECK(free.above_table);  // no table given
  // The table 5 mm above the hand's lowest point: that capsule goes 5 mm below it.
  o.table = Eigen::Hyperplane<double, 3>(Eigen::Vector3d::UnitZ(), -(lowest + 0.005));
  const eval::Judgement under = eval::judge(g, manipulator, mesh, o);
  CHECK_FALSE(under.above_table);
  CHECK_FALSE(under.success());
  CHECK(under.table_depth == doctest::Approx(0.005).epsilon(1e-9));
  CHECK(under.failure_kind().rfind("below the table (", 0) == 0);
  CHECK(under.failure() == "below the table (" + under.lowest_part + ", 5 mm)");
  // The same grasp (and its cubes) lifted 1 cm: 5 mm above the table, the verdict without one.
  Grasp lifted = g;
  lifted.palm_in_root = Eigen::Translation3d(0.0, 0.0, 0.01) * g.palm_in_root;
  const Mesh m2 = cubes_under_pads(hand, q, lifted.palm_in_root);
  const eval::MeshDistance mesh2(m2.vertices, m2.triangles, Eigen::Isometry3d::Identity());
  const eval::Judgement up = eval::judge(lifted, manipulator, mesh2, o);
  CHECK(up.above_table);
  CHECK(up.table_depth == doctest::Approx(-0.005).epsilon(1e-9));
  CHECK(up.success() == free.success());
  CHECK(up.failure().find("below the table") == std::string::npos);
}

TEST_CASE("the judge fails an iCub forearm below the table, and passes it lifted 1 cm") {
  const IcubRightHand hand;
  const IcubRightArm arm;
  const IcubRightHand::Joints q = hand.lower_limits() + 0.1 * (hand.upper_limits() - hand.lower_limits());
  const Manipulator<IcubRightHand, IcubRightArm> manipulator{"right", hand, arm, Eigen::Isometry3d::Identity()};
  Grasp g;
  g.hand_joints = q;
  g.arm_joints = arm.rest();
  g.palm_in_root = arm.end_effector(arm.rest());
  const Mesh m = cubes_under_pads(hand, q, g.palm_in_root);
  const eval::MeshDistance mesh(m.vertices, m.triangles, Eigen::Isometry3d::Identity());
  const std::vector<Capsule> forearm = arm.capsules(arm.rest());
  REQUIRE(forearm.size() == 1);
  CHECK(std::string(forearm[0].part) == "forearm");
  CHECK((forearm[0].b - forearm[0].a).norm() == doctest::Approx(0.1373).epsilon(1e-3));  // iKin v1's forearm
  // A plane the hand is far above and the forearm 5 mm below: its normal from the elbow toward the palm.
  const Eigen::Vector3d up = (g.palm_in_root.translation() - forearm[0].a).normalized();
  const double low = lowest_along(forearm, up);
  REQUIRE(lowest_along(hand.capsules(q), up, g.palm_in_root) > low + 0.03);
  eval::JudgeOptions o;
  const eval::Judgement free = eval::judge(g, manipulator, mesh, o);
  REQUIRE(free.pads_on_surface);
  REQUIRE(free.no_penetration);
  o.table = Eigen::Hyperplane<double, 3>(up, -(low + 0.005));
  const eval::Judgement under = eval::judge(g, manipulator, mesh, o);
  CHECK_FALSE(under.above_table);
  CHECK(under.lowest_part == "forearm");
  CHECK(under.failure() == "below the table (forearm, 5 mm)");
  o.table = Eigen::Hyperplane<double, 3>(up, -(low - 0.005));  // the arm 1 cm higher up the normal
  const eval::Judgement lifted = eval::judge(g, manipulator, mesh, o);
  CHECK(lifted.above_table);
  CHECK(lifted.success() == free.success());
}

TEST_CASE("a box mesh renders the points and normals of the analytic box, whichever way it winds") {
  const Eigen::Vector3d h(0.03, 0.02, 0.04);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(-0.3, 0.02, -0.05);
  sensor::Box box;
  box.centre = pose.translation();
  box.rotation = pose.linear();
  box.half_extents = h;
  const sensor::Camera camera = sensor::icub_eyes_looking_at(box.centre);
  const sensor::View analytic = sensor::render({box}, camera);
  for (bool inward : {false, true}) {
    const Mesh m = box_mesh(h, inward);
    const sensor::View mesh = sensor::render_mesh(m.vertices, m.triangles, pose, camera);
    REQUIRE(mesh.points.size() > 1000);
    // Pixels exactly on an outline may fall either way: the counts agree to a few.
    CHECK(std::abs(static_cast<double>(mesh.points.size()) - static_cast<double>(analytic.points.size())) <= 0.002 * analytic.points.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < mesh.points.size(); ++i) {
      worst = std::max(worst, std::abs(box_sdf(pose.inverse() * mesh.points[i], h)));
      const Eigen::Vector3d local = pose.linear().transpose() * mesh.normals[i];
      // The outward normal of a face of an axis-aligned box is a signed axis.
      CHECK(local.cwiseAbs().maxCoeff() == doctest::Approx(1.0));
      const int axis = [&] { int a = 0; local.cwiseAbs().maxCoeff(&a); return a; }();
      const Eigen::Vector3d p = pose.inverse() * mesh.points[i];
      CHECK(local[axis] * p[axis] > 0.0);
    }
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("mesh distances and inside tests are exact on a box mesh") {
  const Eigen::Vector3d h(0.03, 0.02, 0.04);
  const Mesh m = box_mesh(h);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.1, -0.2, 0.3);
  const eval::MeshDistance mesh(m.vertices, m.triangles, pose);
  Rng rng(5);
  int inside = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d local(rng.uniform(-0.06, 0.06), rng.uniform(-0.05, 0.05), rng.uniform(-0.07, 0.07));
    const Eigen::Vector3d p = pose * local;
    const double exact = box_sdf(local, h);
    CHECK(mesh.signed_distance(p) == doctest::Approx(exact).epsilon(1e-9).scale(1e-3));
    CHECK(mesh.inside(p) == (exact < 0.0));
    inside += exact < 0.0;
    const auto near = mesh.nearest(p);
    CHECK(box_sdf(pose.inverse() * near.point, h) == doctest::Approx(0.0).scale(1e-3).epsilon(1e-9));
  }
  CHECK(inside > 200);  // both sides were tried
  // Just outside the middle of the +x face: the nearest normal is the face's.
  const auto near = mesh.nearest(pose * Eigen::Vector3d(0.035, 0.001, -0.002));
  CHECK((near.normal - pose.linear().col(0)).norm() < 1e-12);
  CHECK(near.distance == doctest::Approx(0.005));
}

TEST_CASE("a round pad's contact normal on a box mesh is the distance's gradient, on faces, edges and corners") {
  const Eigen::Vector3d h(0.03, 0.02, 0.04);
  const Mesh m = box_mesh(h);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(-1, 2, 1).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(-0.2, 0.1, 0.05);
  const eval::MeshDistance mesh(m.vertices, m.triangles, pose);
  Rng rng(11);
  int off_faces = 0;
  for (int k = 0; k < 1000; ++k) {
    // Pad centres 1.5-11.5 mm outside the box (the judge's pad band), anywhere round it.
    const Eigen::Vector3d local(rng.uniform(-0.045, 0.045), rng.uniform(-0.035, 0.035), rng.uniform(-0.055, 0.055));
    const double d = box_sdf(local, h);
    if (d < 0.0015 || d > 0.0115) continue;
    // The analytic gradient by central differences, in the box's frame.
    Eigen::Vector3d grad;
    for (int a = 0; a < 3; ++a) {
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(a) * 1e-6;
      grad[a] = (box_sdf(local + e, h) - box_sdf(local - e, h)) / 2e-6;
    }
    const Eigen::Vector3d p = pose * local;
    const auto near = mesh.nearest(p);
    const Eigen::Vector3d n = eval::MeshDistance::contact_normal(p, near, mesh.inside(p));
    CHECK((n - pose.linear() * grad.normalized()).norm() < 1e-6);
    // Beyond an edge or a corner the nearest triangle's own normal is a face's, not this one.
    if ((local.cwiseAbs() - h).cwiseMax(0.0).count() >= 2) {
      ++off_faces;
      CHECK((near.normal - n).norm() > 1e-3);
    }
  }
  CHECK(off_faces > 50);  // edges and corners were tried
}

TEST_CASE("the judge measures a capsule's penetration in closed form and flags pads off the surface") {
  // A small box centred on the palm capsule's midpoint, the hand at rest: the capsule's axis
  // passes through the box's centre, 10 mm inside, so the palm goes r + 10 mm deep.
  const IcubRightHand hand;
  const Eigen::Matrix<double, 8, 1> q = 0.5 * (hand.lower_limits() + hand.upper_limits());
  const Capsule palm = hand.capsules(q).front();
  REQUIRE(std::string(palm.part) == "palm");
  const Eigen::Vector3d h(0.01, 0.01, 0.01);
  const Mesh m = box_mesh(h);
  Eigen::Isometry3d place = Eigen::Isometry3d::Identity();
  place.translation() = 0.5 * (palm.a + palm.b);
  const eval::MeshDistance mesh(m.vertices, m.triangles, place);
  Grasp g;
  g.hand_joints = q;
  g.palm_in_root = Eigen::Isometry3d::Identity();
  const Manipulator<IcubRightHand, NoArm> manipulator{"right", hand, NoArm{}, Eigen::Isometry3d::Identity()};
  eval::JudgeOptions o;
  o.capsule_step = (palm.b - palm.a).norm() / 10.0;  // the midpoint is a sample
  const eval::Judgement j = eval::judge(g, manipulator, mesh, o);
  CHECK(j.joint_limits);
  CHECK(j.worst_penetration == doctest::Approx(palm.radius + 0.01).epsilon(1e-9));
  CHECK(j.deepest_part == "palm");
  CHECK_FALSE(j.no_penetration);
  CHECK_FALSE(j.pads_on_surface);  // the pads are nowhere near this box
  CHECK_FALSE(j.success());
  CHECK(j.failure().find("pad off the surface") != std::string::npos);
  // Joints out of their limits are the first failure named.
  g.hand_joints[0] = hand.upper_limits()[0] + 0.1;
  CHECK(eval::judge(g, manipulator, mesh, o).failure() == "joint limits");
}


TEST_CASE("the harness uniform triplet rank lies between 0 and 1, is the same for the same area, and is evenly spread over areas") {
  const eval::UniformTripletRank rank;
  std::array<int, 10> bins{};
  for (int i = 0; i < 5000; ++i) {
    const double area = 1e-5 + 2e-3 * i / 5000.0;  // m^2, the iCub's range of triangles
    const double r = rank(area);
    REQUIRE(r >= 0.0);
    REQUIRE(r < 1.0);
    CHECK(rank(area) == r);
    ++bins[static_cast<std::size_t>(10.0 * r)];
  }
  for (int b : bins) CHECK(std::abs(b - 500) < 75);  // a uniform sample's bins: 500 +- 22 (1 sigma)
  // As a size cost with no shape cost, the objective keeps force closure and the spacing as
  // constraints: the rank only orders the feasible triplets.
  GraspObjective<eval::UniformTripletRank, eval::NoShapeCost> objective;
  const Triplet antipodal{{{{0.03, 0, 0}, {1, 0, 0}}, {{-0.03, 0.005, 0}, {-1, 0, 0}}, {{-0.03, -0.02, 0.01}, {-1, 0, 0}}}};
  const TripletEvaluation e = objective.evaluate(antipodal);
  CHECK(e.feasible() == is_force_closure(antipodal, objective.mu));
  if (e.feasible()) CHECK(e.cost == doctest::Approx(rank(triangle_area(antipodal))));
}

TEST_CASE("the harness failure summary counts, per kind, the objects and what the planner believed of each grasp") {
  // Trials made by hand: the counts below follow from them alone.
  auto trial = [](const char* object, const char* kind, bool clear, bool robust, double depth) {
    eval::Trial t;
    t.object = object;
    t.failure = t.failure_kind = kind;
    t.planner_clear = clear;
    t.planner_robust = robust;
    t.judgement.worst_penetration = depth;
    return t;
  };
  std::vector<eval::Trial> trials{trial("box", "judged on the mesh: not force closure on the mesh", true, true, 0.0),
                                  trial("box", "judged on the mesh: not force closure on the mesh", true, false, 0.0),
                                  trial("can", "judged on the mesh: not force closure on the mesh", true, true, 0.0),
                                  trial("can", "judged on the mesh: penetration (thumb)", true, true, 0.003),
                                  trial("can", "judged on the mesh: penetration (thumb)", false, true, 0.009),
                                  trial("can", "judged on the mesh: penetration (thumb)", false, true, 0.005)};
  eval::Trial passed = trial("box", "", true, false, 0.0);
  passed.success = true;  // a success is no failure, whatever its flags
  trials.push_back(passed);
  const std::string summary = eval::failure_summary(trials);
  MESSAGE(summary);
  CHECK(summary.find("- 3 x judged on the mesh: not force closure on the mesh, 2 of them counted robust by the planner (box 2, can 1)") != std::string::npos);
  CHECK(summary.find("- 3 x judged on the mesh: penetration (thumb), median depth 5 mm, 1 of them counted clear by the planner (can 3)") != std::string::npos);
  const std::string table = eval::trial_table(trials);
  CHECK(table.find("| robust | FC margin (rad) |") != std::string::npos);
  CHECK(std::count(table.begin(), table.end(), '\n') == 2 + 7);
}
