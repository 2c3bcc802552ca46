// Must not compile: the build of this file is a ctest whose output must carry the message.
#include <trigrasp/core.hpp>

struct MyPoint {
  double position[3];
};

int main() {
  std::vector<MyPoint> cloud(10);
  return static_cast<int>(trigrasp::voxel_sample(cloud, 0.01).size());
}
