// Uses the installed headers: normals and sampling on a tiny synthetic plane.
#include <trigrasp/trigrasp.hpp>

#include <cstdio>
#include <vector>

int main() {
  std::vector<Eigen::Vector3f> plane;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) plane.emplace_back(0.001F * i, 0.001F * j, 0.5F);
  }
  const auto normals = trigrasp::estimate_normals(plane, {});
  const auto sample = trigrasp::voxel_sample(plane, 0.01);
  std::printf("trigrasp %s: %zu valid normals, %zu voxels\n", trigrasp::kVersion, normals.valid_count, sample.size());
  // The plane z = 0.5 seen from the origin: every normal is -z.
  return normals.valid_count == plane.size() && normals.normal[0].z() < -0.999 && sample.size() == 16 ? 0 : 1;
}
