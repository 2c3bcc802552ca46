// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// One hand IK problem (one assignment of contacts to fingers, one start orientation): the
// objective and constraints of ik/hand_ik.hpp with their analytic gradients, laid out for a
// local solver. Internal.
#pragma once

#include "../contact.hpp"
#include "../detail/check.hpp"
#include "../geometry/ellipsoid.hpp"
#include "../hand/hand_model.hpp"
#include "../kinematics/so3.hpp"
#include "hand_ik_options.hpp"
#include "surface.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

namespace trigrasp {
namespace detail {


/// One IK problem (one assignment, one start orientation R0): objective and constraints with
/// analytic gradients, laid out for NLopt (x = [p, w, q]; gradients row-major, m x n).
template <class H>
struct HandIkProblem {
  static constexpr int N = H::kActuatedJoints;  // Eigen::Dynamic for a runtime hand
  static constexpr int kConstraints = 4;  // three pad distances, the palm

  using Joints = Eigen::Matrix<double, N, 1>;

  const H* hand = nullptr;
  int joints = 0;  ///< the hand's actuated joints (nq)
  int variables() const { return 6 + joints; }
  std::array<Eigen::Vector3d, 3> target{};  ///< per finger: contact + radius * normal
  std::array<Eigen::Vector3d, 3> normal{};  ///< per finger: outward unit normal
  Ellipsoid object;
  Eigen::Vector3d palm_centre = Eigen::Vector3d::Zero();  ///< palm frame
  /// Capsule points kept outside `grown` (the object's ellipsoid grown by their radius), or a
  /// radius from `surface` when it is set.
  struct ClearancePoint {
    std::size_t capsule = 0;
    double along = 0.0;  ///< 0: the capsule's end a, 1: end b, between: on its axis
    Ellipsoid grown;
    double radius = 0.0;  ///< metres: the capsule's
    bool above_table = false;  ///< kept its radius above `table` instead (the support plane)
  };
  std::vector<ClearancePoint> clearance;
  /// When set, the clearance points keep their radius from this surface (signed distance)
  /// instead of staying outside their grown ellipsoids.
  const SurfaceModel* surface = nullptr;
  /// The support plane (unit normal up) for the points marked above_table.
  Eigen::Hyperplane<double, 3> table{Eigen::Vector3d::UnitZ(), 0.0};
  Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity();
  double tolerance = 1e-3;
  int evaluations = 0;

  struct Pose {
    Eigen::Vector3d p, w;
    Joints q;
    Eigen::Matrix3d rotation, jr;
  };
  // Fingertips depend on q only; SLSQP asks for the objective and the constraints at the same x.
  mutable Joints cached_q;
  mutable HandState<N> cached_tips{};
  const HandState<N>& tips_at(const Joints& q) const {
    if (cached_q.size() != q.size() || !(q.array() == cached_q.array()).all()) {
      cached_tips = hand->fingertips(q);
      cached_q = q;
    }
    return cached_tips;
  }

  Pose pose(const double* x) const {
    Pose s;
    s.p = Eigen::Vector3d(x[0], x[1], x[2]);
    s.w = Eigen::Vector3d(x[3], x[4], x[5]);
    s.q = Eigen::Map<const Joints>(x + 6, joints);
    s.rotation = r0 * so3_exp(s.w);
    s.jr = so3_right_jacobian(s.w);
    return s;
  }

  double objective(const double* x, double* grad) {
    ++evaluations;
    const Pose s = pose(x);
    const HandState<N>& tips = tips_at(s.q);
    double f = 0.0;
    const int nv = variables();
    if (grad) std::fill(grad, grad + nv, 0.0);
    for (int i = 0; i < 3; ++i) {
      const auto& tip = tips[static_cast<std::size_t>(i)];
      const Eigen::Vector3d& n = normal[static_cast<std::size_t>(i)];
      f += 1.0 + n.dot(s.rotation * tip.push);
      if (grad) {
        const Eigen::RowVector3d dw = -n.transpose() * s.rotation * skew(tip.push) * s.jr;
        const Eigen::Matrix<double, 1, N> dq = n.transpose() * s.rotation * tip.d_push;
        for (int k = 0; k < 3; ++k) grad[3 + k] += dw[k];
        for (int j = 0; j < joints; ++j) grad[6 + j] += dq[j];
      }
    }
    return f;
  }

