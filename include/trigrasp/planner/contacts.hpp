// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Stages 1-2 of the planner: the cloud's input checks, voxel sampling, normals at the sampled
// points (PCA over the full cloud, oriented toward the viewpoint), and the pad fit that makes a
// sampled point a contact. Contacts come out in the root frame. Every step checks the deadline,
// so that a dense cloud, a fine leaf or a wide normal radius ends in "the budget ran out" rather
// than overrunning it.
#pragma once

#include "../cloud/cloud_traits.hpp"
#include "../cloud/kdtree.hpp"
#include "../detail/check.hpp"
#include "../normals.hpp"
#include "../sampling.hpp"
#include "../search/contact_set.hpp"
#include "options.hpp"
#include "result.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace trigrasp::detail {

/// One plan's clock: when it began and when its budget ends.
class PlanClock {
 public:
  using Clock = std::chrono::steady_clock;
  PlanClock(Clock::time_point started, double budget_seconds)
      : started_(started), deadline_(started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(budget_seconds))) {}
  /// Seconds left (negative once the deadline has passed).
  double remaining() const { return std::chrono::duration<double>(deadline_ - Clock::now()).count(); }
  bool expired() const { return Clock::now() >= deadline_; }
  Clock::time_point deadline() const { return deadline_; }
  double elapsed() const { return since(started_); }
  static double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
  /// The same start with the deadline `fraction` (in [0, 1]) of the budget earlier: the clock of
  /// the stages that must leave that share to a last one.
  PlanClock leaving(double fraction) const {
    return PlanClock(started_, (1.0 - fraction) * std::chrono::duration<double>(deadline_ - started_).count());
  }

 private:
  Clock::time_point started_, deadline_;
};

/// Ends a plan with no usable grasp: the stage, the reason and the total time.
inline PlanResult& fail(PlanResult& result, PlanStage stage, std::string reason, const PlanClock& clock) {
  result.failed_stage = stage;
  result.reason = std::move(reason);
  result.seconds.total = clock.elapsed();
  return result;
}

/// The reason for a plan the budget ended in `stage`; marks the deadline hit.
inline std::string out_of_time(PlanResult& result, double time_budget, const char* stage, const std::string& progress) {
  result.deadline_hit = true;
  return "the time budget (" + std::to_string(time_budget) + " s) ran out in the " + stage + " stage" + progress +
         ": give a longer time_budget, a larger voxel_leaf or a smaller normal_radius";
}

/// What stages 1-2 give the rest of the plan.
struct FrontEnd {
  ContactSet contacts;               ///< root frame, with their indices in the cloud
  std::vector<char> on_edge;         ///< of each contact: an edge (FrontEndOptions::max_contact_curvature)
  std::vector<double> plane_offset;  ///< of each contact: to its fitted plane (Normals::plane_offset)
};

/// Counts the cloud's points and checks that it can be planned on (before any work): throws
/// std::invalid_argument on fewer than 3 finite points or an extent beyond max_extent.
template <class Cloud>
void check_cloud(const Cloud& cloud, const FrontEndOptions& options, PlanResult& result) {
  result.cloud_points = cloud_size(cloud);
  Eigen::AlignedBox3d box;
  for (std::size_t i = 0; i < result.cloud_points; ++i) {
    if (cloud_point_finite(cloud, i)) {
      box.extend(cloud_point(cloud, i));
      ++result.finite_points;
    }
  }
  if (result.finite_points < 3) throw_invalid("plan", "cloud", result.finite_points, "needs at least 3 finite points");
  const double extent = box.diagonal().norm();
  if (extent > options.max_extent) {
    throw_invalid("plan", "cloud extent (m)", extent, "exceeds max_extent: trigrasp expects metres (is the cloud in millimetres?)");
  }
}

