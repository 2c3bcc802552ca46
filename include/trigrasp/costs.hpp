// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The triplet costs of the paper (sec. III-B.2, III-B.3, problem (5)) as small policy types a
// user can replace, and the objective that composes them:
//
//   minimise d(T) + w s(T)   subject to   T force closure, T within the hand's finger spacing.
//
// - HandSizeCost, d(T) (eq. 3): k1 (a_max - a)^2 for a <= a_max, k2 a above it, with a the
//   triangle's area (m^2). Large triangles are preferred up to what the hand can span.
// - HandShapeCost, s(T) (eq. 4): with f = m - c(T) (m the desired number of counter-overlapping
//   pairs, c(T) the actual one), 0 when f = 0; when f > 0 the sum of the f smallest angular gaps
//   theta_ij - 2 atan(mu) of the pairs that do not counter-overlap (how far each is from doing
//   so); when f < 0 the sum of the |f| smallest 2 atan(mu) - theta_ij of the pairs that do.
//   Radians.
// - SpacingLimits: every pair of contacts between min_pair and max_pair metres apart, and at
//   least one pair closer than closest_pair_below (the iCub's thumb can oppose two close fingers).
//
// A size policy is any type with `double operator()(double area_m2) const`; a shape policy any
// type with `double operator()(const Triplet&, double mu, int desired_shape) const`.
#pragma once

#include "contact.hpp"
#include "detail/check.hpp"
#include "force_closure.hpp"
#include "icub_constants.hpp"
#include "spacing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <utility>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace trigrasp {


/// d(T), eq. 3. Defaults: the iCub's a_max; k1 = 1e5 m^-4 makes d(0) = 0.51, comparable to a
/// shape mismatch of half a radian; k2 = 1e3 m^-2 makes crossing a_max cost at least 2.25.
struct HandSizeCost {
  double a_max = kIcubMaxTriangleArea;  ///< m^2, > 0
  double k1 = 1e5;                      ///< m^-4, >= 0
  double k2 = 1e3;                      ///< m^-2, >= 0

  double operator()(double area) const {
    return area <= a_max ? k1 * (a_max - area) * (a_max - area) : k2 * area;
  }
  /// This cost for a hand whose triangles should stay within `area` m^2: the planner calls it
  /// with each hand's max_triangle_area() times CandidateSearchOptions::area_fraction. A cost
  /// policy without this member is used as it was made.
  HandSizeCost with_area_limit(double area) const {
    HandSizeCost c = *this;
    c.a_max = area;
    return c;
  }
  void validate() const {
    detail::require_positive("HandSizeCost", "a_max", a_max);
    detail::require_non_negative("HandSizeCost", "k1", k1);
    detail::require_non_negative("HandSizeCost", "k2", k2);
  }
};

/// s(T), eq. 4 (as the paper writes it; the authors' code also multiplied by |f|^3).
struct HandShapeCost {
  double operator()(const Triplet& t, double mu, int desired_shape) const {
    const int c = counter_overlap_count(t, mu);
    const int f = desired_shape - c;
    if (f == 0) return 0.0;
    const double limit = 2.0 * cone_half_angle(mu);
    std::array<double, 3> gaps{};
    int n = 0;
    for (const auto& [i, j] : kTripletPairs) {
      const double theta = opposition_angle(t[i].normal, t[j].normal);
      const bool overlapping = theta < limit;
      if (f > 0 && !overlapping) gaps[n++] = theta - limit;  // how far from overlapping
      if (f < 0 && overlapping) gaps[n++] = limit - theta;   // how far from not overlapping
    }
    for (int a = 1; a < n; ++a) {  // insertion sort of at most three gaps
      for (int b = a; b > 0 && gaps[b] < gaps[b - 1]; --b) std::swap(gaps[b], gaps[b - 1]);
    }
    double s = 0.0;
    for (int k = 0; k < std::min(n, std::abs(f)); ++k) s += gaps[k];
    return s;
  }
};


template <class P>
concept SizeCostPolicy = requires(const P& p, double area) {
  { p(area) } -> std::convertible_to<double>;
};
template <class P>
concept ShapeCostPolicy = requires(const P& p, const Triplet& t, double mu, int m) {
  { p(t, mu, m) } -> std::convertible_to<double>;
};

