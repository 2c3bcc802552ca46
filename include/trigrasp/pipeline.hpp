// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The planner (paper Fig. 1): cloud in, ranked grasps out.
//   1. voxel sampling of the cloud (leaf `voxel_leaf`);
//   2. normals at the sampled points only, each by PCA over its neighbourhood in the full cloud
//      (radius `normal_radius`), oriented toward the viewpoint: the answer is the one computing
//      every normal would give, for a few hundred PCAs instead of thousands;
//   3. the triplet search, one run per shape (in parallel, each with its own seed);
//   4. hand IK for every candidate triplet with every manipulator (hand + arm, e.g. the iCub's
//      right and left: with the paper's settings, 4 shapes x 1 triplet x 2 hands = 8 solutions);
//   5. arm IK to each palm pose, and the manipulability there; when the arm reaches none of the
//      hand's poses, hand and arm IK solved together from the arm's closest approach;
//   6. the ranked grasps, with the reason and the stage when there are none.
// Ranking (independent of thread timing): grasps whose hand IK succeeded and whose palm pose the
// arm reaches come first; among them, those whose palm and phalanges stay clear of the object
// (within `max_intrusion` of its ellipsoid, or with phalanx clearance of the completed surface;
// both complete the single view by symmetry) before those that do not, and among those that do
// not, the shallowest first; then by hand IK cost
// (sum_i 1 + z_i . n_i); when the best is clear, costs within `cost_tie` of it count as equal,
// and among those the highest manipulability comes first; remaining ties by candidate order
// (shape, then search rank) and manipulator order.
// Frames: the cloud is in the frame whose pose in the robot's root frame is `cloud_to_root`
// (identity: the cloud is in the root frame); the viewpoint is in the cloud's frame. Everything
// returned is in the root frame. Units: metres, radians, seconds.
// Thread safety: plan() has no shared state; several calls may run at once.
// Link trigrasp::ik (NLopt).
#pragma once

#include "arm/arm_model.hpp"
#include "arm/icub_arm.hpp"
#include "cloud/kdtree.hpp"
#include "costs.hpp"
#include "detail/parallel.hpp"
#include "detail/sort.hpp"
#include "force_closure.hpp"
#include "hand/hand_model.hpp"
#include "hand/icub_hand.hpp"
#include "ik/arm_ik.hpp"
#include "ik/hand_arm_ik.hpp"
#include "ik/hand_ik.hpp"
#include "normals.hpp"
#include "sampling.hpp"
#include "search/contact_set.hpp"
#include "search/dpso.hpp"
#include "search/shapes.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <span>
#include <tuple>
#include <unordered_map>

namespace trigrasp {

/// A hand on an arm. `palm_in_end_effector`: the hand's palm frame in the arm's end-effector
/// frame (identity for the iCub, whose arm ends at the hand frame).
template <class Hand, class Arm>
struct Manipulator {
  std::string label;
  Hand hand = Hand();
  Arm arm = Arm();
  Eigen::Isometry3d palm_in_end_effector = Eigen::Isometry3d::Identity();
};

/// A hand without an arm model (a Barrett hand on an arm of your own, a researcher comparing
/// hands): the arm stage is skipped, every palm pose counts as reachable, manipulability 1.
struct NoArm {};

/// The iCub's right and left hand and arm (arm hardware version V). With V2_5 the hands are the
/// iCub 2.5 URDF's too (IcubHandVersion::V2_5); otherwise iKin's 2014 hand.
template <IcubArmVersion V = IcubArmVersion::V1>
auto icub_manipulators() {
  constexpr IcubHandVersion hv = V == IcubArmVersion::V2_5 ? IcubHandVersion::V2_5 : IcubHandVersion::Ikin;
  using Right = IcubHand<Side::Right, hv>;
  using Left = IcubHand<Side::Left, hv>;
  return std::make_tuple(
      Manipulator<Right, IcubArm<Side::Right, V>>{"right", Right{}, IcubArm<Side::Right, V>{}, Eigen::Isometry3d::Identity()},
      Manipulator<Left, IcubArm<Side::Left, V>>{"left", Left{}, IcubArm<Side::Left, V>{}, Eigen::Isometry3d::Identity()});
}

/// The planner's default swarm: Dpso's defaults with a stagnation limit of 150 iterations.
inline DpsoParameters planner_swarm() {
  DpsoParameters p;
  p.stagnation_iterations = 150;
  return p;
}

/// The planner's default arm IK: ArmIk's defaults (the authors' 10 mm and 0.05 rad) with a
/// reach within 2 mm and 0.01 rad. The arm places the hand: a palm 10 mm or 0.05 rad (3.5 mm at
/// the fingertips, 70 mm out) from the planned pose moves the pads off their contacts by far
/// more than the hand IK's 1 mm, into the object or off it. With the tighter reach, a pose the
/// arm only nearly reaches goes to the hand-arm rounds, where the hand is solved again from the
/// pose the arm does reach. On the harness (trigrasp_eval --clearance --reserve 4 --hidden
/// --seeds 6, 288 trials) the successes rose by about 20: 152 to 172 in one pair of runs (apple
/// 44 to 48 of 48, orange 41 to 47; beside a start-selection change tried and dropped), and 159
/// (the previous code) to 170 without it; 1 mm and 0.005 rad gave the same. About 20% more
/// planning time.
inline ArmIkOptions planner_arm_ik() {
  ArmIkOptions a;
  a.position_tolerance = 0.002;
  a.orientation_tolerance = 0.01;
  // orientation_weight stays 0.04 m^2/rad^2, (0.002 m / 0.01 rad)^2: the two still weigh alike.
  return a;
}

struct PlanOptions {
  Eigen::Isometry3d cloud_to_root = Eigen::Isometry3d::Identity();  ///< pose of the cloud's frame in the root frame
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();              ///< sensor position, cloud frame (orients normals)
  /// Root frame: the upward normal of the support the object stands on (the iCub's root frame
  /// has z up). The hidden back's surface (the phalanx clearance's, hidden_contacts') is the
  /// seen contacts' half turn about the vertical line through the object, which keeps heights;
  /// zero: their point reflection through its centre, for an object held in the air (the
  /// ranking's ellipsoid always uses that: detail::complete_view).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double normal_radius = kIcubFingertipRadius;  ///< metres: PCA neighbourhood (the fingertip)
  int normal_min_neighbours = 5;
  double voxel_leaf = 0.01;                     ///< metres
  double mu = 0.6;                              ///< friction coefficient
  /// radians: how far an estimated normal may be from the true one (GraspObjective::normal_error).
  /// The search puts a triplet that is force closure only with cones wider than atan(mu) minus
  /// this angle after every triplet that stays force closure with all its normals tilted by up
  /// to this much; on an object with only such fragile triplets (a can seen from above, whose
  /// side grasps need most of the cone) they are still the candidates. PCA normals of a noisy
  /// single view err by a few degrees, more near edges. 0.08 (4.6 degrees: mu 0.6 searched as
  /// 0.50 first): on the harness (trigrasp_eval --clearance --reserve 4 --hidden) the grasps not
  /// force closure on the mesh fell from 12 to 5 and the successes rose from 70 to 78 of 144
  /// (0.05, 0.12, 0.16: 64, 79, 69); with the defaults from 15 to 25. 0: no such ranking.
  double normal_error = 0.08;
  double shape_weight = 1.0;                    ///< w in d + w s
  /// The hand-size cost d(T) favours triangles up to this fraction of the hand's largest
  /// (max_triangle_area; the paper: 1). The paper's failures were triplets too big for the hand;
  /// judged on the complete meshes, a triangle at the iCub's limit makes the fingers wrap round
  /// the object and go into it, and half of it gave the most grasps that stay clear
  /// (trigrasp_eval: 0.4-0.53 best, 1 worst).
  double area_fraction = 0.5;
  std::vector<int> shapes;                      ///< desired shapes to search; empty: those the hands realise
  std::size_t triplets_per_shape = 1;           ///< K
  /// More triplets per shape kept from the search and solved only when none of the first K
  /// gives a usable grasp that stays clear of the object and is robust (Grasp::robust; the hand
  /// cannot take the best triplet without going into the object, the arm cannot reach it, or it
  /// is force closure only if the normals are right): the next best ones are tried
  /// then, at the cost of their IK only where it is needed. Off by default, for speed: on the
  /// harness (trigrasp_eval --reserve 2) it raised the grasps that pass on the complete mesh from
  /// 14 to 31 of 144, and with phalanx clearance from 52 to 60, at about twice the planning time.
  std::size_t reserve_triplets_per_shape = 0;
  /// metres: the triplets kept per shape (the first K and the reserve) differ pairwise by more
  /// than this (SearchOptions::keep_separation: some contact of one is farther than it from
  /// every contact of the other), so that a triplet the hand cannot take is not followed by its
  /// neighbour one voxel over. Only the reserve feels it (with K = 1 the best is kept either
  /// way). On the harness (trigrasp_eval --clearance --reserve 4 --hidden --seeds 6, 288 trials)
  /// 0, 0.01, 0.02 and 0.03 gave 170, 176, 177 and 171 successes (the gelatin box 17 to 23 of
  /// 48 at 0.02), at no extra time. 0: the plain best K + reserve.
  double keep_separation = 0.02;
  std::uint64_t seed = 1;
  double time_budget = 1.0;                     ///< seconds, whole plan; the best so far when it runs out
  double search_fraction = 0.5;                 ///< of the budget left after normals, for the search
  unsigned threads = 0;                         ///< search and IK workers (0: hardware)
  double cost_tie = 0.05;                       ///< hand IK costs this close count as equal (then manipulability)
  int hand_arm_rounds = 2;                      ///< hand IK restarts from the arm's closest pose when it reaches none
  bool joint_hand_arm = true;                   ///< then, still none: solve hand and arm together
  double max_extent = 3.0;                      ///< metres: a larger cloud is refused (millimetres?)
  /// metres: grasps whose palm or phalanges go deeper into the object's ellipsoid (the single
  /// view completed by symmetry; with phalanx clearance its surface) rank after the grasps that
  /// stay clear, and send the plan on to the reserve and the further searches. Half a
  /// millimetre, well inside the 2 mm a judge on the true object allows, because the completed
  /// view is only near the truth: on the harness (trigrasp_eval --clearance --reserve 4 --hidden
  /// --near-top --seeds 6) 2 mm gave 208 of 288 and 0.5 mm 214 (the gelatin box 23 to 25 of 48,
  /// the banana 42 to 44, apple and orange one more each, none fewer; 0: 26 and 44 on those two);
  /// with the defaults 37 either way.
  double max_intrusion = 0.0005;
  /// Refuse grasps that go deeper than max_intrusion: they are then not usable, and when no
  /// grasp is clear the result is no grasp, with the shallowest intrusion in the reason. Off by
  /// default: the shallowest intruding grasp is returned (ranked after any clear one, and marked
  /// by Grasp::clear), for callers that judge it themselves.
  bool require_clear = false;
  /// With HandIkOptions::phalanx_clearance: keep the phalanges clear of the completed surface
  /// (the sampled contacts and their mirrors on the hidden side: ViewSymmetry) rather than of the
  /// ellipsoid, and measure the intrusion for the ranking from it too.
  bool clearance_surface = true;
  /// Contacts on the hidden back too: when the view's own triplets give no grasp that stays
  /// clear, usable and robust (or no force-closure triplet at all), the search runs again over the
  /// contacts and their mirrors (ViewSymmetry: the completion the clearance uses), and its
  /// triplets with a mirrored contact are solved. For an object the view cannot be grasped on
  /// alone (a box showing no two opposite faces). Off by default: on the harness it found
  /// grasps for all 24 gelatin-box trials (against 14) and judged on the meshes moved the
  /// successes from 73 to 78 of 144 with phalanx clearance and 4 reserve triplets (25 to 27
  /// without; the soup can's from 1 to 6 of 24), at twice the planning time (trigrasp_eval
  /// --hidden). Not used when the view contradicts the mirror (min_possible_mirrors): a mug's.
  bool hidden_contacts = false;
  /// Contacts near the top too: when the triplets solved so far (the first K, the reserve, the
  /// hidden back) give no grasp that stays clear, usable and robust, the search runs once more
  /// with each triplet's cost raised by near_top_weight per metre that its contacts' mean height
  /// (along `up`) lies below the view's highest contact less near_top_band
  /// (NearTopPreference), and its new triplets are solved. A hand that takes an object near its
  /// top comes from above and keeps clear of what lies below and behind, which the view does not
  /// show: a mug's inside, whose walls are seen only in part. A fallback rather than the search's
  /// own cost because it is wrong for objects gripped best round their middle: on the harness
  /// the same preference in the first search took the mug from 11 to 23 of 48 but the banana
  /// from 41 to 34 and the soup can from 9 to 2. Off by default, and not used with `up` zero.
  bool near_top_search = false;
  double near_top_band = 0.015;   ///< metres below the view's top where no penalty applies
  double near_top_weight = 10.0;  ///< cost per metre below the band (d and s are of order 0.1-1)
  /// metres: a sampled point is a contact only if a fingertip pad resting on it, its centre a
  /// fingertip radius out along the estimated normal, keeps at least that radius less this
  /// tolerance from every point of the cloud (pad_fits; the radius is the smallest
  /// fingertip_radius() of the manipulators). It refuses a normal wrong by much (at a box's
  /// corner, a thin rim) and, under sensor noise, a point lying below the seen points around it,
  /// where a pad would stop on those first. On the harness (trigrasp_eval --clearance --reserve 4
  /// --hidden --seeds 6, 288 trials) it raised the successes from 142 to 159; counting a pad
  /// misfit only when 2 or 3 points are too close gave 153 and 143. Negative: no check.
  double pad_fit_tolerance = 0.002;
  /// Contacts whose neighbourhood's surface variation (Normals::curvature, in [0, 1/3]) exceeds
  /// this are edges: the search leaves them out, and searches every contact again only when the
  /// others (the reserve, hidden back and near-top fallbacks included) give no clear, usable,
  /// robust grasp (Grasp::on_edge). A normal fitted across an edge (a can's rim, a box's corner)
  /// points between the faces, and the fingertip's true contact is on one of them: on the soup
  /// can's views the grasps not force closure on the mesh had one contact at 0.10-0.13, the side
  /// 0.01-0.03 under sensor noise. The completion and the clearance surface keep every contact.
  /// On the harness (trigrasp_eval --thorough --budget 3 --reserve 8 --normal-error 0.16
  /// --seeds 6): 0.06 gave 269 of 288 against 263 without (0.08: 263; 0.06 with no fallback:
  /// 267, the thin banana's flanks all counted edges, 41 of 48 against 46). 1/3 or more: none.
  double max_contact_curvature = 1.0;
  /// Check each mirrored contact against the view's depth image (ViewDepth): a mirror the view
  /// contradicts, more than voxel_leaf in front of the surface seen in its direction or off the
  /// object's silhouette, is left out of the hidden contacts and the clearance surface.
  bool check_mirrors = true;
  /// The hidden contacts are used only when at least this fraction of the mirrors is possible:
  /// below it the symmetry itself is wrong (a mug's handle, a lying banana), and even the
  /// possible mirrors are far from the true back.
  double min_possible_mirrors = 0.8;
  /// metres: each mirrored contact is moved this far out along its mirrored normal. The mirror
  /// errs by its axis' error twice over, and the two ways of erring are not alike: a finger aimed
  /// a little short of the true back still touches it, one aimed beyond it goes into the object
  /// (the judge allows a pad 5 mm off the surface, a capsule 2 mm into it). On the harness's best
  /// row (trigrasp_eval --clearance --reserve 4 --hidden --near-top --seeds 6): 236 of 288 with
  /// 2 mm, 212 without (the soup can 28 and 13 of 48, the gelatin box 33 and 20). With
  /// mirror_from_plane, whose mirrors lie a little farther in, 2.5 mm (below).
  double mirror_outset = 0.0025;
  /// Each mirror is made from its seen contact moved along its normal onto the plane fitted to
  /// its neighbourhood (Normals::plane_offset), not from the seen point itself. A seen point
  /// carries the sensor's depth noise whole, and its mirror carries it onto the back, where
  /// nothing seen corrects it: on the harness the pads beyond 5 mm of the mesh were on mirrors
  /// of points 2 mm out of the true surface. The plane lies a little inside a convex surface
  /// (rho^2 / (4 R) on a sphere), hence mirror_outset's extra 0.5 mm. The seen contacts stay
  /// where they were seen (moved too, the harness lost 11 trials). On the harness's thorough
  /// row with --seeds 6: 277 of 288 with a 2.5 mm outset, against 273 from the seen points with
  /// 2 mm (271 with 2.5 mm); from the planes with 2 and 3 mm, 273 and 275; with --seeds 9, 417
  /// of 432 against 408.
  bool mirror_from_plane = true;
  /// With phalanx clearance: a hand solution that goes into the object (deeper than
  /// max_intrusion) and that the arm does not reach at once is not sent through the hand-arm
  /// rounds and the joint solve until the whole plan (reserve, hidden back, near top) has found
  /// no clear grasp; then those tasks are solved again in full. Those rounds took about 60% of
  /// the IK time on a soup can's view, where nearly every triplet intrudes. With time enough the
  /// answer is the same; within a budget the time goes to the triplets that may stay clear. Only
  /// with a fallback that adds candidates (reserve, hidden_contacts, near_top_search): alone it
  /// would only solve the deferred hands twice (--clearance: median 69 to 98 ms, no gain). On
  /// the harness's best row (trigrasp_eval --clearance --reserve 4 --hidden --near-top --seeds 6)
  /// it alone gave 232 of 288 against 236 (noise), median plan 253 ms against 335; with the hand
  /// IK's six passes (--ik-starts 6), which the time saved pays for within 1 s, 242 (the soup can
  /// 33 of 48 against 28). Without phalanx clearance nothing is deferred.
  bool defer_intruding_reach = true;
  /// The front end (sampling, kd-tree, normals) reads at most this many points per second of
  /// time_budget (and never fewer than min_front_end_points): a larger cloud is thinned to every
  /// k-th point, so that a 20 ms budget holds on a million points (10,000 are read). Deterministic: it depends on
  /// the options and the point count only, never on timing. 0 turns thinning off.
  double front_end_points_per_second = 5e5;
  std::size_t min_front_end_points = 5000;
  /// The swarm of each shape's run. The planner stops a run after 150 iterations without a
  /// better triplet (Dpso's own default: 400): the hand and arm IK need the time, and on the
  /// shared views the lower limit changed the best triplet on 1 of 19 (mug_v0) while halving
  /// the search (trigrasp_bench_pipeline --stagnation).
  DpsoParameters swarm = planner_swarm();
  HandIkOptions hand_ik{};
  ArmIkOptions arm_ik = planner_arm_ik();
  /// Optional grasp quality (e.g. the Ferrari-Canny epsilon of trigrasp/quality.hpp), root frame.
  std::function<double(const Triplet&, double mu)> quality;

