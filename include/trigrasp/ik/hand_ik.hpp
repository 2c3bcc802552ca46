// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Hand inverse kinematics (paper sec. IV): given three contacts (positions and outward unit
// normals, in any frame: the object frame, usually the robot's root frame) and the object's
// ellipsoid in the same frame, find the palm pose and the actuated finger joints so that
//   - each fingertip pad centre lies within `position_tolerance` of its target, the contact moved
//     out by the fingertip radius plus `pad_standoff` along the normal (the pad touches the
//     surface, or stops that short of it; its centre does not sink into it),
//   - the palm centre lies outside the ellipsoid grown by the palm capsule's radius (so the
//     palm surface stays outside the ellipsoid),
//   - the joints respect their limits,
// minimising sum_i (1 + z_i . n_i) in [0, 6]: each pad pushes along -n_i (0 is ideal).
// Solved with NLopt's SLSQP (the LocalSolver policy; ik/ipopt_solver.hpp offers IPOPT) from
// analytic gradients (checked against finite differences in the tests), for every assignment of
// contacts to fingers and several starts (the first ones chosen from a table of sampled hand
// configurations whose pads fit the targets); the best success wins
// by a fixed order (lowest cost, then assignment and start order), so the answer does not depend
// on timing. The palm pose is x = [p, w, q]: position p, orientation R = R0 Exp(w) about a start
// orientation R0 (fitted to the contacts), actuated joints q.
// Link trigrasp::ik (NLopt).
#pragma once

#include "../contact.hpp"
#include "../detail/check.hpp"
#include "../detail/sort.hpp"
#include "../geometry/ellipsoid.hpp"
#include "hand_ik_options.hpp"
#include "hand_ik_problem.hpp"
#include "local_solver.hpp"
#include "../hand/hand_model.hpp"
#include "../kinematics/so3.hpp"
#include "nlopt_handle.hpp"
#include "../random.hpp"
#include "surface.hpp"

#include <nlopt.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <array>
#include <chrono>
#include <concepts>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <numeric>
#include <optional>
#include <string>
#include <vector>

namespace trigrasp {

/// Hand IK for hand model H; LocalSolver solves one start (SlsqpSolver by default).
template <class H, class LocalSolver = SlsqpSolver>
class HandIk {
 public:
  static constexpr int N = H::kActuatedJoints;
  using Solution = HandIkSolution<N>;
  using Joints = Eigen::Matrix<double, N, 1>;

  /// A hand without a default constructor (the iCub's: its side is a value) makes HandIk not
  /// default-constructible rather than a hard error where a library asks (std::tuple does).
  HandIk()
    requires std::default_initializable<H>
      : HandIk(H{}) {}
  explicit HandIk(H hand, HandIkOptions options = {}, LocalSolver solver = LocalSolver{})
      : hand_(std::move(hand)), options_(options), solver_(std::move(solver)) {
    require_hand_model<H>();
    options_.validate();
    palm_centre_ = detail::palm_centre_of(hand_);
    palm_radius_ = detail::palm_radius_of(hand_);
    find_clearance_points();
    sample_hand();
  }

  /// Per pair of fingers (thumb-index, thumb-middle, index-middle), the range of distances (m)
  /// between their pad centres over the joint limits, sampled at construction.
  const std::array<std::pair<double, double>, 3>& pad_spans() const { return spans_; }

  /// The capsule end points kept outside `object` grown by their radii when
  /// HandIkOptions::phalanx_clearance is on.
  std::vector<typename detail::HandIkProblem<H>::ClearancePoint> clearance_for(const Ellipsoid& object) const {
    std::vector<typename detail::HandIkProblem<H>::ClearancePoint> out;
    for (const auto& c : clearance_points_) out.push_back({c.capsule, c.along, detail::inflated(object, c.radius), c.radius});
    return out;
  }

  /// This solver with phalanx clearance off; what the constructor measured is kept, not redone.
  HandIk without_phalanx_clearance() const {
    HandIkOptions o = options_;
    o.phalanx_clearance = false;
    return with_options(o);
  }
  /// This solver with other options; the hand's sampled configurations (the constructor's work,
  /// about 1.2 ms per 1024) are kept unless `options` asks for another number of them.
  HandIk with_options(const HandIkOptions& options) const {
    options.validate();
    HandIk copy = *this;
    copy.options_ = options;
    if (options.start_samples != options_.start_samples) copy.sample_hand();
    return copy;
  }

