// The JSON report read back by a parser of its own (tests/support/json_reader.hpp) and checked
// against the models' own kinematics: the hand's capsules placed by the arm's forward
// kinematics, the models' joint names, both quaternion orders against the palm's rotation, and
// the pad radius against the contacts and pad centres.
#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/pipeline.hpp>
#include <trigrasp/report/json.hpp>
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
  const PlanResult r = plan(view.points, o);
  REQUIRE(r.found());
  const Json json = test::parse_json(io::to_json(r));
  CHECK(json["schema"].string == "trigrasp-plan/2");
  CHECK(json["frame"].string == "icub_root");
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
    for (std::size_t c = 0; c < capsules.size(); ++c) {
      const Json& jc = jg["hand_capsules"][c];
      CHECK(jc["part"].string == capsules[c].part);
      CHECK(jc["radius"].number == doctest::Approx(capsules[c].radius).epsilon(1e-9));
      CHECK((vec3(jc["a"]) - reached * capsules[c].a).norm() < 1e-8);
      CHECK((vec3(jc["b"]) - reached * capsules[c].b).norm() < 1e-8);
    }

    // A pad centre lies pad_radius out from its contact, along the normal, to within the IK's error.
    CHECK(jg["pad_radius"].number == doctest::Approx(hand.fingertip_radius()));
    for (std::size_t f = 0; f < 3; ++f) {
      const Contact& c = g.contacts[static_cast<std::size_t>(g.contact_of_finger[f])];
      const Eigen::Vector3d pad = vec3(jg["pad_positions"][f]);
      CHECK((pad - (c.position + jg["pad_radius"].number * c.normal)).norm() == doctest::Approx(g.position_error[f]).epsilon(1e-6));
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
