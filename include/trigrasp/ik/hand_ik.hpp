// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Hand inverse kinematics (paper sec. IV): given three contacts (positions and outward unit
// normals, in any frame: the object frame, usually the robot's root frame) and the object's
// ellipsoid in the same frame, find the palm pose and the actuated finger joints so that
//   - each fingertip pad centre lies within `position_tolerance` of its target, the contact moved
//     out by the fingertip radius along the normal (the pad touches the surface; its centre does
//     not sink into it),
//   - the palm centre lies outside the ellipsoid grown by the palm capsule's radius (so the
//     palm surface stays outside the ellipsoid),
//   - the joints respect their limits,
// minimising sum_i (1 + z_i . n_i) in [0, 6]: each pad pushes along -n_i (0 is ideal).
// Solved with NLopt's SLSQP (the LocalSolver policy; ik/ipopt_solver.hpp offers IPOPT) from
// analytic gradients (checked against finite differences in the tests), for every assignment of
// contacts to fingers and several starts (the first ones chosen from a table of sampled hand
// configurations whose pads fit the targets); the best success wins
// by a fixed order (lowest cost, then assignment and start order), so the answer does not depend
// on timing. The palm pose is x = [p, w, q]: position p, orientation R = R0 Exp(w) about a start
// orientation R0 (fitted to the contacts), actuated joints q.
// Link trigrasp::ik (NLopt).
#pragma once

#include "../contact.hpp"
#include "../detail/check.hpp"
#include "../detail/sort.hpp"
#include "../hand/hand_model.hpp"
#include "../random.hpp"
#include "surface.hpp"

#include <nlopt.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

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

struct HandIkOptions {
  double position_tolerance = 1e-3;  ///< metres: pad centre to target
  int starts = 3;                    ///< passes over the assignments (>= 1): the first from sampled starts (see start_samples), later ones from random joints, only while nothing succeeded
  bool all_assignments = true;       ///< try the 6 assignments (false: contact i on finger i only)
  /// Seconds for the whole triplet (> 0): an outer bound only. The counted limits (starts,
  /// max_evaluations, screening) end a solve long before it, so that the answer does not depend
  /// on the machine's load; a solve it does cut says so (HandIkSolution::deadline_hit).
  double time_budget = 1.0;
  int max_evaluations = 400;         ///< per start (SLSQP iterations evaluate once each)
  double xtol_rel = 1e-7;
  double ftol_abs = 1e-9;
  double palm_reach = 0.3;           ///< metres: the palm position is searched within this of the contacts' centroid
  std::uint64_t seed = 1;            ///< starts after the first are drawn from this
  int screening_evaluations = 10;    ///< per start before choosing which to finish (0: finish all)
  int screened_keep = 2;             ///< starts finished per pass after screening
  int screening_starts = 2;          ///< starts screened per assignment and pass
  /// Joint configurations sampled once, at construction, from which the first pass's starts are
  /// chosen: for each assignment, the `screening_starts` samples whose pads, moved rigidly onto
  /// the targets, land closest and push most against the normals (0: the first pass starts from
  /// mid-range joints). On the YCB views (trigrasp_bench_hand_ik) this raised the mean angle from
  /// 2.48 to 2.63 rad with fewer evaluations than the mid-range start.
  int start_samples = 1024;
  int min_passes = 1;                ///< passes made even after a success (more: a better optimum, slower)
  bool pads_as_equalities = true;    ///< pads exactly on the targets (9 equalities) rather than within the tolerance (3 inequalities)
  /// Metres (>= 0): each pad centre is aimed at its contact plus (fingertip_radius() + pad_standoff)
  /// along the contact's normal, so the pad stops this short of the sensed surface. A margin for
  /// the sensor's noise and for hands whose last phalanx capsule is wider than the pad: the iCub's
  /// is 0.5 mm wider, so a pad exactly on the surface already puts that capsule 0.5 mm into it.
  double pad_standoff = 0.0;
  /// Keep the ends and midpoints of the phalanges' and the palm's capsules outside the object
  /// by their radii (not the capsules that end at a pad, which touch by design): outside the
  /// ellipsoid grown by the radius, or, when solve_all is given a SurfaceModel, at least a
  /// radius from that surface. Gradients in the finger joints by central differences of the
  /// capsules. Off by default: the IK then fails on many triplets (the planner solves those
  /// again without it) and takes longer (trigrasp_bench_pipeline --clearance).
  bool phalanx_clearance = false;

