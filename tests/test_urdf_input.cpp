// URDF hands and arms on broken text: the inputs libFuzzer found (a <mimic> of a joint that does
// not exist, a cycle of links, bytes that are not UTF-8) are clear errors, not crashes.
#include <trigrasp/arm/urdf_arm.hpp>
#include <trigrasp/hand/urdf_hand.hpp>

#include <doctest/doctest.h>

namespace {
std::string hand_urdf(const std::string& extra_joint_xml) {
  std::string links, joints;
  for (const char* n : {"palm", "f0", "f1", "f2", "tip0", "tip1", "tip2"}) links += std::string("<link name='") + n + "'/>";
  for (int i = 0; i < 3; ++i) {
    const std::string k = std::to_string(i);
    joints += "<joint name='j" + k + "' type='revolute'><parent link='palm'/><child link='f" + k +
              "'/><axis xyz='0 0 1'/><limit lower='0' upper='1' effort='1' velocity='1'/></joint>";
    joints += "<joint name='t" + k + "' type='revolute'><parent link='f" + k + "'/><child link='tip" + k +
              "'/><origin xyz='0.04 0 0'/><axis xyz='0 1 0'/><limit lower='0' upper='1' effort='1' velocity='1'/>" +
              (i == 1 ? extra_joint_xml : "") + "</joint>";
  }
  return "<?xml version='1.0'?><robot name='h'>" + links + joints + "</robot>";
}
trigrasp::UrdfHandOptions options() {
  trigrasp::UrdfHandOptions o;
  o.palm_link = "palm";
  o.tip_links = {"tip0", "tip1", "tip2"};
  return o;
}
void fails_with(const std::string& xml, const std::string& what) {
  CAPTURE(what);
  try {
    (void)trigrasp::UrdfHand::from_string(xml, options(), "test.urdf");
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CAPTURE(e.what());
    CHECK(std::string(e.what()).find(what) != std::string::npos);
  }
}
}  // namespace

TEST_CASE("URDF hands on broken text: clear errors") {
  const auto good = trigrasp::UrdfHand::from_string(hand_urdf("<mimic joint='j1' multiplier='0.5'/>"), options());
  CHECK(good.lower_limits().size() == 5);  // t1 follows j1
  fails_with(hand_urdf("<mimic joint='no_such_joint' multiplier='0.5'/>"), "mimics 'no_such_joint', which does not exist");
  fails_with(hand_urdf("") + std::string("\xC3", 1), "not plain UTF-8");
  fails_with(std::string("<robot name='h'>\0</robot>", 24), "not plain UTF-8");
  fails_with("   \n", "empty");
  // A cycle: f0's parent is tip0, whose parent is f0.
  const std::string cycle = "<robot name='c'><link name='palm'/><link name='f0'/><link name='tip0'/><link name='tip1'/><link name='tip2'/>"
                            "<joint name='a' type='fixed'><parent link='tip0'/><child link='f0'/></joint>"
                            "<joint name='b' type='fixed'><parent link='f0'/><child link='tip0'/></joint></robot>";
  CHECK_THROWS_AS((void)trigrasp::UrdfHand::from_string(cycle, options()), std::invalid_argument);
  CHECK_THROWS_AS((void)trigrasp::UrdfArm::from_string(cycle, "palm", "tip0"), std::invalid_argument);
}