  const H& hand() const { return hand_; }
  const HandIkOptions& options() const { return options_; }

  /// Solves for one triplet (positions, outward unit normals; any frame) against the object's
  /// ellipsoid in the same frame. Throws std::invalid_argument on non-finite or non-unit input;
  /// a triplet the hand cannot take is a failed Solution with its reason.
  Solution solve(const Triplet& contacts, const Ellipsoid& object) const { return solve(contacts, object, options_.time_budget); }

  /// As above, with a time budget (seconds) for this call instead of the options'.
  Solution solve(const Triplet& contacts, const Ellipsoid& object, double time_budget) const {
    return solve_all(contacts, object, time_budget).front();
  }

  /// Every successful solution found (distinct starts or assignments, each a different palm
  /// pose), by ascending cost; when none succeeded, the best failure alone. The planner offers
  /// them to the arm in turn: the cheapest hand pose is not always one the arm can reach.
  /// `palm_start` (optional, same frame): the first pass starts every assignment from this palm
  /// pose instead of the rigid fit to the contacts (e.g. a pose the arm is known to reach).
  /// `surface` (optional, same frame): with phalanx_clearance on, the capsule points keep
  /// their radius from it (its signed distance) instead of from the ellipsoid; the palm centre
  /// stays outside the ellipsoid either way.
  /// `table` (optional, same frame, unit normal up): the support plane the object stands on.
  /// Every capsule of the hand is kept above it, its radius clear (its ends, but the pad
  /// centres, which sit on the contacts, and for those capsules their middles): the IK lifts the
  /// hand rather than put it under.
  std::vector<Solution> solve_all(const Triplet& contacts, const Ellipsoid& object, double time_budget,
                                  const std::optional<Eigen::Isometry3d>& palm_start = std::nullopt,
                                  const SurfaceModel* surface = nullptr,
                                  const std::optional<Eigen::Hyperplane<double, 3>>& table = std::nullopt) const {
    detail::require_duration("HandIk::solve", "time_budget", time_budget);
    detail::check_contact_input(contacts);
    if (!object.centre.allFinite() || !object.inverse_shape.allFinite())
      detail::throw_invalid("HandIk::solve", "object", "non-finite", "the ellipsoid must be finite");
    const auto start_time = std::chrono::steady_clock::now();
    const auto deadline = start_time + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                           std::chrono::duration<double>(time_budget));
    Rng rng(options_.seed);
    const Joints lo = hand_.lower_limits(), hi = hand_.upper_limits();
    const int nq = static_cast<int>(lo.size());
    const Eigen::Vector3d centroid = (contacts[0].position + contacts[1].position + contacts[2].position) / 3.0;
    const Ellipsoid palm_clearance = detail::inflated(object, palm_radius_);
    // The clearance points' grown ellipsoids: once per call, shared by every start.
    auto clearance = options_.phalanx_clearance ? clearance_for(object) : std::vector<typename detail::HandIkProblem<H>::ClearancePoint>{};
    if (table) {
      for (const auto& c : table_points_) clearance.push_back({c.capsule, c.along, {}, c.radius, true});
    }

    std::vector<std::array<int, 3>> assignments;
    std::array<int, 3> perm{0, 1, 2};
    do {
      assignments.push_back(perm);
    } while (options_.all_assignments && std::next_permutation(perm.begin(), perm.end()));

