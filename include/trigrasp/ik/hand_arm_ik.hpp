// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Hand and arm IK solved together: the variables are the arm's joints and the hand's actuated
// joints, the palm is where the arm puts it (so the pose is reachable by construction), and the
// problem is the hand IK's: pads on their targets (9 equalities), the palm centre outside the
// object's (grown) ellipsoid, joint limits and the arm's linear constraints, and with phalanx
// clearance the hand IK's capsule points kept their radius out of the object; minimise
// sum_i (1 + z_i . n_i). The planner uses it when the arm reaches none of the hand IK's palm
// poses, starting from the arm's closest approach and that hand solution's finger joints.
// Gradients: a point r attached to the palm moves with v = J_v dq + (J_w dq) x r, so
// d(p + R t)/dq_arm = J_v - [R t]x J_w and dZ/dq_arm = -[R z]x J_w. Link trigrasp::ik.
#pragma once

#include "arm_ik.hpp"
#include "hand_ik.hpp"

namespace trigrasp {

template <class H, class A>
struct HandArmIkResult {
  std::string reason;  ///< empty on success
  Eigen::Matrix<double, H::kActuatedJoints, 1> joints = detail::zero_or_empty<H::kActuatedJoints, 1>();  ///< the hand's, actuated
  Eigen::VectorXd kinematic_joints;                                                                       ///< the hand's, after coupling
  std::array<int, 3> contact_of_finger{0, 1, 2};
  Eigen::Matrix<double, A::kJoints, 1> arm_joints = detail::zero_or_empty<A::kJoints, 1>();
  Eigen::Isometry3d palm = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector3d, 3> pad_positions{};
  std::array<double, 3> position_error{};
  std::array<double, 3> force_normal_angle{};
  double cost = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  bool deadline_hit = false;  ///< the time budget cut a phase short or skipped the second attempt

  bool success() const { return reason.empty(); }
};

namespace detail {

template <class H, class A>
struct HandArmProblem {
  const H* hand = nullptr;
  const A* arm = nullptr;
  int na = 0, nh = 0;
  Eigen::Isometry3d palm_in_ee = Eigen::Isometry3d::Identity();
  std::array<Eigen::Vector3d, 3> target{}, normal{};  // per finger
  Ellipsoid object;                                   // already grown by the palm radius
  Eigen::Vector3d palm_centre = Eigen::Vector3d::Zero();
  double tolerance = 1e-3;
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  /// The hand IK's clearance points (HandIk::clearance_for): each keeps its capsule's radius
  /// from `surface` when that is set, else stays outside its grown ellipsoid. Empty: none.
  std::vector<typename HandIkProblem<H>::ClearancePoint> clearance;
  const SurfaceModel* surface = nullptr;
  int evaluations = 0;

  /// The palm, then the arm's A q <= b, then the clearance points.
  int inequality_count() const { return 1 + static_cast<int>(a.rows()) + static_cast<int>(clearance.size()); }

  struct State {
    Eigen::Isometry3d palm;
    Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian;  // of the palm frame (same angular part; linear at the palm origin)
    HandState<H::kActuatedJoints> tips;
  };
  State state(const double* x) const {
    const Eigen::Matrix<double, A::kJoints, 1> qa = Eigen::Map<const Eigen::Matrix<double, A::kJoints, 1>>(x, na);
    const Eigen::Matrix<double, H::kActuatedJoints, 1> qh = Eigen::Map<const Eigen::Matrix<double, H::kActuatedJoints, 1>>(x + na, nh);
    State s;
    const Eigen::Isometry3d ee = arm->end_effector(qa);
    s.palm = ee * palm_in_ee;
    s.jacobian = arm->jacobian(qa);
    // Move the linear rows from the end-effector origin to the palm origin.
    const Eigen::Vector3d offset = s.palm.translation() - ee.translation();
    s.jacobian.template topRows<3>() -= skew(offset) * s.jacobian.template bottomRows<3>();
    s.tips = hand->fingertips(qh);
    return s;
  }
  int variables() const { return na + nh; }