  /// k: the front end reads every k-th of `points` points (1: all of them).
  std::size_t thinning_step(std::size_t points) const {
    if (front_end_points_per_second <= 0.0) return 1;
    const double allowed = std::max(static_cast<double>(min_front_end_points), front_end_points_per_second * time_budget);
    if (static_cast<double>(points) <= allowed) return 1;
    return static_cast<std::size_t>(std::ceil(static_cast<double>(points) / allowed));
  }

  void validate() const {
    const char* w = "PlanOptions";
    if (!cloud_to_root.matrix().allFinite() || std::abs(cloud_to_root.linear().determinant() - 1.0) > 1e-6)
      detail::throw_invalid(w, "cloud_to_root", "non-rigid", "must be a finite rigid transform");
    if (!viewpoint.allFinite()) detail::throw_invalid(w, "viewpoint", "non-finite", "must be finite");
    if (!up.allFinite() || (up.norm() > 0.0 && std::abs(up.norm() - 1.0) > 1e-6))
      detail::throw_invalid(w, "up", up.norm(), "must be a unit vector or zero");
    detail::require_positive(w, "normal_radius", normal_radius);
    if (normal_min_neighbours < 3) detail::throw_invalid(w, "normal_min_neighbours", normal_min_neighbours, "must be at least 3");
    detail::require_positive(w, "voxel_leaf", voxel_leaf);
    detail::require_positive(w, "mu", mu);
    if (!(normal_error >= 0.0 && normal_error < std::atan(mu)))
      detail::throw_invalid(w, "normal_error", normal_error, "must be in [0, atan(mu)) radians");
    detail::require_non_negative(w, "shape_weight", shape_weight);
    if (std::isnan(max_contact_curvature))
      detail::throw_invalid(w, "max_contact_curvature", max_contact_curvature,
                            "must be a number (1/3 or more: no edges)");
    if (std::isnan(pad_fit_tolerance)) detail::throw_invalid(w, "pad_fit_tolerance", pad_fit_tolerance, "must be a number (negative: no check)");
    if (!(area_fraction > 0.0 && area_fraction <= 1.0)) detail::throw_invalid(w, "area_fraction", area_fraction, "must be in (0, 1]");
    for (int s : shapes) {
      if (s < 0 || s > 3) detail::throw_invalid(w, "shapes", s, "each must be 0, 1, 2 or 3");
    }
    detail::require_non_negative(w, "near_top_band", near_top_band);
    detail::require_non_negative(w, "near_top_weight", near_top_weight);
    if (!(min_possible_mirrors >= 0.0 && min_possible_mirrors <= 1.0))
      detail::throw_invalid(w, "min_possible_mirrors", min_possible_mirrors, "must be in [0, 1]");
    if (!(mirror_outset >= 0.0 && mirror_outset < 0.05))
      detail::throw_invalid(w, "mirror_outset", mirror_outset, "must be in [0, 0.05) metres");
    if (triplets_per_shape < 1) detail::throw_invalid(w, "triplets_per_shape", triplets_per_shape, "must be at least 1");
    if (reserve_triplets_per_shape > 100) detail::throw_invalid(w, "reserve_triplets_per_shape", reserve_triplets_per_shape, "must be at most 100");
    detail::require_duration(w, "time_budget", time_budget);
    if (threads > detail::kMaxThreads) detail::throw_invalid(w, "threads", threads, "must be at most 256 (0: one per core)");
    if (!(search_fraction > 0.0 && search_fraction < 1.0)) detail::throw_invalid(w, "search_fraction", search_fraction, "must be in (0, 1)");
    detail::require_non_negative(w, "cost_tie", cost_tie);
    detail::require_non_negative(w, "keep_separation", keep_separation);
    if (std::isnan(max_intrusion)) detail::throw_invalid(w, "max_intrusion", max_intrusion, "must not be NaN");
    if (hand_arm_rounds < 0) detail::throw_invalid(w, "hand_arm_rounds", hand_arm_rounds, "must be >= 0");
    detail::require_positive(w, "max_extent", max_extent);
    detail::require_non_negative(w, "front_end_points_per_second", front_end_points_per_second);
    if (min_front_end_points < 3) detail::throw_invalid(w, "min_front_end_points", min_front_end_points, "must be at least 3");
    swarm.validate();
    hand_ik.validate();
    arm_ik.validate();
  }
};

/// The planner's thorough settings, on top of `options`: the hand IK keeps the phalanges and
/// the palm clear of the view completed by symmetry; eight reserve triplets per shape, the hidden
/// back's contacts, the search near the top and the edges (max_contact_curvature 0.06) as
/// fallbacks; normals trusted to 0.16 rad (normal_error); six hand IK passes per triplet while
/// none succeeds (the deferred hand-arm rounds pay for them); the pads aimed 0.5 mm short of the
/// contacts (HandIkOptions::pad_standoff); and a budget of at least 3 s, which the fallbacks need
/// (a longer one of the caller's is kept). The harness's best row (trigrasp_eval --thorough;
/// trigrasp-plan --thorough): on 288 single views of six YCB objects (--seeds 6) 271-272 grasps
/// pass on the complete mesh, at a median plan of about 380 ms (269 without the standoff); the
/// same settings within 1 s passed 258 (the soup can's plans are cut short), the defaults 37.
inline PlanOptions thorough_options(PlanOptions options = {}) {
  options.hand_ik.phalanx_clearance = true;
  options.reserve_triplets_per_shape = 8;
  options.hidden_contacts = true;
  options.near_top_search = true;
  options.max_contact_curvature = 0.06;
  options.normal_error = 0.16;
  options.hand_ik.starts = 6;
  options.hand_ik.pad_standoff = 0.0005;
  options.time_budget = std::max(options.time_budget, 3.0);
  return options;
}

/// One planned grasp, root frame.
struct Grasp {
  std::array<Contact, 3> contacts{};             ///< positions and outward normals
  std::array<std::size_t, 3> cloud_indices{};    ///< of the contacts in the caller's cloud
  /// The contact is on the view's hidden back (PlanOptions::hidden_contacts): the mirror of the
  /// seen point that cloud_indices names.
  std::array<bool, 3> hidden{false, false, false};
  /// The contact (or the seen point it mirrors) is on an edge (PlanOptions::max_contact_curvature):
  /// found by the fallback search over every contact, or by the first search when fewer than 3
  /// contacts are off the edges (all are then searched at once).
  std::array<bool, 3> on_edge{false, false, false};
  int desired_shape = 0;                         ///< the search run that found it
  /// Found by the search near the top (PlanOptions::near_top_search): its shape_cost and
  /// search_cost include NearTopPreference's penalty.
  bool near_top = false;
  int shape = 0;                                 ///< counter-overlapping pairs it has
  double size_cost = 0.0, shape_cost = 0.0, search_cost = 0.0;
  double force_closure_margin = 0.0;             ///< radians of friction angle to spare
  /// Force closure with every contact normal up to PlanOptions::normal_error off
  /// (TripletEvaluation::robust); a fragile grasp ranks after the clear robust ones.
  bool robust = true;
  std::optional<double> quality;                 ///< when PlanOptions::quality is set
  std::size_t manipulator = 0;                   ///< index in the manipulators given
  std::string manipulator_label, hand_name, arm_name;
  Eigen::Isometry3d palm_in_root = Eigen::Isometry3d::Identity();
  Eigen::VectorXd hand_joints, hand_kinematic_joints;  ///< radians: actuated, and after coupling
  std::array<int, 3> contact_of_finger{0, 1, 2};
  std::array<Eigen::Vector3d, 3> pad_positions{};      ///< fingertip pad centres, root frame
  std::array<double, 3> position_error{};              ///< metres, pad centre to target
  std::array<double, 3> force_normal_angle{};          ///< radians, pi is ideal
  double hand_ik_cost = 0.0;
  bool hand_ik_success = false;
  std::string hand_ik_reason;
  Eigen::VectorXd arm_joints;                          ///< radians (empty without an arm)
  bool reachable = false;
  double arm_position_error = 0.0, arm_orientation_error = 0.0;
  double manipulability = 0.0;
  std::string arm_reason;
  /// Metres the palm and phalanx capsules (not the distal ones, whose pads touch) go into the
  /// completed single view: its ellipsoid, or with phalanx clearance (and clearance_surface) its
  /// surface (<= 0: clear).
  double intrusion = 0.0;
  bool clear = true;            ///< intrusion <= PlanOptions::max_intrusion
  bool clear_required = false;  ///< PlanOptions::require_clear: then only a clear grasp is usable

