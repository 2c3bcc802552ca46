// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The planner's options, grouped by the stage that reads them. Each group validates itself;
// the value written in a struct is the value the planner uses (there is no second layer of
// defaults), and "off" is a bool or an empty std::optional, never a magic number.
// Frames: the cloud is in the frame whose pose in the robot's root frame is `cloud_to_root`;
// the viewpoint is in the cloud's frame; `up` and everything returned are in the root frame.
// Units: metres, radians, seconds.
#pragma once

#include "../contact.hpp"
#include "../detail/check.hpp"
#include "../detail/parallel.hpp"
#include "../icub_constants.hpp"
#include "../ik/arm_ik.hpp"
#include "../ik/hand_ik_options.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace trigrasp {

/// Stages 1-2: which points of the cloud become contacts.
struct FrontEndOptions {
  double voxel_leaf = 0.01;                     ///< metres: the sampling grid
  double normal_radius = kIcubFingertipRadius;  ///< metres: PCA neighbourhood (the fingertip)
  int normal_min_neighbours = 5;                ///< fewer within normal_radius: no normal
  /// Metres: a sampled point is a contact only if a fingertip pad resting on it (its centre a
  /// fingertip radius out along the normal; the smallest fingertip_radius() of the hands) keeps
  /// at least that radius less this tolerance from every point of the cloud (pad_fits). It
  /// refuses normals wrong by much (a box's corner, a thin rim) and points lying below their
  /// neighbours under sensor noise, where a pad would stop on the neighbours first. Empty: no check.
  std::optional<double> pad_fit_tolerance = 0.002;
  /// Contacts whose surface variation (Normals::curvature, in [0, 1/3]) exceeds this are edges:
  /// a normal fitted across an edge, a rim or stray points points between the surfaces, and a
  /// grasp that counts on it fails on the true one. They are searched only by the last fallback
  /// (FallbackOptions; Grasp::on_edge), which runs whenever nothing off the edges gave a clear,
  /// robust grasp; the completion and the clearance surface keep them. A patch of points off
  /// its plane by an rms of s over a normal_radius r has a variation of about s^2 / (s^2 + r^2 / 2):
  /// 0.08 at r = 6.5 mm is s = 1.4 mm, three times the shared views' noise on a flat face.
  /// Empty: no contact is an edge.
  std::optional<double> max_contact_curvature = 0.08;
  /// The front end reads at most this many points per second of time_budget (and never fewer
  /// than min_points): a larger cloud is thinned to every k-th point, so that a short budget
  /// holds on a million points. Depends on the options and the point count only, never on
  /// timing. Empty: every point is read.
  std::optional<double> points_per_second = 5e5;
  std::size_t min_points = 5000;
  double max_extent = 3.0;  ///< metres: a larger cloud is refused (is it in millimetres?)

  /// k: the front end reads every k-th of `points` points (1: all of them).
  std::size_t thinning_step(std::size_t points, double time_budget) const {
    if (!points_per_second) return 1;
    const double allowed = std::max(static_cast<double>(min_points), *points_per_second * time_budget);
    if (static_cast<double>(points) <= allowed) return 1;
    return static_cast<std::size_t>(std::ceil(static_cast<double>(points) / allowed));
  }

  /// `w`: how the error names the group.
  void validate(const char* w = "FrontEndOptions") const {
    detail::require_positive(w, "voxel_leaf", voxel_leaf);
    detail::require_positive(w, "normal_radius", normal_radius);
    if (normal_min_neighbours < 3) detail::throw_invalid(w, "normal_min_neighbours", normal_min_neighbours, "must be at least 3");
    if (pad_fit_tolerance) detail::require_non_negative(w, "pad_fit_tolerance", *pad_fit_tolerance);
    if (max_contact_curvature) detail::require_non_negative(w, "max_contact_curvature", *max_contact_curvature);
    if (points_per_second) detail::require_positive(w, "points_per_second", *points_per_second);
    if (min_points < 3) detail::throw_invalid(w, "min_points", min_points, "must be at least 3");
    detail::require_positive(w, "max_extent", max_extent);
  }
};

