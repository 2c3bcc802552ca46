// The JSON report read back by a parser of its own (tests/support/json_reader.hpp) and checked
// against the models' own kinematics: the hand's capsules placed by the arm's forward
// kinematics, the models' joint names, both quaternion orders against the palm's rotation, and
// the pad radius against the contacts and pad centres.
#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/pipeline.hpp>
#include <trigrasp/report/json.hpp>
#include <trigrasp/report/svg.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include <doctest/doctest.h>

#include "support/json_reader.hpp"

using namespace trigrasp;
using test::Json;

namespace {

const Eigen::Vector3d kSphereCentre(-0.3, 0.0, -0.05);  // root frame: 30 cm in front of the waist

Eigen::Vector3d vec3(const Json& j) {
  REQUIRE(j.size() == 3);
  return {j[0].number, j[1].number, j[2].number};
}

std::vector<std::string> strings(const Json& j) {
  std::vector<std::string> out;
  for (const Json& e : j.array) out.push_back(e.string);
  return out;
}

// The pose's two quaternions as rotations, each checked against `expected`.
void check_pose(const Json& pose, const Eigen::Isometry3d& expected) {
  const Json& wxyz = pose["quaternion_wxyz"];
  const Json& xyzw = pose["quaternion_xyzw"];
  REQUIRE(wxyz.size() == 4);
  REQUIRE(xyzw.size() == 4);
  const Eigen::Quaterniond a(wxyz[0].number, wxyz[1].number, wxyz[2].number, wxyz[3].number);
  const Eigen::Quaterniond b(xyzw[3].number, xyzw[0].number, xyzw[1].number, xyzw[2].number);
  CHECK(std::abs(a.norm() - 1.0) < 1e-8);
  CHECK((a.toRotationMatrix() - expected.linear()).norm() < 1e-8);
  CHECK((b.toRotationMatrix() - expected.linear()).norm() < 1e-8);
  CHECK((vec3(pose["position"]) - expected.translation()).norm() < 1e-8);
}

sensor::View sphere_view() {
  return sensor::render({sensor::Sphere{kSphereCentre, 0.035}}, sensor::icub_eyes_looking_at(kSphereCentre), sensor::NoiseModel{}, 3);
}

}  // namespace

