// A one-file consumer that calls plan(): what benchmarks/compile_time.sh compiles.
#include <trigrasp/pipeline.hpp>
#include <cstdio>
#include <vector>
int main() {
  std::vector<Eigen::Vector3d> cloud;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) {
      const double a = 0.1 * i, b = 0.08 * j;
      cloud.emplace_back(0.3 + 0.03 * std::cos(a), 0.03 * std::sin(a), 0.1 * b / 3.2);
    }
  trigrasp::PlanOptions options;
  options.viewpoint = Eigen::Vector3d(0, 0, 0.3);
  const auto result = trigrasp::plan(cloud, options);
  std::printf("%s %s\n", result.found() ? "found" : "none", result.reason.c_str());
}