  bool usable() const { return hand_ik_success && reachable && (clear || !clear_required); }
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
  std::vector<Grasp> grasps;    ///< usable grasps first, in the ranking order; then the others (for diagnosis)
  PlanTimes seconds;
  PlanStage failed_stage = PlanStage::None;  ///< where it stopped when no grasp is usable
  std::string reason;                        ///< why no grasp is usable (empty when one is)
  bool deadline_hit = false;
  std::size_t cloud_points = 0;              ///< in the caller's cloud
  std::size_t thinning_step = 1;             ///< the front end read every k-th point (PlanOptions::thinning_step)
  std::size_t finite_points = 0, sampled_points = 0, contacts = 0;  ///< among the points read
  std::vector<SearchResult> searches;        ///< one per desired shape
  /// Sampled points with a valid normal left out because a pad resting on them would go into the
  /// cloud (PlanOptions::pad_fit_tolerance).
  std::size_t pad_misfits = 0;
  /// Contacts counted edges, searched only as the last fallback (PlanOptions::max_contact_curvature;
  /// when fewer than 3 others are left, every contact is searched at once).
  std::size_t edge_points = 0;
  /// Of the contacts' mirrors (hidden back), how many the view allows (PlanOptions::check_mirrors);
  /// both 0 when no mirror was made.
  std::size_t mirrors = 0, possible_mirrors = 0;

  bool found() const { return !grasps.empty() && grasps.front().usable(); }
  const Grasp& best() const { return grasps.front(); }
};

namespace detail {

template <class M>
concept HasArm = !std::is_same_v<decltype(std::declval<M>().arm), NoArm>;

/// The symmetry that completes a single view: a point p of the visible front stands for its
/// mirror on the hidden back. With an `axis` (unit, root frame: the support's upward normal) the
/// mirror is the half turn about the line through `centre` along it, which keeps every point's
/// height: exact for a body of revolution standing on the support (a can, a mug's body, a
/// fruit) and for a box, whatever the centre's height. With a zero axis it is the point
/// reflection through `centre` (exact for a sphere, a cylinder or a box in any pose).
struct ViewSymmetry {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();

  Eigen::Vector3d mirror_direction(const Eigen::Vector3d& d) const { return -d + 2.0 * d.dot(axis) * axis; }
  Eigen::Vector3d mirror(const Eigen::Vector3d& p) const { return centre + mirror_direction(p - centre); }
  /// A contact's mirror, moved `outset` metres out along its mirrored normal (PlanOptions::mirror_outset).
  Contact mirror(const Contact& c, double outset = 0.0) const {
    const Eigen::Vector3d normal = mirror_direction(c.normal);
    return {mirror(c.position) + outset * normal, normal};
  }
};

/// The view as the sensor saw it: for each direction from the viewpoint (cells of `cell` metres
/// at the view's mean range), the nearest range seen. It tells a point that could lie on the
/// object's hidden side (behind the seen surface) from one the view contradicts: in front of
/// the surface the sensor saw (free space), or off the object's silhouette, where the sensor
/// would have seen it. A mirror of the view that puts many points there is the wrong mirror.
class ViewDepth {
 public:
  ViewDepth() = default;
  /// `points`, `viewpoint` in one frame (root); `toward` the unit direction the sensor looks.
  ViewDepth(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& viewpoint, const Eigen::Vector3d& toward, double cell)
      : viewpoint_(viewpoint), toward_(toward), across_(toward.unitOrthogonal()), up_(toward.cross(across_)) {
    if (points.empty() || !(cell > 0.0)) return;
    double range = 0.0;
    for (const auto& p : points) range += (p - viewpoint).norm();
    range /= static_cast<double>(points.size());
    angle_ = cell / std::max(range, 1e-6);
    for (const auto& p : points) {
      const auto key = cell_of(p);
      if (!key) continue;
      const double r = (p - viewpoint).norm();
      const auto [it, added] = nearest_.try_emplace(*key, r);
      if (!added) it->second = std::min(it->second, r);
    }
  }

  /// True unless the view contradicts a surface point at p: p more than `tolerance` (metres) in
  /// front of the nearest surface seen around its direction (the cell and its 8 neighbours, so
  /// that a gap of a pixel or two is not read as the silhouette; on a steep surface this widens
  /// the band by the slope times a cell), or no surface seen there at all.
  bool could_be_hidden(const Eigen::Vector3d& p, double tolerance) const {
    const auto key = cell_of(p);
    if (!key) return false;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::int64_t da = -1; da <= 1; ++da) {
      for (std::int64_t db = -1; db <= 1; ++db) {
        const auto it = nearest_.find(*key + da * kStride + db);
        if (it != nearest_.end()) nearest = std::min(nearest, it->second);
      }
    }
    return std::isfinite(nearest) && (p - viewpoint_).norm() >= nearest - tolerance;
  }

 private:
  static constexpr std::int64_t kStride = std::int64_t{1} << 32;
  // The cell of p's direction (tangent coordinates over the viewing direction); none behind the sensor.
  std::optional<std::int64_t> cell_of(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - viewpoint_;
    const double ahead = d.dot(toward_);
    if (!(ahead > 1e-9) || !(angle_ > 0.0)) return std::nullopt;
    const double a = std::floor(d.dot(across_) / ahead / angle_), b = std::floor(d.dot(up_) / ahead / angle_);
    if (std::abs(a) > 1e9 || std::abs(b) > 1e9) return std::nullopt;
    return static_cast<std::int64_t>(a) * kStride + static_cast<std::int64_t>(b);
  }

  Eigen::Vector3d viewpoint_ = Eigen::Vector3d::Zero(), toward_ = Eigen::Vector3d::UnitZ(), across_ = Eigen::Vector3d::UnitX(),
                  up_ = Eigen::Vector3d::UnitY();
  double angle_ = 0.0;
  std::unordered_map<std::int64_t, double> nearest_;
};

/// The contact moved `plane_offset` metres along its normal (Normals::plane_offset: onto the plane
/// fitted to its neighbourhood), where PlanOptions::mirror_from_plane mirrors it from.
inline Contact on_fitted_plane(const Contact& c, double plane_offset) {
  return {c.position + plane_offset * c.normal, c.normal};
}

/// A single view completed by symmetry, root frame: the mirror for the hidden back's surface
/// (the clearance's SurfaceModel, PlanOptions::hidden_contacts), the ellipsoid of the view and
/// its point reflection (their mean and covariance), which the ranking keeps the palm out of,
/// and the view's depth image, against which a mirrored point is checked.
struct CompletedView {
  ViewSymmetry symmetry;
  Ellipsoid ellipsoid;
  ViewDepth depth;
};

/// complete_view's weight of a top face's points against a side's. A box's side faces hold its
/// axis only along each face, and a face seen at a grazing angle (its pixels thinned, its edge
/// voxels cut) holds it off by millimetres; its top, seen whole from above, holds it at its
/// middle. Hence a top face weighs three times a side's: on the
/// harness's gelatin box (8 headings, trigrasp_eval's views) the mirrored contacts' median
/// distance to the mesh fell from 4.5 to 2.3 mm, while the can's, the apple's and the orange's
/// moved by less than 0.15 mm (0.95, 1.55, 0.95 mm before).
inline constexpr double kTopFaceWeight = 3.0;

/// A flat top's outline (FlatTop): the view's points within kFlatTopBand (metres) of its top
/// (the 99.5th percentile of heights), their extent trimmed by kFlatTopTrim at each end (a
/// rectangular top's middle: rectangular_top_middle), and
/// the band counts as flat when doubling it widens the outline by less than kFlatTopFlat (a
/// box's, a can's or a mug's rim: 0.93-1.08 on the harness; a sphere's cap grows by sqrt 2, the
/// apple's and the orange's 1.32-1.52). There the top face weighs kFlatTopWeight per unit of
/// (n.up)^8 instead of kTopFaceWeight, at the outline's middle instead of its contacts'.
inline constexpr double kFlatTopBand = 0.005, kFlatTopTrim = 0.005, kFlatTopWeight = 6.0;
inline constexpr double kFlatTopFlat = 1.1, kFlatTopRound = 1.2;  ///< fully flat below, not at all above

inline constexpr double kFlatTopSmoothing = 0.005;  ///< metres: neighbourhood of flat_top's smoothing along the rays
/// A rectangular top's outline: its convex hull fills at least this share of its smallest
/// rectangle (a box's top all of it, a disc's pi/4).
inline constexpr double kFlatTopRectangular = 0.9;

/// The k-th smallest of x (x reordered).
inline double kth_smallest(std::vector<double>& x, std::size_t k) {
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
  return x[k];
}

/// A flat top's height (metres along `up`) from its points' heights: their 99.5th percentile,
/// above the odd stray point (`height` non-empty, reordered).
inline double top_height(std::vector<double>& height) {
  return kth_smallest(height, static_cast<std::size_t>(0.995 * static_cast<double>(height.size() - 1)));
}

/// The convex hull of 2-D `points` (Andrew's monotone chain), counter-clockwise.
inline std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto turn = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t m = 0;
  for (const auto& q : points) {  // the lower hull
    while (m >= 2 && turn(hull[m - 2], hull[m - 1], q) <= 0.0) --m;
    hull[m++] = q;
  }
  for (std::size_t i = points.size() - 1, lower = m + 1; i-- > 0;) {  // the upper
    while (m >= lower && turn(hull[m - 2], hull[m - 1], points[i]) <= 0.0) --m;
    hull[m++] = points[i];
  }
  hull.resize(m - 1);
  return hull;
}

