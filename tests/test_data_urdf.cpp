// URDF hands (urdfdom) on the shared URDFs: the compiled-in iCub hands against the iCub URDF,
// mimic joints read from the Barrett URDF, the Robotiq 3-finger loaded; their Jacobians against
// finite differences; the IK on a URDF hand; and broken input.
#include "support/data.hpp"
#include "support/robotiq_3f.hpp"

#include <trigrasp/arm/icub_arm.hpp>
#include <trigrasp/arm/urdf_arm.hpp>
#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/hand/icub_hand.hpp>
#include <trigrasp/hand/urdf_hand.hpp>
#include <trigrasp/ik/hand_ik.hpp>

#include <doctest/doctest.h>

#include <numbers>

using namespace trigrasp;
using trigrasp::test::data_file;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The iCub URDF as an 8-joint hand like the compiled-in one: each distal motor drives its two
// links through links 2 and 3 (3 follows 2), the middle finger's abduction (0..0 in the URDF) is
// held, and the index abduction is URDF index_0 = abduction - 20 deg (data/README.md).
UrdfHand icub_from_urdf(Side side) {
  const std::string s = side == Side::Right ? "r" : "l";
  UrdfHandOptions o;
  o.name = "icub-urdf";
  o.palm_link = s + "_hand_dh_frame";
  o.tip_links = {s + "_hand_thumb_tip", s + "_hand_index_tip", s + "_hand_middle_tip"};
  o.couplings = {{s + "_hand_thumb_3_joint", s + "_hand_thumb_2_joint", 1.0, 0.0},
                 {s + "_hand_index_3_joint", s + "_hand_index_2_joint", 1.0, 0.0},
                 {s + "_hand_middle_3_joint", s + "_hand_middle_2_joint", 1.0, 0.0},
                 {s + "_hand_middle_0_joint", "", 1.0, 0.0}};
  return UrdfHand::from_file(data_file("urdf/iCubGazeboV2_5_visuomanip.model.urdf"), o);
}

UrdfHand barrett_from_urdf() {
  UrdfHandOptions o;
  o.name = "barrett-urdf";
  o.palm_link = "bh_base_link";
  o.tip_links = {"bh_finger_13_link", "bh_finger_23_link", "bh_finger_33_link"};
  // The pad 40 mm along the distal link (its visual runs along -x), pushing the way the finger
  // closes: the joint turns about -z, so the pad moves along (-z) x (-x) = +y.
  for (auto& pad : o.pad_in_tip) pad = Eigen::Vector3d(-0.04, 0.0, 0.0);
  for (auto& push : o.push_in_tip) push = Eigen::Vector3d::UnitY();
  o.fingertip_radius = 0.008;
  o.max_triangle_area = 0.006;
  o.spacing = SpacingLimits{0.015, 0.16, 0.12};
  o.shapes = {false, true, true, true};
  return UrdfHand::from_file(data_file("urdf/barrett_bh280.urdf"), o);
}

UrdfHand robotiq_from_urdf() { return UrdfHand::from_file(data_file("urdf/robotiq-3f-gripper_articulated.urdf"), test::robotiq_3f_options()); }

template <class H>
double worst_jacobian_error(const H& hand, int trials) {
  Rng rng(3);
  const auto lo = hand.lower_limits(), hi = hand.upper_limits();
  double worst = 0.0;
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd q(lo.size());
    for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = lo[j] + rng.uniform() * (hi[j] - lo[j]);
    const auto tips = hand.fingertips(q);
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp[j] += 1e-6;
      qm[j] -= 1e-6;
      const auto a = hand.fingertips(qp), b = hand.fingertips(qm);
      for (std::size_t f = 0; f < 3; ++f) {
        worst = std::max(worst, ((a[f].position - b[f].position) / 2e-6 - tips[f].d_position.col(j)).norm());
        worst = std::max(worst, ((a[f].push - b[f].push) / 2e-6 - tips[f].d_push.col(j)).norm());
      }
    }
  }
  return worst;
}

}  // namespace

