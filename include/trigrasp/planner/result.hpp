// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// What the planner returns: the ranked grasps (root frame; metres, radians, seconds), the
// stage and reason when none is usable, and what each stage saw.
#pragma once

#include "../contact.hpp"
#include "../search/search.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace trigrasp {

/// A capsule of the hand's collision model (a segment with a radius, metres) placed in the root
/// frame: the hand as a grasp puts it, for a user's own collision checks and viewers.
struct PlacedCapsule {
  std::string part;  ///< "palm", or the finger the phalanx belongs to
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0.0;
  /// Metres it goes into the object as the planner completed it (as Grasp::intrusion measures;
  /// <= 0: clear); NaN for a distal capsule, whose pad touches the object by design.
  double depth = 0.0;
  /// Metres it goes below the support plane (PlanOptions::support_plane; <= 0: above it), pads
  /// included; NaN without a support plane.
  double table_depth = std::numeric_limits<double>::quiet_NaN();
};

/// Where the hand waits before a grasp, and whether the straight way in is clear (root frame;
/// trigrasp/planner/approach.hpp).
struct PreGrasp {
  /// False: not planned (no hand solution the arm reaches; ranked after a grasp whose approach is
  /// clear, ApproachOptions; the budget ran out; or approaches are off).
  bool planned = false;
  Eigen::Isometry3d palm_in_root = Eigen::Isometry3d::Identity();  ///< the grasp's palm backed off along approach_direction
  Eigen::Vector3d approach_direction = Eigen::Vector3d::Zero();   ///< unit: the palm moves along it into the grasp
  Eigen::VectorXd hand_joints;  ///< radians, the open pre-shape, within the joint limits
  Eigen::VectorXd arm_joints;   ///< radians (empty without an arm), solved from the grasp's
  bool reachable = false;       ///< the arm reaches palm_in_root (true without an arm)
  double arm_position_error = 0.0, arm_orientation_error = 0.0;
  double path_depth = 0.0;  ///< metres: the deepest any palm or phalanx capsule goes along the path (<= 0 clear)
  /// Metres the deepest capsule (pads included) goes below the support plane along the path
  /// (<= 0 clear; -inf without a support plane).
  double path_table_depth = -std::numeric_limits<double>::infinity();
  /// path_depth within RankingOptions::max_intrusion (or the grasp's own intrusion), and
  /// path_table_depth within RankingOptions::max_below_table.
  bool path_clear = false;
  bool clear = false;       ///< path_clear and reachable
  std::string reason;       ///< why the approach is not clear, or not planned
  std::vector<PlacedCapsule> hand_capsules;  ///< the hand at the pre-grasp, where arm_joints put it
};

/// One planned grasp, root frame.
struct Grasp {
  std::array<Contact, 3> contacts{};             ///< positions and outward normals
  std::array<std::size_t, 3> cloud_indices{};    ///< of the contacts in the caller's cloud
  /// The contact is on the view's hidden back (FallbackOptions::hidden_contacts): the mirror of the
  /// seen point that cloud_indices names.
  std::array<bool, 3> hidden{false, false, false};
  /// The contact (or the seen point it mirrors) is on an edge (FrontEndOptions::max_contact_curvature):
  /// found by the fallback search over every contact, or by the first search when fewer than 3
  /// contacts are off the edges (all are then searched at once).
  std::array<bool, 3> on_edge{false, false, false};
  int desired_shape = 0;                         ///< the search run that found it
  /// Found by the search near the top (FallbackOptions::near_top_search): its shape_cost and
  /// search_cost include NearTopPreference's penalty.
  bool near_top = false;
  int shape = 0;                                 ///< counter-overlapping pairs it has
  double size_cost = 0.0, shape_cost = 0.0, search_cost = 0.0;
  double force_closure_margin = 0.0;             ///< radians of friction angle to spare
  /// Force closure with every contact normal up to CandidateSearchOptions::normal_error off
  /// (TripletEvaluation::robust); a fragile grasp ranks after the clear robust ones.
  bool robust = true;
  std::optional<double> quality;                 ///< when RankingOptions::quality is set
  std::size_t manipulator = 0;                   ///< index in the manipulators given
  std::string manipulator_label, hand_name, arm_name;
  Eigen::Isometry3d palm_in_root = Eigen::Isometry3d::Identity();
  Eigen::VectorXd hand_joints, hand_kinematic_joints;  ///< radians: actuated, and after coupling
  std::vector<std::string> hand_joint_names;           ///< of hand_joints, the hand's own names
  double pad_radius = 0.0;    ///< metres: the fingertip pad's radius
  double pad_standoff = 0.0;  ///< metres: each pad centre was aimed pad_radius + pad_standoff out from its contact, along the normal
  std::array<int, 3> contact_of_finger{0, 1, 2};
  std::array<Eigen::Vector3d, 3> pad_positions{};      ///< fingertip pad centres, root frame
  std::array<double, 3> position_error{};              ///< metres, pad centre to target
  std::array<double, 3> force_normal_angle{};          ///< radians, pi is ideal
  double hand_ik_cost = 0.0;
  bool hand_ik_success = false;
  std::string hand_ik_reason;
  Eigen::VectorXd arm_joints;                          ///< radians (empty without an arm)
  std::vector<std::string> arm_joint_names;            ///< of arm_joints
  bool reachable = false;
  double arm_position_error = 0.0, arm_orientation_error = 0.0;
  double manipulability = 0.0;
  std::string arm_reason;
  /// Metres the palm and phalanx capsules (not the distal ones, whose pads touch) go into the
  /// completed single view: its ellipsoid, or with phalanx clearance (and CompletionOptions::clearance_surface) its
  /// surface (<= 0: clear).
  double intrusion = 0.0;
  bool clear = true;            ///< intrusion <= RankingOptions::max_intrusion
  /// Metres the deepest capsule of the hand (pads included) or the arm (arm_capsules) goes below
  /// the support plane (PlanOptions::support_plane), at the pose the arm reaches; <= 0: above it;
  /// -inf without one.
  double table_depth = -std::numeric_limits<double>::infinity();
  /// table_depth <= RankingOptions::max_below_table: a grasp under the table is not usable.
  bool above_table = true;
  bool clear_required = false;  ///< RankingOptions::require_clear: then only a clear grasp is usable
  /// Where arm_joints put the palm (the arm's forward kinematics; palm_in_root without an arm):
  /// within arm_position_error and arm_orientation_error of palm_in_root.
  Eigen::Isometry3d reached_palm_in_root = Eigen::Isometry3d::Identity();
  /// The hand's capsules (palm and phalanges) at hand_joints and reached_palm_in_root, root frame.
  std::vector<PlacedCapsule> hand_capsules;
  /// The arm's capsules at arm_joints (the iCub's forearm; none for an arm without a model of
  /// them, HasArmCapsules), root frame; their table_depth counts in table_depth.
  std::vector<PlacedCapsule> arm_capsules;
  PreGrasp pre_grasp;  ///< see PreGrasp::planned and ApproachOptions