  double objective(const double* x, double* grad) {
    ++evaluations;
    const State s = state(x);
    const auto jw = s.jacobian.template bottomRows<3>();
    double f = 0.0;
    if (grad) std::fill(grad, grad + variables(), 0.0);
    for (std::size_t i = 0; i < 3; ++i) {
      const Eigen::Vector3d z = s.palm.linear() * s.tips[i].push;
      f += 1.0 + normal[i].dot(z);
      if (grad) {
        const Eigen::RowVectorXd ga = -normal[i].transpose() * skew(z) * jw;
        const Eigen::RowVectorXd gh = normal[i].transpose() * s.palm.linear() * s.tips[i].d_push;
        for (int k = 0; k < na; ++k) grad[k] += ga[k];
        for (int k = 0; k < nh; ++k) grad[na + k] += gh[k];
      }
    }
    return f;
  }
  // 9 pad equalities (in units of the tolerance).
  void pads(double* result, const double* x, double* grad) const {
    const State s = state(x);
    const auto jv = s.jacobian.template topRows<3>();
    const auto jw = s.jacobian.template bottomRows<3>();
    const int n = variables();
    for (std::size_t i = 0; i < 3; ++i) {
      const Eigen::Vector3d r = s.palm.linear() * s.tips[i].position;
      const Eigen::Vector3d e = (s.palm.translation() + r - target[i]) / tolerance;
      for (int k = 0; k < 3; ++k) result[3 * i + static_cast<std::size_t>(k)] = e[k];
      if (grad) {
        const Eigen::MatrixXd ga = (jv - skew(r) * jw) / tolerance;
        const Eigen::MatrixXd gh = s.palm.linear() * s.tips[i].d_position / tolerance;
        for (int k = 0; k < 3; ++k) {
          double* g = grad + (3 * i + static_cast<std::size_t>(k)) * static_cast<std::size_t>(n);
          for (int c = 0; c < na; ++c) g[c] = ga(k, c);
          for (int c = 0; c < nh; ++c) g[na + c] = gh(k, c);
        }
      }
    }
  }
  // Inequalities: the palm outside, then the arm's A q <= b, then the clearance points.
  void inequalities(unsigned m, double* result, const double* x, double* grad) const {
    const State s = state(x);
    const int n = variables();
    if (grad) std::fill(grad, grad + m * static_cast<unsigned>(n), 0.0);
    const Eigen::Vector3d r = s.palm.linear() * palm_centre;
    const Eigen::Vector3d c = s.palm.translation() + r;
    const Eigen::Vector3d ac = object.inverse_shape * (c - object.centre);
    result[0] = 1.0 - (c - object.centre).dot(ac);
    if (grad) {
      const Eigen::RowVectorXd g = -2.0 * ac.transpose() * (s.jacobian.template topRows<3>() - skew(r) * s.jacobian.template bottomRows<3>());
      for (int k = 0; k < na; ++k) grad[k] = g[k];
    }
    const Eigen::Map<const Eigen::VectorXd> qa(x, na);
    for (Eigen::Index row = 0; row < a.rows(); ++row) {
      result[1 + row] = a.row(row).dot(qa) - b[row];
      if (grad) {
        for (int k = 0; k < na; ++k) grad[static_cast<std::size_t>(1 + row) * static_cast<std::size_t>(n) + static_cast<std::size_t>(k)] = a(row, k);
      }
    }
    if (!clearance.empty())
      clearance_rows(result + 1 + a.rows(), s, x + na, grad ? grad + (1 + a.rows()) * n : nullptr);
  }
  // The hand IK's clearance rows (HandIkProblem::phalanges_outside) at this palm pose. Its
  // variables are [p, w, q] with the palm rotation R exp(w); at w = 0 the arm moves them by
  // dp = J_v dq and w = R^T J_w dq (J_w in the root frame), which gives the arm's columns.
  void clearance_rows(double* result, const State& s, const double* hand_joints, double* grad) const {
    HandIkProblem<H> hp;
    hp.hand = hand;
    hp.joints = nh;
    hp.clearance = clearance;
    hp.surface = surface;
    hp.r0 = s.palm.linear();
    const std::size_t hn = static_cast<std::size_t>(6 + nh), rows = clearance.size();
    std::vector<double> hx(hn, 0.0);
    for (int k = 0; k < 3; ++k) hx[static_cast<std::size_t>(k)] = s.palm.translation()[k];
    std::copy(hand_joints, hand_joints + nh, hx.begin() + 6);
    thread_local std::vector<double> hg;
    hg.resize(grad ? rows * hn : 0);
    hp.phalanges_outside(result, hx.data(), grad ? hg.data() : nullptr);
    if (!grad) return;
    const Eigen::Matrix<double, 3, Eigen::Dynamic> jv = s.jacobian.template topRows<3>();
    const Eigen::Matrix<double, 3, Eigen::Dynamic> jw_palm =
        s.palm.linear().transpose() * s.jacobian.template bottomRows<3>();
    const auto n = static_cast<std::size_t>(variables());
    for (std::size_t k = 0; k < rows; ++k) {
      const double* g = hg.data() + k * hn;
      const Eigen::RowVectorXd by_arm =
          Eigen::Map<const Eigen::RowVector3d>(g) * jv + Eigen::Map<const Eigen::RowVector3d>(g + 3) * jw_palm;
      double* out = grad + k * n;
      for (int c = 0; c < na; ++c) out[c] = by_arm[c];
      for (int c = 0; c < nh; ++c) out[na + c] = g[6 + c];
    }
  }
  static double nlopt_objective(unsigned, const double* x, double* grad, void* self) {
    return static_cast<HandArmProblem*>(self)->objective(x, grad);
  }
  /// Phase 1: the pads' squared errors (tolerance units) as the objective, from its residuals.
  double pad_error(const double* x, double* grad) {
    ++evaluations;
    const int n = variables();
    double r[9];
    thread_local std::vector<double> j;
    j.resize(static_cast<std::size_t>(9 * n));
    pads(r, x, grad ? j.data() : nullptr);
    double f = 0.0;
    for (int i = 0; i < 9; ++i) f += r[i] * r[i];
    if (grad) {
      for (int k = 0; k < n; ++k) {
        double g = 0.0;
        for (int i = 0; i < 9; ++i) g += 2.0 * r[i] * j[static_cast<std::size_t>(i * n + k)];
        grad[k] = g;
      }
    }
    return f;
  }
  static double nlopt_pad_error(unsigned, const double* x, double* grad, void* self) {
    return static_cast<HandArmProblem*>(self)->pad_error(x, grad);
  }
  static void nlopt_pads(unsigned, double* result, unsigned, const double* x, double* grad, void* self) {
    static_cast<const HandArmProblem*>(self)->pads(result, x, grad);
  }
  static void nlopt_inequalities(unsigned m, double* result, unsigned, const double* x, double* grad, void* self) {
    static_cast<const HandArmProblem*>(self)->inequalities(m, result, x, grad);
  }
};

}  // namespace detail

/// Solves hand and arm together for one assignment (contact_of_finger[f] is finger f's contact),
/// from the given arm and hand joints. `object` is the object's ellipsoid (not grown).
/// `clearance` (HandIk::clearance_for(object), with HandIkOptions::phalanx_clearance) keeps the
/// phalanges out of `surface`, or out of the grown ellipsoids without one; the result's success
/// does not depend on it: measure the intrusion (the planner does).
template <class H, class A>
HandArmIkResult<H, A> solve_hand_arm(const H& hand, const A& arm, const Eigen::Isometry3d& palm_in_ee,
                                     const Triplet& contacts, const std::array<int, 3>& contact_of_finger,
                                     const Ellipsoid& object, const Eigen::Matrix<double, A::kJoints, 1>& arm_start,
                                     const Eigen::Matrix<double, H::kActuatedJoints, 1>& hand_start,
                                     const HandIkOptions& options, double time_budget,
                                     std::vector<typename detail::HandIkProblem<H>::ClearancePoint> clearance = {},
                                     const SurfaceModel* surface = nullptr) {
  detail::check_contact_input(contacts);
  detail::HandArmProblem<H, A> p;
  p.hand = &hand;
  p.arm = &arm;
  p.na = static_cast<int>(arm.lower_limits().size());
  p.nh = static_cast<int>(hand.lower_limits().size());
  p.palm_in_ee = palm_in_ee;
  p.object = detail::inflated(object, detail::palm_radius_of(hand));
  p.palm_centre = detail::palm_centre_of(hand);
  p.tolerance = options.position_tolerance;
  std::tie(p.a, p.b) = arm.linear_constraints();
  p.clearance = std::move(clearance);
  p.surface = surface;
  for (std::size_t f = 0; f < 3; ++f) {
    const Contact& c = contacts[static_cast<std::size_t>(contact_of_finger[f])];
    p.normal[f] = c.normal;
    p.target[f] = c.position + (hand.fingertip_radius() + options.pad_standoff) * c.normal;
  }
  const int n = p.variables();
  std::vector<double> x(static_cast<std::size_t>(n)), lo(x.size()), hi(x.size());
  const auto alo = arm.lower_limits(), ahi = arm.upper_limits();
  const auto hlo = hand.lower_limits(), hhi = hand.upper_limits();
  for (int k = 0; k < p.na; ++k) {
    lo[static_cast<std::size_t>(k)] = alo[k];
    hi[static_cast<std::size_t>(k)] = ahi[k];
    x[static_cast<std::size_t>(k)] = std::clamp(arm_start[k], alo[k], ahi[k]);
  }
  for (int k = 0; k < p.nh; ++k) {
    lo[static_cast<std::size_t>(p.na + k)] = hlo[k];
    hi[static_cast<std::size_t>(p.na + k)] = hhi[k];
    x[static_cast<std::size_t>(p.na + k)] = std::clamp(hand_start[k], hlo[k], hhi[k]);
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<double> itol(static_cast<std::size_t>(p.inequality_count()), 1e-8);
  const std::vector<double> x0 = x;
  // One attempt: phase 1 brings the pads onto their targets (from a far start SLSQP stalls on
  // the equalities), phase 2 solves the whole problem by SLSQP.
  auto attempt = [&](nlopt_algorithm reach_algorithm, double budget) {
    x = x0;
    bool reach_out_of_time = false;
    const auto ta = std::chrono::steady_clock::now();
    {
      detail::NloptHandle reach(reach_algorithm, static_cast<unsigned>(n));
      nlopt_set_lower_bounds(reach.get(), lo.data());
      nlopt_set_upper_bounds(reach.get(), hi.data());
      nlopt_set_min_objective(reach.get(), &detail::HandArmProblem<H, A>::nlopt_pad_error, &p);
      if (reach_algorithm == NLOPT_LD_SLSQP)
        nlopt_add_inequality_mconstraint(reach.get(), static_cast<unsigned>(itol.size()),
                                         &detail::HandArmProblem<H, A>::nlopt_inequalities, &p, itol.data());
      nlopt_set_stopval(reach.get(), 0.01);  // every pad within a tenth of the tolerance
      nlopt_set_xtol_rel(reach.get(), 1e-10);
      nlopt_set_maxeval(reach.get(), options.max_evaluations);
      nlopt_set_maxtime(reach.get(), std::max(1e-4, 0.5 * budget));
      double f0 = 0.0;
      reach_out_of_time = nlopt_optimize(reach.get(), x.data(), &f0) == NLOPT_MAXTIME_REACHED;
    }
    const double left = budget - std::chrono::duration<double>(std::chrono::steady_clock::now() - ta).count();
    detail::NloptHandle opt(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
    nlopt_set_lower_bounds(opt.get(), lo.data());
    nlopt_set_upper_bounds(opt.get(), hi.data());
    nlopt_set_min_objective(opt.get(), &detail::HandArmProblem<H, A>::nlopt_objective, &p);
    const std::array<double, 9> tol{1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4};
    nlopt_add_equality_mconstraint(opt.get(), 9, &detail::HandArmProblem<H, A>::nlopt_pads, &p, tol.data());
    nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(itol.size()),
                                     &detail::HandArmProblem<H, A>::nlopt_inequalities, &p, itol.data());
    nlopt_set_xtol_rel(opt.get(), options.xtol_rel);
    nlopt_set_ftol_abs(opt.get(), options.ftol_abs);
    nlopt_set_maxeval(opt.get(), options.max_evaluations);
    nlopt_set_maxtime(opt.get(), std::max(1e-4, left));
    double f = 0.0;
    const nlopt_result status = nlopt_optimize(opt.get(), x.data(), &f);

    // Judge the end point independently of the solver.
    HandArmIkResult<H, A> r;
    r.evaluations = p.evaluations;
    r.deadline_hit = reach_out_of_time || status == NLOPT_MAXTIME_REACHED;
    r.arm_joints = Eigen::Map<const Eigen::Matrix<double, A::kJoints, 1>>(x.data(), p.na).cwiseMax(alo).cwiseMin(ahi);
    r.joints = Eigen::Map<const Eigen::Matrix<double, H::kActuatedJoints, 1>>(x.data() + p.na, p.nh)
                   .cwiseMax(hlo)
                   .cwiseMin(hhi);
    r.kinematic_joints = hand.kinematic_joints(r.joints);
    r.contact_of_finger = contact_of_finger;
    r.palm = arm.end_effector(r.arm_joints) * palm_in_ee;
    const auto tips = hand.fingertips(r.joints);
    double worst = 0.0, worst_push = -1.0;
    r.cost = 0.0;
    for (std::size_t f = 0; f < 3; ++f) {
      r.pad_positions[f] = r.palm * tips[f].position;
      r.position_error[f] = (r.pad_positions[f] - p.target[f]).norm();
      const double c = std::clamp((r.palm.linear() * tips[f].push).dot(p.normal[f]), -1.0, 1.0);
      r.force_normal_angle[f] = std::acos(c);
      r.cost += 1.0 + c;
      worst = std::max(worst, r.position_error[f]);
      worst_push = std::max(worst_push, c);
    }
    const double palm_level = p.object.level(r.palm * p.palm_centre);
    const bool constraints_ok = p.a.rows() == 0 || (p.a * r.arm_joints - p.b).maxCoeff() <= 1e-6;
    if (worst > options.position_tolerance * 1.001)
      r.reason = "hand and arm together: a fingertip cannot reach its contact (" + std::to_string(worst * 1e3) + " mm)";
    else if (palm_level < 1.0 - 1e-3)
      r.reason = "hand and arm together: the palm cannot stay outside the object";
    else if (worst_push >= 0.0)
      r.reason = "hand and arm together: a fingertip cannot push against its contact's normal";
    else if (!constraints_ok)
      r.reason = "hand and arm together: the arm's joint constraints are violated";
    if (!r.reason.empty())
      r.reason += " [NLopt " + std::to_string(static_cast<int>(status)) + ", " + std::to_string(p.evaluations) +
                  " evaluations]";
    return r;
  };
  // Phase 1 by SLSQP with the inequalities first; when it fails, by L-BFGS within the joint
  // limits only (SLSQP often stops at its first evaluation there: the arm's closest approach
  // sits against its limits), phase 2 enforcing the inequalities.
  auto r = attempt(NLOPT_LD_SLSQP, time_budget);
  const double left = time_budget - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!r.success() && left > 1e-4) {
    auto again = attempt(NLOPT_LD_LBFGS, left);
    again.deadline_hit = again.deadline_hit || r.deadline_hit;
    if (again.success()) r = std::move(again);
    else r.deadline_hit = again.deadline_hit;
  } else if (!r.success()) {
    r.deadline_hit = true;  // no time left for the second attempt
  }
  return r;
}

}  // namespace trigrasp
