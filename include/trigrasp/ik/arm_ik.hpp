// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Arm (and torso) inverse kinematics to a palm pose in the root frame, with NLopt's SLSQP from
// analytic gradients: minimise |p(q) - p*|^2 + (orientation_weight) |Log(R(q) R*^T)|^2 (+ a small
// pull toward the rest posture, which makes the redundant problem well posed), within the joint
// limits and the arm's linear constraints A q <= b. Reachable when the position error is at most
// `position_tolerance` (2 mm) and the orientation error (angle) at most `orientation_tolerance`
// (0.01 rad; the authors used 10 mm and 0.05 rad). Manipulability sqrt(det(J J^T)) at the solution, optionally
// times the joint-limit factor (method-notes.md). Link trigrasp::ik.
#pragma once

#include "../arm/arm_model.hpp"
#include "../random.hpp"
#include "../kinematics/so3.hpp"
#include "nlopt_handle.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace trigrasp {

struct ArmIkOptions {
  /// Metres and radians of reach. The arm places the hand: a palm a few millimetres from the
  /// planned pose moves the pads off their contacts by more than the hand IK's 1 mm, so a pose
  /// the arm only nearly reaches goes to the planner's joint hand-arm solve instead
  /// (ArmStageOptions::joint_hand_arm).
  double position_tolerance = 0.002;
  double orientation_tolerance = 0.01;
  double orientation_weight = 0.04;     ///< m^2 per rad^2: (0.002 m / 0.01 rad)^2 weighs the two tolerances alike
  double rest_weight = 1e-6;            ///< m^2 per rad^2: pull toward rest()
  int starts = 3;                       ///< rest posture, then random postures, until reachable
  int max_evaluations = 300;
  /// Seconds per pose: an outer bound only (starts and max_evaluations end a solve first); a
  /// solve it cuts says so (ArmIkSolution::deadline_hit).
  double time_budget = 1.0;
  bool joint_limit_factor = false;      ///< multiply the manipulability by the joint-limit factor
  std::uint64_t seed = 1;

  void validate() const {
    const char* w = "ArmIkOptions";
    detail::require_positive(w, "position_tolerance", position_tolerance);
    detail::require_positive(w, "orientation_tolerance", orientation_tolerance);
    detail::require_non_negative(w, "orientation_weight", orientation_weight);
    detail::require_non_negative(w, "rest_weight", rest_weight);
    if (starts < 1) detail::throw_invalid(w, "starts", starts, "must be at least 1");
    if (max_evaluations < 1) detail::throw_invalid(w, "max_evaluations", max_evaluations, "must be at least 1");
    detail::require_duration(w, "time_budget", time_budget);
  }
};

template <int N>
struct ArmIkSolution {
  bool reachable = false;
  Eigen::Matrix<double, N, 1> joints = detail::zero_or_empty<N, 1>();  ///< radians
  Eigen::Isometry3d reached = Eigen::Isometry3d::Identity();          ///< the end effector at `joints`, root frame
  double position_error = std::numeric_limits<double>::infinity();     ///< metres
  double orientation_error = std::numeric_limits<double>::infinity();  ///< radians
  double manipulability = 0.0;                                         ///< 0 when unreachable
  int solver_status = 0;
  int evaluations = 0;
  double seconds = 0.0;
  bool deadline_hit = false;  ///< the time budget skipped a start or cut one short
  /// Metres the arm's lowest capsule goes below the support plane given to solve() (-inf without).
  double below_support = -std::numeric_limits<double>::infinity();
  std::string reason;  ///< empty when reachable
};

namespace detail {

template <class A>
struct ArmIkProblem {
  using Joints = Eigen::Matrix<double, A::kJoints, 1>;
  const A* arm = nullptr;
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  Joints rest;
  double orientation_weight = 0.04, rest_weight = 1e-6;
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  int n = 0;
  int evaluations = 0;

