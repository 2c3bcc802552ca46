// The Robotiq 3-finger gripper as the tests and the evaluation harness load it from
// ../shared/data/urdf: the file's joint limits are placeholders (0..pi), the realistic ones are
// in the data's README. The same flags for trigrasp-plan are in the README's example.
#pragma once

#include <trigrasp/hand/urdf_hand.hpp>

namespace trigrasp::test {

inline UrdfHandOptions robotiq_3f_options() {
  UrdfHandOptions o;
  o.name = "robotiq-3f";
  o.palm_link = "palm";
  o.tip_links = {"finger_1_link_3", "finger_2_link_3", "finger_middle_link_3"};
  o.limits = {{"finger_*_joint_1", 0.0, 1.2217},
              {"finger_*_joint_2", 0.0, 1.5708},
              {"finger_*_joint_3", -0.6632, 1.0471},
              {"palm_finger_1_joint", -0.16, 0.25},
              {"palm_finger_2_joint", -0.25, 0.16}};
  return o;
}

}  // namespace trigrasp::test
