// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// How far a hand goes into the object as the planner completed it: the ranking's measure.
#pragma once

#include "../geometry/ellipsoid.hpp"
#include "../arm/arm_model.hpp"
#include "../hand/hand_model.hpp"
#include "../ik/hand_ik.hpp"
#include "../ik/surface.hpp"
#include "result.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace trigrasp::detail {

/// How deep the capsule a-b of `radius` (root frame) goes into the ellipsoid (metres, along the
/// ray from its centre; <= 0: clear), or with `surface` into it (see capsule_depths).
inline double capsule_depth(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, const Ellipsoid& object, const SurfaceModel* surface) {
  double worst = -std::numeric_limits<double>::infinity();
  const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.002)));
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(k) / steps);
    if (surface) {
      worst = std::max(worst, radius - surface->bounded_signed_distance(p, surface->bandwidth()));
      continue;
    }
    const double r = (p - object.centre).norm();
    const double level = object.level(p);
    const double outside = level > 0.0 ? r * (1.0 - 1.0 / std::sqrt(level)) : -1.0;  // signed, along the ray
    worst = std::max(worst, radius - outside);
  }
  return worst;
}

/// How deep each capsule of `hand` at joints q, palm pose `palm`, goes into the ellipsoid
/// (metres, along the ray from its centre; <= 0: clear), in the order of hand.capsules(q). The
/// capsules that end at a pad centre touch the object by design: their depth is NaN (not checked).
/// With `surface`, the depth is measured from it instead of the ellipsoid: its signed distance,
/// bounded so that a capsule point beyond the sampled surface's edge counts outside
/// (SurfaceModel::bounded_signed_distance, with the samples' spacing, the voxel leaf).
template <class Hand>
std::vector<double> capsule_depths(const Hand& hand, const Eigen::VectorXd& joints, const Eigen::Isometry3d& palm, const Ellipsoid& object,
                                   const SurfaceModel* surface = nullptr) {
  const typename HandIk<Hand>::Joints q = joints;
  const auto tips = hand.fingertips(q);
  std::vector<double> depths;
  for (const Capsule& c : hand.capsules(q)) {
    if (is_pad_centre(c.a, tips) || is_pad_centre(c.b, tips)) depths.push_back(std::numeric_limits<double>::quiet_NaN());
    else depths.push_back(capsule_depth(palm * c.a, palm * c.b, c.radius, object, surface));
  }
  return depths;
}

/// A capsule's depth below `table` (metres; <= 0: above it): its radius less the height of its
/// lower end (a segment's lowest point is one of its ends).
inline double capsule_table_depth(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, const Eigen::Hyperplane<double, 3>& table) {
  return radius - std::min(table.signedDistance(a), table.signedDistance(b));
}

/// An arm's capsules at joints q (root frame; arm_capsules_of), with their depths into the object
/// and below the table (NaN without one).
template <class Arm>
std::vector<PlacedCapsule> placed_arm_capsules(const Arm& arm, const Eigen::VectorXd& joints, const Ellipsoid& object, const SurfaceModel* surface,
                                               const std::optional<Eigen::Hyperplane<double, 3>>& table) {
  std::vector<PlacedCapsule> placed;
  if (joints.size() != Arm::kJoints || !joints.allFinite()) return placed;
  for (const Capsule& c : arm_capsules_of(arm, Eigen::Matrix<double, Arm::kJoints, 1>(joints)))
    placed.push_back(PlacedCapsule{c.part, c.a, c.b, c.radius, capsule_depth(c.a, c.b, c.radius, object, surface),
                                   table ? capsule_table_depth(c.a, c.b, c.radius, *table) : std::numeric_limits<double>::quiet_NaN()});
  return placed;
}

/// How deep each capsule of `hand` at joints q, palm pose `palm`, goes below `table` (metres;
/// <= 0: above it), pads included, in the order of hand.capsules(q): its radius less the height
/// of its lower end (a segment's lowest point is one of its ends). `table`'s normal points up.
template <class Hand>
std::vector<double> capsule_table_depths(const Hand& hand, const Eigen::VectorXd& joints, const Eigen::Isometry3d& palm,
                                         const Eigen::Hyperplane<double, 3>& table) {
  const typename HandIk<Hand>::Joints q = joints;
  std::vector<double> depths;
  for (const Capsule& c : hand.capsules(q)) depths.push_back(capsule_table_depth(palm * c.a, palm * c.b, c.radius, table));
  return depths;
}

/// The deepest of capsule_table_depths (-inf without a table).
template <class Hand>
double table_depth(const Hand& hand, const Eigen::VectorXd& joints, const Eigen::Isometry3d& palm,
                   const std::optional<Eigen::Hyperplane<double, 3>>& table) {
  double worst = -std::numeric_limits<double>::infinity();
  if (table)
    for (const double d : capsule_table_depths(hand, joints, palm, *table)) worst = std::max(worst, d);
  return worst;
}

/// The hand's capsules at joints q placed by `palm` in the root frame, each with its depth into
/// the object (capsule_depths) and below the table (capsule_table_depths; NaN without a table).
template <class Hand>
std::vector<PlacedCapsule> placed_capsules(const Hand& hand, const Eigen::VectorXd& joints, const Eigen::Isometry3d& palm, const Ellipsoid& object,
                                           const SurfaceModel* surface, const std::optional<Eigen::Hyperplane<double, 3>>& table) {
  const typename HandIk<Hand>::Joints q = joints;
  const auto capsules = hand.capsules(q);
  const std::vector<double> depths = capsule_depths(hand, joints, palm, object, surface);
  const std::vector<double> below = table ? capsule_table_depths(hand, joints, palm, *table)
                                          : std::vector<double>(capsules.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<PlacedCapsule> placed;
  for (std::size_t k = 0; k < capsules.size(); ++k)
    placed.push_back(PlacedCapsule{capsules[k].part, palm * capsules[k].a, palm * capsules[k].b, capsules[k].radius, depths[k], below[k]});
  return placed;
}

/// The deepest of capsule_depths: how far the hand goes into the object (-inf with no capsule checked).
template <class Hand>
double capsule_intrusion(const Hand& hand, const Eigen::VectorXd& joints, const Eigen::Isometry3d& palm, const Ellipsoid& object,
                         const SurfaceModel* surface = nullptr) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const double d : capsule_depths(hand, joints, palm, object, surface)) {
    if (!std::isnan(d)) worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace trigrasp::detail