TEST_CASE("JSON report: frame, joint names, quaternions, pad radius and hand capsules agree with the models' own kinematics") {
  const sensor::View view = sphere_view();
  PlanOptions o;
  o.viewpoint = sensor::icub_eyes_looking_at(kSphereCentre).position;
  o.mu = std::tan(0.8);
  o.root_frame = "icub_root";
  // The table the sphere rests on, tilted a little: its coefficients and every depth below it come back.
  const Eigen::Vector3d table_normal = Eigen::Vector3d(0.05, -0.03, 1.0).normalized();
  o.support_plane = Eigen::Hyperplane<double, 3>(table_normal, kSphereCentre - 0.035 * table_normal);
  const PlanResult r = plan(view.points, o);
  REQUIRE(r.found());
  const Json json = test::parse_json(io::to_json(r));
  CHECK(json["schema"].string == "trigrasp-plan/4");
  CHECK(json["frame"].string == "icub_root");
  REQUIRE(json["support_plane"].size() == 4);
  for (int c = 0; c < 4; ++c) CHECK(json["support_plane"][c].number == doctest::Approx(o.support_plane->coeffs()[c]).epsilon(1e-9));
  REQUIRE(json["grasps"].size() == r.grasps.size());
  int checked = 0;
  for (std::size_t k = 0; k < r.grasps.size() && checked < 4; ++k) {
    const Grasp& g = r.grasps[k];
    if (!g.hand_ik_success || g.arm_joints.size() != 10) continue;
    ++checked;
    CAPTURE(k);
    const Json& jg = json["grasps"][k];
    const Side side = g.manipulator == 0 ? Side::Right : Side::Left;
    const BasicIcubHand<> hand(side);
    const BasicIcubArm<> arm(side);
    CHECK(strings(jg["hand_joint_names"]) == hand.actuated_joint_names());
    CHECK(strings(jg["arm_joint_names"]) == arm.joint_names());
    CHECK(jg["hand_joint_names"].size() == static_cast<std::size_t>(g.hand_joints.size()));
    CHECK(jg["hand_joint_names"][0].string == (side == Side::Right ? "r_thumb_oppose" : "l_thumb_oppose"));

    check_pose(jg["palm_pose"], g.palm_in_root);
    // Where the arm's joints put the palm, by the arm's forward kinematics, within the arm IK's errors.
    const Eigen::Isometry3d reached = arm.end_effector(BasicIcubArm<>::Joints(g.arm_joints));
    check_pose(jg["reached_palm_pose"], reached);
    CHECK((reached.translation() - g.palm_in_root.translation()).norm() <= g.arm_position_error + 1e-9);

    // The capsules: the hand's own at the returned joints, placed at the reached palm.
    const auto capsules = hand.capsules(BasicIcubHand<>::Joints(g.hand_joints));
    REQUIRE(jg["hand_capsules"].size() == capsules.size());
    double worst_below = -1.0;
    for (std::size_t c = 0; c < capsules.size(); ++c) {
      const Json& jc = jg["hand_capsules"][c];
      CHECK(jc["part"].string == capsules[c].part);
      CHECK(jc["radius"].number == doctest::Approx(capsules[c].radius).epsilon(1e-9));
      CHECK((vec3(jc["a"]) - reached * capsules[c].a).norm() < 1e-8);
      CHECK((vec3(jc["b"]) - reached * capsules[c].b).norm() < 1e-8);
      // Below the table: the radius less the lower end's height above the plane.
      const double height = std::min(table_normal.dot(reached * capsules[c].a - kSphereCentre),
                                     table_normal.dot(reached * capsules[c].b - kSphereCentre)) + 0.035;
      CHECK(jc["table_depth"].number == doctest::Approx(capsules[c].radius - height).epsilon(1e-6));
      worst_below = std::max(worst_below, capsules[c].radius - height);
    }
    // The forearm: the arm's own capsules at the returned joints, with their depth below the table.
    const auto forearm = arm.capsules(BasicIcubArm<>::Joints(g.arm_joints));
    REQUIRE(jg["arm_capsules"].size() == forearm.size());
    for (std::size_t c = 0; c < forearm.size(); ++c) {
      const Json& jc = jg["arm_capsules"][c];
      CHECK(jc["part"].string == forearm[c].part);
      CHECK((vec3(jc["a"]) - forearm[c].a).norm() < 1e-8);
      CHECK((vec3(jc["b"]) - forearm[c].b).norm() < 1e-8);
      const double height = std::min(table_normal.dot(forearm[c].a - kSphereCentre), table_normal.dot(forearm[c].b - kSphereCentre)) + 0.035;
      CHECK(jc["table_depth"].number == doctest::Approx(forearm[c].radius - height).epsilon(1e-6));
      worst_below = std::max(worst_below, forearm[c].radius - height);
    }
    CHECK(jg["table_depth"].number == doctest::Approx(worst_below).epsilon(1e-6));
    CHECK(jg["above_table"].boolean == (worst_below <= o.ranking.max_below_table));

    // A pad centre lies pad_radius + pad_standoff out from its contact, along the normal, to
    // within the IK's error.
    CHECK(jg["pad_radius"].number == doctest::Approx(hand.fingertip_radius()));
    CHECK(jg["pad_standoff"].number == doctest::Approx(o.hand_ik.pad_standoff));
    const double aimed = jg["pad_radius"].number + jg["pad_standoff"].number;
    for (std::size_t f = 0; f < 3; ++f) {
      const Contact& c = g.contacts[static_cast<std::size_t>(g.contact_of_finger[f])];
      const Eigen::Vector3d pad = vec3(jg["pad_positions"][f]);
      CHECK((pad - (c.position + aimed * c.normal)).norm() == doctest::Approx(g.position_error[f]).epsilon(1e-6));
    }
  }
  CHECK(checked >= 1);
}