  void constraints(double* result, const double* x, double* grad) const {
    const Pose s = pose(x);
    const HandState<N>& tips = tips_at(s.q);
    const int nv = variables();
    if (grad) std::fill(grad, grad + kConstraints * nv, 0.0);
    const double inv_tol2 = 1.0 / (tolerance * tolerance);
    for (int i = 0; i < 3; ++i) {
      const auto& tip = tips[static_cast<std::size_t>(i)];
      const Eigen::Vector3d e = s.p + s.rotation * tip.position - target[static_cast<std::size_t>(i)];
      result[i] = e.squaredNorm() * inv_tol2 - 1.0;
      if (grad) {
        double* g = grad + i * nv;
        const Eigen::RowVector3d de = 2.0 * inv_tol2 * e.transpose();
        for (int k = 0; k < 3; ++k) g[k] = de[k];
        const Eigen::RowVector3d dw = -de * s.rotation * skew(tip.position) * s.jr;
        const Eigen::Matrix<double, 1, N> dq = de * s.rotation * tip.d_position;
        for (int k = 0; k < 3; ++k) g[3 + k] = dw[k];
        for (int j = 0; j < joints; ++j) g[6 + j] = dq[j];
      }
    }
    // Palm centre outside the ellipsoid: 1 - level(c) <= 0.
    const Eigen::Vector3d c = s.p + s.rotation * palm_centre;
    const Eigen::Vector3d ac = object.inverse_shape * (c - object.centre);
    result[3] = 1.0 - (c - object.centre).dot(ac);
    if (grad) {
      double* g = grad + 3 * nv;
      const Eigen::RowVector3d dc = -2.0 * ac.transpose();
      for (int k = 0; k < 3; ++k) g[k] = dc[k];
      const Eigen::RowVector3d dw = -dc * s.rotation * skew(palm_centre) * s.jr;
      for (int k = 0; k < 3; ++k) g[3 + k] = dw[k];
    }
  }

