// libFuzzer target for the URDF hand and arm loaders: arbitrary text as a URDF, with the link
// names of a three-finger hand. Must give a hand or std::invalid_argument, nothing else.
#include <trigrasp/arm/urdf_arm.hpp>
#include <trigrasp/hand/urdf_hand.hpp>

#include <cstdint>
#include <stdexcept>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  trigrasp::UrdfHandOptions o;
  o.palm_link = "palm";
  o.tip_links = {"tip0", "tip1", "tip2"};
  try {
    const auto hand = trigrasp::UrdfHand::from_string(xml, o, "fuzz.urdf");
    const auto q = (0.5 * (hand.lower_limits() + hand.upper_limits())).eval();
    (void)hand.fingertips(q);
    (void)hand.capsules(q);
  } catch (const std::invalid_argument&) {
  }
  try {
    const auto arm = trigrasp::UrdfArm::from_string(xml, "palm", "tip0", {}, "fuzz.urdf");
    (void)arm.jacobian(arm.rest());
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