/// The smallest-area rectangle about a convex polygon (counter-clockwise): it has a side along
/// one of the polygon's edges (Freeman and Shapira 1975). Points all alike have no edge: an
/// infinite area; collinear points a zero one.
struct SmallestRectangle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double area = 0.0, polygon_area = 0.0;
};
inline SmallestRectangle smallest_rectangle(const std::vector<Eigen::Vector2d>& hull) {
  SmallestRectangle out;
  out.area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& p = hull[i];
    const Eigen::Vector2d& q = hull[(i + 1) % hull.size()];
    out.polygon_area += 0.5 * (p.x() * q.y() - q.x() * p.y());
    if ((q - p).norm() < 1e-12) continue;
    const Eigen::Vector2d e = (q - p).normalized(), n(-e.y(), e.x());
    double e0 = std::numeric_limits<double>::infinity(), e1 = -e0, n0 = e0, n1 = -e0;
    for (const auto& v : hull) {
      e0 = std::min(e0, v.dot(e)), e1 = std::max(e1, v.dot(e));
      n0 = std::min(n0, v.dot(n)), n1 = std::max(n1, v.dot(n));
    }
    if ((e1 - e0) * (n1 - n0) < out.area) {
      out.area = (e1 - e0) * (n1 - n0);
      out.centre = 0.5 * (e0 + e1) * e + 0.5 * (n0 + n1) * n;
    }
  }
  return out;
}

/// The horizontal middle of a rectangular top (a box's; none for another outline, a disc's: its
/// convex hull fills less than kFlatTopRectangular of its smallest rectangle), from the points
/// within kFlatTopBand of its height `top` (metres along `up`), as (along, across) coordinates
/// mapped back to root. A trimmed extent along the view errs on a box: the outline's near end
/// holds the seen sides' top strips, dense with points, its far end only the top's last pixels,
/// thinning to a corner when the box is turned, so trimming a share of the points cuts deeper at
/// the far end (the gelatin box's middle 1.4 mm toward the camera with a noise-free sensor).
/// The smallest rectangle about the outline needs no trimming, but takes each point's noise
/// whole: a stereo camera's noise lies along the pixel's ray, so each point is first moved along
/// its own ray to its neighbourhood's mean range (kFlatTopSmoothing), which keeps the outline
/// the rays draw and averages the noise away.
inline std::optional<Eigen::Vector3d> rectangular_top_middle(std::span<const Eigen::Vector3d> points,
                                                             const Eigen::Vector3d& up, const Eigen::Vector3d& along,
                                                             const Eigen::Vector3d& across, double top,
                                                             const Eigen::Vector3d& viewpoint) {
  auto in_plane = [&](const Eigen::Vector3d& q) { return Eigen::Vector2d(q.dot(along), q.dot(across)); };
  std::vector<Eigen::Vector2d> band;
  for (const auto& q : points)
    if (q.dot(up) >= top - kFlatTopBand) band.push_back(in_plane(q));
  const SmallestRectangle rough = smallest_rectangle(convex_hull_2d(std::move(band)));
  // A line or a point has no area: no rectangular top.
  if (!(rough.area > 0.0 && std::isfinite(rough.area) && rough.polygon_area >= kFlatTopRectangular * rough.area))
    return std::nullopt;
  // The smoothing's neighbours reach below the band, so that its lowest points have whole
  // neighbourhoods.
  std::vector<Eigen::Vector3d> near_top;
  for (const auto& q : points)
    if (q.dot(up) >= top - 3.0 * kFlatTopBand) near_top.push_back(q);
  const KdTree<std::vector<Eigen::Vector3d>> tree(near_top);
  std::vector<Eigen::Vector3d> smoothed;
  for (const auto& q : near_top) {
    if (q.dot(up) < top - 2.0 * kFlatTopBand) continue;
    const Eigen::Vector3d ray = (q - viewpoint).normalized();
    double range_sum = 0.0;
    int count = 0;
    tree.for_each_in_radius(q, kFlatTopSmoothing, [&](PointIndex i, double) {
      range_sum += (near_top[i] - viewpoint).dot(ray);
      ++count;
    });
    if (count >= 3) smoothed.push_back(viewpoint + (range_sum / count) * ray);  // fewer: a stray pixel
  }
  if (smoothed.size() < 10) return std::nullopt;
  std::vector<double> height(smoothed.size());
  for (std::size_t i = 0; i < smoothed.size(); ++i) height[i] = smoothed[i].dot(up);
  const double smoothed_top = top_height(height);
  std::vector<Eigen::Vector2d> outline;
  for (const auto& q : smoothed)
    if (q.dot(up) >= smoothed_top - kFlatTopBand) outline.push_back(in_plane(q));
  if (outline.size() < 3) return std::nullopt;
  const SmallestRectangle smoothed_rect = smallest_rectangle(convex_hull_2d(std::move(outline)));
  if (!std::isfinite(smoothed_rect.area)) return std::nullopt;  // every point the same: no outline
  const Eigen::Vector2d& m = smoothed_rect.centre;
  return Eigen::Vector3d(m.x() * along + m.y() * across + top * up);
}

/// The horizontal middle of a view's top face, from its outline rather than from its contacts.
/// The contacts' normals are estimated over a fingertip-sized neighbourhood: along the top's
/// front edge the neighbourhood takes in the front face and the normals bend toward the camera,
/// while along its back edge (whose back face is hidden) they stay upright. Weighted by their
/// normals, the contacts put the middle behind the true one (the gelatin box's axis 1.3 mm too
/// far from the camera, the mirrored back 2.6 mm beyond the true back); the outline's two ends
/// are both sharp. On the harness's views (8 headings x 3 seeds, the contacts before pad_fits)
/// the mean horizontal axis error fell from 0.67 to 0.24 mm (soup can) and from 1.88 to 1.40 mm
/// (gelatin box, now 1.1 mm toward the camera rather than 1.0 mm away from it); with a box's
/// smallest rectangle (rectangular_top_middle), to 1.22 mm on the gelatin box (0.7 mm toward
/// the camera), the others unchanged.
struct FlatTop {
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();  ///< root frame, metres, at the top's height
  double flatness = 0.0;                             ///< 1: flat (kFlatTopFlat), 0: round (kFlatTopRound)
};

/// `points` (root frame), `up` (unit), `view` (unit, the sensor's direction), `viewpoint` (root
/// frame, metres: the sensor's position, whose rays the smoothing follows); none for fewer than
/// 20 points, or when fewer than 10 lie in the band.
inline std::optional<FlatTop> flat_top(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& up,
                                       const Eigen::Vector3d& view, const Eigen::Vector3d& viewpoint) {
  if (points.size() < 20) return std::nullopt;
  std::vector<double> height(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) height[i] = points[i].dot(up);
  const double top = top_height(height);
  // Along the viewing direction (where the bias lies) and across it, both horizontal.
  Eigen::Vector3d along = view - view.dot(up) * up;
  along = along.norm() > 1e-6 ? Eigen::Vector3d(along.normalized()) : up.unitOrthogonal();
  const Eigen::Vector3d across = up.cross(along);
  std::vector<double> x_along, x_across, x_across_deeper;
  for (const auto& q : points) {
    const double h = q.dot(up);
    if (h >= top - 2.0 * kFlatTopBand) x_across_deeper.push_back(q.dot(across));
    if (h < top - kFlatTopBand) continue;
    x_along.push_back(q.dot(along));
    x_across.push_back(q.dot(across));
  }
  if (x_along.size() < 10) return std::nullopt;
  auto extent = [](std::vector<double>& x) {
    const auto lo = static_cast<std::size_t>(kFlatTopTrim * static_cast<double>(x.size() - 1));
    const double low = kth_smallest(x, lo);
    return std::pair{low, kth_smallest(x, x.size() - 1 - lo)};
  };
  const auto [a0, a1] = extent(x_along);
  const auto [c0, c1] = extent(x_across);
  const auto [d0, d1] = extent(x_across_deeper);
  const double widening = (d1 - d0) / std::max(1e-6, c1 - c0);
  FlatTop out;
  out.middle = 0.5 * (a0 + a1) * along + 0.5 * (c0 + c1) * across + top * up;
  if (const auto middle = rectangular_top_middle(points, up, along, across, top, viewpoint)) out.middle = *middle;
  out.flatness = std::clamp((kFlatTopRound - widening) / (kFlatTopRound - kFlatTopFlat), 0.0, 1.0);
  return out;
}

