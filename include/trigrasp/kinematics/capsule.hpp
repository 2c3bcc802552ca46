// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The coarse collision model of hands and arms: segments with a radius (metres).
#pragma once

#include <Eigen/Core>

namespace trigrasp {

/// A segment with a radius (metres), in the frame its model states (a hand's palm frame, an
/// arm's root frame).
struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  const char* part = "";
};

}  // namespace trigrasp
