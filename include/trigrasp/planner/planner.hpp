// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The planner (paper Fig. 1): cloud in, ranked grasps out.
//   1-2. contacts: voxel sampling, normals at the sampled points, the pad fit (contacts.hpp);
//        the view completed: a prism's walls under its top's outline, else by symmetry (completion.hpp);
//   3.   candidates from a ladder of sources: the first search (one run per shape and hand
//        group, in parallel), then, while no usable grasp that stays clear and is robust is in
//        hand, the reserve, the hidden back, the search near the top and the edges;
//   4-5. hand IK, arm IK and manipulability for every new candidate and manipulator (solve.hpp);
//   6.   the ranked grasps, or the stage and reason when none is usable (ranking.hpp).
// Frames: the cloud is in the frame whose pose in the robot's root frame is
// PlanOptions::cloud_to_root; the viewpoint is in the cloud's frame; everything returned is in
// the root frame. Units: metres, radians, seconds.
// Thread safety: plan() is const and keeps no state between calls; one Planner may plan on
// several threads at once. The answer does not depend on the number of threads.
// Link trigrasp::ik (NLopt).
#pragma once

#include "../costs.hpp"
#include "../detail/parallel.hpp"
#include "../detail/tuple.hpp"
#include "../search/dpso.hpp"
#include "../search/shapes.hpp"
#include "approach.hpp"
#include "candidates.hpp"
#include "completion.hpp"
#include "contacts.hpp"
#include "manipulator.hpp"
#include "options.hpp"
#include "ranking.hpp"
#include "result.hpp"
#include "solve.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <concepts>
#include <optional>
#include <span>
#include <tuple>
#include <utility>
#include <vector>

namespace trigrasp {

/// What the planner needs of a searcher: one run over a contact set for an objective (see
/// search/search.hpp; ExhaustiveSearch is the shortest example).
template <class S, class Objective = GraspObjective<>>
concept TripletSearcher = std::copy_constructible<S> && requires(const S& s, const ContactSet& c, const Objective& o, const SearchOptions& so) {
  { s.run(c, o, so) } -> std::same_as<SearchResult>;
};

/// Fails to compile, with a message, unless S searches both objectives the planner gives it:
/// the costs' own, and the near-top search's (NearTopPreference about the shape cost).
template <class S, class SizeCost = HandSizeCost, class ShapeCost = HandShapeCost>
constexpr void require_searcher() {
  static_assert(TripletSearcher<S, GraspObjective<SizeCost, ShapeCost>> &&
                    TripletSearcher<S, GraspObjective<SizeCost, NearTopPreference<ShapeCost>>>,
                "trigrasp: this type is not a triplet searcher. Give it a const member "
                "`template <class Objective> SearchResult run(const ContactSet&, const Objective&, const SearchOptions&) const` "
                "returning the best feasible triplets (trigrasp/search/search.hpp: ExhaustiveSearch, RandomSearch, Dpso).");
}

/// The planner's policies, as objects that carry their own settings: the searcher (e.g. a Dpso
/// with its DpsoParameters), the hand-size and hand-shape costs (HandSizeCost is given each
/// hand's area limit through with_area_limit; a cost without it is used as made), and the
/// hand IK's local solver (SlsqpSolver, or IpoptSolver of ik/ipopt_solver.hpp).
template <class Searcher = Dpso, class SizeCost = HandSizeCost, class ShapeCost = HandShapeCost, class LocalSolver = SlsqpSolver>
struct PlannerPolicies {
  using searcher_type = Searcher;
  using size_cost_type = SizeCost;
  using shape_cost_type = ShapeCost;
  using local_solver_type = LocalSolver;
  Searcher searcher{};
  SizeCost size_cost{};
  ShapeCost shape_cost{};
  LocalSolver local_solver{};
};
// Deduction from the objects given (aggregate deduction needs Clang 17; these work before it).
template <class Searcher>
PlannerPolicies(Searcher) -> PlannerPolicies<Searcher>;
template <class Searcher, class SizeCost>
PlannerPolicies(Searcher, SizeCost) -> PlannerPolicies<Searcher, SizeCost>;
template <class Searcher, class SizeCost, class ShapeCost>
PlannerPolicies(Searcher, SizeCost, ShapeCost) -> PlannerPolicies<Searcher, SizeCost, ShapeCost>;
template <class Searcher, class SizeCost, class ShapeCost, class LocalSolver>
PlannerPolicies(Searcher, SizeCost, ShapeCost, LocalSolver) -> PlannerPolicies<Searcher, SizeCost, ShapeCost, LocalSolver>;

namespace detail {

template <class Policies, class M>
using planner_hand_ik_t = HandIk<manipulator_hand_t<M>, typename Policies::local_solver_type>;
template <class Policies, class... Manipulators>
using planner_hand_iks_t = std::tuple<planner_hand_ik_t<Policies, Manipulators>...>;

/// One plan after the front end: everything that does not depend on the cloud's type.
template <class Policies, class... Manipulators>
class PlanRun {
 public:
  using SizeCost = typename Policies::size_cost_type;
  using ShapeCost = typename Policies::shape_cost_type;
  using HandIks = planner_hand_iks_t<Policies, Manipulators...>;

