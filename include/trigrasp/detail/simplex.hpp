// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A small dense two-phase simplex method (Bland's rule, so it never cycles) for
//     maximise c^T x   subject to   A x = b,  x >= 0,  with b >= 0.
// Meant for the few-row problems of wrench-space tests (7 rows, tens to hundreds of columns).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <vector>

namespace trigrasp::detail {

enum class LpStatus { Optimal, Infeasible, Unbounded, IterationLimit };

struct LpResult {
  LpStatus status = LpStatus::Infeasible;
  double value = -std::numeric_limits<double>::infinity();
  Eigen::VectorXd x;
};

class DenseSimplex {
 public:
  static LpResult maximise(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& c,
                           double tol = 1e-11) {
    const Eigen::Index m = a.rows();
    const Eigen::Index n = a.cols();
    // Tableau: m constraint rows + 1 objective row; columns: n variables, m artificials, rhs.
    DenseSimplex s;
    s.tol_ = tol;
    s.t_ = Eigen::MatrixXd::Zero(m + 1, n + m + 1);
    s.t_.topLeftCorner(m, n) = a;
    s.t_.block(0, n, m, m).setIdentity();
    s.t_.topRightCorner(m, 1) = b;
    s.basis_.resize(static_cast<std::size_t>(m));
    for (Eigen::Index i = 0; i < m; ++i) s.basis_[static_cast<std::size_t>(i)] = n + i;
    s.rows_ = m;
    s.cols_ = n + m;

    // Phase 1: minimise the artificials' sum, i.e. reduced costs = -(column sums) over the rows.
    s.t_.row(m).setZero();
    for (Eigen::Index i = 0; i < m; ++i) {
      s.t_.row(m).head(n) -= s.t_.row(i).head(n);
      s.t_(m, n + m) -= s.t_(i, n + m);
    }
    LpResult out;
    if (!s.run(n + m)) {
      out.status = LpStatus::IterationLimit;
      return out;
    }
    if (-s.t_(m, n + m) > 1e-9 * std::max(1.0, b.cwiseAbs().maxCoeff())) return out;  // infeasible

    // Drive zero-level artificials out of the basis; a row with no real pivot is redundant.
    for (Eigen::Index i = 0; i < m; ++i) {
      if (s.basis_[static_cast<std::size_t>(i)] < n) continue;
      Eigen::Index j = 0;
      while (j < n && std::abs(s.t_(i, j)) <= tol) ++j;
      if (j < n) {
        s.pivot(i, j);
      } else {
        s.t_.row(i).setZero();
      }
    }
    // Phase 2 over the real variables only (artificial columns never re-enter).
    s.t_.row(m).setZero();
    s.t_.row(m).head(n) = -c.transpose();
    for (Eigen::Index i = 0; i < m; ++i) {
      const Eigen::Index j = s.basis_[static_cast<std::size_t>(i)];
      if (j < n && c[j] != 0.0) s.t_.row(m) += c[j] * s.t_.row(i);
    }
    const int rc = s.run(n);
    if (rc == 0) {
      out.status = LpStatus::IterationLimit;
      return out;
    }
    if (rc == 2) {
      out.status = LpStatus::Unbounded;
      return out;
    }
    out.status = LpStatus::Optimal;
    out.x = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i = 0; i < m; ++i) {
      const Eigen::Index j = s.basis_[static_cast<std::size_t>(i)];
      if (j < n) out.x[j] = s.t_(i, n + m);
    }
    out.value = c.dot(out.x);
    return out;
  }

 private:
  // Runs simplex iterations with entering columns among the first `allowed`. Returns 1 at the
  // optimum, 2 if unbounded, 0 at the iteration limit.
  int run(Eigen::Index allowed) {
    const Eigen::Index m = rows_;
    const Eigen::Index rhs = cols_;
    int degenerate_run = 0;
    for (int iter = 0; iter < 50 * static_cast<int>(cols_ + rows_); ++iter) {
      // Dantzig's rule (most negative reduced cost) for speed and stable pivots; after a long
      // run of degenerate pivots, Bland's rule (lowest index), which cannot cycle.
      const bool bland = degenerate_run > 2 * static_cast<int>(m);
      Eigen::Index enter = -1;
      double most_negative = -tol_;
      for (Eigen::Index j = 0; j < allowed; ++j) {
        if (t_(m, j) < most_negative) {
          enter = j;
          if (bland) break;
          most_negative = t_(m, j);
        }
      }
      if (enter < 0) return 1;
      // Ratio test; among (near-)ties the largest pivot element, for numerical stability.
      Eigen::Index leave = -1;
      double best = std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < m; ++i) {
        if (t_(i, enter) > pivot_tol_) {
          const double ratio = std::max(0.0, t_(i, rhs)) / t_(i, enter);
          if (leave < 0 || ratio < best - 1e-12) {
            best = ratio;
            leave = i;
          } else if (ratio <= best + 1e-12) {
            const bool better = bland ? basis_[static_cast<std::size_t>(i)] < basis_[static_cast<std::size_t>(leave)]
                                      : t_(i, enter) > t_(leave, enter);
            if (better) leave = i;
          }
        }
      }
      if (leave < 0) return 2;
      degenerate_run = best <= 1e-12 ? degenerate_run + 1 : 0;
      pivot(leave, enter);
    }
    return 0;
  }

  void pivot(Eigen::Index r, Eigen::Index c) {
    t_.row(r) /= t_(r, c);
    for (Eigen::Index i = 0; i < t_.rows(); ++i) {
      if (i != r && t_(i, c) != 0.0) t_.row(i) -= t_(i, c) * t_.row(r);
    }
    basis_[static_cast<std::size_t>(r)] = c;
  }

  Eigen::MatrixXd t_;
  std::vector<Eigen::Index> basis_;
  Eigen::Index rows_ = 0;
  Eigen::Index cols_ = 0;
  double tol_ = 1e-11;
  double pivot_tol_ = 1e-9;
};

}  // namespace trigrasp::detail