TEST_CASE("JSON report: a hand without an arm has no arm joints and is where the hand IK put it") {
  const sensor::View view = sphere_view();
  PlanOptions o;
  o.viewpoint = sensor::icub_eyes_looking_at(kSphereCentre).position;
  o.mu = std::tan(0.8);
  const auto hands = std::make_tuple(Manipulator<BarrettHand, NoArm>{"barrett", BarrettHand{}, {}, Eigen::Isometry3d::Identity()});
  const PlanResult r = plan_with(view.points, o, hands);
  const Json json = test::parse_json(io::to_json(r));
  CHECK(json["frame"].string == "root_link");  // the default
  int checked = 0;
  for (std::size_t k = 0; k < r.grasps.size(); ++k) {
    const Grasp& g = r.grasps[k];
    if (!g.hand_ik_success) continue;
    ++checked;
    const Json& jg = json["grasps"][k];
    CHECK(jg["arm_joint_names"].size() == 0);
    CHECK(strings(jg["hand_joint_names"]) == BarrettHand{}.actuated_joint_names());
    check_pose(jg["reached_palm_pose"], g.palm_in_root);
    const auto capsules = BarrettHand{}.capsules(BarrettHand::Joints(g.hand_joints));
    REQUIRE(jg["hand_capsules"].size() == capsules.size());
    CHECK((vec3(jg["hand_capsules"][0]["a"]) - g.palm_in_root * capsules[0].a).norm() < 1e-8);
  }
  CHECK(checked >= 1);
}

TEST_CASE("SVG: a legend, a scale bar per panel, the table, and red capsules for those into the object or below the table") {
  auto count = [](const std::string& s, const std::string& what) {
    int n = 0;
    for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
    return n;
  };
  io::SvgScene scene;
  scene.cloud = {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.05, 0.02, 0.03)};
  scene.sampled = scene.cloud;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Clear; into the object; below the table; a pad capsule (depth NaN) above the table; see the last.
  scene.hand = {PlacedCapsule{"palm", {0.0, 0.0, 0.05}, {0.02, 0.0, 0.05}, 0.01, -0.01, -0.04},
                PlacedCapsule{"index", {0.0, 0.0, 0.03}, {0.0, 0.02, 0.03}, 0.005, scene.max_intrusion + 0.001, -0.02},
                PlacedCapsule{"thumb", {0.0, 0.0, -0.01}, {0.0, 0.02, 0.0}, 0.005, -0.002, scene.max_below_table + 0.001},
                PlacedCapsule{"middle", {0.0, 0.0, 0.02}, {0.0, 0.02, 0.02}, 0.005, nan, -0.01},
                // Deeper into the object than the table's tolerance, within the object's: not red.
                PlacedCapsule{"ring", {0.0, 0.0, 0.04}, {0.0, 0.02, 0.04}, 0.005, scene.max_below_table + 0.001, -0.03}};
  REQUIRE(scene.max_below_table + 0.001 < scene.max_intrusion);
  // The scene's thresholds are the ranking's defaults (svg.hpp does not include the options).
  CHECK(scene.max_intrusion == RankingOptions{}.max_intrusion);
  CHECK(scene.max_below_table == RankingOptions{}.max_below_table);
  const std::string red = std::string("stroke='") + io::kSvgIntruding + "'";
  // Without a table, only the capsule into the object is red.
  const std::string no_table = io::to_svg(scene);
  CHECK(count(no_table, red) == 4);  // one capsule, four panels
  CHECK(count(no_table, "cm</text>") == 4);
  CHECK(no_table.find(">into the object<") != std::string::npos);
  CHECK(no_table.find("<polygon") == std::string::npos);
  scene.table = Eigen::Hyperplane<double, 3>(Eigen::Vector3d::UnitZ(), 0.0);
  const std::string with_table = io::to_svg(scene);
  CHECK(count(with_table, red) == 8);  // and the one below the table
  CHECK(count(with_table, "<polygon") == 4);
  CHECK(with_table.find(">table<") != std::string::npos);
  CHECK(with_table.find(">into object or table<") != std::string::npos);
}