namespace {

// Mean and worst pad distance (m) and worst pad-direction angle (rad) of a compiled-in iCub hand
// against the URDF's, over 1000 random configurations. The URDF has no coupling: its medial
// and distal joints each take half the distal motor, and its index abduction runs -20..0 deg.
template <class H>
std::array<double, 3> icub_hand_vs_urdf(const H& hand, const UrdfHand& urdf) {
  Rng rng(1);
  double worst = 0.0, worst_angle = 0.0, sum = 0.0;
  int n = 0;
  for (int k = 0; k < 1000; ++k) {
    typename H::Joints q;
    for (int j = 0; j < 8; ++j) q[j] = hand.lower_limits()[j] + rng.uniform() * (hand.upper_limits()[j] - hand.lower_limits()[j]);
    Eigen::VectorXd u(8);
    u << q[0], q[1], q[2] / 2, q[3] - 20 * kDeg, q[4], q[5] / 2, q[6], q[7] / 2;
    const auto a = hand.fingertips(q);
    const auto b = urdf.fingertips(u);
    for (std::size_t f = 0; f < 3; ++f) {
      const double e = (a[f].position - b[f].position).norm();
      worst = std::max(worst, e);
      sum += e;
      ++n;
      worst_angle = std::max(worst_angle, std::acos(std::clamp(a[f].push.dot(b[f].push), -1.0, 1.0)));
    }
  }
  return {sum / n, worst, worst_angle};
}

}  // namespace

TEST_CASE("the compiled-in iCub hands match the iCub URDF's fingertips: iKin's near it, v2.5 on it") {
  for (const Side side : {Side::Right, Side::Left}) {
    CAPTURE(to_string(side));
    const UrdfHand urdf = icub_from_urdf(side);
    REQUIRE(urdf.lower_limits().size() == 8);
    const auto ikin = side == Side::Right ? icub_hand_vs_urdf(IcubRightHand{}, urdf) : icub_hand_vs_urdf(IcubLeftHand{}, urdf);
    MESSAGE(std::string(to_string(side)) << " iKin hand vs URDF: mean " << ikin[0] * 1e3 << " mm, worst " << ikin[1] * 1e3 << " mm, worst pad direction "
                            << ikin[2] / kDeg << " deg");
    // iKin's 2014 hand and the URDF (an iCub 2.5 model) differ by a few millimetres, as
    // data/README.md says ("about 3 mm"); the most at the thumb and the middle finger, whose
    // first link is 28.5 mm in iKin and 25.8 mm in the URDF.
    CHECK(ikin[0] < 3e-3);
    CHECK(ikin[1] < 5e-3);
    CHECK(ikin[2] < 3.0 * kDeg);
    // The v2.5 hand was fitted to this URDF: on it within a micrometre.
    const auto v25 = side == Side::Right ? icub_hand_vs_urdf(IcubHand<Side::Right, IcubHandVersion::V2_5>{}, urdf)
                                         : icub_hand_vs_urdf(IcubHand<Side::Left, IcubHandVersion::V2_5>{}, urdf);
    MESSAGE(std::string(to_string(side)) << " v2.5 hand vs URDF: mean " << v25[0] * 1e3 << " mm, worst " << v25[1] * 1e3 << " mm, worst pad direction "
                            << v25[2] / kDeg << " deg");
    CHECK(v25[1] < 1e-6);
    CHECK(v25[2] < 1e-5);
  }
}

TEST_CASE("URDF hands: mimic joints, limits and Jacobians (iCub, Barrett BH8-280, Robotiq 3-finger)") {
  const UrdfHand barrett = barrett_from_urdf();
  // j21 mimics j11, each distal mimics its proximal: 4 actuated joints, as the BH8-280 has.
  CHECK(barrett.actuated_joint_names() == std::vector<std::string>{"bh_j11_joint", "bh_j12_joint", "bh_j22_joint", "bh_j32_joint"});
  CHECK(barrett.kinematic_joint_names().size() == 8);
  const UrdfHand robotiq = robotiq_from_urdf();
  CHECK(robotiq.lower_limits().size() == 11);
  CHECK(robotiq.upper_limits().maxCoeff() < 1.6);  // the overrides, not the file's placeholder pi
  // Each limit from the override whose pattern matches its name (finger_*_joint_3 and so on).
  for (std::size_t k = 0; k < robotiq.actuated_joint_names().size(); ++k) {
    const std::string& name = robotiq.actuated_joint_names()[k];
    CAPTURE(name);
    const auto i = static_cast<Eigen::Index>(k);
    if (name.rfind("palm_finger_1", 0) == 0) CHECK(robotiq.upper_limits()[i] == 0.25);
    else if (name.rfind("palm_finger_2", 0) == 0) CHECK(robotiq.lower_limits()[i] == -0.25);
    else if (name.ends_with("_joint_1")) CHECK(robotiq.upper_limits()[i] == 1.2217);
    else if (name.ends_with("_joint_2")) CHECK(robotiq.upper_limits()[i] == 1.5708);
    else if (name.ends_with("_joint_3")) CHECK(robotiq.lower_limits()[i] == -0.6632);
    else FAIL("unexpected joint");
  }
  UrdfHandOptions unmatched = test::robotiq_3f_options();
  unmatched.limits.push_back({"thumb_*", 0.0, 1.0});
  CHECK_THROWS_WITH_AS((void)UrdfHand::from_file(data_file("urdf/robotiq-3f-gripper_articulated.urdf"), unmatched),
                       doctest::Contains("matches no joint"), std::invalid_argument);
  CHECK(detail::matches_pattern("finger_*_joint_1", "finger_middle_joint_1"));
  CHECK(detail::matches_pattern("*", ""));
  CHECK(detail::matches_pattern("a*b*c", "abc"));
  CHECK_FALSE(detail::matches_pattern("finger_*_joint_1", "finger_1_joint_2"));
  CHECK_FALSE(detail::matches_pattern("a*b", "ab_"));
  const UrdfHand icub = icub_from_urdf(Side::Right);
  for (const UrdfHand* h : {&barrett, &robotiq, &icub}) {
    CAPTURE(h->name());
    CHECK(worst_jacobian_error(*h, 20) < 1e-8);
  }
}