/// A shape-cost policy that also favours triplets near the object's top: ShapeCost's s(T) times
/// shape_weight, plus `weight` per metre that the contacts' mean height (along `up`, unit, in the
/// contacts' frame) lies below `top - band`. A hand that takes an object near its top comes from above and keeps
/// clear of what lies below and behind, which a single view does not show
/// (FallbackOptions::near_top_search). Units: metres; `weight` is in cost per metre (s is in radians).
template <ShapeCostPolicy ShapeCost = HandShapeCost>
struct NearTopPreference {
  ShapeCost shape{};
  double shape_weight = 1.0;  ///< multiplies ShapeCost's s (the planner moves GraspObjective::weight here)
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double top = 0.0;      ///< metres along `up`: the object's highest seen point
  double band = 0.015;   ///< metres below `top` where no penalty applies
  double weight = 10.0;  ///< per metre below the band

  /// How far (metres) the triplet's mean height lies below the band; 0 within it.
  double depth_below_band(const Triplet& t) const {
    const double height = (t[0].position + t[1].position + t[2].position).dot(up) / 3.0;
    return std::max(0.0, top - band - height);
  }
  double operator()(const Triplet& t, double mu, int desired_shape) const {
    return shape_weight * shape(t, mu, desired_shape) + weight * depth_below_band(t);
  }
};

/// A shape-cost policy for the search over the edges (FrontEndOptions::max_contact_curvature):
/// ShapeCost's s(T) times shape_weight, plus `penalty` when none of the triplet's contacts is at
/// one of `edges` (the edge contacts' positions, exactly as the searched set holds them). The
/// triplets off the edges were searched before; this search ranks those with an edge first,
/// so that the best it keeps are not the ones found already.
template <ShapeCostPolicy ShapeCost = HandShapeCost>
struct EdgePreference {
  ShapeCost shape{};
  double shape_weight = 1.0;          ///< multiplies ShapeCost's s (the planner moves GraspObjective::weight here)
  std::vector<Eigen::Vector3d> edges;  ///< contact positions
  double penalty = 100.0;             ///< above GraspObjective::fragile_penalty: a fragile edge triplet still ranks first

  bool has_edge(const Triplet& t) const {
    return std::any_of(t.begin(), t.end(), [&](const Contact& c) {
      return std::any_of(edges.begin(), edges.end(), [&](const Eigen::Vector3d& e) { return e == c.position; });
    });
  }
  double operator()(const Triplet& t, double mu, int desired_shape) const {
    return shape_weight * shape(t, mu, desired_shape) + (has_edge(t) ? 0.0 : penalty);
  }
};

/// Why a triplet is not a candidate.
enum class TripletVerdict : std::uint8_t { Feasible, OutsideSpacing, NotForceClosure, InvalidInput };

inline const char* to_string(TripletVerdict v) {
  switch (v) {
    case TripletVerdict::Feasible: return "feasible";
    case TripletVerdict::OutsideSpacing: return "outside the hand's finger spacing";
    case TripletVerdict::NotForceClosure: return "not force closure";
    case TripletVerdict::InvalidInput: return "invalid input";
  }
  return "unknown";
}

struct TripletEvaluation {
  TripletVerdict verdict = TripletVerdict::InvalidInput;
  double cost = std::numeric_limits<double>::infinity();  ///< d + w s (+ the fragile penalty); +inf unless feasible
  double size_cost = 0.0;                                 ///< d(T)
  double shape_cost = 0.0;                                ///< s(T), radians
  double area = 0.0;                                      ///< m^2
  int shape = 0;                                          ///< c(T), counter-overlapping pairs
  /// Feasible and still force closure with cones narrowed by GraspObjective::normal_error
  bool robust = false;
  bool feasible() const { return verdict == TripletVerdict::Feasible; }
};