  // It points into itself (the searched sets into the front end and the mirrors): never copied.
  PlanRun(const PlanRun&) = delete;
  PlanRun& operator=(const PlanRun&) = delete;

  PlanRun(const PlanOptions& options, const std::tuple<Manipulators...>& manipulators, const HandIks& prepared, const Policies& policies,
          const PlanClock& clock, PlanResult result)
      : options_(options),
        manipulators_(manipulators),
        policies_(policies),
        plan_clock_(clock),
        clock_(options.approach.enabled ? clock.leaving(kApproachShare) : clock),
        result_(std::move(result)),
        hand_iks_(std::apply([&](const auto&... ik) { return std::make_tuple(ik.with_options(options.hand_ik)...); }, prepared)) {}

  /// Stages 3-6 from the contacts and the completed view (its mirrors made when `make_mirrors`).
  PlanResult run(FrontEnd front, const CompletedView& completed, bool make_mirrors) {
    front_ = std::move(front);
    completed_ = &completed;
    if (make_mirrors) hidden_ = mirror_contacts(front_.contacts, front_.plane_offset, completed, options_.completion, options_.front_end.voxel_leaf);
    result_.mirrors = hidden_.mirrors.size();
    result_.possible_mirrors = hidden_.possible_count;
    sets_.emplace(front_, hidden_, options_.fallbacks.hidden_contacts, options_.front_end.voxel_leaf);
    if (clock_.expired())
      return fail(result_, PlanStage::Search, out_of_time(result_, options_.time_budget, "view completion", " (before the search)"), clock_);
    groups_ = group_hands(manipulators_, options_.search.shapes);
    for (const HandGroup& g : groups_) objectives_.push_back(group_objective(g, options_, policies_.size_cost, policies_.shape_cost));
    climb_ladder();
    solve_intruding();
    if (candidates_.empty()) return fail(result_, PlanStage::Search, no_triplet_reason(), clock_);
    return finish();
  }

 private:
  using Objective = GraspObjective<SizeCost, ShapeCost>;
  struct Task {
    std::size_t candidate = 0, manipulator = 0;
    bool first_of_candidate = true;
  };
  /// A source of candidates: appends them and returns how many. `refines`: it only adds to
  /// candidates found before (it runs only when there are some).
  struct Source {
    const char* name;
    std::size_t (PlanRun::*produce)();
    bool refines;
  };
  // ---- the sources -------------------------------------------------------------------------

  // Every hand group's search gets the same share of the time left, whatever its place.
  SearchOptions search_options() const {
    SearchOptions so;
    so.seed = options_.seed;
    so.keep = options_.search.triplets_per_shape + options_.fallbacks.reserve_triplets_per_shape;
    so.keep_separation = options_.search.keep_separation;
    so.time_budget = std::max(1e-4, clock_.remaining() * options_.search.search_fraction / static_cast<double>(groups_.size()));
    return so;
  }

