// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Primitive contact wrenches of a triplet with linearised friction cones: the classical
// (GraspIt!-style) description of the grasp wrench space, used for the Ferrari-Canny quality
// (quality.hpp) and as the independent oracle of the exact force-closure test.
//
// Each cone is replaced by the inscribed pyramid with `edges` edges: unit forces
//   f_j = cos(a) (-n) + sin(a) (cos(2 pi j / edges) t1 + sin(2 pi j / edges) t2),  a = atan(mu),
// with (t1, t2) a fixed tangent basis of n. Doubling `edges` keeps every edge, so pyramids nest
// and grow toward the cone. A wrench is (f, (p - reference) x f / torque_length): the torque
// is made dimensionless by a length, by default the largest distance from the reference point
// (by default the contacts' centroid) to a contact.
#pragma once

#include "contact.hpp"
#include "detail/simplex.hpp"
#include "force_closure.hpp"

#include <Eigen/Core>
#include <Eigen/LU>

#include <cmath>
#include <numbers>
#include <optional>

namespace trigrasp {

struct WrenchSpaceOptions {
  int edges = 8;  ///< edges of each linearised cone, >= 3
  /// Torque reference point, metres, cloud frame (the object's centre when known); default:
  /// the contacts' centroid.
  std::optional<Eigen::Vector3d> reference;
  /// Length dividing torques, metres (> 0); default: the largest reference-to-contact distance.
  std::optional<double> torque_length;
};

/// A fixed unit tangent basis (t1, t2) of the unit normal n, right-handed with n.
inline void tangent_basis(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  t1 = n.unitOrthogonal();
  t2 = n.cross(t1);
}

/// The 6 x (3 * edges) primitive wrenches of the triplet's linearised cones, column 3-block by
/// contact. Assumes valid input (finite, unit normals, mu > 0, edges >= 3).
inline Eigen::Matrix<double, 6, Eigen::Dynamic> primitive_wrenches(const Triplet& t, double mu,
                                                                   const WrenchSpaceOptions& o = {}) {
  const Eigen::Vector3d ref =
      o.reference.value_or((t[0].position + t[1].position + t[2].position) / 3.0);
  double length = 0.0;
  for (const auto& c : t) length = std::max(length, (c.position - ref).norm());
  length = o.torque_length.value_or(length > 0.0 ? length : 1.0);
  const double a = std::atan(mu);
  Eigen::Matrix<double, 6, Eigen::Dynamic> w(6, 3 * o.edges);
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d t1, t2;
    tangent_basis(t[i].normal, t1, t2);
    const Eigen::Vector3d r = t[i].position - ref;
    for (int j = 0; j < o.edges; ++j) {
      const double phase = 2.0 * std::numbers::pi * j / o.edges;
      const Eigen::Vector3d f =
          std::cos(a) * (-t[i].normal) + std::sin(a) * (std::cos(phase) * t1 + std::sin(phase) * t2);
      w.col(i * o.edges + j) << f, r.cross(f) / length;
    }
  }
  return w;
}

namespace detail {
/// True when the wrenches' affine hull is all of R^6, so the hull can have an interior. With
/// three equal normals, say, every wrench has the same normal force: the hull is flat although
/// the wrenches span R^6 linearly.
inline bool hull_is_full_dimensional(const Eigen::Matrix<double, 6, Eigen::Dynamic>& w) {
  const Eigen::Matrix<double, 6, 1> mean = w.rowwise().mean();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(w.colwise() - mean);
  lu.setThreshold(1e-10);
  return lu.rank() == 6;
}
}  // namespace detail

/// Force closure decided in wrench space with linearised cones, by linear programming: the
/// origin is strictly inside the convex hull of the primitive wrenches iff their affine hull is
/// 6-D and some convex combination with every weight >= t > 0 sums to zero. The LP maximises t.
/// This is the independent (and far slower) counterpart of is_force_closure; inscribed pyramids
/// make it conservative: true here implies true for the exact cones.
inline bool wrench_space_force_closure(const Triplet& t, double mu, int edges = 8) {
  if (!detail::triplet_input_ok(t, mu) || edges < 3) return false;
  WrenchSpaceOptions o;
  o.edges = edges;
  const Eigen::Matrix<double, 6, Eigen::Dynamic> w = primitive_wrenches(t, mu, o);
  if (!w.allFinite()) return false;
  if (!detail::hull_is_full_dimensional(w)) return false;  // flat hull: no interior
  // Weights l_k = m_k + t with m_k, t >= 0:  W m + t (W 1) = 0,  1^T m + n t = 1;  maximise t.
  const Eigen::Index n = w.cols();
  Eigen::MatrixXd a(7, n + 1);
  a.topLeftCorner(6, n) = w;
  a.topRightCorner(6, 1) = w.rowwise().sum();
  a.bottomLeftCorner(1, n).setOnes();
  a(6, n) = static_cast<double>(n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(7);
  b[6] = 1.0;
  // Scale the normalisation row to the others' size, for the pivots' sake.
  a.row(6) /= static_cast<double>(n);
  b[6] /= static_cast<double>(n);
  // Rows with b = 0 may be negated freely; the LP needs b >= 0, which holds already.
  Eigen::VectorXd c = Eigen::VectorXd::Zero(n + 1);
  c[n] = 1.0;
  const auto r = detail::DenseSimplex::maximise(a, b, c);
  if (r.status != detail::LpStatus::Optimal) return false;
  // t is at most 1/n; an origin on a facet (parallel box faces) gives t = 0 up to round-off.
  // Check the weights really balance, so that a numerical slip cannot pass for closure.
  const Eigen::VectorXd lambda = r.x.head(n).array() + r.x[n];
  return r.value > 1e-9 && (w * lambda).norm() < 1e-9;
}

}  // namespace trigrasp