  void validate() const {
    const char* w = "HandIkOptions";
    detail::require_positive(w, "position_tolerance", position_tolerance);
    if (starts < 1) detail::throw_invalid(w, "starts", starts, "must be at least 1");
    detail::require_duration(w, "time_budget", time_budget);
    if (max_evaluations < 1) detail::throw_invalid(w, "max_evaluations", max_evaluations, "must be at least 1");
    detail::require_positive(w, "xtol_rel", xtol_rel);
    detail::require_non_negative(w, "ftol_abs", ftol_abs);
    detail::require_positive(w, "palm_reach", palm_reach);
    if (screening_evaluations < 0) detail::throw_invalid(w, "screening_evaluations", screening_evaluations, "must not be negative");
    if (screened_keep < 1) detail::throw_invalid(w, "screened_keep", screened_keep, "must be at least 1");
    if (screening_starts < 1) detail::throw_invalid(w, "screening_starts", screening_starts, "must be at least 1");
    if (min_passes < 1) detail::throw_invalid(w, "min_passes", min_passes, "must be at least 1");
    if (start_samples < 0) detail::throw_invalid(w, "start_samples", start_samples, "must not be negative");
    detail::require_non_negative(w, "pad_standoff", pad_standoff);
  }
};

enum class HandIkStatus : std::uint8_t { Success, OutsideHandSpan, PositionNotReached, NotPushing, PalmInsideObject, Deadline };

inline const char* to_string(HandIkStatus s) {
  switch (s) {
    case HandIkStatus::Success: return "success";
    case HandIkStatus::OutsideHandSpan: return "the contacts are farther apart (or closer) than the hand's fingertips can be";
    case HandIkStatus::PositionNotReached: return "a fingertip cannot reach its contact";
    case HandIkStatus::NotPushing: return "a fingertip cannot push against its contact's normal";
    case HandIkStatus::PalmInsideObject: return "the palm cannot stay outside the object";
    case HandIkStatus::Deadline: return "the time budget ran out before any start finished";
  }
  return "unknown";
}

template <int N>
struct HandIkSolution {
  HandIkStatus status = HandIkStatus::Deadline;
  std::string reason;                        ///< empty on success
  Eigen::Isometry3d palm = Eigen::Isometry3d::Identity();  ///< palm frame in the contacts' frame
  Eigen::Matrix<double, N, 1> joints = detail::zero_or_empty<N, 1>();  ///< actuated, radians
  Eigen::VectorXd kinematic_joints;          ///< after coupling, radians
  std::array<int, 3> contact_of_finger{0, 1, 2};  ///< finger f touches contact contact_of_finger[f]
  std::array<Eigen::Vector3d, 3> pad_positions{};  ///< per finger, contacts' frame
  std::array<double, 3> position_error{};    ///< per finger, metres, pad centre to target
  std::array<double, 3> force_normal_angle{};  ///< per finger, radians between z_i and n_i (pi is ideal)
  double cost = std::numeric_limits<double>::infinity();  ///< sum_i (1 + z_i . n_i)
  double palm_level = 0.0;                   ///< the palm centre's ellipsoid level (> 1 outside)
  int solver_status = 0;                     ///< the local solver's status at the winning start (SlsqpSolver: an nlopt_result)
  int evaluations = 0;                       ///< objective evaluations over all starts
  int starts_run = 0;
  double seconds = 0.0;
  /// The time budget ended the solve (a start skipped or cut short): the answer may then depend
  /// on the machine's speed and load.
  bool deadline_hit = false;

  bool success() const { return status == HandIkStatus::Success; }
};

namespace detail {

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}
inline Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double t = w.norm();
  if (t < 1e-12) return Eigen::Matrix3d::Identity() + skew(w);
  return Eigen::AngleAxisd(t, w / t).toRotationMatrix();
}
/// Right Jacobian of SO(3): Exp(w + dw) = Exp(w) Exp(Jr(w) dw) to first order.
inline Eigen::Matrix3d so3_right_jacobian(const Eigen::Vector3d& w) {
  const double t2 = w.squaredNorm();
  const Eigen::Matrix3d k = skew(w);
  if (t2 < 1e-10) return Eigen::Matrix3d::Identity() - 0.5 * k + k * k / 6.0;
  const double t = std::sqrt(t2);
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(t)) / t2 * k + (t - std::sin(t)) / (t2 * t) * k * k;
}