/// Problem (5): cost d + w s under force closure and the spacing limits, for one desired shape.
template <SizeCostPolicy SizeCost = HandSizeCost, ShapeCostPolicy ShapeCost = HandShapeCost>
struct GraspObjective {
  double mu = 0.6;         ///< Coulomb friction coefficient (> 0); the paper used 0.6
  double weight = 1.0;     ///< w, per radian (>= 0)
  int desired_shape = 2;   ///< m, counter-overlapping pairs wanted, 0..3
  SizeCost size_cost{};
  ShapeCost shape_cost{};
  SpacingLimits spacing{};
  /// radians: how far the contacts' normals may be from the true ones. A feasible triplet that
  /// is not force closure with friction cones narrowed by this angle (half-angle atan(mu) - e;
  /// one such cone about an estimate lies inside the true cone of any normal within e of it)
  /// is fragile: it stays a candidate, so that an object with no robust triplet is still
  /// grasped, but its cost gains `fragile_penalty`, which puts it after the robust ones.
  /// 0: no such test.
  double normal_error = 0.08;
  double fragile_penalty = 10.0;  ///< added to a fragile triplet's cost (>= 0): it ranks after the robust ones while d + w s stays below this

  /// Throws std::invalid_argument naming the first bad parameter.
  void validate() const {
    detail::require_positive("GraspObjective", "mu", mu);
    if (!(normal_error >= 0.0 && normal_error < std::atan(mu)))
      detail::throw_invalid("GraspObjective", "normal_error", normal_error, "must be in [0, atan(mu)) radians");
    detail::require_non_negative("GraspObjective", "fragile_penalty", fragile_penalty);
    detail::require_non_negative("GraspObjective", "weight", weight);
    if (desired_shape < 0 || desired_shape > 3) {
      detail::throw_invalid("GraspObjective", "desired_shape", desired_shape, "must be 0, 1, 2 or 3");
    }
    if constexpr (requires { size_cost.validate(); }) size_cost.validate();
    spacing.validate();
  }

  /// Cheap checks first: spacing (a few distances), then force closure, then the costs.
  TripletEvaluation evaluate(const Triplet& t) const {
    TripletEvaluation e;
    if (!detail::triplet_input_ok(t, mu)) return e;
    if (!spacing.admits(t)) {
      e.verdict = TripletVerdict::OutsideSpacing;
      return e;
    }
    if (!is_force_closure(t, mu)) {
      e.verdict = TripletVerdict::NotForceClosure;
      return e;
    }
    e.verdict = TripletVerdict::Feasible;
    e.area = triangle_area(t);
    e.shape = counter_overlap_count(t, mu);
    e.size_cost = size_cost(e.area);
    e.shape_cost = shape_cost(t, mu, desired_shape);
    e.cost = e.size_cost + weight * e.shape_cost;
    e.robust = normal_error <= 0.0 || is_force_closure(t, std::tan(std::atan(mu) - normal_error));
    if (!e.robust) e.cost += fragile_penalty;
    return e;
  }

  /// How infeasible a triplet is, for searches that rank infeasible triplets (0 when feasible,
  /// +inf on invalid input). Inside the spacing limits: the friction angle it lacks, in radians
  /// (alpha* - atan(mu), to about 0.001 rad, pi/2 when no cone would do). Outside them: pi/2 plus
  /// the spacing violation in centimetres, so that any triplet the hand can span ranks first.
  double violation(const Triplet& t) const {
    if (!detail::triplet_input_ok(t, mu)) return std::numeric_limits<double>::infinity();
    const double spacing_violation = spacing.violation(t);
    if (spacing_violation > 0.0) return std::numbers::pi / 2.0 + 100.0 * spacing_violation;
    return std::max(0.0, -force_closure_margin(t, mu, 1e-3));
  }
};

/// The grasp objective of the search for a hand (any HandModel, trigrasp/hand/hand_model.hpp): its a_max and spacing, the given friction,
/// weight and desired shape.
template <class H>
GraspObjective<> objective_for(const H& hand, double mu, int desired_shape, double weight = 1.0) {
  GraspObjective<> o;
  o.mu = mu;
  o.weight = weight;
  o.desired_shape = desired_shape;
  o.size_cost.a_max = hand.max_triangle_area();
  o.spacing = hand.spacing();
  return o;
}

}  // namespace trigrasp
