// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// IPOPT (the interior-point solver the paper's authors used) as HandIk's local solver:
//   trigrasp::HandIk<trigrasp::IcubRightHand, trigrasp::IpoptSolver> ik;
// The same formulation as SlsqpSolver: the same variables, bounds, objective, constraints and
// analytic gradients (HandIkProblem::all_constraints), the same starts; the Hessian of the
// Lagrangian by IPOPT's limited-memory quasi-Newton approximation (the problem gives no second
// derivatives). Optional: needs Debian's coinor-libipopt-dev (pkg-config ipopt), which trigrasp
// itself does not require; the benchmark trigrasp_bench_hand_ik compares the two when it is found.
// IPOPT's default linear solver (MUMPS, sequential) is not re-entrant: solve from one thread at
// a time.
#pragma once

#include "hand_ik.hpp"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <vector>

namespace trigrasp {

namespace detail {

/// One HandIkProblem start as an IPOPT TNLP (dense constraint Jacobian, C-style indices).
template <class Problem>
class IpoptHandIkNlp final : public Ipopt::TNLP {
 public:
  IpoptHandIkNlp(Problem& problem, std::vector<double>& x, const std::vector<double>& lower, const std::vector<double>& upper,
                 const LocalSolveLimits& limits)
      : problem_(problem), x_(x), lower_(lower), upper_(upper), limits_(limits),
        deadline_(std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                         std::chrono::duration<double>(std::max(1e-4, limits.seconds)))),
        equalities_(problem.equality_count(limits.pads_as_equalities)),
        constraints_(equalities_ + problem.inequality_count(limits.pads_as_equalities)) {}

  bool timed_out() const { return timed_out_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = static_cast<Ipopt::Index>(x_.size());
    m = constraints_;
    nnz_jac_g = n * m;
    nnz_h_lag = 0;  // limited-memory Hessian
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    std::copy(lower_.begin(), lower_.begin() + n, x_l);
    std::copy(upper_.begin(), upper_.begin() + n, x_u);
    for (Ipopt::Index k = 0; k < m; ++k) {
      g_l[k] = k < equalities_ ? 0.0 : -2e19;  // IPOPT reads below -1e19 as no bound
      g_u[k] = 0.0;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index, bool,
                          Ipopt::Number*) override {
    if (init_x) std::copy(x_.begin(), x_.begin() + n, x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = problem_.objective(x, nullptr);
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* grad) override {
    // The objective and its gradient in one pass; counted as one evaluation with eval_f's.
    problem_.objective(x, grad);
    --problem_.evaluations;
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    problem_.all_constraints(g, x, nullptr, limits_.pads_as_equalities);
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* row, Ipopt::Index* col,
                  Ipopt::Number* values) override {
    if (!values) {  // the structure: dense, row-major, as all_constraints lays it out
      for (Ipopt::Index i = 0; i < m; ++i) {
        for (Ipopt::Index j = 0; j < n; ++j) {
          row[i * n + j] = i;
          col[i * n + j] = j;
        }
      }
      return true;
    }
    scratch_.resize(static_cast<std::size_t>(m));
    problem_.all_constraints(scratch_.data(), x, values, limits_.pads_as_equalities);
    return true;
  }
  bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Index, const Ipopt::IpoptData*,
                             Ipopt::IpoptCalculatedQuantities*) override {
    timed_out_ = std::chrono::steady_clock::now() >= deadline_;
    return !timed_out_;  // false: IPOPT stops (User_Requested_Stop) with the current iterate
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*, const Ipopt::Number*,
                         Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    std::copy(x, x + n, x_.begin());
  }

 private:
  Problem& problem_;
  std::vector<double>& x_;
  const std::vector<double>& lower_;
  const std::vector<double>& upper_;
  LocalSolveLimits limits_;
  std::chrono::steady_clock::time_point deadline_;
  Ipopt::Index equalities_, constraints_;
  std::vector<double> scratch_;
  bool timed_out_ = false;
};

}  // namespace detail

/// HandIk's local solver by IPOPT. `max_evaluations` bounds IPOPT's iterations (each evaluates
/// the objective about once); the time limit is checked after every iteration.
struct IpoptSolver {
  double tolerance = 1e-7;  ///< IPOPT's "tol" (scaled KKT error)

  template <class Problem>
  LocalSolveOutcome operator()(Problem& problem, std::vector<double>& x, const std::vector<double>& lower, const std::vector<double>& upper,
                               const LocalSolveLimits& limits) const {
    // One application per thread: creating one registers every IPOPT option (about a millisecond).
    thread_local Ipopt::SmartPtr<Ipopt::IpoptApplication> app = [] {
      Ipopt::SmartPtr<Ipopt::IpoptApplication> a = IpoptApplicationFactory();
      a->Options()->SetIntegerValue("print_level", 0);
      a->Options()->SetStringValue("sb", "yes");  // no banner
      a->Options()->SetStringValue("hessian_approximation", "limited-memory");
      a->Options()->SetStringValue("mu_strategy", "adaptive");
      a->Initialize();
      return a;
    }();
    app->Options()->SetNumericValue("tol", tolerance);
    app->Options()->SetIntegerValue("max_iter", std::max(1, limits.max_evaluations));
    Ipopt::SmartPtr<detail::IpoptHandIkNlp<Problem>> nlp = new detail::IpoptHandIkNlp<Problem>(problem, x, lower, upper, limits);
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp)));
    const bool limit = status == Ipopt::Maximum_Iterations_Exceeded || status == Ipopt::Maximum_CpuTime_Exceeded || nlp->timed_out();
    return {static_cast<int>(status), limit, status == Ipopt::Maximum_CpuTime_Exceeded || nlp->timed_out()};
  }
};

}  // namespace trigrasp