/// The unseen side (trigrasp/planner/completion.hpp): the single view completed (a prism's
/// walls under its top's outline, otherwise by symmetry), its mirrored contacts for the hidden
/// back and the clearance surface.
struct CompletionOptions {
  /// With HandIkOptions::phalanx_clearance: keep the phalanges clear of the completed surface
  /// (the contacts and their mirrors) rather than of the view's ellipsoid, and measure the
  /// ranking's intrusion from it too.
  bool clearance_surface = true;
  /// Check each mirror against the view's depth image (ViewDepth): one more than voxel_leaf in
  /// front of the seen surface, or off the silhouette, is not the object's back and is left out.
  /// The depth image also moves the half turn's axis where the view's free space does not
  /// contradict it (free_space_centre): off, neither is done.
  bool check_mirrors = true;
  /// The mirrors are used only when at least this fraction of them is possible: below it the
  /// completion itself is wrong (a mug's handle, a lying banana).
  double min_possible_mirrors = 0.8;
  /// Metres: each mirror made by the half turn is moved this far out along its normal. The
  /// mirror errs by its axis' error twice over, and a finger aimed short of the true back still
  /// touches it, while one aimed beyond it goes in. (A prism's walls placed by its top outline,
  /// which errs by about a millimetre, move 1 mm: completion.hpp's kOutlineOutset.)
  double mirror_outset = 0.0025;

  /// `w`: how the error names the group.
  void validate(const char* w = "CompletionOptions") const {
    if (!(min_possible_mirrors >= 0.0 && min_possible_mirrors <= 1.0))
      detail::throw_invalid(w, "min_possible_mirrors", min_possible_mirrors, "must be in [0, 1]");
    if (!(mirror_outset >= 0.0 && mirror_outset < 0.05)) detail::throw_invalid(w, "mirror_outset", mirror_outset, "must be in [0, 0.05) metres");
  }
};

/// Stage 3: the triplet search (the searcher's own settings belong to the searcher object given
/// to the planner, e.g. Dpso::parameters).
struct CandidateSearchOptions {
  /// Radians: how far an estimated normal may be from the true one (GraspObjective::normal_error):
  /// triplets that stay force closure with every normal tilted by this much rank first.
  double normal_error = 0.08;
  double shape_weight = 1.0;  ///< w in d + w s
  /// d(T) favours triangles up to this fraction of each hand's max_triangle_area() (the paper: 1):
  /// at the hand's limit the fingers wrap round the object and go into it.
  double area_fraction = 0.5;
  std::vector<int> shapes;              ///< desired shapes to search; empty: those the hands realise
  std::size_t triplets_per_shape = 1;   ///< K, solved first
  /// Metres: the triplets kept per shape differ pairwise by more than this
  /// (SearchOptions::keep_separation), so that a triplet the hand cannot take is not followed by
  /// its neighbour one voxel over. 0: the plain best.
  double keep_separation = 0.02;
  double search_fraction = 0.5;  ///< of the budget left, for each search

  /// `w`: how the error names the group.
  void validate(double mu, const char* w = "CandidateSearchOptions") const {
    if (!(normal_error >= 0.0 && normal_error < std::atan(mu)))
      detail::throw_invalid(w, "normal_error", normal_error, "must be in [0, atan(mu)) radians");
    detail::require_non_negative(w, "shape_weight", shape_weight);
    if (!(area_fraction > 0.0 && area_fraction <= 1.0)) detail::throw_invalid(w, "area_fraction", area_fraction, "must be in (0, 1]");
    for (int s : shapes) {
      if (s < 0 || s > 3) detail::throw_invalid(w, "shapes", s, "each must be 0, 1, 2 or 3");
    }
    if (triplets_per_shape < 1) detail::throw_invalid(w, "triplets_per_shape", triplets_per_shape, "must be at least 1");
    detail::require_non_negative(w, "keep_separation", keep_separation);
    if (!(search_fraction > 0.0 && search_fraction < 1.0)) detail::throw_invalid(w, "search_fraction", search_fraction, "must be in (0, 1)");
  }
};

/// Stage 5: the arm that places the hand.
struct ArmStageOptions {
  ArmIkOptions ik{};
  /// When the arm reaches none of the hand's solutions: solve hand and arm together, from the
  /// arm's closest approach (the palm then goes where the arm puts it).
  bool joint_hand_arm = true;

  /// `w`: how the error names the group (its own options are all valid; ArmIkOptions names itself).
  void validate([[maybe_unused]] const char* w = "ArmStageOptions") const { ik.validate(); }
};

/// The pre-grasp and approach of the grasps the arm reaches (trigrasp/planner/approach.hpp): a
/// grasp whose straight approach goes into the completed object, or whose pre-grasp the arm does
/// not reach, ranks after those whose approach is clear. Planned in ranking order, `grasps` at a
/// time, until the best-ranked one has a clear approach. When enabled, the stages before it stop
/// 5% of PlanOptions::time_budget early, so that a plan cut by its deadline still has pre-grasps.
struct ApproachOptions {
  bool enabled = true;
  std::size_t grasps = 4;    ///< pre-grasps planned at a time (at least this many, when there are)
  double distance = 0.05;    ///< metres the palm backs off along the approach
  double opening = 0.5;      ///< of the way from the grasp's joints to the limits that open the hand
  double path_step = 0.005;  ///< metres of palm travel between the path's samples