/// Rigid fit (Kabsch): R, p minimising sum |R a_i + p - b_i|^2.
inline Eigen::Isometry3d rigid_fit(const std::array<Eigen::Vector3d, 3>& a, const std::array<Eigen::Vector3d, 3>& b) {
  const Eigen::Vector3d ca = (a[0] + a[1] + a[2]) / 3.0, cb = (b[0] + b[1] + b[2]) / 3.0;
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) h += (a[static_cast<std::size_t>(i)] - ca) * (b[static_cast<std::size_t>(i)] - cb).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = svd.matrixV() * d * svd.matrixU().transpose();
  t.translation() = cb - t.linear() * ca;
  return t;
}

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
  };
  std::vector<ClearancePoint> clearance;
  /// When set, the clearance points keep their radius from this surface (signed distance)
  /// instead of staying outside their grown ellipsoids.
  const SurfaceModel* surface = nullptr;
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
  /// radius - signed_distance(p) <= 0 (metres). The joint derivatives of the capsule points are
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
      if (surface) {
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

/// Owns an nlopt_opt.
class NloptHandle {
 public:
  NloptHandle(nlopt_algorithm a, unsigned n) : opt_(nlopt_create(a, n)) {
    if (!opt_) throw std::runtime_error("trigrasp: nlopt_create failed");
  }
  ~NloptHandle() { nlopt_destroy(opt_); }
  NloptHandle(const NloptHandle&) = delete;
  NloptHandle& operator=(const NloptHandle&) = delete;
  nlopt_opt get() const { return opt_; }

 private:
  nlopt_opt opt_;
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

/// What HandIk asks of a local solver for one start: stop after `max_evaluations` objective
/// evaluations (screening gives a few, finishing many) or `seconds`, or on the tolerances.
struct LocalSolveLimits {
  int max_evaluations = 400;
  double seconds = 0.05;
  double xtol_rel = 1e-7;
  double ftol_abs = 1e-9;
  bool pads_as_equalities = true;  ///< the 9 pad equalities, or the 3 distance inequalities
};
/// How a local solve ended: the solver's own status code, and whether it stopped at a limit
/// (a start that converged or failed is final; one cut short by screening may be finished).
struct LocalSolveOutcome {
  int status = 0;
  bool hit_limit = false;
  bool out_of_time = false;  ///< of which the time limit (LocalSolveLimits::seconds)
};

/// The default local solver: NLopt's SLSQP (gradient-based sequential quadratic programming),
/// the pads as 9 equalities (or 3 distance inequalities), the palm and the clearance points as
/// inequalities. A LocalSolver is any type with this call operator (see ik/ipopt_solver.hpp).
struct SlsqpSolver {
  template <class Problem>
  LocalSolveOutcome operator()(Problem& problem, std::vector<double>& x, const std::vector<double>& lower, const std::vector<double>& upper,
                               const LocalSolveLimits& limits) const {
    detail::NloptHandle opt(NLOPT_LD_SLSQP, static_cast<unsigned>(x.size()));
    nlopt_set_lower_bounds(opt.get(), lower.data());
    nlopt_set_upper_bounds(opt.get(), upper.data());
    nlopt_set_min_objective(opt.get(), &Problem::nlopt_objective, &problem);
    if (limits.pads_as_equalities) {
      const std::array<double, 9> tol{1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4};
      nlopt_add_equality_mconstraint(opt.get(), 9, &Problem::nlopt_pad_equalities, &problem, tol.data());
      nlopt_add_inequality_constraint(opt.get(), &Problem::nlopt_palm_outside, &problem, 1e-6);
    } else {
      const std::array<double, 4> tol{1e-6, 1e-6, 1e-6, 1e-6};
      nlopt_add_inequality_mconstraint(opt.get(), 4, &Problem::nlopt_constraints, &problem, tol.data());
    }
    const std::vector<double> clearance_tol(problem.clearance.size(), 1e-6);
    if (!problem.clearance.empty()) {
      nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(clearance_tol.size()), &Problem::nlopt_phalanges_outside, &problem,
                                       clearance_tol.data());
    }
    nlopt_set_xtol_rel(opt.get(), limits.xtol_rel);
    nlopt_set_ftol_abs(opt.get(), limits.ftol_abs);
    nlopt_set_maxeval(opt.get(), limits.max_evaluations);
    nlopt_set_maxtime(opt.get(), std::max(1e-4, limits.seconds));
    double f = 0.0;
    const nlopt_result r = nlopt_optimize(opt.get(), x.data(), &f);
    return {static_cast<int>(r), r == NLOPT_MAXEVAL_REACHED || r == NLOPT_MAXTIME_REACHED, r == NLOPT_MAXTIME_REACHED};
  }
};

/// Hand IK for hand model H; LocalSolver solves one start (SlsqpSolver by default).
template <class H, class LocalSolver = SlsqpSolver>
class HandIk {
 public:
  static constexpr int N = H::kActuatedJoints;
  using Solution = HandIkSolution<N>;
  using Joints = Eigen::Matrix<double, N, 1>;

  explicit HandIk(H hand = H{}, HandIkOptions options = {}, LocalSolver solver = LocalSolver{})
      : hand_(std::move(hand)), options_(options), solver_(std::move(solver)) {
    require_hand_model<H>();
    options_.validate();
    palm_centre_ = detail::palm_centre_of(hand_);
    palm_radius_ = detail::palm_radius_of(hand_);
    find_clearance_points();
    sample_hand();
  }

  /// Per pair of fingers (thumb-index, thumb-middle, index-middle), the range of distances (m)
  /// between their pad centres over the joint limits, sampled at construction.
  const std::array<std::pair<double, double>, 3>& pad_spans() const { return spans_; }

  /// The capsule end points kept outside `object` grown by their radii when
  /// HandIkOptions::phalanx_clearance is on.
  std::vector<typename detail::HandIkProblem<H>::ClearancePoint> clearance_for(const Ellipsoid& object) const {
    std::vector<typename detail::HandIkProblem<H>::ClearancePoint> out;
    for (const auto& c : clearance_points_) out.push_back({c.capsule, c.along, detail::inflated(object, c.radius), c.radius});
    return out;
  }

  /// This solver with phalanx clearance off; what the constructor measured is kept, not redone.
  HandIk without_phalanx_clearance() const {
    HandIkOptions o = options_;
    o.phalanx_clearance = false;
    return with_options(o);
  }
  /// This solver with other options; the hand's sampled configurations (the constructor's work,
  /// about 1.2 ms per 1024) are kept unless `options` asks for another number of them.
  HandIk with_options(const HandIkOptions& options) const {
    options.validate();
    HandIk copy = *this;
    copy.options_ = options;
    if (options.start_samples != options_.start_samples) copy.sample_hand();
    return copy;
  }

  const H& hand() const { return hand_; }
  const HandIkOptions& options() const { return options_; }

  /// Solves for one triplet (positions, outward unit normals; any frame) against the object's
  /// ellipsoid in the same frame. Throws std::invalid_argument on non-finite or non-unit input;
  /// a triplet the hand cannot take is a failed Solution with its reason.
  Solution solve(const Triplet& contacts, const Ellipsoid& object) const { return solve(contacts, object, options_.time_budget); }

  /// As above, with a time budget (seconds) for this call instead of the options'.
  Solution solve(const Triplet& contacts, const Ellipsoid& object, double time_budget) const {
    return solve_all(contacts, object, time_budget).front();
  }

  /// Every successful solution found (distinct starts or assignments, each a different palm
  /// pose), by ascending cost; when none succeeded, the best failure alone. The planner offers
  /// them to the arm in turn: the cheapest hand pose is not always one the arm can reach.
  /// `palm_start` (optional, same frame): the first pass starts every assignment from this palm
  /// pose instead of the rigid fit to the contacts (e.g. a pose the arm is known to reach).
  /// `surface` (optional, same frame): with phalanx_clearance on, the capsule points keep
  /// their radius from it (its signed distance) instead of from the ellipsoid; the palm centre
  /// stays outside the ellipsoid either way.
  std::vector<Solution> solve_all(const Triplet& contacts, const Ellipsoid& object, double time_budget,
                                  const std::optional<Eigen::Isometry3d>& palm_start = std::nullopt,
                                  const SurfaceModel* surface = nullptr) const {
    detail::require_duration("HandIk::solve", "time_budget", time_budget);
    detail::check_contact_input(contacts);
    if (!object.centre.allFinite() || !object.inverse_shape.allFinite())
      detail::throw_invalid("HandIk::solve", "object", "non-finite", "the ellipsoid must be finite");
    const auto start_time = std::chrono::steady_clock::now();
    const auto deadline = start_time + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                           std::chrono::duration<double>(time_budget));
    Rng rng(options_.seed);
    const Joints lo = hand_.lower_limits(), hi = hand_.upper_limits();
    const int nq = static_cast<int>(lo.size());
    const Eigen::Vector3d centroid = (contacts[0].position + contacts[1].position + contacts[2].position) / 3.0;
    const Ellipsoid palm_clearance = detail::inflated(object, palm_radius_);
    // The clearance points' grown ellipsoids: once per call, shared by every start.
    const auto clearance = options_.phalanx_clearance ? clearance_for(object) : std::vector<typename detail::HandIkProblem<H>::ClearancePoint>{};

    std::vector<std::array<int, 3>> assignments;
    std::array<int, 3> perm{0, 1, 2};
    do {
      assignments.push_back(perm);
    } while (options_.all_assignments && std::next_permutation(perm.begin(), perm.end()));

    Solution best;
    std::vector<Solution> successes;
    int evaluations = 0, starts_run = 0, pruned = 0;
    bool out_of_time = false;  // a start skipped or cut short by the time budget
    std::vector<std::array<int, 3>> admitted;
    for (const auto& assignment : assignments) {
      if (within_spans(contacts, assignment)) admitted.push_back(assignment);
      else ++pruned;
    }
    // One start: the problem for an assignment, its start point (mid-range joints on the first
    // pass, random ones later, the palm fitted rigidly to the contacts) and bounds.
    struct Start {
      detail::HandIkProblem<H> problem;
      std::array<int, 3> assignment;
      std::vector<double> x, xl, xu;
      Solution judged;
      bool final = false;  // screening ended it (converged or failed): not finished again
    };
    auto prepare = [&](const std::array<int, 3>& assignment, bool first_start, const Joints* sampled = nullptr) {
      Start st;
      st.assignment = assignment;
      Joints q0 = sampled ? *sampled : Joints(0.5 * (lo + hi));
      if (!first_start && !sampled) {
        for (int j = 0; j < nq; ++j) q0[j] = lo[j] + rng.uniform() * (hi[j] - lo[j]);
      }
      auto& problem = st.problem;
      problem.hand = &hand_;
      problem.joints = nq;
      problem.object = palm_clearance;
      problem.palm_centre = palm_centre_;
      problem.clearance = clearance;
      if (options_.phalanx_clearance) problem.surface = surface;
      problem.tolerance = options_.position_tolerance;
      const HandState<N> tips0 = hand_.fingertips(q0);
      std::array<Eigen::Vector3d, 3> tip_positions;
      for (std::size_t f = 0; f < 3; ++f) {
        const auto& c = contacts[static_cast<std::size_t>(assignment[f])];
        problem.normal[f] = c.normal;
        problem.target[f] = pad_target(c);
        tip_positions[f] = tips0[f].position;
      }
      const Eigen::Isometry3d fit = first_start && palm_start ? *palm_start : detail::rigid_fit(tip_positions, problem.target);
      problem.r0 = fit.linear();
      const auto nv = static_cast<std::size_t>(problem.variables());
      st.x.resize(nv);
      st.xl.resize(nv);
      st.xu.resize(nv);
      for (std::size_t k = 0; k < 3; ++k) {
        st.xl[k] = centroid[static_cast<Eigen::Index>(k)] - options_.palm_reach;
        st.xu[k] = centroid[static_cast<Eigen::Index>(k)] + options_.palm_reach;
        st.x[k] = std::clamp(fit.translation()[static_cast<Eigen::Index>(k)], st.xl[k], st.xu[k]);
        st.xl[3 + k] = -std::numbers::pi;
        st.xu[3 + k] = std::numbers::pi;
      }
      for (int j = 0; j < nq; ++j) {
        st.x[6 + static_cast<std::size_t>(j)] = q0[j];
        st.xl[6 + static_cast<std::size_t>(j)] = lo[j];
        st.xu[6 + static_cast<std::size_t>(j)] = hi[j];
      }
      return st;
    };
    auto optimise = [&](Start& st, int max_evaluations) {
      LocalSolveLimits limits;
      limits.max_evaluations = max_evaluations;
      limits.seconds = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      limits.xtol_rel = options_.xtol_rel;
      limits.ftol_abs = options_.ftol_abs;
      limits.pads_as_equalities = options_.pads_as_equalities;
      const int before = st.problem.evaluations;
      const LocalSolveOutcome r = solver_(st.problem, st.x, st.xl, st.xu, limits);
      out_of_time = out_of_time || r.out_of_time;
      evaluations += st.problem.evaluations - before;
      st.judged = judge(st.problem, st.x.data(), st.assignment);
      st.judged.solver_status = r.status;
      return r;
    };

    // Passes: every admitted assignment from the mid-range start, then, only while nothing has
    // succeeded, from random starts. With screening, each pass first runs every assignment for a
    // few evaluations and finishes only the most promising (by the order of `better`).
    for (int pass = 0; pass < options_.starts && !(pass >= options_.min_passes && best.success()); ++pass) {
      std::vector<Start> starts;
      const int per_assignment = options_.screening_evaluations > 0 ? options_.screening_starts : 1;
      const bool from_table = pass == 0 && !palm_start && !start_table_->empty();
      for (const auto& assignment : admitted) {
        const std::vector<Joints> sampled = from_table ? table_starts(contacts, assignment, palm_clearance, per_assignment) : std::vector<Joints>{};
        for (int k = 0; k < per_assignment; ++k) {
          if (std::chrono::steady_clock::now() >= deadline) {
            out_of_time = true;
            break;
          }
          starts.push_back(from_table ? prepare(assignment, false, &sampled[static_cast<std::size_t>(k)]) : prepare(assignment, pass == 0 && k == 0));
          ++starts_run;
        }
      }
      const bool screen = options_.screening_evaluations > 0 && starts.size() > static_cast<std::size_t>(options_.screened_keep);
      std::vector<std::size_t> order(starts.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      if (screen) {
        for (auto& st : starts) st.final = !optimise(st, options_.screening_evaluations).hit_limit;  // converged or failed: final
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return better(starts[a].judged, starts[b].judged); });
      }
      for (std::size_t k = 0; k < order.size(); ++k) {
        Start& st = starts[order[k]];
        if (!screen || (k < static_cast<std::size_t>(options_.screened_keep) && !st.final)) {
          if (std::chrono::steady_clock::now() < deadline) optimise(st, options_.max_evaluations);
          else out_of_time = true;
        }
        if (st.judged.success()) successes.push_back(st.judged);
        if (better(st.judged, best)) best = st.judged;
      }
    }
    best.evaluations = evaluations;
    best.starts_run = starts_run;
    best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    best.deadline_hit = out_of_time;
    if (starts_run == 0) {
      best.status = pruned == static_cast<int>(assignments.size()) ? HandIkStatus::OutsideHandSpan : HandIkStatus::Deadline;
      best.reason = to_string(best.status);
      if (best.status == HandIkStatus::OutsideHandSpan) {
        std::array<double, 3> d{};
        for (std::size_t k = 0; k < 3; ++k) {
          const auto [i, j] = kTripletPairs[k];
          d[k] = (contacts[i].position - contacts[j].position).norm();
        }
        best.reason += " (contact distances " + std::to_string(d[0] * 1e3) + ", " + std::to_string(d[1] * 1e3) + ", " +
                       std::to_string(d[2] * 1e3) + " mm; largest pad distance of the hand " +
                       std::to_string(std::max({spans_[0].second, spans_[1].second, spans_[2].second}) * 1e3) + " mm)";
      }
    }
    if (successes.empty()) return {best};
    detail::stable_sort_aligned(successes.begin(), successes.end(), [](const Solution& a, const Solution& b) { return a.cost < b.cost; });
    for (auto& s : successes) {
      s.evaluations = best.evaluations;
      s.starts_run = best.starts_run;
      s.seconds = best.seconds;
      s.deadline_hit = best.deadline_hit;
    }
    return successes;
  }

 private:
  /// Evaluates a solver's end point independently of the solver's own verdict.
  Solution judge(detail::HandIkProblem<H>& problem, const double* x, const std::array<int, 3>& assignment) const {
    const auto pose = problem.pose(x);
    Solution s;
    s.joints = pose.q.cwiseMax(hand_.lower_limits()).cwiseMin(hand_.upper_limits());
    s.palm.linear() = pose.rotation;
    s.palm.translation() = pose.p;
    s.kinematic_joints = hand_.kinematic_joints(s.joints);
    s.contact_of_finger = assignment;
    const HandState<N> tips = hand_.fingertips(s.joints);
    double cost = 0.0, worst_error = 0.0, worst_push = -1.0;
    for (int f = 0; f < 3; ++f) {
      const auto fi = static_cast<std::size_t>(f);
      s.pad_positions[fi] = s.palm * tips[fi].position;
      s.position_error[fi] = (s.pad_positions[fi] - problem.target[fi]).norm();
      const double c = std::clamp((pose.rotation * tips[fi].push).dot(problem.normal[fi]), -1.0, 1.0);
      s.force_normal_angle[fi] = std::acos(c);
      cost += 1.0 + c;
      worst_error = std::max(worst_error, s.position_error[fi]);
      worst_push = std::max(worst_push, c);
    }
    s.cost = cost;
    s.palm_level = problem.object.level(s.palm * problem.palm_centre);
    const double slack = 1e-3;  // relative: the solver's constraint tolerance
    if (worst_error > options_.position_tolerance * (1.0 + slack)) {
      s.status = HandIkStatus::PositionNotReached;
      s.reason = std::string(to_string(s.status)) + " (worst pad error " + std::to_string(worst_error * 1e3) + " mm, tolerance " +
                 std::to_string(options_.position_tolerance * 1e3) + " mm)";
    } else if (s.palm_level < 1.0 - slack) {
      s.status = HandIkStatus::PalmInsideObject;
      s.reason = to_string(s.status);
    } else if (worst_push >= 0.0) {
      s.status = HandIkStatus::NotPushing;
      s.reason = std::string(to_string(s.status)) + " (a pad at " + std::to_string(std::acos(worst_push)) + " rad from its normal)";
    } else {
      s.status = HandIkStatus::Success;
      s.reason.clear();
    }
    return s;
  }
  /// Success first, then lower cost; among failures, the smaller worst position error.
  static bool better(const Solution& a, const Solution& b) {
    if (a.success() != b.success()) return a.success();
    if (a.success()) return a.cost < b.cost;
    if (b.status == HandIkStatus::Deadline) return true;
    const double ea = *std::max_element(a.position_error.begin(), a.position_error.end());
    const double eb = *std::max_element(b.position_error.begin(), b.position_error.end());
    return ea < eb;
  }

  // The capsule points to keep clear: both ends and the midpoint of every capsule, except the
  // capsules that end at a pad centre (the distal phalanx lies on the surface by design, its
  // joint too), and each shared end once.
  void find_clearance_points() {
    const Joints q = 0.5 * (hand_.lower_limits() + hand_.upper_limits());
    const auto caps = hand_.capsules(q);
    const auto tips = hand_.fingertips(q);
    auto at_pad = [&](const Eigen::Vector3d& p) { return is_pad_centre(p, tips); };
    // The distal joints (the far ends of the capsules that end at a pad) lie on the surface too.
    std::vector<Eigen::Vector3d> taken;
    for (const auto& c : caps) {
      if (at_pad(c.b)) taken.push_back(c.a);
      if (at_pad(c.a)) taken.push_back(c.b);
    }
    for (std::size_t k = 0; k < caps.size(); ++k) {
      if (at_pad(caps[k].a) || at_pad(caps[k].b)) continue;
      for (double along : {0.0, 0.5, 1.0}) {
        const Eigen::Vector3d p = caps[k].a + along * (caps[k].b - caps[k].a);
        if (std::any_of(taken.begin(), taken.end(), [&](const Eigen::Vector3d& t) { return (t - p).norm() < 1e-6; })) continue;
        taken.push_back(p);
        clearance_points_.push_back({k, along, caps[k].radius});
      }
    }
  }
  // Samples the joint space once: both limit corners, mid-range, then uniform random joints
  // (fixed seed). Gives the pad spans and the table of sampled starts.
  void sample_hand() {
    Rng rng(12345);
    const Joints lo = hand_.lower_limits(), hi = hand_.upper_limits();
    for (auto& s : spans_) s = {std::numeric_limits<double>::infinity(), 0.0};
    auto table = std::make_shared<std::vector<SampledStart>>();
    const int samples = std::max(1024, options_.start_samples);
    table->reserve(static_cast<std::size_t>(options_.start_samples));
    for (int k = 0; k < samples; ++k) {
      Joints q(lo.size());
      for (int j = 0; j < static_cast<int>(lo.size()); ++j) {
        const double u = k < 3 ? 0.5 * k : rng.uniform();
        q[j] = lo[j] + u * (hi[j] - lo[j]);
      }
      const HandState<N> t = hand_.fingertips(q);
      SampledStart e;
      e.q = q;
      for (std::size_t f = 0; f < 3; ++f) {
        e.position[f] = t[f].position;
        e.push[f] = t[f].push;
      }
      for (std::size_t p = 0; p < 3; ++p) {
        const auto [i, j] = kTripletPairs[p];
        e.span[p] = (t[i].position - t[j].position).norm();
        spans_[p].first = std::min(spans_[p].first, e.span[p]);
        spans_[p].second = std::max(spans_[p].second, e.span[p]);
      }
      if (k < options_.start_samples) table->push_back(std::move(e));
    }
    start_table_ = std::move(table);
  }
  /// Where a pad centre goes for a contact: moved out along the normal by the fingertip radius and pad_standoff.
  Eigen::Vector3d pad_target(const Contact& c) const {
    return c.position + (hand_.fingertip_radius() + options_.pad_standoff) * c.normal;
  }
  /// The distances between the targets (contacts moved out by the fingertip radius) fit the
  /// sampled pad spans of the fingers they are assigned to, with a margin for unsampled extremes.
  bool within_spans(const Triplet& contacts, const std::array<int, 3>& contact_of_finger) const {
    for (std::size_t p = 0; p < 3; ++p) {
      const auto [i, j] = kTripletPairs[p];  // fingers i, j
      const auto& a = contacts[static_cast<std::size_t>(contact_of_finger[i])];
      const auto& b = contacts[static_cast<std::size_t>(contact_of_finger[j])];
      const double d = (pad_target(a) - pad_target(b)).norm();
      const double margin = 0.005 + 0.05 * spans_[p].second;
      if (d > spans_[p].second + margin || d < spans_[p].first - margin) return false;
    }
    return true;
  }

  struct SampledStart {
    Joints q;
    std::array<Eigen::Vector3d, 3> position, push;
    std::array<double, 3> span;  // pad distances per finger pair (kTripletPairs)
  };
  /// The `count` sampled configurations that best suit this assignment: among the 8 * count whose
  /// pad triangle is most like the targets', those of lowest cost once moved rigidly onto the
  /// targets, plus the squared fit residual in units of kFitScale, plus 2 when the palm lands
  /// inside the object. The solver closes the residual; the cost is what it cannot easily change.
  static constexpr double kFitScale = 0.01;  // metres
  std::vector<Joints> table_starts(const Triplet& contacts, const std::array<int, 3>& assignment, const Ellipsoid& palm_clearance,
                                   int count) const {
    std::array<Eigen::Vector3d, 3> target, normal;
    for (std::size_t f = 0; f < 3; ++f) {
      const auto& c = contacts[static_cast<std::size_t>(assignment[f])];
      normal[f] = c.normal;
      target[f] = pad_target(c);
    }
    std::array<double, 3> span{};
    for (std::size_t p = 0; p < 3; ++p) span[p] = (target[kTripletPairs[p][0]] - target[kTripletPairs[p][1]]).norm();
    const std::vector<SampledStart>& table = *start_table_;
    std::vector<std::pair<double, std::size_t>> mismatch(table.size());
    for (std::size_t k = 0; k < table.size(); ++k) {
      double m = 0.0;
      for (std::size_t p = 0; p < 3; ++p) m += (table[k].span[p] - span[p]) * (table[k].span[p] - span[p]);
      mismatch[k] = {m, k};
    }
    const std::size_t shortlist = std::min<std::size_t>(mismatch.size(), static_cast<std::size_t>(8 * count));
    std::partial_sort(mismatch.begin(), mismatch.begin() + static_cast<std::ptrdiff_t>(shortlist), mismatch.end());
    std::vector<std::pair<double, std::size_t>> scored;
    for (std::size_t s = 0; s < shortlist; ++s) {
      const SampledStart& e = table[mismatch[s].second];
      const Eigen::Isometry3d fit = detail::rigid_fit(e.position, target);
      double score = 0.0;
      for (std::size_t f = 0; f < 3; ++f) {
        score += 1.0 + normal[f].dot(fit.linear() * e.push[f]) + (fit * e.position[f] - target[f]).squaredNorm() / (kFitScale * kFitScale);
      }
      if (palm_clearance.level(fit * palm_centre_) < 1.0) score += 2.0;
      scored.push_back({score, mismatch[s].second});
    }
    std::stable_sort(scored.begin(), scored.end());
    std::vector<Joints> out;
    for (std::size_t s = 0; s < static_cast<std::size_t>(count); ++s) out.push_back(table[scored[s % scored.size()].second].q);
    return out;
  }

  H hand_;
  HandIkOptions options_;
  LocalSolver solver_;
  std::shared_ptr<const std::vector<SampledStart>> start_table_;  // shared by copies (with_options)
  Eigen::Vector3d palm_centre_;
  double palm_radius_ = 0.0;
  struct ClearanceEnd {
    std::size_t capsule;
    double along;
    double radius;
  };
  std::vector<ClearanceEnd> clearance_points_;
  std::array<std::pair<double, double>, 3> spans_{};
};

}  // namespace trigrasp
