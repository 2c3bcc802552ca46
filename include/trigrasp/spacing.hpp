// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The finger-spacing limits a hand puts on a triplet of contacts (metres).
#pragma once

#include "contact.hpp"
#include "detail/check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trigrasp {

/// The hand's finger-spacing limits on a triplet. Defaults: the iCub hand (authors' numbers).
struct SpacingLimits {
  double min_pair = 0.01;            ///< metres: fingertips cannot be closer
  double max_pair = 0.08;            ///< metres: the hand cannot span more
  double closest_pair_below = 0.06;  ///< metres: at least one pair this close (inf: no such rule)

  bool operator==(const SpacingLimits&) const = default;

  bool admits(const Triplet& t) const {
    double closest = std::numeric_limits<double>::infinity();
    for (const auto& [i, j] : kTripletPairs) {
      const double d = (t[i].position - t[j].position).norm();
      if (!(d >= min_pair && d <= max_pair)) return false;
      closest = std::min(closest, d);
    }
    return closest < closest_pair_below;
  }
  /// How far (metres, summed over the rules) a triplet is outside the limits; 0 when admitted.
  double violation(const Triplet& t) const {
    double v = 0.0, closest = std::numeric_limits<double>::infinity();
    for (const auto& [i, j] : kTripletPairs) {
      const double d = (t[i].position - t[j].position).norm();
      v += std::max(0.0, d - max_pair) + std::max(0.0, min_pair - d);
      closest = std::min(closest, d);
    }
    return v + (closest < closest_pair_below ? 0.0 : closest - closest_pair_below + 1e-6);
  }
  void validate() const {
    detail::require_non_negative("SpacingLimits", "min_pair", min_pair);
    detail::require_positive("SpacingLimits", "max_pair", max_pair);
    if (!(min_pair < max_pair)) detail::throw_invalid("SpacingLimits", "min_pair", min_pair, "must be below max_pair");
    if (!(closest_pair_below > min_pair)) {
      detail::throw_invalid("SpacingLimits", "closest_pair_below", closest_pair_below, "must exceed min_pair");
    }
  }
};

}  // namespace trigrasp
