// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The hand IK's LocalSolver policy: what it is asked for one start, what it answers, and the
// default, NLopt's SLSQP. Link trigrasp::ik (NLopt).
#pragma once

#include "nlopt_handle.hpp"

#include <nlopt.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <vector>

namespace trigrasp {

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

}  // namespace trigrasp