  // One search per hand group over `over`: every run's result recorded, the triplets that
  // `keep` admits appended as candidates (the group's objective made by `objective_of`).
  template <class ObjectiveOf, class Keep>
  std::size_t search(const ContactSet& over, ObjectiveOf objective_of, Keep keep, bool near_top, bool with_edges) {
    const auto ts = PlanClock::Clock::now();
    const std::size_t before = candidates_.size();
    const SearchOptions so = search_options();
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      auto runs = search_shapes(policies_.searcher, over, objective_of(g), groups_[g].shapes, so, options_.threads);
      for (const auto& r : runs) {
        if (r.stop == SearchStop::Deadline) result_.deadline_hit = true;
        for (std::size_t k = 0; k < r.best.size(); ++k) {
          if (keep(g, k, r.best[k])) candidates_.push_back({r.best[k].indices, r.desired_shape, r.best[k].evaluation, near_top, with_edges, g});
        }
      }
      result_.searches.insert(result_.searches.end(), runs.begin(), runs.end());
      search_group_.insert(search_group_.end(), runs.size(), g);
    }
    result_.seconds.search += PlanClock::since(ts);
    return candidates_.size() - before;
  }

  // The first K of every shape; the rest of what the search kept waits for the reserve.
  std::size_t first_search() {
    const std::size_t k_first = options_.search.triplets_per_shape;
    const std::size_t runs_before = result_.searches.size();
    const std::size_t added = search(
        sets_->seen(), [&](std::size_t g) { return objectives_[g]; }, [&](std::size_t, std::size_t k, const ScoredTriplet&) { return k < k_first; },
        false, false);
    for (std::size_t i = runs_before; i < result_.searches.size(); ++i) first_runs_.push_back(i);
    return added;
  }

  // The reserve: the first search's triplets after the first K, in shape order.
  std::size_t reserve() {
    const std::size_t before = candidates_.size();
    std::size_t run = 0;
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      for (std::size_t s = 0; s < groups_[g].shapes.size(); ++s, ++run) {
        const SearchResult& r = result_.searches[first_runs_[run]];
        for (std::size_t k = options_.search.triplets_per_shape; k < r.best.size(); ++k)
          candidates_.push_back({r.best[k].indices, r.desired_shape, r.best[k].evaluation, false, false, g});
      }
    }
    return candidates_.size() - before;
  }

  // The search again over the seen contacts and the hidden back's: its triplets with a mirror.
  std::size_t hidden_back() {
    const ContactSet* with_hidden = sets_->with_hidden();
    if (!with_hidden || clock_.remaining() <= 0.0) return 0;
    const std::size_t seen = sets_->seen().size();
    return search(
        *with_hidden, [&](std::size_t g) { return objectives_[g]; },
        [&](std::size_t, std::size_t, const ScoredTriplet& b) {
          return std::any_of(b.indices.begin(), b.indices.end(), [&](PointIndex i) { return i >= seen; });
        },
        false, false);
  }

  // The search again favouring triplets near the view's top: those not already candidates.
  std::size_t near_top() {
    const std::optional<Eigen::Vector3d> vertical = options_.vertical();
    if (!options_.fallbacks.near_top_search || !vertical || clock_.remaining() <= 0.0) return 0;
    const Eigen::Vector3d up = vertical->normalized();
    return search(
        sets_->searched(), [&](std::size_t g) { return near_top_objective(objectives_[g], options_.fallbacks, up, front_.contacts); },
        [&](std::size_t g, std::size_t, const ScoredTriplet& b) {
          return std::none_of(candidates_.begin(), candidates_.end(),
                              [&](const Candidate& c) { return c.hand_group == g && !c.with_edges && c.indices == b.indices; });
        },
        true, false);
  }

  // The search again over every contact, edges included, ranking the triplets with an edge
  // contact first (EdgePreference): its triplets with one.
  std::size_t edges() {
    if (!sets_->edges_left_out() || sets_->with_edges_made() || clock_.remaining() <= 0.0) return 0;
    const ContactSet& every = sets_->with_edges();
    std::vector<Eigen::Vector3d> edge_positions;
    for (std::size_t i = 0; i < every.size(); ++i)
      if (sets_->with_edges_on_edge(static_cast<PointIndex>(i))) edge_positions.push_back(every[i].position);
    return search(
        every, [&](std::size_t g) { return edge_objective(objectives_[g], edge_positions); },
        [&](std::size_t, std::size_t, const ScoredTriplet& b) {
          return std::any_of(b.indices.begin(), b.indices.end(), [&](PointIndex i) { return sets_->with_edges_on_edge(i); });
        },
        false, true);
  }