/// Completes a single view (paper: the view shows only the object's front; a palm kept outside
/// the front's own ellipsoid, flat and in front of the true centre, can sit inside the unseen
/// back). `up` (root frame) is the support's upward normal.
///
/// The ellipsoid: the view and its point reflection through a centre c, which fills the unseen
/// bottom as well as the back (a half turn keeps heights, and a view from above shows little of
/// the lower half: on the harness its ellipsoid was too small and counted grasps clear that are
/// not, trigrasp_eval --reserve 2 passing 21 of 144 against 31). The centre c:
///   - where surface normals are given (the contacts, root frame), the point nearest all their
///     lines in the least-squares sense: a convex object's normals point away from its middle
///     (a sphere's all pass through its centre; a can's side normals through its axis and its
///     top's along it), softly pulled toward the rim estimate below where they leave it free;
///   - otherwise, and when the normals put it in front of the view, the rim estimate: behind
///     the view's mean along the viewing direction, at the depth of the deepest visible points
///     (the 99th percentile, against outliers), which is right for a sphere and too deep for a
///     can seen from above (the back of its top).
/// Regularised by (1 mm)^2 so that a flat patch still has volume.
///
/// The mirror (`symmetry`): with `up` zero, that point reflection. With `up` a unit vector, the
/// half turn about the vertical line through a centre fitted across it: the contacts' normal
/// lines projected onto the support's plane, each weighing as much as its normal lies across
/// `up` (a body of revolution's all pass through its axis), plus, for normals along `up` (a top
/// face), their points' horizontal middle, weighted by kTopFaceWeight (n.up)^8 so that a
/// sphere's oblique upper normals, whose visible points lean toward the camera, count little;
/// pulled toward the rim estimate ten times more softly than the 3-D fit. A flat top (FlatTop:
/// a box's, a can's lid) weighs at its outline's middle instead. In 3-D the lines of a
/// standing can's rim (leaning 45 degrees) meet the axis higher than its side's, and the
/// silhouette's normals lean toward the camera: the mirrored contacts of the shared soup-can
/// views lay 6.1 mm from the mesh (mean of the views' medians) by point reflection, 0.9 mm by
/// the half turn.
template <class Cloud>
CompletedView complete_view(const Cloud& cloud, const Eigen::Isometry3d& to_root, const Eigen::Vector3d& viewpoint_root,
                            std::span<const Contact> normals_root = {}, const Eigen::Vector3d& up = Eigen::Vector3d::Zero(),
                            double depth_cell = 0.0) {
  std::vector<Eigen::Vector3d> points;
  const std::size_t size = cloud_size(cloud);
  points.reserve(size);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < size; ++i) {
    if (cloud_point_finite(cloud, i)) {
      points.push_back(to_root * cloud_point(cloud, i));
      mean += points.back();
    }
  }
  mean /= static_cast<double>(points.size());
  Eigen::Vector3d view = mean - viewpoint_root;
  view = view.norm() > 1e-9 ? Eigen::Vector3d(view.normalized()) : Eigen::Vector3d::UnitZ();
  std::vector<double> depth(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) depth[i] = (points[i] - mean).dot(view);
  const std::size_t k99 = std::min(depth.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(depth.size())));
  std::nth_element(depth.begin(), depth.begin() + static_cast<std::ptrdiff_t>(k99), depth.end());
  const Eigen::Vector3d rim_centre = mean + std::max(0.0, depth[k99]) * view;
  const Eigen::Vector3d u = up.norm() > 1e-12 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d::Zero();

  const std::optional<FlatTop> top = u.norm() > 0.0 ? flat_top(points, u, view, viewpoint_root) : std::nullopt;
  const double flatness = top ? top->flatness : 0.0;
  // min sum_i |(I - n_i n_i^T)(c - p_i)|^2 + pull |c - rim_centre|^2 in 3-D; across `up`, each
  // term's horizontal block with the weight along `up` replaced, and c's height left free.
  auto fit_centre = [&](bool across_up, double pull_per_normal) {
    if (normals_root.size() < 3) return rim_centre;
    const Eigen::Matrix3d p = across_up ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() - u * u.transpose()) : Eigen::Matrix3d::Identity();
    const double pull = pull_per_normal * static_cast<double>(normals_root.size());
    Eigen::Matrix3d a = pull * p;
    Eigen::Vector3d b = pull * p * rim_centre;
    if (across_up) {
      a += u * u.transpose();
      b += u * u.dot(rim_centre);
    }
    double flat_top_weight = 0.0;
    for (const Contact& c : normals_root) {
      Eigen::Matrix3d lines = Eigen::Matrix3d::Identity() - c.normal * c.normal.transpose();
      if (across_up) {
        const Eigen::Vector3d m = p * c.normal;
        const double upright = std::pow(std::abs(c.normal.dot(u)), 8);
        flat_top_weight += flatness * kFlatTopWeight * upright;
        lines = (m.squaredNorm() + (1.0 - flatness) * kTopFaceWeight * upright) * p - m * m.transpose();
      }
      a += lines;
      b += lines * c.position;
    }
    if (flat_top_weight > 0.0) {
      a += flat_top_weight * p;
      b += flat_top_weight * p * top->middle;
    }
    const Eigen::Vector3d fitted = a.ldlt().solve(b);
    return fitted.allFinite() && (fitted - mean).dot(p * view) > 0.0 ? fitted : rim_centre;
  };
  CompletedView out;
  const Eigen::Vector3d centre = fit_centre(false, 0.05);
  // The points and their reflections have the mean `centre` and this covariance.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& q : points) cov += (q - centre) * (q - centre).transpose();
  cov /= static_cast<double>(points.size());
  cov += Eigen::Matrix3d::Identity() * 1e-6;
  out.ellipsoid = Ellipsoid::from_covariance(centre, cov);
  out.symmetry.centre = centre;
  if (u.norm() > 0.0) {
    out.symmetry.axis = u;
    out.symmetry.centre = fit_centre(true, 0.005);
    out.symmetry.centre += u * u.dot(mean - out.symmetry.centre);  // the height does not matter: the view's
  }
  if (depth_cell > 0.0) out.depth = ViewDepth(points, viewpoint_root, view, depth_cell);
  return out;
}

/// The ellipsoid of the completed view (complete_view; it does not depend on `up`).
template <class Cloud>
Ellipsoid cloud_ellipsoid(const Cloud& cloud, const Eigen::Isometry3d& to_root, const Eigen::Vector3d& viewpoint_root,
                          std::span<const Contact> normals_root = {}) {
  return complete_view(cloud, to_root, viewpoint_root, normals_root).ellipsoid;
}

/// How deep the palm and phalanx capsules of `hand` at joints q, palm pose `palm`, go into the
/// ellipsoid (metres, along the ray from its centre; <= 0: clear). The capsules that end at a
/// pad centre are left out: the pads touch the object by design.
/// With `surface`, the depth is measured from it instead of the ellipsoid: its signed distance,
/// bounded so that a capsule point beyond the sampled surface's edge counts outside
/// (SurfaceModel::bounded_signed_distance, with the samples' spacing, the voxel leaf).
template <class Hand>
double capsule_intrusion(const Hand& hand, const Eigen::VectorXd& joints, const Eigen::Isometry3d& palm, const Ellipsoid& object,
                         const SurfaceModel* surface = nullptr) {
  const typename HandIk<Hand>::Joints q = joints;
  const auto tips = hand.fingertips(q);
  double worst = -std::numeric_limits<double>::infinity();
  for (const Capsule& c : hand.capsules(q)) {
    if (is_pad_centre(c.a, tips) || is_pad_centre(c.b, tips)) continue;
    const int steps = std::max(1, static_cast<int>(std::ceil((c.b - c.a).norm() / 0.002)));
    for (int k = 0; k <= steps; ++k) {
      const Eigen::Vector3d p = palm * (c.a + (c.b - c.a) * (static_cast<double>(k) / steps));
      if (surface) {
        worst = std::max(worst, c.radius - surface->bounded_signed_distance(p, surface->bandwidth()));
        continue;
      }
      const double r = (p - object.centre).norm();
      const double level = object.level(p);
      const double outside = level > 0.0 ? r * (1.0 - 1.0 / std::sqrt(level)) : -1.0;  // signed, along the ray
      worst = std::max(worst, c.radius - outside);
    }
  }
  return worst;
}

