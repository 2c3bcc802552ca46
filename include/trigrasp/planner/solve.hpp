// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Stages 4-5 for one candidate and one manipulator (a task): the hand IK, then the arm to each of
// the hand's solutions in order of cost; when the arm reaches none, hand and arm solved together
// from the arm's closest approach (ArmStageOptions::joint_hand_arm). A task
// writes only its own record, so the tasks of a plan can run on any number of threads and give
// the same answer.
#pragma once

#include "../arm/arm_model.hpp"
#include "../force_closure.hpp"
#include "../geometry/ellipsoid.hpp"
#include "../ik/arm_ik.hpp"
#include "../ik/hand_arm_ik.hpp"
#include "../ik/hand_ik.hpp"
#include "../ik/surface.hpp"
#include "contacts.hpp"
#include "intrusion.hpp"
#include "manipulator.hpp"
#include "options.hpp"
#include "result.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

namespace trigrasp::detail {

/// What one task leaves: its grasp (none when the budget skipped it), its time and how it ended.
struct TaskRecord {
  std::optional<Grasp> grasp;
  double hand_seconds = 0.0, arm_seconds = 0.0;
  bool timed_out = false;  ///< the budget cut it short somewhere
  /// With phalanx clearance, the hand found no configuration clear of the object; solving it
  /// again without the clearance (a grasp that intrudes) waits until the plan has no usable clear
  /// grasp, since one that intrudes would rank after it.
  bool intruding_pending = false;
};

/// How a task solves the hand: with the phalanx clearance (when the options ask for it), the
/// re-solve without it left to a later pass; or that later pass, without the clearance.
enum class HandPass : std::uint8_t { Clear, Intruding };

/// What every task of a plan shares, read only.
struct SolveContext {
  const PlanOptions& options;
  const PlanClock& clock;
  const Ellipsoid& object;        ///< the completed view's ellipsoid, root frame
  const SurfaceModel* surface;    ///< the completed surface the phalanges keep clear of, or none
};

/// A hand IK solution (or hand and arm solved together) into the grasp.
template <class Solution>
void take_hand(Grasp& g, const Solution& h) {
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
}

/// One task: `g` holds the candidate's description on entry and the solved grasp on return.
template <class M, class HandIkT>
class TaskSolve {
 public:
  TaskSolve(const M& man, const HandIkT& hand_ik, const Triplet& triplet, const SolveContext& ctx, TaskRecord& record)
      : man_(man), hand_ik_(hand_ik), triplet_(triplet), ctx_(ctx), record_(record) {}

  /// `left`: seconds of the plan left when the task began (the first hand IK's budget).
  void run(Grasp g, double left, HandPass pass) {
    left_ = left;
    solve_hand(g, pass);
    record_.intruding_pending = pass == HandPass::Clear && !g.hand_ik_success && ctx_.options.hand_ik.phalanx_clearance;
    if (record_.intruding_pending)
      g.hand_ik_reason += " (with the phalanges clear of the object; not solved without that, as the plan found a usable clear"
                          " grasp or ran out of time first)";
    if constexpr (HasArm<M>) {
      place_with_arm(g);
    } else {
      g.reachable = g.hand_ik_success;
      g.manipulability = g.hand_ik_success ? 1.0 : 0.0;
      g.arm_name = "none";
    }
    if (g.hand_ik_success) g.intrusion = capsule_intrusion(man_.hand, g.hand_joints, g.palm_in_root, ctx_.object, ctx_.surface);
    g.clear = g.intrusion <= ctx_.options.ranking.max_intrusion;
    g.clear_required = ctx_.options.ranking.require_clear;
    place_hand(g);
    record_.grasp = std::move(g);
  }

 private:
  using Clock = PlanClock::Clock;
  using HandSolutions = decltype(std::declval<const HandIkT&>().solve_all(Triplet{}, Ellipsoid{}, 1.0));

  // The names of the joints, and the hand's capsules where the arm's joints put it.
  void place_hand(Grasp& g) const {
    g.hand_joint_names = actuated_joint_names_of(man_.hand, g.hand_joints.size());
    g.reached_palm_in_root = g.palm_in_root;
    if constexpr (HasArm<M>) {
      using Arm = std::decay_t<decltype(man_.arm)>;
      g.arm_joint_names = joint_names_of(man_.arm, g.arm_joints.size());
      if (g.arm_joints.size() == Arm::kJoints && g.arm_joints.allFinite())
        g.reached_palm_in_root = man_.arm.end_effector(typename ArmIk<Arm>::Joints(g.arm_joints)) * man_.palm_in_end_effector;
    }
    g.hand_capsules.clear();
    using HandJoints = typename HandIk<manipulator_hand_t<M>>::Joints;
    if (g.hand_joints.size() != HandJoints::RowsAtCompileTime && HandJoints::RowsAtCompileTime != Eigen::Dynamic) return;
    if (g.hand_joints.size() == 0 || !g.hand_joints.allFinite()) return;
    g.hand_capsules = placed_capsules(man_.hand, g.hand_joints, g.reached_palm_in_root, ctx_.object, ctx_.surface, ctx_.options.support_plane);
    if constexpr (HasArm<M>) g.arm_capsules = placed_arm_capsules(man_.arm, g.arm_joints, ctx_.object, ctx_.surface, ctx_.options.support_plane);
    for (const auto* capsules : {&g.hand_capsules, &g.arm_capsules})
      for (const PlacedCapsule& c : *capsules)
        if (!std::isnan(c.table_depth)) g.table_depth = std::max(g.table_depth, c.table_depth);
    g.above_table = !(g.table_depth > ctx_.options.ranking.max_below_table);
  }