    Solution best;
    std::vector<Solution> successes;
    int evaluations = 0, starts_run = 0, pruned = 0;
    bool out_of_time = false;  // a start skipped or cut short by the time budget
    std::vector<std::array<int, 3>> admitted;
    for (const auto& assignment : assignments) {
      if (within_spans(contacts, assignment)) admitted.push_back(assignment);
      else ++pruned;
    }
    // One start: the problem for an assignment, its start point (mid-range joints on the first
    // pass, random ones later, the palm fitted rigidly to the contacts) and bounds.
    struct Start {
      detail::HandIkProblem<H> problem;
      std::array<int, 3> assignment;
      std::vector<double> x, xl, xu;
      Solution judged;
      bool final = false;  // screening ended it (converged or failed): not finished again
    };
    auto prepare = [&](const std::array<int, 3>& assignment, bool first_start, const Joints* sampled = nullptr) {
      Start st;
      st.assignment = assignment;
      Joints q0 = sampled ? *sampled : Joints(0.5 * (lo + hi));
      if (!first_start && !sampled) {
        for (int j = 0; j < nq; ++j) q0[j] = lo[j] + rng.uniform() * (hi[j] - lo[j]);
      }
      auto& problem = st.problem;
      problem.hand = &hand_;
      problem.joints = nq;
      problem.object = palm_clearance;
      problem.palm_centre = palm_centre_;
      problem.clearance = clearance;
      if (table) problem.table = *table;
      if (options_.phalanx_clearance) problem.surface = surface;
      problem.tolerance = options_.position_tolerance;
      const HandState<N> tips0 = hand_.fingertips(q0);
      std::array<Eigen::Vector3d, 3> tip_positions;
      for (std::size_t f = 0; f < 3; ++f) {
        const auto& c = contacts[static_cast<std::size_t>(assignment[f])];
        problem.normal[f] = c.normal;
        problem.target[f] = pad_target(c);
        tip_positions[f] = tips0[f].position;
      }
      const Eigen::Isometry3d fit = first_start && palm_start ? *palm_start : detail::rigid_fit(tip_positions, problem.target);
      problem.r0 = fit.linear();
      const auto nv = static_cast<std::size_t>(problem.variables());
      st.x.resize(nv);
      st.xl.resize(nv);
      st.xu.resize(nv);
      for (std::size_t k = 0; k < 3; ++k) {
        st.xl[k] = centroid[static_cast<Eigen::Index>(k)] - options_.palm_reach;
        st.xu[k] = centroid[static_cast<Eigen::Index>(k)] + options_.palm_reach;
        st.x[k] = std::clamp(fit.translation()[static_cast<Eigen::Index>(k)], st.xl[k], st.xu[k]);
        st.xl[3 + k] = -std::numbers::pi;
        st.xu[3 + k] = std::numbers::pi;
      }
      for (int j = 0; j < nq; ++j) {
        st.x[6 + static_cast<std::size_t>(j)] = q0[j];
        st.xl[6 + static_cast<std::size_t>(j)] = lo[j];
        st.xu[6 + static_cast<std::size_t>(j)] = hi[j];
      }
      return st;
    };
    auto optimise = [&](Start& st, int max_evaluations) {
      LocalSolveLimits limits;
      limits.max_evaluations = max_evaluations;
      limits.seconds = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
      limits.xtol_rel = options_.xtol_rel;
      limits.ftol_abs = options_.ftol_abs;
      limits.pads_as_equalities = options_.pads_as_equalities;
      const int before = st.problem.evaluations;
      const LocalSolveOutcome r = solver_(st.problem, st.x, st.xl, st.xu, limits);
      out_of_time = out_of_time || r.out_of_time;
      evaluations += st.problem.evaluations - before;
      st.judged = judge(st.problem, st.x.data(), st.assignment);
      st.judged.solver_status = r.status;
      return r;
    };

