// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A link in standard Denavit-Hartenberg form, for fingers and arms alike. Metres and radians.
#pragma once

#include <Eigen/Geometry>
#include <cmath>

namespace trigrasp {

/// One standard DH link: T = Rz(theta) Tz(d) Tx(a) Rx(alpha), theta = offset + coupling . q.
struct DhLink {
  double a = 0.0, d = 0.0, alpha = 0.0, offset = 0.0;
};

inline Eigen::Isometry3d dh_transform(const DhLink& l, double theta) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(l.alpha), sa = std::sin(l.alpha);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() << ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca;
  t.translation() << l.a * ct, l.a * st, l.d;
  return t;
}

}  // namespace trigrasp