  double objective(const double* x, double* grad) {
    ++evaluations;
    const Joints q = Eigen::Map<const Joints>(x, n);
    const Eigen::Isometry3d t = arm->end_effector(q);
    const Eigen::Vector3d ep = t.translation() - target.translation();
    const Eigen::Vector3d eo = so3_log(t.linear() * target.linear().transpose());
    const Joints dq = q - rest;
    const double f = ep.squaredNorm() + orientation_weight * eo.squaredNorm() + rest_weight * dq.squaredNorm();
    if (grad) {
      const auto j = arm->jacobian(q);
      const Eigen::Matrix<double, 1, A::kJoints> g =
          2.0 * ep.transpose() * j.template topRows<3>() +
          2.0 * orientation_weight * eo.transpose() * so3_left_jacobian_inverse(eo) * j.template bottomRows<3>() +
          2.0 * rest_weight * dq.transpose();
      for (int k = 0; k < n; ++k) grad[k] = g[k];
    }
    return f;
  }
  void constraints(unsigned m, double* result, const double* x, double* grad) const {
    const Eigen::Map<const Eigen::VectorXd> q(x, n);
    const Eigen::VectorXd r = a * q - b;
    for (unsigned i = 0; i < m; ++i) {
      result[i] = r[i];
      if (grad) {
        for (int k = 0; k < n; ++k) grad[i * static_cast<unsigned>(n) + static_cast<unsigned>(k)] = a(i, k);
      }
    }
  }
  /// With a support plane and an arm that has capsules (HasArmCapsules): each capsule's two ends
  /// a radius above the plane, radius - height <= 0 (metres); joint derivatives from the arm's
  /// capsule_jacobians(q) when it has them, else by central differences.
  const Eigen::Hyperplane<double, 3>* above = nullptr;
  int above_rows() const {
    if constexpr (HasArmCapsules<A>) return above ? 2 * static_cast<int>(arm->capsules(rest).size()) : 0;
    else return 0;
  }
  void heights(double* result, const Joints& q) const {
    if constexpr (HasArmCapsules<A>) {
      int row = 0;
      for (const Capsule& c : arm->capsules(q)) {
        result[row++] = c.radius - above->signedDistance(c.a);
        result[row++] = c.radius - above->signedDistance(c.b);
      }
    }
  }
  void above_constraints(unsigned m, double* result, const double* x, double* grad) const {
    const Joints q = Eigen::Map<const Joints>(x, n);
    heights(result, q);
    if (!grad) return;
    if constexpr (requires { arm->capsule_jacobians(q); }) {  // analytic, when the arm gives them
      const Eigen::RowVector3d dn = -above->normal().transpose();
      unsigned row = 0;
      for (const auto& [ja, jb] : arm->capsule_jacobians(q)) {
        for (const auto* j : {&ja, &jb}) {
          const Eigen::Matrix<double, 1, A::kJoints> g = dn * *j;
          for (int k = 0; k < n; ++k) grad[row * static_cast<unsigned>(n) + static_cast<unsigned>(k)] = g[k];
          ++row;
        }
      }
      return;
    }
    std::vector<double> plus(m), minus(m);
    constexpr double h = 1e-6;
    for (int k = 0; k < n; ++k) {
      Joints qp = q, qm = q;
      qp[k] += h;
      qm[k] -= h;
      heights(plus.data(), qp);
      heights(minus.data(), qm);
      for (unsigned i = 0; i < m; ++i) grad[i * static_cast<unsigned>(n) + static_cast<unsigned>(k)] = (plus[i] - minus[i]) / (2.0 * h);
    }
  }
  static void nlopt_above(unsigned m, double* result, unsigned, const double* x, double* grad, void* self) {
    static_cast<const ArmIkProblem*>(self)->above_constraints(m, result, x, grad);
  }
  static double nlopt_objective(unsigned, const double* x, double* grad, void* self) {
    return static_cast<ArmIkProblem*>(self)->objective(x, grad);
  }
  static void nlopt_constraints(unsigned m, double* result, unsigned, const double* x, double* grad, void* self) {
    static_cast<const ArmIkProblem*>(self)->constraints(m, result, x, grad);
  }
};

}  // namespace detail

template <class A>
class ArmIk {
 public:
  static constexpr int N = A::kJoints;
  using Solution = ArmIkSolution<N>;
  using Joints = Eigen::Matrix<double, N, 1>;

  explicit ArmIk(A arm = A{}, ArmIkOptions options = {}) : arm_(std::move(arm)), options_(options) {
    require_arm_model<A>();
    options_.validate();
  }
  const A& arm() const { return arm_; }
  const ArmIkOptions& options() const { return options_; }