  /// `w`: how the error names the group.
  void validate(const char* w = "ApproachOptions") const {
    if (grasps < 1) detail::throw_invalid(w, "grasps", grasps, "must be at least 1");
    detail::require_positive(w, "distance", distance);
    if (!(opening >= 0.0 && opening <= 1.0)) detail::throw_invalid(w, "opening", opening, "must be in [0, 1]");
    detail::require_positive(w, "path_step", path_step);
    if (distance / path_step > 1000.0) detail::throw_invalid(w, "path_step", path_step, "must be at least distance / 1000");
  }
};

/// Stage 6: the order of the grasps.
struct RankingOptions {
  double cost_tie = 0.05;  ///< hand IK costs this close count as equal (then manipulability)
  /// Metres: grasps whose palm or phalanges go deeper into the completed object rank after those
  /// that stay clear, and send the plan on to the fallbacks. The completed object is larger than
  /// the true one where it is guessed: its hidden contacts stand CompletionOptions::mirror_outset
  /// (2.5 mm) out, and the seen contacts lie within about 1 mm of the surface. On the corpus's
  /// tuning split 3 to 4 mm passed most on the true meshes (0.5 mm: the plan went on to worse
  /// fallbacks for grasps that held); benchmarks/README.md.
  double max_intrusion = 0.0035;
  /// Metres any capsule of the hand or the arm (pads included) may go below the support plane
  /// (PlanOptions::support_plane): deeper, the grasp is not usable (the iCub's forearm is held to
  /// 0.5 mm by the arm IK itself). Apart from max_intrusion: the table is given, the object's
  /// hidden side only guessed. 2 mm, as deep as the judge on the true scene lets any capsule go
  /// below the table (eval::JudgeOptions::max_below_table); 0.5 mm refused grasps that held.
  double max_below_table = 0.002;
  /// Refuse grasps deeper than max_intrusion: when none is clear the result is no grasp, with
  /// the shallowest intrusion in the reason. Off: the shallowest is returned, marked by
  /// Grasp::clear, for callers that judge it themselves.
  bool require_clear = false;
  /// Optional grasp quality (e.g. the Ferrari-Canny epsilon of trigrasp/quality.hpp), root frame.
  std::function<double(const Triplet&, double mu)> quality;

  /// `w`: how the error names the group.
  void validate(const char* w = "RankingOptions") const {
    detail::require_non_negative(w, "cost_tie", cost_tie);
    if (std::isnan(max_intrusion)) detail::throw_invalid(w, "max_intrusion", max_intrusion, "must not be NaN");
    if (std::isnan(max_below_table)) detail::throw_invalid(w, "max_below_table", max_below_table, "must not be NaN");
  }
};

/// The fallback ladder (trigrasp/planner/candidates.hpp): sources of further candidates, each
/// tried only while no usable grasp that stays clear and is robust is in hand, so a plan whose
/// first triplets hold never pays for them. All on by default: on the corpus's tuning split they
/// take the grasps that hold from about a third of the trials to more than half (benchmarks/README.md).
struct FallbackOptions {
  /// More triplets per shape kept from the first search and solved next.
  std::size_t reserve_triplets_per_shape = 2;
  /// Search again over the contacts and their mirrors on the hidden back (for an object the view
  /// cannot be grasped on alone: a box showing no two opposite faces). Not used when the view
  /// contradicts the mirror (CompletionOptions::min_possible_mirrors).
  bool hidden_contacts = true;
  /// Search again favouring triplets near the view's top (NearTopPreference): a hand that takes
  /// an object near its top keeps clear of what the view does not show below and behind it (a
  /// mug's inside). Not used without a vertical (`up` or `support_plane`).
  bool near_top_search = true;
  double near_top_band = 0.015;   ///< metres below the view's top where no penalty applies
  double near_top_weight = 10.0;  ///< cost per metre below the band (d and s are of order 0.1-1)

  /// No fallback: the first search's triplets only, then those with an edge contact
  /// (FrontEndOptions::max_contact_curvature; faster when they fail, fails more often). The other
  /// members stay as they are.
  void turn_off() {
    reserve_triplets_per_shape = 0;
    hidden_contacts = false;
    near_top_search = false;
  }