    // Passes: every admitted assignment from the mid-range start, then, only while nothing has
    // succeeded, from random starts. With screening, each pass first runs every assignment for a
    // few evaluations and finishes only the most promising (by the order of `better`).
    for (int pass = 0; pass < options_.starts && !(pass >= options_.min_passes && best.success()); ++pass) {
      std::vector<Start> starts;
      const int per_assignment = options_.screening_evaluations > 0 ? options_.screening_starts : 1;
      const bool from_table = pass == 0 && !palm_start && !start_table_->empty();
      for (const auto& assignment : admitted) {
        const std::vector<Joints> sampled = from_table ? table_starts(contacts, assignment, palm_clearance, per_assignment) : std::vector<Joints>{};
        for (int k = 0; k < per_assignment; ++k) {
          if (std::chrono::steady_clock::now() >= deadline) {
            out_of_time = true;
            break;
          }
          starts.push_back(from_table ? prepare(assignment, false, &sampled[static_cast<std::size_t>(k)]) : prepare(assignment, pass == 0 && k == 0));
          ++starts_run;
        }
      }
      const bool screen = options_.screening_evaluations > 0 && starts.size() > static_cast<std::size_t>(options_.screened_keep);
      std::vector<std::size_t> order(starts.size());
      std::iota(order.begin(), order.end(), std::size_t{0});
      if (screen) {
        for (auto& st : starts) st.final = !optimise(st, options_.screening_evaluations).hit_limit;  // converged or failed: final
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return better(starts[a].judged, starts[b].judged); });
      }
      for (std::size_t k = 0; k < order.size(); ++k) {
        Start& st = starts[order[k]];
        if (!screen || (k < static_cast<std::size_t>(options_.screened_keep) && !st.final)) {
          if (std::chrono::steady_clock::now() < deadline) optimise(st, options_.max_evaluations);
          else out_of_time = true;
        }
        if (st.judged.success()) successes.push_back(st.judged);
        if (better(st.judged, best)) best = st.judged;
      }
    }
    best.evaluations = evaluations;
    best.starts_run = starts_run;
    best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
    best.deadline_hit = out_of_time;
    if (starts_run == 0) {
      best.status = pruned == static_cast<int>(assignments.size()) ? HandIkStatus::OutsideHandSpan : HandIkStatus::Deadline;
      best.reason = to_string(best.status);
      if (best.status == HandIkStatus::OutsideHandSpan) {
        std::array<double, 3> d{};
        for (std::size_t k = 0; k < 3; ++k) {
          const auto [i, j] = kTripletPairs[k];
          d[k] = (contacts[i].position - contacts[j].position).norm();
        }
        best.reason += " (contact distances " + std::to_string(d[0] * 1e3) + ", " + std::to_string(d[1] * 1e3) + ", " +
                       std::to_string(d[2] * 1e3) + " mm; largest pad distance of the hand " +
                       std::to_string(std::max({spans_[0].second, spans_[1].second, spans_[2].second}) * 1e3) + " mm)";
      }
    }
    if (successes.empty()) return {best};
    detail::stable_sort_aligned(successes.begin(), successes.end(), [](const Solution& a, const Solution& b) { return a.cost < b.cost; });
    for (auto& s : successes) {
      s.evaluations = best.evaluations;
      s.starts_run = best.starts_run;
      s.seconds = best.seconds;
      s.deadline_hit = best.deadline_hit;
    }
    return successes;
  }

 private:
  /// Evaluates a solver's end point independently of the solver's own verdict.
  Solution judge(detail::HandIkProblem<H>& problem, const double* x, const std::array<int, 3>& assignment) const {
    const auto pose = problem.pose(x);
    Solution s;
    s.joints = pose.q.cwiseMax(hand_.lower_limits()).cwiseMin(hand_.upper_limits());
    s.palm.linear() = pose.rotation;
    s.palm.translation() = pose.p;
    s.kinematic_joints = hand_.kinematic_joints(s.joints);
    s.contact_of_finger = assignment;
    const HandState<N> tips = hand_.fingertips(s.joints);
    double cost = 0.0, worst_error = 0.0, worst_push = -1.0;
    for (int f = 0; f < 3; ++f) {
      const auto fi = static_cast<std::size_t>(f);
      s.pad_positions[fi] = s.palm * tips[fi].position;
      s.position_error[fi] = (s.pad_positions[fi] - problem.target[fi]).norm();
      const double c = std::clamp((pose.rotation * tips[fi].push).dot(problem.normal[fi]), -1.0, 1.0);
      s.force_normal_angle[fi] = std::acos(c);
      cost += 1.0 + c;
      worst_error = std::max(worst_error, s.position_error[fi]);
      worst_push = std::max(worst_push, c);
    }
    s.cost = cost;
    s.palm_level = problem.object.level(s.palm * problem.palm_centre);
    const double slack = 1e-3;  // relative: the solver's constraint tolerance
    if (worst_error > options_.position_tolerance * (1.0 + slack)) {
      s.status = HandIkStatus::PositionNotReached;
      s.reason = std::string(to_string(s.status)) + " (worst pad error " + std::to_string(worst_error * 1e3) + " mm, tolerance " +
                 std::to_string(options_.position_tolerance * 1e3) + " mm)";
    } else if (s.palm_level < 1.0 - slack) {
      s.status = HandIkStatus::PalmInsideObject;
      s.reason = to_string(s.status);
    } else if (worst_push >= 0.0) {
      s.status = HandIkStatus::NotPushing;
      s.reason = std::string(to_string(s.status)) + " (a pad at " + std::to_string(std::acos(worst_push)) + " rad from its normal)";
    } else {
      s.status = HandIkStatus::Success;
      s.reason.clear();
    }
    return s;
  }
  /// Success first, then lower cost; among failures, the smaller worst position error.
  static bool better(const Solution& a, const Solution& b) {
    if (a.success() != b.success()) return a.success();
    if (a.success()) return a.cost < b.cost;
    if (b.status == HandIkStatus::Deadline) return true;
    const double ea = *std::max_element(a.position_error.begin(), a.position_error.end());
    const double eb = *std::max_element(b.position_error.begin(), b.position_error.end());
    return ea < eb;
  }

  // The capsule points to keep clear: both ends and the midpoint of every capsule, except the
  // capsules that end at a pad centre (the distal phalanx lies on the surface by design, its
  // joint too), and each shared end once.
  void find_clearance_points() {
    const Joints q = 0.5 * (hand_.lower_limits() + hand_.upper_limits());
    const auto caps = hand_.capsules(q);
    const auto tips = hand_.fingertips(q);
    auto at_pad = [&](const Eigen::Vector3d& p) { return is_pad_centre(p, tips); };
    // The distal joints (the far ends of the capsules that end at a pad) lie on the surface too.
    std::vector<Eigen::Vector3d> taken;
    for (const auto& c : caps) {
      if (at_pad(c.b)) taken.push_back(c.a);
      if (at_pad(c.a)) taken.push_back(c.b);
    }
    for (std::size_t k = 0; k < caps.size(); ++k) {
      if (at_pad(caps[k].a) || at_pad(caps[k].b)) continue;
      for (double along : {0.0, 0.5, 1.0}) {
        const Eigen::Vector3d p = caps[k].a + along * (caps[k].b - caps[k].a);
        if (std::any_of(taken.begin(), taken.end(), [&](const Eigen::Vector3d& t) { return (t - p).norm() < 1e-6; })) continue;
        taken.push_back(p);
        clearance_points_.push_back({k, along, caps[k].radius});
      }
    }
    // Above the table: every capsule's ends, each once, but the pad centres. A segment's lowest
    // point is one of its ends, so a middle adds nothing where both ends are kept: it is kept
    // only for the capsules that end at a pad.
    std::vector<Eigen::Vector3d> seen;
    for (std::size_t k = 0; k < caps.size(); ++k) {
      const bool pad_end = at_pad(caps[k].a) || at_pad(caps[k].b);
      for (double along : {0.0, 0.5, 1.0}) {
        if (along == 0.5 && !pad_end) continue;
        const Eigen::Vector3d p = caps[k].a + along * (caps[k].b - caps[k].a);
        if (at_pad(p) || std::any_of(seen.begin(), seen.end(), [&](const Eigen::Vector3d& t) { return (t - p).norm() < 1e-6; })) continue;
        seen.push_back(p);
        table_points_.push_back({k, along, caps[k].radius});
      }
    }
  }
  // Samples the joint space once: both limit corners, mid-range, then uniform random joints
  // (fixed seed). Gives the pad spans and the table of sampled starts.
  void sample_hand() {
    Rng rng(12345);
    const Joints lo = hand_.lower_limits(), hi = hand_.upper_limits();
    for (auto& s : spans_) s = {std::numeric_limits<double>::infinity(), 0.0};
    auto table = std::make_shared<std::vector<SampledStart>>();
    const int samples = std::max(1024, options_.start_samples);
    table->reserve(static_cast<std::size_t>(options_.start_samples));
    for (int k = 0; k < samples; ++k) {
      Joints q(lo.size());
      for (int j = 0; j < static_cast<int>(lo.size()); ++j) {
        const double u = k < 3 ? 0.5 * k : rng.uniform();
        q[j] = lo[j] + u * (hi[j] - lo[j]);
      }
      const HandState<N> t = hand_.fingertips(q);
      SampledStart e;
      e.q = q;
      for (std::size_t f = 0; f < 3; ++f) {
        e.position[f] = t[f].position;
        e.push[f] = t[f].push;
      }
      for (std::size_t p = 0; p < 3; ++p) {
        const auto [i, j] = kTripletPairs[p];
        e.span[p] = (t[i].position - t[j].position).norm();
        spans_[p].first = std::min(spans_[p].first, e.span[p]);
        spans_[p].second = std::max(spans_[p].second, e.span[p]);
      }
      if (k < options_.start_samples) table->push_back(std::move(e));
    }
    start_table_ = std::move(table);
  }
  /// Where a pad centre goes for a contact: moved out along the normal by the fingertip radius and pad_standoff.
  Eigen::Vector3d pad_target(const Contact& c) const {
    return c.position + (hand_.fingertip_radius() + options_.pad_standoff) * c.normal;
  }
  /// The distances between the targets (contacts moved out by the fingertip radius) fit the
  /// sampled pad spans of the fingers they are assigned to, with a margin for unsampled extremes.
  bool within_spans(const Triplet& contacts, const std::array<int, 3>& contact_of_finger) const {
    for (std::size_t p = 0; p < 3; ++p) {
      const auto [i, j] = kTripletPairs[p];  // fingers i, j
      const auto& a = contacts[static_cast<std::size_t>(contact_of_finger[i])];
      const auto& b = contacts[static_cast<std::size_t>(contact_of_finger[j])];
      const double d = (pad_target(a) - pad_target(b)).norm();
      const double margin = 0.005 + 0.05 * spans_[p].second;
      if (d > spans_[p].second + margin || d < spans_[p].first - margin) return false;
    }
    return true;
  }

  struct SampledStart {
    Joints q;
    std::array<Eigen::Vector3d, 3> position, push;
    std::array<double, 3> span;  // pad distances per finger pair (kTripletPairs)
  };
  /// The `count` sampled configurations that best suit this assignment: among the 8 * count whose
  /// pad triangle is most like the targets', those of lowest cost once moved rigidly onto the
  /// targets, plus the squared fit residual in units of kFitScale, plus 2 when the palm lands
  /// inside the object. The solver closes the residual; the cost is what it cannot easily change.
  static constexpr double kFitScale = 0.01;  // metres
  std::vector<Joints> table_starts(const Triplet& contacts, const std::array<int, 3>& assignment, const Ellipsoid& palm_clearance,
                                   int count) const {
    std::array<Eigen::Vector3d, 3> target, normal;
    for (std::size_t f = 0; f < 3; ++f) {
      const auto& c = contacts[static_cast<std::size_t>(assignment[f])];
      normal[f] = c.normal;
      target[f] = pad_target(c);
    }
    std::array<double, 3> span{};
    for (std::size_t p = 0; p < 3; ++p) span[p] = (target[kTripletPairs[p][0]] - target[kTripletPairs[p][1]]).norm();
    const std::vector<SampledStart>& table = *start_table_;
    std::vector<std::pair<double, std::size_t>> mismatch(table.size());
    for (std::size_t k = 0; k < table.size(); ++k) {
      double m = 0.0;
      for (std::size_t p = 0; p < 3; ++p) m += (table[k].span[p] - span[p]) * (table[k].span[p] - span[p]);
      mismatch[k] = {m, k};
    }
    const std::size_t shortlist = std::min<std::size_t>(mismatch.size(), static_cast<std::size_t>(8 * count));
    std::partial_sort(mismatch.begin(), mismatch.begin() + static_cast<std::ptrdiff_t>(shortlist), mismatch.end());
    std::vector<std::pair<double, std::size_t>> scored;
    for (std::size_t s = 0; s < shortlist; ++s) {
      const SampledStart& e = table[mismatch[s].second];
      const Eigen::Isometry3d fit = detail::rigid_fit(e.position, target);
      double score = 0.0;
      for (std::size_t f = 0; f < 3; ++f) {
        score += 1.0 + normal[f].dot(fit.linear() * e.push[f]) + (fit * e.position[f] - target[f]).squaredNorm() / (kFitScale * kFitScale);
      }
      if (palm_clearance.level(fit * palm_centre_) < 1.0) score += 2.0;
      scored.push_back({score, mismatch[s].second});
    }
    std::stable_sort(scored.begin(), scored.end());
    std::vector<Joints> out;
    for (std::size_t s = 0; s < static_cast<std::size_t>(count); ++s) out.push_back(table[scored[s % scored.size()].second].q);
    return out;
  }

  H hand_;
  HandIkOptions options_;
  LocalSolver solver_;
  std::shared_ptr<const std::vector<SampledStart>> start_table_;  // shared by copies (with_options)
  Eigen::Vector3d palm_centre_;
  double palm_radius_ = 0.0;
  struct ClearanceEnd {
    std::size_t capsule;
    double along;
    double radius;
  };
  std::vector<ClearanceEnd> clearance_points_;
  std::vector<ClearanceEnd> table_points_;
  std::array<std::pair<double, double>, 3> spans_{};
};

}  // namespace trigrasp
