// Must not compile: the build of this file is a ctest whose output must carry the message.
#include <trigrasp/pipeline.hpp>

struct MySearcher {
  int run() const { return 0; }  // not a triplet search
};

int main() {
  const auto planner = trigrasp::make_planner(trigrasp::icub_manipulators(), trigrasp::PlannerPolicies<MySearcher>{});
  return 0;
}