  /// The fallback ladder, in order: each source runs only while no usable grasp that stays clear
  /// and is robust is in hand, and its candidates are solved before the next one is asked. The
  /// edges run even when nothing else found a triplet: a thin plate's or a bowl's only opposed
  /// faces may be within a fingertip of an edge.
  static constexpr std::array<Source, 5> kLadder{{{"first search", &PlanRun::first_search, false},
                                                  {"reserve", &PlanRun::reserve, false},
                                                  {"hidden back", &PlanRun::hidden_back, false},
                                                  {"near top", &PlanRun::near_top, true},
                                                  {"edges", &PlanRun::edges, false}}};

  void climb_ladder() {
    for (const Source& source : kLadder) {
      if (clear_grasp_in_hand(true)) return;
      if (source.refines && candidates_.empty()) continue;
      if ((this->*source.produce)() > 0) solve_new();
    }
  }

  std::string no_triplet_reason() const {
    std::string why = "no force-closure triplet within the hand's spacing:";
    for (std::size_t i = 0; i < result_.searches.size(); ++i) {
      const SearchResult& r = result_.searches[i];
      why += " shape " + std::to_string(r.desired_shape);
      if (groups_.size() > 1) why += " (" + group_label(search_group_[i]) + ")";
      why += ": " + r.reason() + ";";
    }
    if (options_.fallbacks.hidden_contacts && !hidden_.trusted) {
      why += " no hidden contacts: the view allows only " + std::to_string(hidden_.possible_count) + " of the " +
             std::to_string(hidden_.mirrors.size()) +
             " mirrored contacts (the object is neither a prism nor symmetric about a vertical axis; CompletionOptions::min_possible_mirrors);";
    }
    return why;
  }

  // The labels of a hand group's manipulators, for a reason that names them.
  std::string group_label(std::size_t g) const {
    std::string label;
    const auto& ms = groups_[g].manipulators;
    for_each_indexed(manipulators_, [&](std::size_t m, const auto& man) {
      if (std::find(ms.begin(), ms.end(), m) != ms.end()) label += (label.empty() ? "" : ", ") + man.label;
    });
    return label;
  }

  // ---- solving -----------------------------------------------------------------------------

  // A usable grasp that stays clear of the object (and, with `robust_too`, is robust) among the solved tasks.
  bool clear_grasp_in_hand(bool robust_too) const {
    return std::any_of(records_.begin(), records_.end(), [&](const TaskRecord& r) {
      return r.grasp && r.grasp->usable() && r.grasp->clear && (r.grasp->robust || !robust_too);
    });
  }

  // With phalanx clearance (and CompletionOptions::clearance_surface), the phalanges keep clear
  // of the completed surface: the contacts and their possible mirrors. Made before the first solve.
  const SurfaceModel* surface() {
    if (!surface_made_) {
      surface_made_ = true;
      if (options_.hand_ik.phalanx_clearance && options_.completion.clearance_surface && front_.contacts.size() > 0) {
        std::vector<Eigen::Vector3d> points, normals;
        for (std::size_t k = 0; k < front_.contacts.size(); ++k) {
          points.push_back(front_.contacts[k].position);
          normals.push_back(front_.contacts[k].normal);
          if (!hidden_.trusted || !hidden_.possible[k]) continue;
          points.push_back(hidden_.mirrors[k].position);
          normals.push_back(hidden_.mirrors[k].normal);
        }
        surface_.emplace(std::move(points), std::move(normals), options_.front_end.voxel_leaf);
      }
    }
    return surface_ ? &*surface_ : nullptr;
  }

  // The tasks of the candidates not yet solved (one per candidate and manipulator of its group).
  void solve_new() {
    const std::size_t first = tasks_.size();
    for (std::size_t c = solved_candidates_; c < candidates_.size(); ++c) {
      const auto& ms = groups_[candidates_[c].hand_group].manipulators;
      for (std::size_t i = 0; i < ms.size(); ++i) tasks_.push_back({c, ms[i], i == 0});
    }
    solved_candidates_ = candidates_.size();
    records_.resize(tasks_.size());
    std::vector<std::size_t> list(tasks_.size() - first);
    for (std::size_t i = 0; i < list.size(); ++i) list[i] = first + i;
    solve_listed(list, HandPass::Clear);
  }

