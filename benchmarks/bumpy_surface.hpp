// The benchmarks' single-view cloud: a bumpy surface seen from above (viewpoint 0.6 m over
// it), a jittered grid with 1.2 mm spacing (the density of the shared iCub views), 2 cm bumps
// of 10 cm wavelength and 1 mm depth noise. Made once per size; the same points for every
// benchmark that compares methods.
#pragma once

#include <trigrasp/random.hpp>

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <map>
#include <vector>

namespace trigrasp::bench {

inline const std::vector<Eigen::Vector3f>& bumpy_surface(std::size_t n) {
  static std::map<std::size_t, std::vector<Eigen::Vector3f>> cache;
  auto& cloud = cache[n];
  if (!cloud.empty()) return cloud;
  const double spacing = 0.0012;
  const auto side = static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  Rng rng(n);
  cloud.reserve(n);
  for (std::size_t i = 0; i < side && cloud.size() < n; ++i) {
    for (std::size_t j = 0; j < side && cloud.size() < n; ++j) {
      const double x = (static_cast<double>(i) + rng.uniform(-0.3, 0.3)) * spacing;
      const double y = (static_cast<double>(j) + rng.uniform(-0.3, 0.3)) * spacing;
      const double z = 0.02 * std::sin(x * 62.8) * std::cos(y * 62.8) + rng.normal(0.0, 0.001);
      cloud.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  }
  return cloud;
}

/// The viewpoint the benchmarks orient normals toward, metres, in the surface's frame.
inline Eigen::Vector3d bumpy_surface_viewpoint() { return {0.5, 0.5, 0.6}; }

}  // namespace trigrasp::bench