  /// The pads on their targets as 9 equalities, in units of the tolerance (pad - target) / tol.
  void pad_equalities(double* result, const double* x, double* grad) const {
    const Pose s = pose(x);
    const HandState<N>& tips = tips_at(s.q);
    const int nv = variables();
    if (grad) std::fill(grad, grad + 9 * nv, 0.0);
    const double inv_tol = 1.0 / tolerance;
    for (int i = 0; i < 3; ++i) {
      const auto& tip = tips[static_cast<std::size_t>(i)];
      const Eigen::Vector3d e = (s.p + s.rotation * tip.position - target[static_cast<std::size_t>(i)]) * inv_tol;
      for (int k = 0; k < 3; ++k) result[3 * i + k] = e[k];
      if (grad) {
        const Eigen::Matrix3d dw = -inv_tol * s.rotation * skew(tip.position) * s.jr;
        const Eigen::Matrix<double, 3, N> dq = inv_tol * s.rotation * tip.d_position;
        for (int k = 0; k < 3; ++k) {
          double* g = grad + (3 * i + k) * nv;
          g[k] = inv_tol;
          for (int c = 0; c < 3; ++c) g[3 + c] = dw(k, c);
          for (int j = 0; j < joints; ++j) g[6 + j] = dq(k, j);
        }
      }
    }
  }
  /// The palm centre outside the ellipsoid: 1 - level(c) <= 0.
  void palm_outside(double* result, const double* x, double* grad) const {
    double all[kConstraints];
    thread_local std::vector<double> all_grad;
    all_grad.resize(static_cast<std::size_t>(kConstraints * variables()));
    constraints(all, x, grad ? all_grad.data() : nullptr);
    result[0] = all[3];
    if (grad) std::copy(all_grad.begin() + 3 * variables(), all_grad.begin() + 4 * variables(), grad);
  }
  /// Each clearance point outside its grown ellipsoid: 1 - level(p) <= 0; with a surface,
  /// radius - signed_distance(p) <= 0 (metres); marked above_table, radius - its height over
  /// the table <= 0 (metres). The joint derivatives of the capsule points are
  /// the hand's capsule_jacobians when it has them (HasCapsuleJacobians), otherwise central
  /// differences of capsules(q); those in the palm pose are analytic.
  void phalanges_outside(double* result, const double* x, double* grad) const {
    const Pose s = pose(x);
    const std::vector<Capsule> caps = hand->capsules(s.q);
    auto point = [](const std::vector<Capsule>& c, const ClearancePoint& k) {
      return Eigen::Vector3d(c[k.capsule].a + k.along * (c[k.capsule].b - c[k.capsule].a));
    };
    const int nv = variables();
    const std::size_t m = clearance.size();
    std::vector<std::vector<Capsule>> plus, minus;
    constexpr double h = 1e-6;
    constexpr bool analytic = HasCapsuleJacobians<H>;
    std::vector<CapsuleJacobian<H::kActuatedJoints>> jacobians;
    if (grad) {
      std::fill(grad, grad + m * static_cast<std::size_t>(nv), 0.0);
      if constexpr (analytic) {
        jacobians = hand->capsule_jacobians(s.q);
      } else {
        for (int j = 0; j < joints; ++j) {
          Joints qp = s.q, qm = s.q;
          qp[j] += h;
          qm[j] -= h;
          plus.push_back(hand->capsules(qp));
          minus.push_back(hand->capsules(qm));
        }
      }
    }
    for (std::size_t k = 0; k < m; ++k) {
      const Ellipsoid& e = clearance[k].grown;
      const Eigen::Vector3d o = point(caps, clearance[k]);
      const Eigen::Vector3d c = s.p + s.rotation * o;
      Eigen::RowVector3d dc;  // d result / d c
      if (clearance[k].above_table) {
        result[k] = clearance[k].radius - table.signedDistance(c);
        dc = -table.normal().transpose();
      } else if (surface) {
        Eigen::Vector3d g;
        result[k] = clearance[k].radius - surface->signed_distance(c, &g);
        dc = -g.transpose();
      } else {
        const Eigen::Vector3d ac = e.inverse_shape * (c - e.centre);
        result[k] = 1.0 - (c - e.centre).dot(ac);
        dc = -2.0 * ac.transpose();
      }
      if (grad) {
        double* g = grad + k * static_cast<std::size_t>(nv);
        for (int a = 0; a < 3; ++a) g[a] = dc[a];
        const Eigen::RowVector3d dw = -dc * s.rotation * skew(o) * s.jr;
        for (int a = 0; a < 3; ++a) g[3 + a] = dw[a];
        if constexpr (analytic) {
          const auto& jc = jacobians[clearance[k].capsule];
          const Eigen::RowVectorXd dq = dc * s.rotation * (jc.a + clearance[k].along * (jc.b - jc.a));
          for (int j = 0; j < joints; ++j) g[6 + j] = dq[j];
        } else {
          for (int j = 0; j < joints; ++j) {
            const Eigen::Vector3d d = (point(plus[static_cast<std::size_t>(j)], clearance[k]) - point(minus[static_cast<std::size_t>(j)], clearance[k])) / (2.0 * h);
            g[6 + j] = dc * (s.rotation * d);
          }
        }
      }
    }
  }
  /// For a solver that takes every constraint in one vector (IpoptSolver): the equalities
  /// first (the 9 pads, when `pads_as_equalities`), then the inequalities, each <= 0 (the palm,
  /// or the 3 pad distances and the palm; then the clearance points). Gradients row-major.
  int equality_count(bool pads_as_equalities) const { return pads_as_equalities ? 9 : 0; }
  int inequality_count(bool pads_as_equalities) const {
    return (pads_as_equalities ? 1 : kConstraints) + static_cast<int>(clearance.size());
  }
  void all_constraints(double* result, const double* x, double* grad, bool pads_as_equalities) const {
    const auto nv = static_cast<std::size_t>(variables());
    std::size_t row = 0;
    if (pads_as_equalities) {
      pad_equalities(result, x, grad);
      palm_outside(result + 9, x, grad ? grad + 9 * nv : nullptr);
      row = 10;
    } else {
      constraints(result, x, grad);
      row = kConstraints;
    }
    if (!clearance.empty()) phalanges_outside(result + row, x, grad ? grad + row * nv : nullptr);
  }