  // When the ladder found no usable grasp clear of the object: the tasks whose hand took no
  // clear configuration, solved again without the clearance, so that the plan still offers the
  // shallowest grasp that intrudes (and require_clear's reason names it). With a clear one in hand
  // they are not solved: they would rank after it.
  void solve_intruding() {
    if (clear_grasp_in_hand(false)) return;
    std::vector<std::size_t> list;
    for (std::size_t task = 0; task < records_.size(); ++task)
      if (records_[task].intruding_pending) list.push_back(task);
    solve_listed(list, HandPass::Intruding);
  }

  // Tasks differ in length (an unreachable palm pose costs a joint hand-arm solve), so a shared queue in
  // task order keeps every worker busy; each task writes only its own record.
  void solve_listed(const std::vector<std::size_t>& list, HandPass pass) {
    const SolveContext ctx{options_, clock_, completed_->ellipsoid, surface()};
    parallel_for_each_index(list.size(), resolve_threads(options_.threads), [&](std::size_t i) {
      const std::size_t task = list[i];
      const double left = clock_.remaining();
      if (left <= 0.0) return;
      const Task& t = tasks_[task];
      for_each_indexed(manipulators_, [&](auto m, const auto& man) {
        if (m == t.manipulator) solve_task(man, std::get<decltype(m)::value>(hand_iks_), t, ctx, left, pass, records_[task]);
      });
    });
  }

  template <class M, class HandIkT>
  void solve_task(const M& man, const HandIkT& hand_ik, const Task& t, const SolveContext& ctx, double left, HandPass pass,
                  TaskRecord& record) const {
    const Candidate& cand = candidates_[t.candidate];
    const Triplet triplet = sets_->set_of(cand).triplet(cand.indices);
    Grasp g;
    for (std::size_t f = 0; f < 3; ++f) {
      g.contacts[f] = triplet[f];
      g.cloud_indices[f] = sets_->set_of(cand).cloud_index(cand.indices[f]);
      g.hidden[f] = sets_->hidden(cand, f);
      g.on_edge[f] = sets_->on_edge(cand, f);
    }
    g.desired_shape = cand.desired_shape;
    g.near_top = cand.near_top;
    g.shape = cand.evaluation.shape;
    g.size_cost = cand.evaluation.size_cost;
    g.shape_cost = cand.evaluation.shape_cost;
    g.search_cost = cand.evaluation.cost;
    g.robust = cand.evaluation.robust;
    // The margin is the triplet's alone (a bisection of about twenty exact tests): computed by
    // the candidate's first task, copied to the others in finish().
    if (t.first_of_candidate) g.force_closure_margin = force_closure_margin(triplet, options_.mu, 1e-6);
    if (options_.ranking.quality) g.quality = options_.ranking.quality(triplet, options_.mu);
    g.manipulator = t.manipulator;
    g.manipulator_label = man.label;
    g.hand_name = man.hand.name();
    g.pad_radius = man.hand.fingertip_radius();
    g.pad_standoff = options_.hand_ik.pad_standoff;
    TaskSolve<M, HandIkT>(man, hand_ik, triplet, ctx, record).run(std::move(g), left, pass);
  }

  // Of the time budget, kept for the pre-grasps: a few arm IK solves, some milliseconds each.
  static constexpr double kApproachShare = 0.05;