  /// A pre-grasp was planned and its approach is not clear: ranks after the clear ones.
  bool approach_blocked() const { return pre_grasp.planned && !pre_grasp.clear; }
  bool usable() const { return hand_ik_success && reachable && above_table && (clear || !clear_required); }
};

enum class PlanStage : std::uint8_t { None, Sampling, Normals, Search, HandIk, ArmIk };

inline const char* to_string(PlanStage s) {
  switch (s) {
    case PlanStage::None: return "none";
    case PlanStage::Sampling: return "sampling";
    case PlanStage::Normals: return "normals";
    case PlanStage::Search: return "search";
    case PlanStage::HandIk: return "hand IK";
    case PlanStage::ArmIk: return "arm IK";
  }
  return "unknown";
}

struct PlanTimes {
  double sampling = 0, normals = 0, search = 0, hand_ik = 0, arm_ik = 0, total = 0;  ///< seconds
};

struct PlanResult {
  std::string frame;            ///< the root frame's name (PlanOptions::root_frame): every pose and point is in it
  /// PlanOptions::support_plane, as (a, b, c, d) with a x + b y + c z + d = 0 and (a, b, c) the
  /// unit upward normal; empty when none was given.
  std::optional<Eigen::Vector4d> support_plane;
  std::vector<Grasp> grasps;    ///< usable grasps first, in the ranking order; then the others (for diagnosis)
  PlanTimes seconds;
  PlanStage failed_stage = PlanStage::None;  ///< where it stopped when no grasp is usable
  std::string reason;                        ///< why no grasp is usable (empty when one is)
  bool deadline_hit = false;
  std::size_t cloud_points = 0;              ///< in the caller's cloud
  std::size_t thinning_step = 1;             ///< the front end read every k-th point (FrontEndOptions::thinning_step)
  std::size_t finite_points = 0, sampled_points = 0, contacts = 0;  ///< among the points read
  std::vector<SearchResult> searches;        ///< one per desired shape
  /// Sampled points with a valid normal left out because a pad resting on them would go into the
  /// cloud (FrontEndOptions::pad_fit_tolerance).
  std::size_t pad_misfits = 0;
  /// Sampled points left out because a pad resting on them would go below the support plane
  /// (PlanOptions::support_plane): they lie within a fingertip of the table.
  std::size_t table_misfits = 0;
  /// Contacts counted edges, searched only as the last fallback (FrontEndOptions::max_contact_curvature;
  /// when fewer than 3 others are left, every contact is searched at once).
  std::size_t edge_points = 0;
  /// Of the contacts' mirrors (hidden back), how many the view allows (CompletionOptions::check_mirrors);
  /// both 0 when no mirror was made.
  std::size_t mirrors = 0, possible_mirrors = 0;

  bool found() const { return !grasps.empty() && grasps.front().usable(); }
  const Grasp& best() const { return grasps.front(); }
};

}  // namespace trigrasp