/// The planner on every point of `cloud` (plan_with thins first); t0 is when the call began.
/// `prepared`: one HandIk per manipulator, in order (their options are replaced by options.hand_ik).
template <class Searcher, class SizeCost, class ShapeCost, class Cloud, class... Manipulators, class... HandIks>
PlanResult plan_points(const Cloud& cloud, const PlanOptions& options, const std::tuple<Manipulators...>& manipulators,
                       const std::tuple<HandIks...>& prepared, const Searcher& searcher, std::chrono::steady_clock::time_point t0) {
  using Clock = std::chrono::steady_clock;
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options.time_budget));
  auto since = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
  auto remaining = [&] { return std::chrono::duration<double>(deadline - Clock::now()).count(); };

  PlanResult result;
  result.cloud_points = cloud_size(cloud);
  // Input checks, before any work.
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < result.cloud_points; ++i) {
    if (cloud_point_finite(cloud, i)) {
      box.extend(cloud_point(cloud, i));
      ++result.finite_points;
    }
  }
  if (result.finite_points < 3) detail::throw_invalid("plan", "cloud", result.finite_points, "needs at least 3 finite points");
  const double extent = box.diagonal().norm();
  if (extent > options.max_extent) {
    detail::throw_invalid("plan", "cloud extent (m)", extent,
                          "exceeds max_extent: trigrasp expects metres (is the cloud in millimetres?)");
  }

  auto finish = [&](PlanStage stage, std::string reason) {
    result.failed_stage = stage;
    result.reason = std::move(reason);
    result.seconds.total = since(t0);
    return result;
  };
  // The front end's stages check the deadline too: a dense cloud, a fine leaf or a wide normal
  // radius ends in "no grasp: the budget ran out" rather than overrunning the budget.
  auto out_of_time = [&](const char* stage, const std::string& progress) {
    result.deadline_hit = true;
    return "the time budget (" + std::to_string(options.time_budget) + " s) ran out in the " + stage + " stage" + progress +
           ": give a longer time_budget, a larger voxel_leaf or a smaller normal_radius";
  };

  // 1. Sampling.
  auto t = Clock::now();
  const VoxelSample sample = voxel_sample(cloud, options.voxel_leaf);
  result.sampled_points = sample.size();
  result.seconds.sampling = since(t);
  if (Clock::now() >= deadline) return finish(PlanStage::Sampling, out_of_time("sampling", ""));

  // 2. Normals at the sampled points, from the full cloud.
  t = Clock::now();
  const KdTree tree(cloud);
  NormalOptions no;
  no.radius = options.normal_radius;
  no.viewpoint = options.viewpoint;
  no.min_neighbours = options.normal_min_neighbours;
  no.threads = options.threads;
  no.not_after = deadline;
  const Normals normals = estimate_normals(tree, std::span<const PointIndex>(sample.indices), no);
  if (normals.not_computed_count > 0) {
    result.seconds.normals = since(t);
    return finish(PlanStage::Normals, out_of_time("normals", " (" + std::to_string(sample.size() - normals.not_computed_count) + " of " +
                                                                 std::to_string(sample.size()) + " sampled points done)"));
  }
  const ContactSet in_cloud_frame = ContactSet::from_sample(cloud, sample, normals);
  std::vector<Contact> in_root;
  std::vector<PointIndex> index;
  in_root.reserve(in_cloud_frame.size());
  const double pad_radius = std::apply([](const auto&... man) { return std::min({man.hand.fingertip_radius()...}); }, manipulators);
  std::vector<char> on_edge;            // of contacts: curvature above max_contact_curvature
  std::vector<double> plane_offset;     // of contacts (Normals::plane_offset)
  std::vector<std::size_t> valid;       // of in_cloud_frame's contacts, in its order: their entry in `normals`
  valid.reserve(in_cloud_frame.size());
  for (std::size_t k = 0; k < sample.size(); ++k)
    if (normals.valid(k)) valid.push_back(k);
  for (std::size_t k = 0; k < in_cloud_frame.size(); ++k) {
    if (k % 256 == 0 && Clock::now() >= deadline) {
      result.seconds.normals = since(t);
      return finish(PlanStage::Normals, out_of_time("normals", " (checking where the fingertip pads fit)"));
    }
    const Contact& c = in_cloud_frame[k];
    if (options.pad_fit_tolerance >= 0.0 && !pad_fits(tree, c.position, c.normal, pad_radius, options.pad_fit_tolerance)) {
      ++result.pad_misfits;
      continue;
    }
    in_root.push_back(Contact{options.cloud_to_root * c.position, (options.cloud_to_root.linear() * c.normal).normalized()});
    index.push_back(in_cloud_frame.cloud_index(k));
    on_edge.push_back(normals.curvature[valid[k]] > options.max_contact_curvature);
    plane_offset.push_back(normals.plane_offset[valid[k]]);
    result.edge_points += on_edge.back();
  }
  const ContactSet contacts(std::move(in_root), std::move(index));
  result.contacts = contacts.size();
  result.seconds.normals = since(t);

  if (contacts.size() < 3) {
    std::string why = "fewer than 3 contacts (" + std::to_string(contacts.size()) + " of " + std::to_string(sample.size()) +
                      " sampled points): ";
    // The causes, largest first, so that the reason names the one that matters.
    std::vector<std::pair<std::size_t, std::string>> causes;
    causes.emplace_back(normals.degenerate_count, std::to_string(normals.degenerate_count) +
                                                      " have neighbourhoods without a surface (coincident or collinear points)");
    causes.emplace_back(normals.too_few_neighbours_count,
                        std::to_string(normals.too_few_neighbours_count) + " have fewer than " + std::to_string(options.normal_min_neighbours) +
                            " neighbours within the " + std::to_string(options.normal_radius * 1e3) + " mm normal radius (the cloud is too sparse)");
    causes.emplace_back(result.pad_misfits, std::to_string(result.pad_misfits) +
                                                " have normals that would send a fingertip pad into the cloud (pad_fit_tolerance; "
                                                "is the object smaller than a fingertip, or the cloud not in metres?)");
    std::stable_sort(causes.begin(), causes.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    bool first = true;
    for (const auto& [count, text] : causes) {
      if (count == 0) continue;
      why += (first ? "" : "; ") + text;
      first = false;
    }
    if (first) why += "the cloud has too few points";
    return finish(PlanStage::Normals, why);
  }

  // The view completed by symmetry: the ranking's ellipsoid, and each contact's mirror on the
  // hidden back (for the clearance's surface and the hidden contacts).
  const bool clearance_surface = options.hand_ik.phalanx_clearance && options.clearance_surface;
  // The mirror (the half turn about `up`, its flat-top fit included) only when mirrors are made:
  // the ellipsoid does not depend on it. The depth image (cells of half a voxel) only when they
  // are made and checked.
  const bool make_mirrors = clearance_surface || options.hidden_contacts;
  const double depth_cell = make_mirrors && options.check_mirrors ? 0.5 * options.voxel_leaf : 0.0;
  const detail::CompletedView completed = detail::complete_view(
      cloud, options.cloud_to_root, options.cloud_to_root * options.viewpoint,
      std::span<const Contact>(contacts.contacts()), make_mirrors ? options.up : Eigen::Vector3d::Zero(), depth_cell);
  std::vector<Contact> mirrors;
  // Whether the view leaves room for each mirror (ViewDepth): one in front of the seen surface
  // or off the silhouette is not the object's back, and is left out of the hidden contacts and
  // the clearance surface.
  std::vector<char> mirror_possible;
  std::size_t possible_mirrors = 0;
  if (make_mirrors) {
    mirrors.reserve(contacts.size());
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      const Contact source =
          options.mirror_from_plane ? detail::on_fitted_plane(contacts[k], plane_offset[k]) : contacts[k];
      mirrors.push_back(completed.symmetry.mirror(source, options.mirror_outset));
      const bool possible = !options.check_mirrors || completed.depth.could_be_hidden(mirrors.back().position, options.voxel_leaf);
      mirror_possible.push_back(possible);
      possible_mirrors += possible;
    }
  }
  const bool trust_mirror = static_cast<double>(possible_mirrors) >= options.min_possible_mirrors * static_cast<double>(mirrors.size());
  result.mirrors = mirrors.size();
  result.possible_mirrors = possible_mirrors;
  // The searched sets are made of the contacts that take_contact admits, then the mirrors that
  // take_mirror admits (both by contact index), each entry with its seen point's cloud index and,
  // into `source` when given, the contact it is or mirrors.
  auto gather = [&](auto take_contact, auto take_mirror, std::vector<std::size_t>* source) {
    std::vector<Contact> picked;
    std::vector<PointIndex> picked_index;
    auto add = [&](const Contact& c, std::size_t k) {
      picked.push_back(c);
      picked_index.push_back(contacts.cloud_index(k));
      if (source) source->push_back(k);
    };
    for (std::size_t k = 0; k < contacts.size(); ++k)
      if (take_contact(k)) add(contacts[k], k);
    for (std::size_t k = 0; k < contacts.size(); ++k)
      if (take_mirror(k)) add(mirrors[k], k);
    return ContactSet(std::move(picked), std::move(picked_index));
  };
  // The contacts the search may choose: those off the edges (max_contact_curvature). The
  // completion and the clearance surface above keep every contact.
  // With fewer than 3 off them, every contact (and mirror) is searched at once, edges included.
  std::optional<ContactSet> off_edges;
  std::vector<std::size_t> off_edges_source, with_hidden_source, every_contact(contacts.size());
  std::iota(every_contact.begin(), every_contact.end(), std::size_t{0});
  if (result.edge_points > 0 && contacts.size() - result.edge_points >= 3)
    off_edges.emplace(
        gather([&](std::size_t k) { return !on_edge[k]; }, [](std::size_t) { return false; }, &off_edges_source));
  const ContactSet& seen = off_edges ? *off_edges : contacts;
  // With hidden_contacts, the contacts and then their mirrors: those the view allows, and not
  // within 3/4 of a voxel of a seen contact (which shows nothing new).
  const double too_close2 = 0.75 * 0.75 * options.voxel_leaf * options.voxel_leaf;
  auto mirror_adds = [&](std::size_t k) {
    return mirror_possible[k] &&
           (contacts[contacts.nearest(mirrors[k].position)].position - mirrors[k].position).squaredNorm() >= too_close2;
  };
  std::optional<ContactSet> with_hidden;
  if (options.hidden_contacts && trust_mirror) {
    auto searched_contact = [&](std::size_t k) { return !off_edges || !on_edge[k]; };
    with_hidden.emplace(gather(
        searched_contact, [&](std::size_t k) { return searched_contact(k) && mirror_adds(k); }, &with_hidden_source));
  }
  // The visible contacts come first in it: a triplet of the view is the same triplet in both.
  const ContactSet& searched = with_hidden ? *with_hidden : seen;
  // Of each entry of `searched`, the contact it is or mirrors.
  const std::vector<std::size_t>& searched_source =
      with_hidden ? with_hidden_source : (off_edges ? off_edges_source : every_contact);
  // With edges left out, the fallback's contacts (made by search_with_edges, when it runs):
  // every contact, then (with hidden_contacts) the mirrors of every one.
  std::optional<ContactSet> with_edges_set;
  std::vector<std::size_t> with_edges_source;  // of each of its entries, the contact it is or mirrors

  // 3. The search, one run per shape.
  t = Clock::now();
  const auto& first_hand = std::get<0>(manipulators).hand;
  std::vector<int> shapes = options.shapes;
  if (shapes.empty()) {
    for (int m = 0; m <= 3; ++m) {
      const bool any = std::apply([&](const auto&... man) { return (man.hand.can_realise(m) || ...); }, manipulators);
      if (any) shapes.push_back(m);
    }
  }
  // The view's completion and the contact sets take time in proportion to the cloud read.
  if (Clock::now() >= deadline) return finish(PlanStage::Search, out_of_time("view completion", " (before the search)"));
  GraspObjective<SizeCost, ShapeCost> objective;
  objective.mu = options.mu;
  objective.normal_error = options.normal_error;
  objective.weight = options.shape_weight;
  if constexpr (requires { objective.size_cost.a_max; }) objective.size_cost.a_max = first_hand.max_triangle_area() * options.area_fraction;
  objective.spacing = first_hand.spacing();
  SearchOptions so;
  so.seed = options.seed;
  so.keep = options.triplets_per_shape + options.reserve_triplets_per_shape;
  so.keep_separation = options.keep_separation;
  so.time_budget = std::max(1e-4, remaining() * options.search_fraction);
  Searcher configured = searcher;
  if constexpr (std::is_same_v<Searcher, Dpso>) configured.parameters = options.swarm;
  result.searches = search_shapes(configured, seen, objective, shapes, so, options.threads == 0 ? 0 : options.threads);
  result.seconds.search = since(t);
  struct Candidate {
    std::array<PointIndex, 3> indices;
    int desired_shape;
    TripletEvaluation evaluation;
    bool near_top = false;
    bool with_edges = false;  // indices into with_edges_set, not searched
  };
  // The first K of every shape, then the reserve (those after K), each in shape order.
  std::vector<Candidate> candidates;
  std::size_t first_candidates = 0;
  for (const bool in_reserve : {false, true}) {
    for (const auto& r : result.searches) {
      for (std::size_t k = 0; k < r.best.size(); ++k) {
        if ((k >= options.triplets_per_shape) == in_reserve) candidates.push_back({r.best[k].indices, r.desired_shape, r.best[k].evaluation});
      }
    }
    if (!in_reserve) first_candidates = candidates.size();
  }
  for (const auto& r : result.searches) {
    if (r.stop == SearchStop::Deadline) result.deadline_hit = true;
  }
  // A further search over `over` with `objective_again`, after the first: its budget a share of
  // what is left, its time and stops counted with the first's, and its triplets that `keep`
  // admits appended to the candidates (marked near_top as asked). Returns how many it appended.
  auto search_again = [&](const ContactSet& over, const auto& objective_again, auto keep, bool near_top,
                          bool with_edges = false) -> std::size_t {
    const auto ts = Clock::now();
    SearchOptions again = so;
    again.time_budget = std::max(1e-4, remaining() * options.search_fraction);
    auto more = search_shapes(configured, over, objective_again, shapes, again, options.threads == 0 ? 0 : options.threads);
    result.seconds.search += since(ts);
    const std::size_t before = candidates.size();
    for (const auto& r : more) {
      if (r.stop == SearchStop::Deadline) result.deadline_hit = true;
      for (const auto& b : r.best) {
        if (keep(b)) candidates.push_back({b.indices, r.desired_shape, b.evaluation, near_top, with_edges});
      }
    }
    result.searches.insert(result.searches.end(), more.begin(), more.end());
    return candidates.size() - before;
  };
  // With hidden_contacts: the search again over the completed view, its triplets with a hidden
  // contact appended; done when the view's own give no clear usable grasp (or none at all).
  bool hidden_searched = false;
  auto search_hidden = [&]() -> std::size_t {
    if (!with_hidden || hidden_searched || remaining() <= 0.0) return 0;
    hidden_searched = true;
    return search_again(
        *with_hidden, objective,
        [&](const ScoredTriplet& b) {
          return std::any_of(b.indices.begin(), b.indices.end(), [&](PointIndex i) { return i >= seen.size(); });
        },
        false);
  };
  // With edges left out (max_contact_curvature): the search again over every contact, the
  // mirrors too with hidden_contacts; its triplets with an edge contact appended.
  auto search_with_edges = [&]() -> std::size_t {
    if (!off_edges || with_edges_set || remaining() <= 0.0) return 0;
    with_edges_set.emplace(gather([](std::size_t) { return true; },
                                  [&](std::size_t k) { return with_hidden && mirror_adds(k); }, &with_edges_source));
    return search_again(
        *with_edges_set, objective,
        [&](const ScoredTriplet& b) {
          return std::any_of(b.indices.begin(), b.indices.end(),
                             [&](PointIndex i) { return on_edge[with_edges_source[i]] != 0; });
        },
        false, true);
  };
  // With near_top_search: the search again over the same contacts, favouring triplets near the
  // view's top (NearTopPreference); its triplets not already candidates are appended.
  auto search_near_top = [&]() -> std::size_t {
    const double up_norm = options.up.norm();
    if (!options.near_top_search || !(up_norm > 0.0) || remaining() <= 0.0) return 0;
    GraspObjective<SizeCost, NearTopPreference<ShapeCost>> near_top;
    near_top.mu = objective.mu;
    near_top.weight = 1.0;  // w moves into the policy, so that the penalty stays with w = 0
    near_top.size_cost = objective.size_cost;
    near_top.spacing = objective.spacing;
    near_top.normal_error = objective.normal_error;
    near_top.fragile_penalty = objective.fragile_penalty;
    near_top.shape_cost.shape = objective.shape_cost;
    near_top.shape_cost.up = options.up / up_norm;
    near_top.shape_cost.top = -std::numeric_limits<double>::infinity();
    for (const Contact& c : contacts.contacts()) near_top.shape_cost.top = std::max(near_top.shape_cost.top, c.position.dot(near_top.shape_cost.up));
    near_top.shape_cost.band = options.near_top_band;
    near_top.shape_cost.shape_weight = objective.weight;
    near_top.shape_cost.weight = options.near_top_weight;
    return search_again(searched, near_top, [&](const ScoredTriplet& b) {
      return std::none_of(candidates.begin(), candidates.end(), [&](const Candidate& c) { return c.indices == b.indices; });
    }, true);
  };
  if (candidates.empty()) first_candidates = search_hidden();
  if (candidates.empty()) {
    std::string why = "no force-closure triplet within the hand's spacing:";
    for (const auto& r : result.searches) why += " shape " + std::to_string(r.desired_shape) + ": " + r.reason() + ";";
    if (options.hidden_contacts && !trust_mirror) {
      why += " no hidden contacts: the view allows only " + std::to_string(possible_mirrors) + " of the " + std::to_string(mirrors.size()) +
             " mirrored contacts (the object is not symmetric about a vertical axis; PlanOptions::min_possible_mirrors);";
    }
    return finish(PlanStage::Search, why);
  }

  // 4 and 5. Hand IK for every candidate and manipulator, then arm IK; tasks in a fixed order,
  // each independent, so the result does not depend on the threads.
  const Ellipsoid& object = completed.ellipsoid;
  // With phalanx clearance, the phalanges keep clear of the completed surface: the contacts and
  // their mirrors (the hidden side, by symmetry).
  std::optional<SurfaceModel> surface;
  if (clearance_surface && contacts.size() > 0) {
    std::vector<Eigen::Vector3d> points, normals;
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      points.push_back(contacts[k].position);
      normals.push_back(contacts[k].normal);
      if (!trust_mirror || !mirror_possible[k]) continue;
      points.push_back(mirrors[k].position);
      normals.push_back(mirrors[k].normal);
    }
    surface.emplace(std::move(points), std::move(normals), options.voxel_leaf);
  }
  const SurfaceModel* surface_ptr = surface ? &*surface : nullptr;
  constexpr std::size_t kManipulators = sizeof...(Manipulators);
  // The task of candidate c and manipulator m is c * kManipulators + m, the reserve's included.
  std::size_t all_tasks = candidates.size() * kManipulators;
  std::vector<std::optional<Grasp>> solved(all_tasks);
  std::vector<double> hand_seconds(all_tasks, 0.0), arm_seconds(all_tasks, 0.0);
  // One hand IK solver per manipulator, with this plan's options (the hands' sampled
  // configurations are the prepared solvers', not redone).
  const auto hand_iks = std::apply([&](const auto&... ik) { return std::make_tuple(ik.with_options(options.hand_ik)...); }, prepared);

  // One task: hand IK of one candidate with one manipulator, then its arm IK.
  // Tasks whose hand went into the object and whose arm did not reach it at once: their
  // hand-arm rounds wait until no clear grasp is found (defer_intruding_reach).
  std::vector<char> deferred(all_tasks, 0);
  // Tasks that the time budget cut short somewhere (PlanResult::deadline_hit).
  std::vector<char> timed_out(all_tasks, 0);
  auto solve_one = [&](const auto& man, const auto& hand_ik, std::size_t m, const Candidate& cand, double left, std::size_t task, bool chase_reach) {
    using M = std::decay_t<decltype(man)>;
    const ContactSet& over = cand.with_edges ? *with_edges_set : searched;
    const Triplet triplet = over.triplet(cand.indices);
    const auto th = Clock::now();
    auto hand_solutions = hand_ik.solve_all(triplet, object, std::min(options.hand_ik.time_budget, left), std::nullopt, surface_ptr);
    const bool first_solve_cut = hand_solutions.front().deadline_hit;
    // With phalanx clearance on, a triplet the hand cannot take clear of the object is solved
    // again without it: a grasp that intrudes (and ranks after the clear ones) rather than none.
    if (options.hand_ik.phalanx_clearance && !hand_solutions.front().success() && remaining() > 0.0)
      hand_solutions = hand_ik.without_phalanx_clearance().solve_all(triplet, object, std::min(options.hand_ik.time_budget, std::max(1e-4, remaining())));
    hand_seconds[task] = since(th);
    timed_out[task] = 0;
    auto note_time = [&](bool cut) {
      if (cut) timed_out[task] = 1;
    };
    note_time(first_solve_cut || hand_solutions.front().deadline_hit);
    Grasp g;
    for (std::size_t f = 0; f < 3; ++f) {
      g.contacts[f] = triplet[f];
      g.cloud_indices[f] = over.cloud_index(cand.indices[f]);
      g.hidden[f] = cand.indices[f] >= (cand.with_edges ? contacts.size() : seen.size());
      g.on_edge[f] = on_edge[(cand.with_edges ? with_edges_source : searched_source)[cand.indices[f]]] != 0;
    }
    g.desired_shape = cand.desired_shape;
    g.near_top = cand.near_top;
    g.shape = cand.evaluation.shape;
    g.size_cost = cand.evaluation.size_cost;
    g.shape_cost = cand.evaluation.shape_cost;
    g.search_cost = cand.evaluation.cost;
    g.robust = cand.evaluation.robust;
    // The margin is the triplet's alone: computed by the first manipulator's task (a bisection
    // of about twenty exact tests), copied to the others' below.
    if (m == 0) g.force_closure_margin = force_closure_margin(triplet, options.mu, 1e-6);
    if (options.quality) g.quality = options.quality(triplet, options.mu);
    g.manipulator = m;
    g.manipulator_label = man.label;
    g.hand_name = man.hand.name();
    auto take_hand = [&](const auto& h) {  // a hand IK solution, or hand and arm solved together
      g.palm_in_root = h.palm;
      g.hand_joints = h.joints;
      g.hand_kinematic_joints = h.kinematic_joints;
      g.contact_of_finger = h.contact_of_finger;
      g.pad_positions = h.pad_positions;
      g.position_error = h.position_error;
      g.force_normal_angle = h.force_normal_angle;
      g.hand_ik_cost = h.cost;
      g.hand_ik_success = h.success();
      g.hand_ik_reason = h.reason;
    };
    take_hand(hand_solutions.front());
    deferred[task] = 0;  // set below when this attempt defers the hand-arm rounds
    if constexpr (detail::HasArm<M>) {
      g.arm_name = man.arm.name();
      // The hand's solutions in order of cost: the first the arm reaches is the grasp; when the
      // arm reaches none, the cheapest is kept with the arm's closest approach.
      const auto ta = Clock::now();
      bool have_arm = false;
      auto offer_to_arm = [&](const auto& solutions) {
        for (const auto& h : solutions) {
          if (!h.success()) break;
        const double arm_left = remaining();
        if (arm_left <= 0.0) {
          if (!have_arm) g.arm_reason = "the time budget ran out before the arm IK";
          note_time(true);
          return false;
        }
        ArmIkOptions ao = options.arm_ik;
        ao.time_budget = std::min(ao.time_budget, arm_left);
        const ArmIk<std::decay_t<decltype(man.arm)>> arm_ik(man.arm, ao);
        const auto a = arm_ik.solve(h.palm * man.palm_in_end_effector.inverse());
        note_time(a.deadline_hit);
        if (!have_arm || a.reachable) {
          take_hand(h);
          g.arm_joints = a.joints;
          g.reachable = a.reachable;
          g.arm_position_error = a.position_error;
          g.arm_orientation_error = a.orientation_error;
          g.manipulability = a.manipulability;
          g.arm_reason = a.reason;
          have_arm = true;
        }
        if (a.reachable) return true;
        }
        return false;
      };
      bool reached = offer_to_arm(hand_solutions);
      // A hand that goes into the object is worth the rounds below only when no clear grasp
      // turns up: with phalanx clearance they are deferred (they cost most of its time).
      if (!reached && !chase_reach && g.hand_ik_success) {
        const double intrusion = detail::capsule_intrusion(man.hand, g.hand_joints, g.palm_in_root, object, surface_ptr);
        if (intrusion > options.max_intrusion) {
          deferred[task] = 1;  // the hand below stays as it is: its intrusion is final
          g.intrusion = intrusion;
          g.arm_reason += "; hand-arm rounds deferred, the hand going " + std::to_string(g.intrusion * 1e3) +
                          " mm into the object (defer_intruding_reach), and not run: a clear grasp was found or the budget ran out";
        }
      }
      const bool rounds = !deferred[task];
      // None reachable: restart the hand IK from the pose the arm came closest to, and offer
      // what it finds, up to hand_arm_rounds times. The hand's cheapest pose is often on the far
      // side of the object; the arm's closest approach pulls it round.
      for (int round = 0; rounds && round < options.hand_arm_rounds && !reached && have_arm && g.hand_ik_success && remaining() > 0.0; ++round) {
        const Eigen::Isometry3d closest = man.arm.end_effector(g.arm_joints) * man.palm_in_end_effector;
        const auto th2 = Clock::now();
        const auto again = hand_ik.solve_all(triplet, object, std::min(options.hand_ik.time_budget, std::max(1e-4, remaining())), closest, surface_ptr);
        const double rehand = since(th2);
        hand_seconds[task] += rehand;
        arm_seconds[task] -= rehand;
        note_time(again.front().deadline_hit);
        reached = offer_to_arm(again);
      }
      // None reachable: solve hand and arm together, from the arm's closest approach and that
      // hand solution's fingers. The palm is then where the arm puts it: reachable by construction.
      if (rounds && !reached && have_arm && g.hand_ik_success && options.joint_hand_arm && remaining() > 0.0) {
        const auto th2 = Clock::now();
        // With phalanx clearance its capsule points are kept out as in the hand IK; when that
        // fails, solved again without them: a reachable grasp that intrudes rather than none.
        auto joint_solve = [&](bool clearance) {
          return solve_hand_arm(man.hand, man.arm, man.palm_in_end_effector, triplet, g.contact_of_finger, object,
                                typename ArmIk<std::decay_t<decltype(man.arm)>>::Joints(g.arm_joints),
                                typename HandIk<std::decay_t<decltype(man.hand)>>::Joints(g.hand_joints),
                                options.hand_ik, std::min(options.hand_ik.time_budget, std::max(1e-4, remaining())),
                                clearance ? hand_ik.clearance_for(object) : decltype(hand_ik.clearance_for(object)){},
                                surface_ptr);
        };
        auto j = joint_solve(options.hand_ik.phalanx_clearance);
        note_time(j.deadline_hit);
        if (!j.success() && options.hand_ik.phalanx_clearance) {
          if (remaining() > 0.0) {
            j = joint_solve(false);
            note_time(j.deadline_hit);
          } else {
            note_time(true);
          }
        }
        const double joint_seconds = since(th2);
        hand_seconds[task] += joint_seconds;
        arm_seconds[task] -= joint_seconds;
        if (j.success()) {
          take_hand(j);
          g.arm_joints = j.arm_joints;
          g.reachable = true;
          g.arm_position_error = 0.0;
          g.arm_orientation_error = 0.0;
          g.manipulability = manipulability(man.arm.jacobian(j.arm_joints));
          if (options.arm_ik.joint_limit_factor)
            g.manipulability *= joint_limit_factor(j.arm_joints, man.arm.lower_limits(), man.arm.upper_limits());
          g.arm_reason.clear();
        } else {
          g.arm_reason += "; " + j.reason;
        }
      }
      arm_seconds[task] += since(ta);
    } else {
      g.reachable = g.hand_ik_success;
      g.manipulability = g.hand_ik_success ? 1.0 : 0.0;
      g.arm_name = "none";
    }
    if (g.hand_ik_success && !deferred[task]) g.intrusion = detail::capsule_intrusion(man.hand, g.hand_joints, g.palm_in_root, object, surface_ptr);
    g.clear = g.intrusion <= options.max_intrusion;
    g.clear_required = options.require_clear;
    solved[task] = std::move(g);
  };
  // Tasks [first, last): tasks differ in length (an unreachable palm pose costs extra rounds),
  // so a shared queue, in task order, keeps both cores busy; each task's result is its own.
  // Deferring pays only when more candidates may follow (a reserve, the hidden back, the search
  // near the top): otherwise the deferred tasks come next anyway, their hand IK solved twice.
  const bool defer = options.defer_intruding_reach && options.hand_ik.phalanx_clearance &&
                     (options.reserve_triplets_per_shape > 0 || options.hidden_contacts || options.near_top_search);
  auto run_listed = [&](const std::vector<std::size_t>& list, bool chase_reach) {
    const unsigned workers = detail::resolve_threads(options.threads);
    detail::parallel_for_each_index(list.size(), workers, [&](std::size_t i) {
      const std::size_t task = list[i], c = task / kManipulators, m = task % kManipulators;
      const double left = remaining();
      if (left <= 0.0) return;
      [&]<std::size_t... I>(std::index_sequence<I...>) {
        ((I == m ? solve_one(std::get<I>(manipulators), std::get<I>(hand_iks), m, candidates[c], left, task, chase_reach) : void()), ...);
      }(std::index_sequence_for<Manipulators...>{});
    });
  };
  auto run_tasks = [&](std::size_t first, std::size_t last) {
    std::vector<std::size_t> list(last - first);
    for (std::size_t i = 0; i < list.size(); ++i) list[i] = first + i;
    run_listed(list, !defer);
  };
  auto clear = [](const Grasp& g) { return g.clear; };
  const std::size_t first_round = first_candidates * kManipulators;
  run_tasks(0, first_round);
  std::size_t tasks = first_round;
  // Whether a task before `end` gave a usable grasp that stays clear and is robust: a fragile
  // one (force closure only if the normals are right) sends the plan on to the reserve and the
  // hidden back, like an intruding one.
  auto clear_one_before = [&](std::size_t end) {
    return std::any_of(solved.begin(), solved.begin() + static_cast<std::ptrdiff_t>(end),
                       [&](const auto& g) { return g && g->usable() && clear(*g) && g->robust; });
  };
  if (!clear_one_before(first_round) && first_round < all_tasks && remaining() > 0.0) {
    run_tasks(first_round, all_tasks);
    tasks = all_tasks;
  }
  // The candidates a further search appended: solved after those before them.
  auto solve_appended = [&]() {
    all_tasks = candidates.size() * kManipulators;
    solved.resize(all_tasks);
    deferred.resize(all_tasks, 0);
    timed_out.resize(all_tasks, 0);
    hand_seconds.resize(all_tasks, 0.0);
    arm_seconds.resize(all_tasks, 0.0);
    run_tasks(tasks, all_tasks);
    tasks = all_tasks;
  };
  if (!clear_one_before(tasks) && search_hidden() > 0) solve_appended();
  if (!clear_one_before(tasks) && search_near_top() > 0) solve_appended();
  if (!clear_one_before(tasks) && search_with_edges() > 0) solve_appended();
  // Still no clear grasp: the deferred tasks solved again in full, their hand-arm rounds too.
  if (defer && !clear_one_before(tasks) && remaining() > 0.0) {
    std::vector<std::size_t> list;
    for (std::size_t task = 0; task < tasks; ++task) {
      if (deferred[task]) list.push_back(task);
    }
    if (!list.empty()) {
      const std::vector<double> hand_before(hand_seconds), arm_before(arm_seconds);
      for (std::size_t task : list) hand_seconds[task] = arm_seconds[task] = 0.0;  // a task the budget skips keeps its first time
      run_listed(list, true);
      for (std::size_t task : list) {  // the time of both attempts counts
        hand_seconds[task] += hand_before[task];
        arm_seconds[task] += arm_before[task];
      }
    }
  }
  for (std::size_t task = 0; task < tasks; ++task) {
    const std::size_t first_of_candidate = task - task % kManipulators;
    if (solved[task] && task != first_of_candidate) {
      solved[task]->force_closure_margin = solved[first_of_candidate] ? solved[first_of_candidate]->force_closure_margin
                                                                      : force_closure_margin(solved[task]->contacts, options.mu, 1e-6);
    }
  }
  for (std::size_t task = 0; task < tasks; ++task) {
    result.seconds.hand_ik += hand_seconds[task];
    result.seconds.arm_ik += arm_seconds[task];
    if (solved[task]) result.grasps.push_back(std::move(*solved[task]));
    else result.deadline_hit = true;
    if (timed_out[task]) result.deadline_hit = true;
  }
  // A step skipped for want of time (a fallback search, a round, a retry) cut the plan short too.
  if (remaining() <= 0.0) result.deadline_hit = true;

  // 6. Ranking.
  detail::stable_sort_aligned(result.grasps.begin(), result.grasps.end(), [&](const Grasp& a, const Grasp& b) {
    if (a.usable() != b.usable()) return a.usable();
    if (clear(a) != clear(b)) return clear(a);
    if (clear(a) && a.robust != b.robust) return a.robust;
    if (!clear(a) && a.hand_ik_success && b.hand_ik_success && a.intrusion != b.intrusion) return a.intrusion < b.intrusion;
    if (a.hand_ik_success != b.hand_ik_success) return a.hand_ik_success;
    return a.hand_ik_cost < b.hand_ik_cost;
  });
  std::size_t usable = 0;
  while (usable < result.grasps.size() && result.grasps[usable].usable()) ++usable;
  // Among intruding grasps the shallowest stays first: the manipulability tie-break is for clear ones.
  if (usable > 1 && clear(result.grasps[0])) {
    const double tie = result.grasps[0].hand_ik_cost + options.cost_tie;
    // The band: the first grasp's group (clear, and as robust as it) within cost_tie of it.
    const bool first_robust = result.grasps[0].robust;
    std::size_t band = 0;
    while (band < usable && result.grasps[band].hand_ik_cost <= tie && clear(result.grasps[band]) &&
           result.grasps[band].robust == first_robust)
      ++band;
    detail::stable_sort_aligned(result.grasps.begin(), result.grasps.begin() + static_cast<std::ptrdiff_t>(band),
                                [](const Grasp& a, const Grasp& b) { return a.manipulability > b.manipulability; });
  }
  result.seconds.total = since(t0);
  if (usable == 0) {
    const bool any_hand = std::any_of(result.grasps.begin(), result.grasps.end(), [](const Grasp& g) { return g.hand_ik_success; });
    if (result.grasps.empty()) return finish(PlanStage::HandIk, "the time budget ran out before any hand IK finished");
    if (!any_hand) return finish(PlanStage::HandIk, "hand IK failed for every candidate: " + result.grasps.front().hand_ik_reason);
    const auto intruding = std::find_if(result.grasps.begin(), result.grasps.end(),
                                        [](const Grasp& g) { return g.hand_ik_success && g.reachable && !g.clear; });
    if (intruding != result.grasps.end()) {  // require_clear refused them: the shallowest ranks first
      return finish(PlanStage::HandIk, "no grasp stays clear of the object (require_clear): the shallowest goes " +
                                           std::to_string(intruding->intrusion * 1e3) + " mm into it (max_intrusion " +
                                           std::to_string(options.max_intrusion * 1e3) + " mm; " + intruding->manipulator_label + ")");
    }
    std::string why = "unreachable: the arm reaches none of the palm poses the hand IK found";
    for (const auto& g : result.grasps) {
      if (g.hand_ik_success) {
        why += " (" + g.manipulator_label + ": " + g.arm_reason + ")";
        break;
      }
    }
    return finish(PlanStage::ArmIk, why);
  }
  return result;
}

