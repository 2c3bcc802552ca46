// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// An ellipsoid {x : (x - c)^T A (x - c) <= 1}: the object as the hand IK and the ranking keep
// the palm out of it. Metres.
#pragma once

#include "../detail/check.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace trigrasp {

/// {x : (x - centre)^T inverse_shape (x - centre) <= 1}, metres, in the contacts' frame.
struct Ellipsoid {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inverse_shape = Eigen::Matrix3d::Identity();

  /// From a centre and a covariance (m^2): semi-axes `scale` standard deviations along the
  /// principal axes (sqrt(3) fits a uniform distribution on a box or ellipsoid). Throws on a
  /// singular, non-symmetric or non-finite covariance.
  static Ellipsoid from_covariance(const Eigen::Vector3d& centre, const Eigen::Matrix3d& covariance, double scale = std::sqrt(3.0)) {
    if (!centre.allFinite()) detail::throw_invalid("Ellipsoid::from_covariance", "centre", "non-finite", "must be finite");
    if (!covariance.allFinite() || (covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + covariance.cwiseAbs().maxCoeff()))
      detail::throw_invalid("Ellipsoid::from_covariance", "covariance", "non-finite or not symmetric", "must be a finite symmetric matrix");
    detail::require_positive("Ellipsoid::from_covariance", "scale", scale);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(covariance);
    const Eigen::Vector3d l = es.eigenvalues();
    if (!(l.minCoeff() > 1e-10 * std::max(1e-12, l.maxCoeff())) || !(l.minCoeff() > 1e-14)) {
      detail::throw_invalid("Ellipsoid::from_covariance", "covariance", l.minCoeff(),
                            "is singular (the points are collinear or coplanar): give an ellipsoid with volume");
    }
    Ellipsoid e;
    e.centre = centre;
    e.inverse_shape = es.eigenvectors() * (l * scale * scale).cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
    return e;
  }
  /// A sphere of `radius` metres.
  static Ellipsoid sphere(const Eigen::Vector3d& centre, double radius) {
    detail::require_positive("Ellipsoid::sphere", "radius", radius);
    Ellipsoid e;
    e.centre = centre;
    e.inverse_shape = Eigen::Matrix3d::Identity() / (radius * radius);
    return e;
  }
  /// (x - c)^T A (x - c): below 1 inside.
  double level(const Eigen::Vector3d& x) const { return (x - centre).dot(inverse_shape * (x - centre)); }
};

}  // namespace trigrasp
