// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Stage 6: the order of the grasps, independent of thread timing. Usable grasps (hand IK
// succeeded, the arm reaches the palm pose, clear when RankingOptions::require_clear) come
// first, then the others above the table, then those the hand and arm reach; among them those
// that stay clear of the completed object, then those whose approach from the pre-grasp is
// clear (Grasp::approach_blocked), and of those the robust ones
// (force closure with the normals off by up to CandidateSearchOptions::normal_error); among those
// that do not stay clear, the shallowest first; then by hand IK cost (sum_i 1 + z_i . n_i). When
// the best is clear, costs within cost_tie of it count as equal and the highest manipulability
// comes first among them. Remaining ties keep the candidate order (source, shape, search rank)
// and the manipulator order.
#pragma once

#include "../detail/sort.hpp"
#include "options.hpp"
#include "result.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace trigrasp::detail {

inline void rank_grasps(std::vector<Grasp>& grasps, const RankingOptions& options) {
  stable_sort_aligned(grasps.begin(), grasps.end(), [](const Grasp& a, const Grasp& b) {
    if (a.usable() != b.usable()) return a.usable();
    if (a.above_table != b.above_table) return a.above_table;
    // Among the refused, those the hand and the arm both reach first: the closest to usable.
    const bool a_reached = a.hand_ik_success && a.reachable, b_reached = b.hand_ik_success && b.reachable;
    if (a_reached != b_reached) return a_reached;
    if (a.clear != b.clear) return a.clear;
    if (a.approach_blocked() != b.approach_blocked()) return !a.approach_blocked();
    if (a.clear && a.robust != b.robust) return a.robust;
    if (!a.clear && a.hand_ik_success && b.hand_ik_success && a.intrusion != b.intrusion) return a.intrusion < b.intrusion;
    if (a.hand_ik_success != b.hand_ik_success) return a.hand_ik_success;
    return a.hand_ik_cost < b.hand_ik_cost;
  });
  std::size_t usable = 0;
  while (usable < grasps.size() && grasps[usable].usable()) ++usable;
  // Among intruding grasps the shallowest stays first: the manipulability tie-break is for clear ones.
  if (usable < 2 || !grasps[0].clear) return;
  const double tie = grasps[0].hand_ik_cost + options.cost_tie;
  // The band: the first grasp's group (clear, and as robust as it) within cost_tie of it.
  const bool first_robust = grasps[0].robust;
  std::size_t band = 0;
  while (band < usable && grasps[band].hand_ik_cost <= tie && grasps[band].clear && grasps[band].robust == first_robust &&
         grasps[band].approach_blocked() == grasps[0].approach_blocked())
    ++band;
  stable_sort_aligned(grasps.begin(), grasps.begin() + static_cast<std::ptrdiff_t>(band),
                      [](const Grasp& a, const Grasp& b) { return a.manipulability > b.manipulability; });
}

/// When no grasp of the ranked `grasps` is usable: the stage that stopped them and why.
inline std::optional<std::pair<PlanStage, std::string>> no_grasp_reason(const std::vector<Grasp>& grasps, const RankingOptions& options) {
  if (!grasps.empty() && grasps.front().usable()) return std::nullopt;
  if (grasps.empty()) return std::pair{PlanStage::HandIk, std::string("the time budget ran out before any hand IK finished")};
  const bool any_hand = std::any_of(grasps.begin(), grasps.end(), [](const Grasp& g) { return g.hand_ik_success; });
  if (!any_hand) return std::pair{PlanStage::HandIk, "hand IK failed for every candidate: " + grasps.front().hand_ik_reason};
  const auto reached = [](const Grasp& g) { return g.hand_ik_success && g.reachable; };
  if (std::any_of(grasps.begin(), grasps.end(), reached) &&
      std::none_of(grasps.begin(), grasps.end(), [&](const Grasp& g) { return reached(g) && g.above_table; })) {
    double shallowest = std::numeric_limits<double>::infinity();
    for (const Grasp& g : grasps)
      if (reached(g)) shallowest = std::min(shallowest, g.table_depth);
    return std::pair{PlanStage::HandIk, "every grasp the hand IK found and the arm reaches goes below the table (support_plane): the shallowest " +
                                            std::to_string(shallowest * 1e3) + " mm (max_below_table " + std::to_string(options.max_below_table * 1e3) +
                                            " mm)"};
  }
  const auto intruding = std::find_if(grasps.begin(), grasps.end(), [](const Grasp& g) { return g.hand_ik_success && g.reachable && g.above_table && !g.clear; });
  if (intruding != grasps.end()) {  // require_clear refused them: the shallowest ranks first
    return std::pair{PlanStage::HandIk, "no grasp stays clear of the object (require_clear): the shallowest goes " +
                                            std::to_string(intruding->intrusion * 1e3) + " mm into it (max_intrusion " +
                                            std::to_string(options.max_intrusion * 1e3) + " mm; " + intruding->manipulator_label + ")"};
  }
  std::string why = "unreachable: the arm reaches none of the palm poses the hand IK found";
  for (const auto& g : grasps) {
    if (g.hand_ik_success) {
      why += " (" + g.manipulator_label + ": " + g.arm_reason + ")";
      break;
    }
  }
  return std::pair{PlanStage::ArmIk, why};
}

}  // namespace trigrasp::detail
