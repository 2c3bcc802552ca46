// Must not compile: the build of this file is a ctest whose output must carry the message.
#include <trigrasp/ik/hand_ik.hpp>

struct MyGripper {
  static constexpr int kActuatedJoints = 2;
};

int main() {
  trigrasp::HandIk<MyGripper> ik;
  return 0;
}