TEST_CASE("hand IK on URDF hands: round trips solved") {
  for (const UrdfHand& hand : {barrett_from_urdf(), icub_from_urdf(Side::Left)}) {
    CAPTURE(hand.name());
    const HandIk<UrdfHand> ik(hand);
    Rng rng(99);
    int tried = 0, solved = 0;
    while (tried < 40) {
      const auto lo = hand.lower_limits(), hi = hand.upper_limits();
      Eigen::VectorXd q(lo.size());
      for (Eigen::Index j = 0; j < q.size(); ++j) q[j] = lo[j] + (0.05 + 0.9 * rng.uniform()) * (hi[j] - lo[j]);
      Eigen::Isometry3d palm = Eigen::Isometry3d::Identity();
      palm.linear() = Eigen::Quaterniond(rng.normal(), rng.normal(), rng.normal(), rng.normal()).normalized().toRotationMatrix();
      palm.translation() = Eigen::Vector3d(-0.3, 0.0, 0.0);
      const auto tips = hand.fingertips(q);
      Triplet t;
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (std::size_t f = 0; f < 3; ++f) {
        t[f].normal = -(palm.linear() * tips[f].push);
        t[f].position = palm * tips[f].position - hand.fingertip_radius() * t[f].normal;
        centroid += t[f].position / 3.0;
      }
      const auto object = Ellipsoid::sphere(centroid, 0.005);
      if (detail::inflated(object, detail::palm_radius_of(hand)).level(palm * detail::palm_centre_of(hand)) <= 1.0) continue;
      ++tried;
      const auto s = ik.solve(t, object);
      if (!s.success()) {
        MESSAGE(hand.name() << " failed: " << s.reason);
        continue;
      }
      ++solved;
      const auto got = hand.fingertips(s.joints);
      for (std::size_t f = 0; f < 3; ++f) {
        const auto& c = t[static_cast<std::size_t>(s.contact_of_finger[f])];
        CHECK((s.palm * got[f].position - (c.position + hand.fingertip_radius() * c.normal)).norm() < 1e-3);
      }
    }
    MESSAGE(hand.name() << ": solved " << solved << " of " << tried);
    CHECK(solved >= 38);
  }
}