template <class M>
using manipulator_hand_t = std::decay_t<decltype(std::declval<M>().hand)>;
}  // namespace detail

/// The planner for a fixed set of manipulators, built once and used for many clouds (a
/// perception loop): each hand's sampled configurations, which the hand IK chooses its starts
/// from (HandIkOptions::start_samples of them, about 1.2 ms per hand for 1024), are made at
/// construction rather than in every plan. plan() is const and keeps no state between calls:
/// one Planner may plan on several threads at once, and gives what plan_with gives.
template <class Searcher, class SizeCost, class ShapeCost, class... Manipulators>
class Planner {
 public:
  static_assert(sizeof...(Manipulators) >= 1, "trigrasp::Planner needs at least one manipulator");

  /// `hand_ik`: the options the hands are sampled with (only start_samples matters here; each
  /// plan uses its own PlanOptions::hand_ik, and samples again if that asks for another number).
  explicit Planner(std::tuple<Manipulators...> manipulators, const HandIkOptions& hand_ik = {}, Searcher searcher = Searcher{})
      : manipulators_(std::move(manipulators)),
        hand_iks_(std::apply(
            [&](const auto&... man) { return std::make_tuple(HandIk<detail::manipulator_hand_t<Manipulators>>(man.hand, hand_ik)...); },
            manipulators_)),
        searcher_(std::move(searcher)) {}