  // Pre-grasps in ranking order, ApproachOptions::grasps at a time, among the grasps the hand IK
  // solved and the arm reaches above the table (usable, or refused only by require_clear, so that both rank
  // alike), until the first of them whose approach is clear: every grasp ranked before it has its
  // pre-grasp, and the ranking (approach before robustness) is redone after each batch. Returns
  // with the grasps ranked.
  void rank_with_approaches() {
    rank_grasps(result_.grasps, options_.ranking);
    if (!options_.approach.enabled) return;
    const SurfaceModel* const surf = surface();  // made here, once: not inside the workers
    const auto reached = [](const Grasp& g) { return g.hand_ik_success && g.reachable && g.above_table; };
    for (;;) {
      std::vector<std::size_t> batch;
      for (std::size_t i = 0; i < result_.grasps.size() && batch.size() < options_.approach.grasps; ++i) {
        const Grasp& g = result_.grasps[i];
        if (!reached(g)) continue;
        if (g.pre_grasp.planned && g.pre_grasp.clear) break;
        if (!g.pre_grasp.planned && g.pre_grasp.reason.empty()) batch.push_back(i);
      }
      if (batch.empty()) return;
      parallel_for_each_index(batch.size(), resolve_threads(options_.threads), [&](std::size_t k) {
        Grasp& g = result_.grasps[batch[k]];
        if (plan_clock_.remaining() <= 0.0) {
          g.pre_grasp.reason = "not planned: the time budget ran out";
          return;
        }
        ArmIkOptions a = options_.arm.ik;
        a.time_budget = std::min(a.time_budget, std::max(1e-4, plan_clock_.remaining()));
        visit_at(manipulators_, g.manipulator, [&](const auto& man) {
          g.pre_grasp = plan_pre_grasp(man, g, options_.approach, a, options_.ranking, completed_->ellipsoid, surf,
                                       options_.support_plane);
        });
        if (!g.pre_grasp.planned && g.pre_grasp.reason.empty()) g.pre_grasp.reason = "not planned";
      });
      rank_grasps(result_.grasps, options_.ranking);
    }
  }

  PlanResult finish() {
    std::size_t first_task = 0;
    for (std::size_t task = 0; task < tasks_.size(); ++task) {
      if (tasks_[task].first_of_candidate) first_task = task;
      auto& g = records_[task].grasp;
      if (g && task != first_task)
        g->force_closure_margin = records_[first_task].grasp ? records_[first_task].grasp->force_closure_margin : force_closure_margin(g->contacts, options_.mu, 1e-6);
    }
    for (TaskRecord& r : records_) {
      result_.seconds.hand_ik += r.hand_seconds;
      result_.seconds.arm_ik += r.arm_seconds;
      if (r.grasp) result_.grasps.push_back(std::move(*r.grasp));
      else result_.deadline_hit = true;
      if (r.timed_out) result_.deadline_hit = true;
    }
    // A step skipped for want of time (a fallback search, a round, a retry, a pre-grasp) cut the
    // plan short too.
    if (clock_.remaining() <= 0.0) result_.deadline_hit = true;
    rank_with_approaches();
    if (plan_clock_.remaining() <= 0.0) result_.deadline_hit = true;
    result_.seconds.total = clock_.elapsed();
    if (auto why = no_grasp_reason(result_.grasps, options_.ranking)) return fail(result_, why->first, std::move(why->second), clock_);
    return std::move(result_);
  }

  const PlanOptions& options_;
  const std::tuple<Manipulators...>& manipulators_;
  const Policies& policies_;
  // The plan's clock, and the clock of the stages before the approach: it ends kApproachShare of
  // the budget early, so that a plan the ladder runs to its deadline still plans the pre-grasps.
  const PlanClock& plan_clock_;
  const PlanClock clock_;
  PlanResult result_;
  HandIks hand_iks_;
  FrontEnd front_;
  const CompletedView* completed_ = nullptr;
  HiddenSide hidden_;
  std::optional<SearchSets> sets_;
  std::vector<HandGroup> groups_;
  std::vector<Objective> objectives_;
  std::vector<std::size_t> search_group_;  // of each of result_.searches, its hand group
  std::vector<std::size_t> first_runs_;  // result_.searches of the first search, group by group, shape by shape
  std::vector<Candidate> candidates_;
  std::size_t solved_candidates_ = 0;
  std::vector<Task> tasks_;
  std::vector<TaskRecord> records_;
  std::optional<SurfaceModel> surface_;
  bool surface_made_ = false;
};

/// One HandIk per manipulator, each hand sampled with `sampling` (HandIkOptions::start_samples).
/// Not inline, like plan_after_front_end below.
template <class Policies, class... Manipulators>
planner_hand_iks_t<Policies, Manipulators...> make_hand_iks(const std::tuple<Manipulators...>& manipulators, const Policies& policies,
                                                           const HandIkOptions& sampling) {
  return std::apply(
      [&](const auto&... man) {
        return planner_hand_iks_t<Policies, Manipulators...>(planner_hand_ik_t<Policies, Manipulators>(man.hand, sampling, policies.local_solver)...);
      },
      manipulators);
}

