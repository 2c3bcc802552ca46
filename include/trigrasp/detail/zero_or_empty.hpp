// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Joint vectors of fixed or runtime size, for hands and arms alike.
#pragma once

#include <Eigen/Core>

namespace trigrasp {

namespace detail {
/// Zero for fixed sizes; empty (sized later) for Eigen::Dynamic.
template <int Rows, int Cols>
Eigen::Matrix<double, Rows, Cols> zero_or_empty() {
  if constexpr (Rows == Eigen::Dynamic || Cols == Eigen::Dynamic) return {};
  else return Eigen::Matrix<double, Rows, Cols>::Zero();
}
}  // namespace detail

}  // namespace trigrasp