  /// Plans grasps on `cloud` (any PointCloud). Throws std::invalid_argument on bad options or an
  /// unusable cloud (empty, non-finite only, an extent beyond max_extent) before any work; "no
  /// grasp" is a result with a stage and a reason. A cloud larger than the budget allows
  /// (PlanOptions::thinning_step) is read every k-th point (those points are copied, 24 bytes
  /// each); the grasps' cloud_indices are always indices into `cloud`. Otherwise the cloud is
  /// read in place.
  template <class Cloud>
  PlanResult plan(const Cloud& cloud, const PlanOptions& options = {}) const {
    return plan(cloud, options, std::chrono::steady_clock::now());
  }
  /// As above, with the time budget (and PlanTimes::total) counted from `started` rather than
  /// from the call, e.g. from when the cloud was captured.
  template <class Cloud>
  PlanResult plan(const Cloud& cloud, const PlanOptions& options, std::chrono::steady_clock::time_point started) const {
    require_point_cloud<Cloud>();
    options.validate();
    const std::size_t points = cloud_size(cloud);
    const std::size_t step = options.thinning_step(points);
    if (step == 1) return detail::plan_points<Searcher, SizeCost, ShapeCost>(cloud, options, manipulators_, hand_iks_, searcher_, started);
    // Every step-th point, gathered: a strided walk over a large cloud misses the cache at every
    // point, and the kd-tree walks the points many times.
    std::vector<Eigen::Vector3d> kept;
    kept.reserve(points / step + 1);
    for (std::size_t i = 0; i < points; i += step) kept.push_back(cloud_point(cloud, i));
    PlanResult result = detail::plan_points<Searcher, SizeCost, ShapeCost>(kept, options, manipulators_, hand_iks_, searcher_, started);
    result.cloud_points = points;
    result.thinning_step = step;
    for (Grasp& g : result.grasps) {
      for (auto& i : g.cloud_indices) i *= step;
    }
    return result;
  }

  const std::tuple<Manipulators...>& manipulators() const { return manipulators_; }

 private:
  std::tuple<Manipulators...> manipulators_;
  std::tuple<HandIk<detail::manipulator_hand_t<Manipulators>>...> hand_iks_;
  Searcher searcher_;
};

/// A Planner for `manipulators`, e.g. `const auto planner = make_planner(icub_manipulators());`
/// then `planner.plan(cloud, options)` for every cloud.
template <class Searcher = Dpso, class SizeCost = HandSizeCost, class ShapeCost = HandShapeCost, class... Manipulators>
Planner<Searcher, SizeCost, ShapeCost, Manipulators...> make_planner(std::tuple<Manipulators...> manipulators, const HandIkOptions& hand_ik = {},
                                                                     Searcher searcher = Searcher{}) {
  return Planner<Searcher, SizeCost, ShapeCost, Manipulators...>(std::move(manipulators), hand_ik, std::move(searcher));
}

/// Plans grasps on `cloud` with the given manipulators: a Planner made for this one call (see
/// Planner::plan for what it throws and returns). To plan on many clouds, make the Planner once.
template <class Searcher = Dpso, class SizeCost = HandSizeCost, class ShapeCost = HandShapeCost, class Cloud, class... Manipulators>
PlanResult plan_with(const Cloud& cloud, const PlanOptions& options, const std::tuple<Manipulators...>& manipulators,
                     const Searcher& searcher = Searcher{}) {
  options.validate();  // before the hands are sampled; the Planner checks the cloud type and the manipulators
  const auto started = std::chrono::steady_clock::now();  // the hands' sampling counts against the budget
  return make_planner<Searcher, SizeCost, ShapeCost>(manipulators, options.hand_ik, searcher).plan(cloud, options, started);
}

/// plan_with for the iCub's two hands and arms.
template <class Cloud>
PlanResult plan(const Cloud& cloud, const PlanOptions& options = {}) {
  return plan_with(cloud, options, icub_manipulators());
}

}  // namespace trigrasp