/// Stages 3-6, the part of a plan that does not depend on the cloud's type. Not inline, so that
/// an explicit instantiation (trigrasp/planner/icub_planner.hpp) can be compiled once and linked.
template <class Policies, class... Manipulators>
PlanResult plan_after_front_end(const PlanOptions& options, const std::tuple<Manipulators...>& manipulators,
                                const planner_hand_iks_t<Policies, Manipulators...>& hand_iks, const Policies& policies, const PlanClock& clock,
                                PlanResult result, FrontEnd front, const CompletedView& completed, bool make_mirrors) {
  return PlanRun<Policies, Manipulators...>(options, manipulators, hand_iks, policies, clock, std::move(result))
      .run(std::move(front), completed, make_mirrors);
}

/// The planner on every point of `cloud` (BasicPlanner::plan thins first); `started`: when the call began.
template <class Policies, class Cloud, class... Manipulators>
PlanResult plan_points(const Cloud& cloud, const PlanOptions& options, const std::tuple<Manipulators...>& manipulators,
                       const planner_hand_iks_t<Policies, Manipulators...>& hand_iks, const Policies& policies,
                       std::chrono::steady_clock::time_point started) {
  const PlanClock clock(started, options.time_budget);
  PlanResult result;
  result.frame = options.root_frame;
  if (options.support_plane) result.support_plane = options.support_plane->coeffs();
  check_cloud(cloud, options.front_end, result);
  const double pad_radius = std::apply([](const auto&... man) { return std::min({man.hand.fingertip_radius()...}); }, manipulators);
  std::optional<FrontEnd> front = run_front_end(cloud, options, pad_radius, clock, result);
  if (!front) return result;
  // The mirrors (the top outline's walls, the half turn about `up`) and the depth image (cells of half a voxel) only when
  // mirrors are made: the ranking's ellipsoid does not depend on them.
  const bool make_mirrors = (options.hand_ik.phalanx_clearance && options.completion.clearance_surface) || options.fallbacks.hidden_contacts;
  const double depth_cell = make_mirrors && options.completion.check_mirrors ? 0.5 * options.front_end.voxel_leaf : 0.0;
  const CompletedView completed =
      complete_view(cloud, options.cloud_to_root, options.cloud_to_root * options.viewpoint, std::span<const Contact>(front->contacts.contacts()),
                    make_mirrors && options.vertical() ? *options.vertical() : Eigen::Vector3d::Zero(), depth_cell);
  return plan_after_front_end<Policies>(options, manipulators, hand_iks, policies, clock, std::move(result), std::move(*front), completed,
                                        make_mirrors);
}

}  // namespace detail

/// The defaults of DpsoParameters and ArmIkOptions, which are the planner's: kept for code that
/// named the planner's settings before they were the defaults.
inline DpsoParameters planner_swarm() { return {}; }
inline ArmIkOptions planner_arm_ik() { return {}; }

/// The planner for a fixed set of manipulators, built once and used for many clouds (a perception
/// loop): each hand's sampled configurations, which the hand IK starts from, are made at
/// construction rather than in every plan.
template <class Policies, class... Manipulators>
class BasicPlanner {
 public:
  static_assert(sizeof...(Manipulators) >= 1, "trigrasp::Planner needs at least one manipulator");
  using Searcher = typename Policies::searcher_type;

  /// `sampling`: the hand IK options the hands are sampled with (only start_samples matters here;
  /// each plan uses its own PlanOptions::hand_ik, and samples again if that asks for another number).
  explicit BasicPlanner(std::tuple<Manipulators...> manipulators, Policies policies = Policies{}, const HandIkOptions& sampling = {})
      : manipulators_(std::move(manipulators)), policies_(std::move(policies)), hand_iks_(detail::make_hand_iks(manipulators_, policies_, sampling)) {
    require_searcher<Searcher, typename Policies::size_cost_type, typename Policies::shape_cost_type>();
    // A searcher's own settings are checked here, before any plan (Dpso::parameters).
    if constexpr (requires { policies_.searcher.parameters.validate(); }) policies_.searcher.parameters.validate();
    if constexpr (requires { policies_.size_cost.validate(); }) policies_.size_cost.validate();
  }
  BasicPlanner(std::tuple<Manipulators...> manipulators, const HandIkOptions& sampling, Searcher searcher = Searcher{})
      : BasicPlanner(std::move(manipulators), Policies{std::move(searcher)}, sampling) {}

