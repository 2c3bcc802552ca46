// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The iCub hand's sizes that the front end and the search default to (metres, m^2).
#pragma once

namespace trigrasp {

/// Contact radius of the iCub fingertip pad (about 13 mm wide), metres: the paper's
/// "fingertip-sized" neighbourhood for normals.
inline constexpr double kIcubFingertipRadius = 0.0065;

/// Largest triangle area the iCub hand covers, m^2 (authors' implementation).
inline constexpr double kIcubMaxTriangleArea = 0.00225;

}  // namespace trigrasp