/// Why fewer than 3 sampled points became contacts: the causes, largest first.
inline std::string no_contacts_reason(const Normals& normals, std::size_t contacts, std::size_t sampled, std::size_t pad_misfits,
                                      std::size_t table_misfits, const FrontEndOptions& options) {
  std::string why = "fewer than 3 contacts (" + std::to_string(contacts) + " of " + std::to_string(sampled) + " sampled points): ";
  std::vector<std::pair<std::size_t, std::string>> causes;
  causes.emplace_back(normals.degenerate_count,
                      std::to_string(normals.degenerate_count) + " have neighbourhoods without a surface (coincident or collinear points)");
  causes.emplace_back(normals.too_few_neighbours_count,
                      std::to_string(normals.too_few_neighbours_count) + " have fewer than " + std::to_string(options.normal_min_neighbours) +
                          " neighbours within the " + std::to_string(options.normal_radius * 1e3) + " mm normal radius (the cloud is too sparse)");
  causes.emplace_back(pad_misfits, std::to_string(pad_misfits) +
                                       " have normals that would send a fingertip pad into the cloud (pad_fit_tolerance; "
                                       "is the object smaller than a fingertip, or the cloud not in metres?)");
  causes.emplace_back(table_misfits, std::to_string(table_misfits) +
                                         " are so near the table that a fingertip pad on them would go below it (support_plane)");
  std::stable_sort(causes.begin(), causes.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  bool first = true;
  for (const auto& [count, text] : causes) {
    if (count == 0) continue;
    why += (first ? "" : "; ") + text;
    first = false;
  }
  if (first) why += "the cloud has too few points";
  return why;
}

/// Stages 1-2 on `cloud` (checked by check_cloud): the contacts, or none with the stage and
/// reason set in `result`. `pad_radius`: metres, the smallest fingertip radius of the hands.
template <class Cloud>
std::optional<FrontEnd> run_front_end(const Cloud& cloud, const PlanOptions& options, double pad_radius, const PlanClock& clock,
                                      PlanResult& result) {
  using Clock = PlanClock::Clock;
  const FrontEndOptions& fe = options.front_end;
  // 1. Sampling.
  auto t = Clock::now();
  const VoxelSample sample = voxel_sample(cloud, fe.voxel_leaf);
  result.sampled_points = sample.size();
  result.seconds.sampling = PlanClock::since(t);
  if (clock.expired()) {
    fail(result, PlanStage::Sampling, out_of_time(result, options.time_budget, "sampling", ""), clock);
    return std::nullopt;
  }
  // 2. Normals at the sampled points, from the full cloud.
  t = Clock::now();
  const KdTree tree(cloud);
  NormalOptions no;
  no.radius = fe.normal_radius;
  no.viewpoint = options.viewpoint;
  no.min_neighbours = fe.normal_min_neighbours;
  no.threads = options.threads;
  no.not_after = clock.deadline();
  const Normals normals = estimate_normals(tree, std::span<const PointIndex>(sample.indices), no);
  auto stop = [&](const std::string& progress) {
    result.seconds.normals = PlanClock::since(t);
    fail(result, PlanStage::Normals, out_of_time(result, options.time_budget, "normals", progress), clock);
    return std::nullopt;
  };
  if (normals.not_computed_count > 0) {
    return stop(" (" + std::to_string(sample.size() - normals.not_computed_count) + " of " + std::to_string(sample.size()) +
                " sampled points done)");
  }
  const ContactSet in_cloud_frame = ContactSet::from_sample(cloud, sample, normals);
  std::vector<std::size_t> valid;  // of in_cloud_frame's contacts, in its order: their entry in `normals`
  valid.reserve(in_cloud_frame.size());
  for (std::size_t k = 0; k < sample.size(); ++k)
    if (normals.valid(k)) valid.push_back(k);
  std::vector<Contact> in_root;
  std::vector<PointIndex> index;
  FrontEnd out;
  in_root.reserve(in_cloud_frame.size());
  for (std::size_t k = 0; k < in_cloud_frame.size(); ++k) {
    if (k % 256 == 0 && clock.expired()) return stop(" (checking where the fingertip pads fit)");
    const Contact& c = in_cloud_frame[k];
    if (fe.pad_fit_tolerance && !pad_fits(tree, c.position, c.normal, pad_radius, *fe.pad_fit_tolerance)) {
      ++result.pad_misfits;
      continue;
    }
    const Contact root{options.cloud_to_root * c.position, (options.cloud_to_root.linear() * c.normal).normalized()};
    // A pad on a contact within a fingertip of the table would go below it: no hand takes it.
    // The pad's centre is aimed (HandIkOptions::pad_standoff) beyond the fingertip's radius.
    const double pad_reach = pad_radius + options.hand_ik.pad_standoff;
    if (options.support_plane &&
        options.support_plane->signedDistance(root.position + pad_reach * root.normal) < pad_radius - options.ranking.max_below_table) {
      ++result.table_misfits;
      continue;
    }
    in_root.push_back(root);
    index.push_back(in_cloud_frame.cloud_index(k));
    out.on_edge.push_back(fe.max_contact_curvature && normals.curvature[valid[k]] > *fe.max_contact_curvature);
    out.plane_offset.push_back(normals.plane_offset[valid[k]]);
    result.edge_points += out.on_edge.back();
  }
  out.contacts = ContactSet(std::move(in_root), std::move(index));
  result.contacts = out.contacts.size();
  result.seconds.normals = PlanClock::since(t);
  if (out.contacts.size() < 3) {
    fail(result, PlanStage::Normals, no_contacts_reason(normals, out.contacts.size(), sample.size(), result.pad_misfits, result.table_misfits, fe), clock);
    return std::nullopt;
  }
  return out;
}

}  // namespace trigrasp::detail
