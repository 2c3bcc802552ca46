// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Contacts and triplets, and the plain geometry of a triplet: its triangle's area, the
// counter-overlap of its friction cones and its grasp shape class (paper sec. III-B).
//
// Convention: a contact's `normal` is the OUTWARD unit surface normal n (away from the object,
// toward the camera for a single view). The finger pushes along -n; its friction cone has its
// apex at the contact, its axis along -n and half-angle atan(mu). Positions in metres, in the
// cloud's frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace trigrasp {

struct Contact {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< metres, cloud frame
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< outward unit normal; the finger pushes along -normal
};

/// Three contacts, one per finger (which finger is decided later, by the hand IK).
using Triplet = std::array<Contact, 3>;

/// The friction cone's half-angle for a Coulomb coefficient mu, radians.
inline double cone_half_angle(double mu) { return std::atan(mu); }

/// Area of the triangle of the three contact positions, square metres.
inline double triangle_area(const Triplet& t) {
  return 0.5 * (t[1].position - t[0].position).cross(t[2].position - t[0].position).norm();
}

/// theta_ij = pi - acos(n_i . n_j): the angle between n_i and -n_j, i.e. how far the two
/// cones' axes are from pointing straight at each other, radians in [0, pi].
inline double opposition_angle(const Eigen::Vector3d& ni, const Eigen::Vector3d& nj) {
  return std::numbers::pi - std::acos(std::clamp(ni.dot(nj), -1.0, 1.0));
}

/// Cones i and j counter-overlap when theta_ij < 2 atan(mu) (paper sec. III-B.3).
inline bool counter_overlap(const Eigen::Vector3d& ni, const Eigen::Vector3d& nj, double mu) {
  return opposition_angle(ni, nj) < 2.0 * cone_half_angle(mu);
}

/// The pairs of a triplet, in a fixed order: (0,1), (0,2), (1,2).
inline constexpr std::array<std::array<int, 2>, 3> kTripletPairs = {{{0, 1}, {0, 2}, {1, 2}}};

/// c(T): the number of counter-overlapping pairs of cones, 0..3.
inline int counter_overlap_count(const Triplet& t, double mu) {
  int c = 0;
  for (const auto& [i, j] : kTripletPairs) c += counter_overlap(t[i].normal, t[j].normal, mu) ? 1 : 0;
  return c;
}

/// The grasp shape class of a force-closure triplet (paper Fig. 3): shape_c has c
/// counter-overlapping pairs. The same number as counter_overlap_count.
inline int shape_class(const Triplet& t, double mu) { return counter_overlap_count(t, mu); }

}  // namespace trigrasp
