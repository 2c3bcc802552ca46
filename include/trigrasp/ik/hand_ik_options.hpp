// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The hand IK's options and its answer (ik/hand_ik.hpp). Metres, radians, seconds.
#pragma once

#include "../detail/check.hpp"
#include "../detail/zero_or_empty.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <limits>
#include <string>

namespace trigrasp {

struct HandIkOptions {
  double position_tolerance = 1e-3;  ///< metres: pad centre to target
  int starts = 3;                    ///< passes over the assignments (>= 1): the first from sampled starts (see start_samples), later ones from random joints, only while nothing succeeded
  bool all_assignments = true;       ///< try the 6 assignments (false: contact i on finger i only)
  /// Seconds for the whole triplet (> 0): an outer bound only. The counted limits (starts,
  /// max_evaluations, screening) end a solve long before it, so that the answer does not depend
  /// on the machine's load; a solve it does cut says so (HandIkSolution::deadline_hit).
  double time_budget = 1.0;
  int max_evaluations = 400;         ///< per start (SLSQP iterations evaluate once each)
  double xtol_rel = 1e-7;
  double ftol_abs = 1e-9;
  double palm_reach = 0.3;           ///< metres: the palm position is searched within this of the contacts' centroid
  std::uint64_t seed = 1;            ///< starts after the first are drawn from this
  int screening_evaluations = 10;    ///< per start before choosing which to finish (0: finish all)
  int screened_keep = 2;             ///< starts finished per pass after screening
  int screening_starts = 2;          ///< starts screened per assignment and pass
  /// Joint configurations sampled once, at construction, from which the first pass's starts are
  /// chosen: for each assignment, the `screening_starts` samples whose pads, moved rigidly onto
  /// the targets, land closest and push most against the normals (0: the first pass starts from
  /// mid-range joints). On the YCB views (trigrasp_bench_hand_ik) this raised the mean angle from
  /// 2.48 to 2.63 rad with fewer evaluations than the mid-range start.
  int start_samples = 1024;
  int min_passes = 1;                ///< passes made even after a success (more: a better optimum, slower)
  bool pads_as_equalities = true;    ///< pads exactly on the targets (9 equalities) rather than within the tolerance (3 inequalities)
  /// Metres (>= 0): each pad centre is aimed at its contact plus (fingertip_radius() + pad_standoff)
  /// along the contact's normal, so the pad stops this short of the sensed surface. A margin for
  /// the sensor's noise and for hands whose last phalanx capsule is wider than the pad: the iCub's
  /// is 0.5 mm wider, so a pad exactly on the surface already puts that capsule 0.5 mm into it.
  /// The planner's default is 1 mm (PlanOptions::hand_ik).
  double pad_standoff = 0.0;
  /// Keep the ends and midpoints of the phalanges' and the palm's capsules outside the object
  /// by their radii (not the capsules that end at a pad, which touch by design): outside the
  /// ellipsoid grown by the radius, or, when solve_all is given a SurfaceModel, at least a
  /// radius from that surface. Gradients in the finger joints by central differences of the
  /// capsules. Off by default in a bare HandIkOptions: the IK then fails on many triplets and
  /// takes longer (trigrasp_bench_pipeline --clearance). The planner turns it on, and solves
  /// those triplets again without it only when it finds no usable grasp that stays clear.
  bool phalanx_clearance = false;

  void validate() const {
    const char* w = "HandIkOptions";
    detail::require_positive(w, "position_tolerance", position_tolerance);
    if (starts < 1) detail::throw_invalid(w, "starts", starts, "must be at least 1");
    detail::require_duration(w, "time_budget", time_budget);
    if (max_evaluations < 1) detail::throw_invalid(w, "max_evaluations", max_evaluations, "must be at least 1");
    detail::require_positive(w, "xtol_rel", xtol_rel);
    detail::require_non_negative(w, "ftol_abs", ftol_abs);
    detail::require_positive(w, "palm_reach", palm_reach);
    if (screening_evaluations < 0) detail::throw_invalid(w, "screening_evaluations", screening_evaluations, "must not be negative");
    if (screened_keep < 1) detail::throw_invalid(w, "screened_keep", screened_keep, "must be at least 1");
    if (screening_starts < 1) detail::throw_invalid(w, "screening_starts", screening_starts, "must be at least 1");
    if (min_passes < 1) detail::throw_invalid(w, "min_passes", min_passes, "must be at least 1");
    if (start_samples < 0) detail::throw_invalid(w, "start_samples", start_samples, "must not be negative");
    detail::require_non_negative(w, "pad_standoff", pad_standoff);
  }
};

enum class HandIkStatus : std::uint8_t { Success, OutsideHandSpan, PositionNotReached, NotPushing, PalmInsideObject, Deadline };

inline const char* to_string(HandIkStatus s) {
  switch (s) {
    case HandIkStatus::Success: return "success";
    case HandIkStatus::OutsideHandSpan: return "the contacts are farther apart (or closer) than the hand's fingertips can be";
    case HandIkStatus::PositionNotReached: return "a fingertip cannot reach its contact";
    case HandIkStatus::NotPushing: return "a fingertip cannot push against its contact's normal";
    case HandIkStatus::PalmInsideObject: return "the palm cannot stay outside the object";
    case HandIkStatus::Deadline: return "the time budget ran out before any start finished";
  }
  return "unknown";
}

template <int N>
struct HandIkSolution {
  HandIkStatus status = HandIkStatus::Deadline;
  std::string reason;                        ///< empty on success
  Eigen::Isometry3d palm = Eigen::Isometry3d::Identity();  ///< palm frame in the contacts' frame
  Eigen::Matrix<double, N, 1> joints = detail::zero_or_empty<N, 1>();  ///< actuated, radians
  Eigen::VectorXd kinematic_joints;          ///< after coupling, radians
  std::array<int, 3> contact_of_finger{0, 1, 2};  ///< finger f touches contact contact_of_finger[f]
  std::array<Eigen::Vector3d, 3> pad_positions{};  ///< per finger, contacts' frame
  std::array<double, 3> position_error{};    ///< per finger, metres, pad centre to target
  std::array<double, 3> force_normal_angle{};  ///< per finger, radians between z_i and n_i (pi is ideal)
  double cost = std::numeric_limits<double>::infinity();  ///< sum_i (1 + z_i . n_i)
  double palm_level = 0.0;                   ///< the palm centre's ellipsoid level (> 1 outside)
  int solver_status = 0;                     ///< the local solver's status at the winning start (SlsqpSolver: an nlopt_result)
  int evaluations = 0;                       ///< objective evaluations over all starts
  int starts_run = 0;
  double seconds = 0.0;
  /// The time budget ended the solve (a start skipped or cut short): the answer may then depend
  /// on the machine's speed and load.
  bool deadline_hit = false;

  bool success() const { return status == HandIkStatus::Success; }
};

}  // namespace trigrasp
