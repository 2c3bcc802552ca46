// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Joint names for the reports: a model's own, or numbered ones for a model that names none.
#pragma once

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace trigrasp::detail {

/// `names` (any range of things convertible to std::string) as strings.
template <class Names>
std::vector<std::string> as_strings(const Names& names) {
  return std::vector<std::string>(names.begin(), names.end());
}

/// "joint_0", "joint_1", ... for `count` joints.
inline std::vector<std::string> numbered_joint_names(Eigen::Index count) {
  std::vector<std::string> names;
  for (Eigen::Index j = 0; j < count; ++j) {
    std::string name = "joint_";  // appended: GCC 12 warns falsely on "literal" + std::string
    name += std::to_string(j);
    names.push_back(std::move(name));
  }
  return names;
}

}  // namespace trigrasp::detail