TEST_CASE("URDF hands: broken input is a clear error") {
  UrdfHandOptions o;
  o.palm_link = "r_hand_dh_frame";
  o.tip_links = {"r_hand_thumb_tip", "r_hand_index_tip", "r_hand_middle_tip"};
  const std::string path = data_file("urdf/iCubGazeboV2_5_visuomanip.model.urdf");
  CHECK_NOTHROW((void)UrdfHand::from_file(path, o));
  auto fails_with = [](auto make, const std::string& what) {
    try {
      (void)make();
      FAIL("no error");
    } catch (const std::invalid_argument& e) {
      CAPTURE(e.what());
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
  };
  fails_with([&] { return UrdfHand::from_string("", o); }, "empty");
  fails_with([&] { return UrdfHand::from_string("<robot name='x'><link name='a'/>", o); }, "not a valid URDF");
  fails_with([&] { return UrdfHand::from_file("/nonexistent.urdf", o); }, "cannot open");
  auto bad = o;
  bad.palm_link = "r_hand_palm_that_is_not_there";
  fails_with([&] { return UrdfHand::from_file(path, bad); }, "no link named 'r_hand_palm_that_is_not_there'");
  bad = o;
  bad.tip_links[1] = "r_hand_index_typo";
  fails_with([&] { return UrdfHand::from_file(path, bad); }, "no link named 'r_hand_index_typo'");
  bad = o;
  bad.tip_links[2] = "l_hand_middle_tip";  // the other arm
  fails_with([&] { return UrdfHand::from_file(path, bad); }, "is not below palm link");
  bad = o;
  bad.couplings = {{"r_hand_index_3_joint", "no_such_joint", 1.0, 0.0}};
  fails_with([&] { return UrdfHand::from_file(path, bad); }, "which does not exist");
  bad = o;
  bad.couplings = {{"r_hand_index_3_joint", "r_hand_index_2_joint", 1.0, 0.0}, {"r_hand_index_2_joint", "r_hand_index_1_joint", 1.0, 0.0}};
  fails_with([&] { return UrdfHand::from_file(path, bad); }, "itself coupled");
  const UrdfHand hand = UrdfHand::from_file(path, o);
  CHECK_THROWS_AS((void)hand.fingertips(Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST_CASE("the compiled-in iCub arms: v2 near the iCub URDF, v2.5 on it, root_link to the hand frame") {
  for (const Side side : {Side::Right, Side::Left}) {
    const std::string s = side == Side::Right ? "r" : "l";
    const UrdfArm urdf = UrdfArm::from_file(data_file("urdf/iCubGazeboV2_5_visuomanip.model.urdf"), "root_link", s + "_hand_dh_frame");
    REQUIRE(urdf.joint_names().size() == 10);
    CHECK(urdf.joint_names()[0] == "torso_pitch");
    CHECK(urdf.joint_names()[9] == s + "_wrist_yaw");
    CHECK(BasicIcubArm<>(side).joint_names() == urdf.joint_names());  // the names the JSON report gives
    Rng rng(5);
    double worst = 0.0, sum = 0.0, worst_angle = 0.0;
    const int trials = 1000;
    for (int k = 0; k < trials; ++k) {
      Eigen::Matrix<double, 10, 1> q;
      for (int j = 0; j < 10; ++j) {
        // Within both models' limits (they differ: data/README.md).
        const double lo = std::max(IcubRightArm{}.lower_limits()[j], urdf.lower_limits()[j]);
        const double hi = std::min(IcubRightArm{}.upper_limits()[j], urdf.upper_limits()[j]);
        q[j] = lo + rng.uniform() * (hi - lo);
      }
      const Eigen::Isometry3d a = side == Side::Right ? IcubArm<Side::Right, IcubArmVersion::V2>{}.end_effector(q)
                                                      : IcubArm<Side::Left, IcubArmVersion::V2>{}.end_effector(q);
      const Eigen::Isometry3d b = urdf.end_effector(Eigen::VectorXd(q));
      const double e = (a.translation() - b.translation()).norm();
      worst = std::max(worst, e);
      sum += e;
      worst_angle = std::max(worst_angle, Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle());
    }
    MESSAGE(s << " arm v2 vs URDF: mean " << sum / trials * 1e3 << " mm, worst " << worst * 1e3 << " mm, worst angle " << worst_angle
              << " rad");
    // The reference says the URDF (v2-like) end effector differs "by up to 6 mm" from right_v2;
    // across the whole joint space we measure more: a mean of 7 mm, at worst 10 mm, with the
    // orientations identical. The tolerance here is what we measured, not the reference's figure.
    CHECK(sum / trials < 8e-3);
    CHECK(worst < 0.012);
    CHECK(worst_angle < 1e-4);
    // The V2_5 model is that URDF's arm: the same comparison over the URDF's own joint space,
    // within 0.01 mm and 1e-5 rad, and the same joint limits.
    const auto v25 = [&](const Eigen::Matrix<double, 10, 1>& qq) {
      return side == Side::Right ? IcubArm<Side::Right, IcubArmVersion::V2_5>{}.end_effector(qq)
                                 : IcubArm<Side::Left, IcubArmVersion::V2_5>{}.end_effector(qq);
    };
    const Eigen::Matrix<double, 10, 1> lo25 = IcubArm<Side::Right, IcubArmVersion::V2_5>{}.lower_limits();
    const Eigen::Matrix<double, 10, 1> hi25 = IcubArm<Side::Right, IcubArmVersion::V2_5>{}.upper_limits();  // both sides alike
    CHECK((lo25 - urdf.lower_limits()).cwiseAbs().maxCoeff() < 1e-3);
    CHECK((hi25 - urdf.upper_limits()).cwiseAbs().maxCoeff() < 1e-3);
    double worst25 = 0.0, worst25_angle = 0.0;
    for (int k = 0; k < trials; ++k) {
      Eigen::Matrix<double, 10, 1> q;
      for (int j = 0; j < 10; ++j) q[j] = urdf.lower_limits()[j] + rng.uniform() * (urdf.upper_limits()[j] - urdf.lower_limits()[j]);
      const Eigen::Isometry3d a = v25(q), b = urdf.end_effector(Eigen::VectorXd(q));
      worst25 = std::max(worst25, (a.translation() - b.translation()).norm());
      worst25_angle = std::max(worst25_angle, Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle());
    }
    MESSAGE(s << " arm v2.5 vs URDF: worst " << worst25 * 1e3 << " mm, worst angle " << worst25_angle << " rad");
    CHECK(worst25 < 1e-5);
    CHECK(worst25_angle < 1e-5);
    // The URDF arm's own Jacobian against finite differences.
    Eigen::VectorXd q = 0.5 * (urdf.lower_limits() + urdf.upper_limits());
    const auto j = urdf.jacobian(q);
    for (Eigen::Index k = 0; k < q.size(); ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp[k] += 1e-6;
      qm[k] -= 1e-6;
      const Eigen::Vector3d v = (urdf.end_effector(qp).translation() - urdf.end_effector(qm).translation()) / 2e-6;
      CHECK((v - j.block<3, 1>(0, k)).norm() < 1e-8);
    }
  }
  CHECK_THROWS_AS(UrdfArm::from_file(data_file("urdf/iCubGazeboV2_5_visuomanip.model.urdf"), "root_link", "no_such_link"),
                  std::invalid_argument);
  CHECK_THROWS_AS(UrdfArm::from_file(data_file("urdf/iCubGazeboV2_5_visuomanip.model.urdf"), "r_hand", "root_link"),
                  std::invalid_argument);
}

TEST_CASE("the compiled-in Barrett hand matches the Barrett URDF's finger chains") {
  // The two models put the palm frame in different places, so the palm frame is fitted (one rigid
  // transform for all configurations); compared are the distal joints' positions, which depend
  // on the spread and the proximal joints only (the URDF's distal coupling, 0.344 p, and the DH
  // table's, p / 3 + 42.46 deg, differ by design). The URDF's proximal zero is the table's -2.46 deg.
  UrdfHandOptions o;
  o.palm_link = "bh_base_link";
  o.tip_links = {"bh_finger_13_link", "bh_finger_23_link", "bh_finger_33_link"};
  const UrdfHand urdf = UrdfHand::from_file(data_file("urdf/barrett_bh280.urdf"), o);
  const BarrettHand dh;
  CHECK(dh.actuated_joint_names() == urdf.actuated_joint_names());  // the names the JSON report gives
  Rng rng(2);
  std::vector<Eigen::Vector3d> a, b;
  for (int k = 0; k < 200; ++k) {
    BarrettHand::Joints q;
    q << rng.uniform() * std::numbers::pi, rng.uniform() * 2.4, rng.uniform() * 2.4, rng.uniform() * 2.4;
    Eigen::VectorXd u(4);
    u << q[0], q[1] - 2.46 * kDeg, q[2] - 2.46 * kDeg, q[3] - 2.46 * kDeg;
    const auto tips = urdf.fingertips(u);
    for (int f = 0; f < 3; ++f) {
      const auto origins = dh.finger(f).joint_origins(q);
      a.push_back(origins[origins.size() - 3]);  // the distal joint: before the distal link and the pad
      b.push_back(tips[static_cast<std::size_t>(f)].position);
    }
  }
  Eigen::Vector3d ca = Eigen::Vector3d::Zero(), cb = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) {
    ca += a[i] / static_cast<double>(a.size());
    cb += b[i] / static_cast<double>(b.size());
  }
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) h += (a[i] - ca) * (b[i] - cb).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  double worst = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (r * (a[i] - ca) + cb - b[i]).norm());
  MESSAGE("Barrett DH vs URDF: distal joints within " << worst * 1e3 << " mm after fitting the palm frame");
  CHECK(worst < 5e-3);
}