  static void nlopt_phalanges_outside(unsigned, double* result, unsigned, const double* x, double* grad, void* self) {
    static_cast<const HandIkProblem*>(self)->phalanges_outside(result, x, grad);
  }
  static void nlopt_pad_equalities(unsigned, double* result, unsigned, const double* x, double* grad, void* self) {
    static_cast<const HandIkProblem*>(self)->pad_equalities(result, x, grad);
  }
  static double nlopt_palm_outside(unsigned, const double* x, double* grad, void* self) {
    double r = 0.0;
    static_cast<const HandIkProblem*>(self)->palm_outside(&r, x, grad);
    return r;
  }

  static double nlopt_objective(unsigned, const double* x, double* grad, void* self) {
    return static_cast<HandIkProblem*>(self)->objective(x, grad);
  }
  static void nlopt_constraints(unsigned, double* result, unsigned, const double* x, double* grad, void* self) {
    static_cast<const HandIkProblem*>(self)->constraints(result, x, grad);
  }
};


/// The palm's centre in the palm frame: the middle of the hand's first ("palm") capsule.
template <class H>
Eigen::Vector3d palm_centre_of(const H& hand) {
  const auto q = (0.5 * (hand.lower_limits() + hand.upper_limits())).eval();
  for (const auto& c : hand.capsules(q)) {
    if (std::string_view(c.part) == "palm") return 0.5 * (c.a + c.b);
  }
  return Eigen::Vector3d::Zero();
}
/// The palm capsule's radius (0 when the hand has none).
template <class H>
double palm_radius_of(const H& hand) {
  const auto q = (0.5 * (hand.lower_limits() + hand.upper_limits())).eval();
  for (const auto& c : hand.capsules(q)) {
    if (std::string_view(c.part) == "palm") return c.radius;
  }
  return 0.0;
}
/// The ellipsoid with every semi-axis longer by `margin` metres: the palm centre outside it keeps
/// a palm of that radius outside the original.
inline Ellipsoid inflated(const Ellipsoid& e, double margin) {
  if (margin <= 0.0) return e;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(e.inverse_shape);
  Eigen::Vector3d l = es.eigenvalues();
  for (int k = 0; k < 3; ++k) {
    const double axis = 1.0 / std::sqrt(std::max(l[k], 1e-300)) + margin;
    l[k] = 1.0 / (axis * axis);
  }
  Ellipsoid out;
  out.centre = e.centre;
  out.inverse_shape = es.eigenvectors() * l.asDiagonal() * es.eigenvectors().transpose();
  return out;
}

inline void check_contact_input(const Triplet& contacts) {
  for (int i = 0; i < 3; ++i) {
    const auto& c = contacts[static_cast<std::size_t>(i)];
    if (!c.position.allFinite()) throw_invalid("HandIk::solve", "contact position", i, "is not finite");
    if (!c.normal.allFinite() || std::abs(c.normal.norm() - 1.0) > 1e-6)
      throw_invalid("HandIk::solve", "contact normal", i, "must be a finite unit vector (outward)");
  }
}

}  // namespace detail

}  // namespace trigrasp
