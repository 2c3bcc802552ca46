// libFuzzer target for the planner: the bytes are read as options (the first 32) and a float
// cloud (the rest, x y z triples, NaN and Inf included). Must give a PlanResult or
// std::invalid_argument before any work; never a crash, a hang or undefined behaviour.
#include <trigrasp/pipeline.hpp>

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 32) return 0;
  float head[8];
  std::memcpy(head, data, sizeof head);
  trigrasp::PlanOptions o;
  o.mu = head[0];
  o.front_end.voxel_leaf = head[1];
  o.front_end.normal_radius = head[2];
  o.viewpoint = Eigen::Vector3d(head[3], head[4], head[5]);
  o.time_budget = 0.02;  // keeps each input short; the budget must hold
  o.seed = static_cast<std::uint64_t>(data[24]);
  o.search.triplets_per_shape = 1 + data[25] % 3;
  o.threads = 1;
  std::vector<Eigen::Vector3f> cloud((size - 32) / 12);
  if (!cloud.empty()) std::memcpy(static_cast<void*>(cloud.data()), data + 32, cloud.size() * 12);
  try {
    (void)trigrasp::plan(cloud, o);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
