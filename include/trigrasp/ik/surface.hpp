// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// An object's surface as oriented samples (points with outward unit normals), for keeping the
// palm and the phalanges out of the object where an ellipsoid cannot: a can's rims, a box's
// corners, a mug's handle. The planner builds it from the view's contacts and their mirrors (the
// hidden side, completed by symmetry: pipeline.hpp's ViewSymmetry).
//
// The signed distance of x (metres, > 0 outside) is the Gaussian-weighted mean, over the k
// samples nearest to x that face the same side as the nearest one, of each sample's plane
// distance (x - p_i) . n_i; its gradient is exact for that fixed set of neighbours (tested
// against central differences). A sample facing the other way (normals more than 120 degrees
// apart) is the far side of a wall thinner than the sampling: a cup's wall, a handle. Averaged
// in, its plane, a wall's thickness behind x, would put a point outside such a wall inside it.
// Where the nearest sample changes to one facing another way the kept set changes, and the
// distance may jump; and where the far face's samples lie nearer than the near face's (the two
// faces sampled out of step), the far face decides and a point just outside comes out inside.
// Units: metres; frame: whatever frame the samples are in (the planner's root frame).
#pragma once

#include "../cloud/kdtree.hpp"
#include "../detail/check.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <memory>
#include <utility>
#include <vector>

namespace trigrasp {

class SurfaceModel {
 public:
  static constexpr std::size_t kMaxNeighbours = 32;
  /// cos(120 degrees): a neighbour whose normal is farther than this from the nearest sample's
  /// faces the other way, and is left out.
  static constexpr double kOtherSide = -0.5;

  /// points and normals (outward, unit) pairwise; bandwidth (m): the weights' length scale;
  /// neighbours: how many samples each query averages.
  SurfaceModel(std::vector<Eigen::Vector3d> points, std::vector<Eigen::Vector3d> normals, double bandwidth = 0.01,
               std::size_t neighbours = 6)
      : data_(std::make_shared<Data>()), bandwidth_(bandwidth), neighbours_(neighbours) {
    const char* w = "SurfaceModel";
    if (points.size() != normals.size()) detail::throw_invalid(w, "normals", normals.size(), "must pair with the points one to one");
    if (points.empty()) detail::throw_invalid(w, "points", 0, "must not be empty");
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!points[i].allFinite()) detail::throw_invalid(w, "point", i, "is not finite");
      if (!normals[i].allFinite() || std::abs(normals[i].norm() - 1.0) > 1e-6) detail::throw_invalid(w, "normal", i, "must be a finite unit vector");
    }
    detail::require_positive(w, "bandwidth", bandwidth);
    if (neighbours < 1 || neighbours > kMaxNeighbours)
      detail::throw_invalid(w, "neighbours", neighbours, "must be between 1 and 32");
    data_->points = std::move(points);
    data_->normals = std::move(normals);
    data_->tree = std::make_unique<KdTree<std::vector<Eigen::Vector3d>>>(data_->points);
  }

  std::size_t size() const { return data_->points.size(); }
  double bandwidth() const { return bandwidth_; }  ///< metres

  /// Signed distance (m, > 0 outside) of x and, when `gradient` is given, its gradient. Far
  /// from the samples it extrapolates their planes: a point well beside a face, below its plane,
  /// comes out inside (see bounded_signed_distance).
  double signed_distance(const Eigen::Vector3d& x, Eigen::Vector3d* gradient = nullptr) const {
    return signed_distance_and_nearest(x, gradient).first;
  }

  /// signed_distance for measuring how far a point is from the surface, not for optimising (it
  /// jumps). On a surface sampled at least every `spacing` (m), every surface point has a sample
  /// within `spacing`, so a point farther than d from every sample is at least d - spacing from
  /// the surface. When the planes put the point closer than that, they are extrapolated beyond
  /// the sampled surface's edge, and the point counts as outside at d - spacing: a point the
  /// planes put inside at depth h but farther than h + spacing from every sample lies beyond the
  /// edge rather than inside, and one they put just outside lies at least d - spacing out. On
  /// the soup can's completed views, palm points 9 cm from any sample came out 5 cm deep, and
  /// points 5 cm above its lid 3 mm outside, by the planes alone.
  double bounded_signed_distance(const Eigen::Vector3d& x, double spacing) const {
    const auto [sd, nearest] = signed_distance_and_nearest(x, nullptr);
    return std::abs(sd) < nearest - spacing ? nearest - spacing : sd;
  }

 private:
  // The signed distance (gradient when asked) and the distance to the nearest sample.
  std::pair<double, double> signed_distance_and_nearest(const Eigen::Vector3d& x, Eigen::Vector3d* gradient) const {
    // The hand IK asks this for every clearance point at every evaluation: no allocation.
    std::array<std::size_t, kMaxNeighbours> near{};
    std::array<double, kMaxNeighbours> near_d2{};
    const std::size_t found = data_->tree->knn_into(x, neighbours_, near.data(), near_d2.data());
    const double inv_h2 = 1.0 / (bandwidth_ * bandwidth_);
    // Weights relative to the nearest sample's, so that far queries do not underflow.
    const double d0 = (x - data_->points[near[0]]).squaredNorm();
    const Eigen::Vector3d& facing = data_->normals[near[0]];
    double wsum = 0.0, num = 0.0;
    Eigen::Vector3d dw_sum = Eigen::Vector3d::Zero(), dnum = Eigen::Vector3d::Zero();
    for (std::size_t k = 0; k < found; ++k) {
      const std::size_t i = near[k];
      if (data_->normals[i].dot(facing) < kOtherSide) continue;  // the far side of a thin wall
      const Eigen::Vector3d e = x - data_->points[i];
      const double w = std::exp(-(e.squaredNorm() - d0) * inv_h2);
      const double plane = e.dot(data_->normals[i]);
      wsum += w;
      num += w * plane;
      if (gradient) {
        // d0 depends on x too; its term cancels in num / wsum (a common factor of every weight).
        const Eigen::Vector3d dw = -2.0 * inv_h2 * w * e;
        dw_sum += dw;
        dnum += dw * plane + w * data_->normals[i];
      }
    }
    const double sd = num / wsum;
    if (gradient) *gradient = (dnum - sd * dw_sum) / wsum;
    return {sd, std::sqrt(d0)};
  }

  struct Data {
    std::vector<Eigen::Vector3d> points, normals;
    std::unique_ptr<KdTree<std::vector<Eigen::Vector3d>>> tree;  // refers to `points`: Data never moves
  };
  std::shared_ptr<Data> data_;
  double bandwidth_;
  std::size_t neighbours_;
};

}  // namespace trigrasp
