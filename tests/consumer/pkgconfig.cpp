// Built with the installed pkg-config file alone (no CMake): the core's normals and sampling,
// and the exact force-closure test, on synthetic input with known answers.
#include <trigrasp/core.hpp>

#include <cmath>
#include <cstdio>
#include <vector>

int main() {
  std::vector<Eigen::Vector3f> plane;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) plane.emplace_back(0.001F * i, 0.001F * j, 0.5F);
  }
  const auto normals = trigrasp::estimate_normals(plane, {});
  const auto sample = trigrasp::voxel_sample(plane, 0.01);
  trigrasp::Triplet t;
  for (int i = 0; i < 3; ++i) {
    const double a = 2.0943951023931953 * i;
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
    t[static_cast<std::size_t>(i)] = {0.04 * n, n};
  }
  const bool fc = trigrasp::is_force_closure(t, 0.5);
  std::printf("pkg-config consumer: %zu valid normals, %zu voxels, force closure %d\n", normals.valid_count, sample.size(), fc ? 1 : 0);
  // A 4 cm plane in 1 cm voxels: 4 x 4 cells; three fingers 120 degrees apart: force closure.
  return normals.valid_count == plane.size() && sample.size() == 16 && fc ? 0 : 1;
}