  /// Joints that bring the end effector to `palm_in_root` (root frame); the closest pose found
  /// when it cannot, with the reason. `first_start`: the first start instead of rest() (a nearby
  /// posture, for a pose near one already solved). `support_plane` (root frame, normal up): the
  /// arm's own capsules (HasArmCapsules: the iCub's forearm) are kept above it, and a solution
  /// with one more than 0.5 mm below it does not reach.
  Solution solve(const Eigen::Isometry3d& palm_in_root, const std::optional<Joints>& first_start = std::nullopt,
                 const std::optional<Eigen::Hyperplane<double, 3>>& support_plane = std::nullopt) const {
    if (!palm_in_root.matrix().allFinite()) detail::throw_invalid("ArmIk::solve", "palm_in_root", "non-finite", "must be finite");
    if (std::abs(palm_in_root.linear().determinant() - 1.0) > 1e-6)
      detail::throw_invalid("ArmIk::solve", "palm_in_root", "not a rotation", "its linear part must be a rotation");
    const auto t0 = std::chrono::steady_clock::now();
    const auto deadline = t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(options_.time_budget));
    const Joints lo = arm_.lower_limits(), hi = arm_.upper_limits();
    const int n = static_cast<int>(lo.size());
    detail::ArmIkProblem<A> problem;
    problem.arm = &arm_;
    problem.target = palm_in_root;
    problem.rest = arm_.rest();
    problem.orientation_weight = options_.orientation_weight;
    problem.rest_weight = options_.rest_weight;
    std::tie(problem.a, problem.b) = arm_.linear_constraints();
    problem.n = n;
    if (support_plane) problem.above = &*support_plane;
    const int above_rows = problem.above_rows();
    std::vector<double> heights(static_cast<std::size_t>(above_rows));
    Rng rng(options_.seed);
    Solution best;
    double best_score = std::numeric_limits<double>::infinity();
    bool out_of_time = false;
    for (int start = 0; start < options_.starts && !best.reachable; ++start) {
      if (start > 0 && std::chrono::steady_clock::now() >= deadline) {
        out_of_time = true;
        break;
      }
      std::vector<double> x(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) {
        const double first = first_start ? (*first_start)[k] : problem.rest[k];
        x[static_cast<std::size_t>(k)] = start == 0 ? std::clamp(first, lo[k], hi[k]) : lo[k] + rng.uniform() * (hi[k] - lo[k]);
      }
      detail::NloptHandle opt(NLOPT_LD_SLSQP, static_cast<unsigned>(n));
      nlopt_set_lower_bounds(opt.get(), lo.data());
      nlopt_set_upper_bounds(opt.get(), hi.data());
      nlopt_set_min_objective(opt.get(), &detail::ArmIkProblem<A>::nlopt_objective, &problem);
      if (problem.a.rows() > 0) {
        const std::vector<double> tol(static_cast<std::size_t>(problem.a.rows()), 1e-8);
        nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(problem.a.rows()), &detail::ArmIkProblem<A>::nlopt_constraints,
                                         &problem, tol.data());
      }
      if (above_rows > 0) {
        const std::vector<double> tol(static_cast<std::size_t>(above_rows), 1e-6);
        nlopt_add_inequality_mconstraint(opt.get(), static_cast<unsigned>(above_rows), &detail::ArmIkProblem<A>::nlopt_above, &problem, tol.data());
      }
      nlopt_set_ftol_abs(opt.get(), 1e-12);
      nlopt_set_xtol_rel(opt.get(), 1e-8);
      nlopt_set_maxeval(opt.get(), options_.max_evaluations);
      nlopt_set_maxtime(opt.get(), std::max(1e-4, std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count()));
      double f = 0.0;
      const nlopt_result r = nlopt_optimize(opt.get(), x.data(), &f);
      out_of_time = out_of_time || r == NLOPT_MAXTIME_REACHED;
      Solution s;
      s.joints = Eigen::Map<const Joints>(x.data(), n).cwiseMax(lo).cwiseMin(hi);
      s.reached = arm_.end_effector(s.joints);
      s.position_error = (s.reached.translation() - palm_in_root.translation()).norm();
      s.orientation_error = Eigen::AngleAxisd(s.reached.linear() * palm_in_root.linear().transpose()).angle();
      s.solver_status = static_cast<int>(r);
      bool within_constraints = problem.a.rows() == 0 || ((problem.a * s.joints.template cast<double>() - problem.b).maxCoeff() <= 1e-6);
      if (above_rows > 0) {
        problem.heights(heights.data(), s.joints);
        s.below_support = *std::max_element(heights.begin(), heights.end());
        within_constraints = within_constraints && s.below_support <= 5e-4;
      }
      s.reachable = within_constraints && s.position_error <= options_.position_tolerance && s.orientation_error <= options_.orientation_tolerance;
      const double score = s.position_error / options_.position_tolerance + s.orientation_error / options_.orientation_tolerance;
      if (s.reachable || score < best_score) {
        best = s;
        best_score = score;
      }
    }
    best.evaluations = problem.evaluations;
    best.deadline_hit = out_of_time;
    if (best.reachable) {
      best.manipulability = manipulability(arm_.jacobian(best.joints));
      if (options_.joint_limit_factor) best.manipulability *= joint_limit_factor(best.joints, lo, hi);
    } else {
      best.manipulability = 0.0;
      best.reason = "unreachable: closest pose " + std::to_string(best.position_error * 1e3) + " mm and " +
                    std::to_string(best.orientation_error) + " rad away (tolerances " + std::to_string(options_.position_tolerance * 1e3) +
                    " mm, " + std::to_string(options_.orientation_tolerance) + " rad)";
      if (best.below_support > 5e-4) best.reason += "; the arm " + std::to_string(best.below_support * 1e3) + " mm below the table";
    }
    best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return best;
  }

 private:
  A arm_;
  ArmIkOptions options_;
};

}  // namespace trigrasp
