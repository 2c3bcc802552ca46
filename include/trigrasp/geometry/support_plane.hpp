// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The table under an object, found in a scene cloud: the plane with the most points within a
// band (RANSAC over point triples, then a least-squares fit to its inliers), its normal turned
// toward the sensor, which sees the table's top. Deterministic for a seed. Units are the
// caller's (metres for the planner), frame the points' own.
#pragma once

#include "../random.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <vector>

namespace trigrasp {

struct SupportPlaneFitOptions {
  double band = 0.005;          ///< metres: a point this close to a plane is on it
  int iterations = 500;         ///< point triples tried
  double min_fraction = 0.1;    ///< of the points, on the plane for it to count as the table
  std::uint64_t seed = 1;
};

struct SupportPlaneFit {
  Eigen::Hyperplane<double, 3> plane;  ///< unit normal toward the viewpoint
  std::size_t inliers = 0;             ///< points within `band` of it
};

/// The largest plane of `points`, oriented toward `viewpoint` (same frame); empty when no plane
/// holds min_fraction of the points (or fewer than 3 finite points are given).
inline std::optional<SupportPlaneFit> fit_support_plane(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& viewpoint,
                                                        const SupportPlaneFitOptions& options = {}) {
  if (!(options.band > 0.0) || options.iterations < 1 || !(options.min_fraction >= 0.0 && options.min_fraction <= 1.0))
    throw std::invalid_argument("trigrasp::fit_support_plane: band must be positive, iterations at least 1, min_fraction in [0, 1]");
  std::vector<Eigen::Vector3d> finite;
  finite.reserve(points.size());
  for (const auto& p : points)
    if (p.allFinite()) finite.push_back(p);
  if (finite.size() < 3) return std::nullopt;
  auto count = [&](const Eigen::Hyperplane<double, 3>& h) {
    std::size_t n = 0;
    for (const auto& p : finite) n += std::abs(h.signedDistance(p)) <= options.band;
    return n;
  };
  Rng rng(options.seed);
  std::optional<Eigen::Hyperplane<double, 3>> best;
  std::size_t best_count = 0;
  for (int it = 0; it < options.iterations; ++it) {
    const Eigen::Vector3d& a = finite[rng.below(finite.size())];
    const Eigen::Vector3d& b = finite[rng.below(finite.size())];
    const Eigen::Vector3d& c = finite[rng.below(finite.size())];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (!(n.norm() > 1e-12)) continue;  // a repeated or collinear triple
    const Eigen::Hyperplane<double, 3> h(n.normalized(), a);
    if (const std::size_t k = count(h); k > best_count) {
      best_count = k;
      best = h;
    }
  }
  if (!best) return std::nullopt;
  // Least squares over the inliers: the normal is the direction of least spread.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  std::vector<const Eigen::Vector3d*> on;
  for (const auto& p : finite)
    if (std::abs(best->signedDistance(p)) <= options.band) on.push_back(&p);
  for (const auto* p : on) mean += *p;
  mean /= static_cast<double>(on.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto* p : on) scatter += (*p - mean) * (*p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d normal = eig.eigenvectors().col(0).normalized();
  if (normal.dot(viewpoint - mean) < 0.0) normal = -normal;
  SupportPlaneFit fit{Eigen::Hyperplane<double, 3>(normal, mean), 0};
  fit.inliers = count(fit.plane);
  if (static_cast<double>(fit.inliers) < options.min_fraction * static_cast<double>(finite.size())) return std::nullopt;
  return fit;
}

}  // namespace trigrasp