  double budget() const { return std::min(ctx_.options.hand_ik.time_budget, std::max(1e-4, ctx_.clock.remaining())); }
  void note_time(bool cut) {
    if (cut) record_.timed_out = true;
  }

  // The hand IK: with phalanx clearance on the first pass (when the options ask for it), without
  // it on the intruding pass, for a triplet the first found no clear configuration of: a grasp
  // that intrudes (and ranks after the clear ones) rather than none.
  void solve_hand(Grasp& g, HandPass pass) {
    const auto th = Clock::now();
    const double seconds = std::min(ctx_.options.hand_ik.time_budget, left_);
    if (pass == HandPass::Clear)
      hand_solutions_ = hand_ik_.solve_all(triplet_, ctx_.object, seconds, std::nullopt, ctx_.surface, ctx_.options.support_plane);
    else
      hand_solutions_ = hand_ik_.without_phalanx_clearance().solve_all(triplet_, ctx_.object, seconds, std::nullopt, nullptr,
                                                                       ctx_.options.support_plane);
    record_.hand_seconds += PlanClock::since(th);
    note_time(hand_solutions_.front().deadline_hit);
    take_hand(g, hand_solutions_.front());
  }

  // The arm to the hand's solutions, then, reaching none, the joint solve.
  void place_with_arm(Grasp& g) {
    g.arm_name = man_.arm.name();
    const auto ta = Clock::now();
    const bool reached = offer_to_arm(g, hand_solutions_);
    if (!reached && have_arm_ && g.hand_ik_success && ctx_.options.arm.joint_hand_arm && ctx_.clock.remaining() > 0.0) joint_solve(g);
    record_.arm_seconds += PlanClock::since(ta);
  }

  // The hand's solutions in order of cost: the first the arm reaches is the grasp; when it
  // reaches none, the cheapest is kept with the arm's closest approach.
  bool offer_to_arm(Grasp& g, const HandSolutions& solutions) {
    for (const auto& h : solutions) {
      if (!h.success()) break;
      const double arm_left = ctx_.clock.remaining();
      if (arm_left <= 0.0) {
        if (!have_arm_) g.arm_reason = "the time budget ran out before the arm IK";
        note_time(true);
        return false;
      }
      ArmIkOptions ao = ctx_.options.arm.ik;
      ao.time_budget = std::min(ao.time_budget, arm_left);
      const ArmIk<std::decay_t<decltype(man_.arm)>> arm_ik(man_.arm, ao);
      const auto a = arm_ik.solve(h.palm * man_.palm_in_end_effector.inverse(), std::nullopt, ctx_.options.support_plane);
      note_time(a.deadline_hit);
      if (!have_arm_ || a.reachable) {
        take_hand(g, h);
        g.arm_joints = a.joints;
        g.reachable = a.reachable;
        g.arm_position_error = a.position_error;
        g.arm_orientation_error = a.orientation_error;
        g.manipulability = a.manipulability;
        g.arm_reason = a.reason;
        have_arm_ = true;
      }
      if (a.reachable) return true;
    }
    return false;
  }

  // Hand and arm solved together, from the arm's closest approach and that hand solution's
  // fingers: the palm is then where the arm puts it, reachable by construction. With phalanx
  // clearance its capsule points are kept out as in the hand IK; when that fails, solved again
  // without them: a reachable grasp that intrudes rather than none.
  void joint_solve(Grasp& g) {
    const auto th = Clock::now();
    auto solve = [&](bool clearance) {
      return solve_hand_arm(man_.hand, man_.arm, man_.palm_in_end_effector, triplet_, g.contact_of_finger, ctx_.object,
                            typename ArmIk<std::decay_t<decltype(man_.arm)>>::Joints(g.arm_joints),
                            typename HandIk<manipulator_hand_t<M>>::Joints(g.hand_joints), ctx_.options.hand_ik, budget(),
                            clearance ? hand_ik_.clearance_for(ctx_.object) : decltype(hand_ik_.clearance_for(ctx_.object)){}, ctx_.surface);
    };
    auto j = solve(ctx_.options.hand_ik.phalanx_clearance);
    note_time(j.deadline_hit);
    if (!j.success() && ctx_.options.hand_ik.phalanx_clearance) {
      if (ctx_.clock.remaining() > 0.0) {
        j = solve(false);
        note_time(j.deadline_hit);
      } else {
        note_time(true);
      }
    }
    const double joint_seconds = PlanClock::since(th);
    record_.hand_seconds += joint_seconds;
    record_.arm_seconds -= joint_seconds;
    if (!j.success()) {
      g.arm_reason += "; " + j.reason;
      return;
    }
    take_hand(g, j);
    g.arm_joints = j.arm_joints;
    g.reachable = true;
    g.arm_position_error = 0.0;
    g.arm_orientation_error = 0.0;
    g.manipulability = manipulability(man_.arm.jacobian(j.arm_joints));
    if (ctx_.options.arm.ik.joint_limit_factor)
      g.manipulability *= joint_limit_factor(j.arm_joints, man_.arm.lower_limits(), man_.arm.upper_limits());
    g.arm_reason.clear();
  }

  const M& man_;
  const HandIkT& hand_ik_;
  const Triplet& triplet_;
  const SolveContext& ctx_;
  TaskRecord& record_;
  HandSolutions hand_solutions_;
  bool have_arm_ = false;
  double left_ = 0.0;
};

}  // namespace trigrasp::detail