  /// `w`: how the error names the group.
  void validate(const char* w = "FallbackOptions") const {
    if (reserve_triplets_per_shape > 100) detail::throw_invalid(w, "reserve_triplets_per_shape", reserve_triplets_per_shape, "must be at most 100");
    detail::require_non_negative(w, "near_top_band", near_top_band);
    detail::require_non_negative(w, "near_top_weight", near_top_weight);
  }
};

struct PlanOptions {
  // The scene.
  Eigen::Isometry3d cloud_to_root = Eigen::Isometry3d::Identity();  ///< pose of the cloud's frame in the root frame
  std::string root_frame = "root_link";  ///< the root frame's name (the iCub's), given back as PlanResult::frame
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();              ///< sensor position, cloud frame (orients normals)
  /// Root frame, unit: the upward normal of the support the object stands on (the iCub's root
  /// frame has z up). The hidden back is then a prism's walls under its seen top's outline, or
  /// the half turn of the view about a vertical axis, which keeps heights; empty: the point
  /// reflection through its centre (an object held in the air).
  std::optional<Eigen::Vector3d> up = Eigen::Vector3d::UnitZ();
  /// Root frame: the table (or any support) the object stands on, normal.dot(x) + offset = 0
  /// with a unit normal pointing up, away from the table. When set, no capsule of the hand
  /// (pads included) may go more than RankingOptions::max_below_table below it, at the grasp or
  /// along the approach (such a grasp is not usable), and its normal is the vertical the
  /// completion uses in place of `up`. Empty: nothing is known below the object.
  std::optional<Eigen::Hyperplane<double, 3>> support_plane;
  /// The upward direction the completion uses: the support plane's normal, else `up`.
  std::optional<Eigen::Vector3d> vertical() const {
    if (support_plane) return Eigen::Vector3d(support_plane->normal());
    return up;
  }
  double mu = 0.6;  ///< Coulomb friction coefficient

  // The run.
  std::uint64_t seed = 1;
  double time_budget = 1.0;  ///< seconds, whole plan; the best so far when it runs out
  unsigned threads = 0;      ///< search and IK workers; 0: one per core (at most detail::kMaxThreads)

  // The stages.
  FrontEndOptions front_end{};
  CompletionOptions completion{};
  CandidateSearchOptions search{};
  /// The planner's hand IK keeps the palm and phalanges clear of the completed view
  /// (phalanx_clearance on; HandIkOptions alone leaves it off): on the corpus's tuning objects it
  /// more than doubles the grasps that hold, for about 40% more time. Its pads are aimed 1 mm
  /// short of the contacts (pad_standoff; 0 in HandIkOptions alone): a finger aimed short closes
  /// the rest of the way, one aimed beyond the surface cannot get there, and a contact voxel's
  /// point lies on or inside a convex surface and a sensor's noise is of that order.
  HandIkOptions hand_ik = [] {
    HandIkOptions o;
    o.phalanx_clearance = true;
    o.pad_standoff = 0.001;
    return o;
  }();
  ArmStageOptions arm{};
  ApproachOptions approach{};
  RankingOptions ranking{};
  FallbackOptions fallbacks{};

  /// Throws std::invalid_argument naming the first bad option.
  void validate() const {
    const char* w = "PlanOptions";
    if (!cloud_to_root.matrix().allFinite() || std::abs(cloud_to_root.linear().determinant() - 1.0) > 1e-6)
      detail::throw_invalid(w, "cloud_to_root", "non-rigid", "must be a finite rigid transform");
    if (!viewpoint.allFinite()) detail::throw_invalid(w, "viewpoint", "non-finite", "must be finite");
    if (up && (!up->allFinite() || std::abs(up->norm() - 1.0) > 1e-6)) detail::throw_invalid(w, "up", up->norm(), "must be a unit vector");
    if (support_plane && (!support_plane->coeffs().allFinite() || std::abs(support_plane->normal().norm() - 1.0) > 1e-6))
      detail::throw_invalid(w, "support_plane", support_plane->normal().norm(), "must be finite with a unit normal");
    detail::require_positive(w, "mu", mu);
    detail::require_duration(w, "time_budget", time_budget);
    if (threads > detail::kMaxThreads) detail::throw_invalid(w, "threads", threads, "must be at most 256 (0: one per core)");
    front_end.validate("PlanOptions::front_end");
    completion.validate("PlanOptions::completion");
    search.validate(mu, "PlanOptions::search");
    hand_ik.validate();
    arm.validate("PlanOptions::arm");
    approach.validate("PlanOptions::approach");
    ranking.validate("PlanOptions::ranking");
    fallbacks.validate("PlanOptions::fallbacks");
  }
};

}  // namespace trigrasp