  /// Plans grasps on `cloud` (any PointCloud). Throws std::invalid_argument on bad options or an
  /// unusable cloud (empty, non-finite only, an extent beyond max_extent) before any work; "no
  /// grasp" is a result with a stage and a reason. A cloud larger than the budget allows
  /// (FrontEndOptions::thinning_step) is read every k-th point (those points are copied, 24
  /// bytes each); the grasps' cloud_indices are always indices into `cloud`. Otherwise the cloud
  /// is read in place.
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
    const std::size_t step = options.front_end.thinning_step(points, options.time_budget);
    if (step == 1) return detail::plan_points<Policies>(cloud, options, manipulators_, hand_iks_, policies_, started);
    // Every step-th point, gathered: a strided walk over a large cloud misses the cache at every
    // point, and the kd-tree walks the points many times.
    std::vector<Eigen::Vector3d> kept;
    kept.reserve(points / step + 1);
    for (std::size_t i = 0; i < points; i += step) kept.push_back(cloud_point(cloud, i));
    PlanResult result = detail::plan_points<Policies>(kept, options, manipulators_, hand_iks_, policies_, started);
    result.cloud_points = points;
    result.thinning_step = step;
    for (Grasp& g : result.grasps) {
      for (auto& i : g.cloud_indices) i *= step;
    }
    return result;
  }

  const std::tuple<Manipulators...>& manipulators() const { return manipulators_; }
  const Policies& policies() const { return policies_; }

 private:
  using HandIks = detail::planner_hand_iks_t<Policies, Manipulators...>;
  std::tuple<Manipulators...> manipulators_;
  Policies policies_;
  HandIks hand_iks_;
};

/// The planner with a searcher and costs given by type (their default settings), as before
/// PlannerPolicies: Planner<Dpso, HandSizeCost, HandShapeCost, M...>.
template <class Searcher, class SizeCost, class ShapeCost, class... Manipulators>
using Planner = BasicPlanner<PlannerPolicies<Searcher, SizeCost, ShapeCost>, Manipulators...>;

/// A planner for `manipulators` with `policies`, e.g.
/// `const auto planner = make_planner(icub_manipulators(), PlannerPolicies{Dpso{parameters}});`
/// then `planner.plan(cloud, options)` for every cloud.
template <class Searcher, class SizeCost, class ShapeCost, class LocalSolver, class... Manipulators>
BasicPlanner<PlannerPolicies<Searcher, SizeCost, ShapeCost, LocalSolver>, Manipulators...> make_planner(
    std::tuple<Manipulators...> manipulators, PlannerPolicies<Searcher, SizeCost, ShapeCost, LocalSolver> policies,
    const HandIkOptions& sampling = {}) {
  return BasicPlanner<PlannerPolicies<Searcher, SizeCost, ShapeCost, LocalSolver>, Manipulators...>(std::move(manipulators), std::move(policies),
                                                                                                   sampling);
}

/// A planner for `manipulators` with the searcher and costs named by type, e.g.
/// `const auto planner = make_planner(icub_manipulators());`.
template <class Searcher = Dpso, class SizeCost = HandSizeCost, class ShapeCost = HandShapeCost, class... Manipulators>
Planner<Searcher, SizeCost, ShapeCost, Manipulators...> make_planner(std::tuple<Manipulators...> manipulators, const HandIkOptions& sampling = {},
                                                                     Searcher searcher = Searcher{}) {
  return Planner<Searcher, SizeCost, ShapeCost, Manipulators...>(std::move(manipulators), sampling, std::move(searcher));
}

/// Plans grasps on `cloud` with the given manipulators: a Planner made for this one call (see
/// BasicPlanner::plan for what it throws and returns). To plan on many clouds, make the Planner once.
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

#ifdef TRIGRASP_EXTERN_ICUB_PLANNER
#include "icub_planner.hpp"
#endif
