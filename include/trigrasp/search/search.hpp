// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Triplet search (paper sec. III-C): find the triplets of a ContactSet that minimise a
// GraspObjective (d + w s under force closure and the hand's spacing), for one desired shape.
// Three searchers share one interface, `Searcher::run(contacts, objective, options)`:
//   - ExhaustiveSearch: the exact optimum, visiting only triplets whose every pair is within
//     the spacing limit (kd-tree radius queries), not all C(N,3);
//   - RandomSearch: uniform random triplets, the paper's baseline;
//   - Dpso (dpso.hpp): the discrete particle swarm.
// Each returns the best K distinct triplets found (K = options.keep), how it stopped, and how
// many triplets it evaluated. Deterministic for a seed, except where a deadline stops it.
#pragma once

#include "../costs.hpp"
#include "../detail/check.hpp"
#include "../random.hpp"
#include "contact_set.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace trigrasp {

using SearchClock = std::chrono::steady_clock;

struct SearchOptions {
  std::uint64_t seed = 1;         ///< the run's own random stream
  std::size_t keep = 1;           ///< K: distinct best triplets to return (>= 1)
  /// metres: two kept triplets must differ by more than this, measured as the Hausdorff
  /// distance between their contact positions (each contact of one within this of a contact of
  /// the other counts as the same grasp); a better triplet displaces the worse ones near it.
  /// 0: only identical triplets count as the same, so the K best may share two contacts and
  /// differ by one neighbouring point.
  double keep_separation = 0.0;
  double time_budget = 1.0;       ///< seconds of wall clock (> 0); the best so far is returned
  double target_cost = -std::numeric_limits<double>::infinity();  ///< stop once a cost <= this
  std::size_t max_evaluations = std::numeric_limits<std::size_t>::max();  ///< RandomSearch's limit
  /// Also stop by this instant (search_shapes sets it, so that a run waiting for a free thread
  /// does not get a whole budget of its own); the earlier of the two ends the run.
  SearchClock::time_point not_after = SearchClock::time_point::max();

  void validate(const char* where) const {
    if (keep < 1) detail::throw_invalid(where, "keep", keep, "must be at least 1");
    detail::require_non_negative(where, "keep_separation", keep_separation);
    detail::require_duration(where, "time_budget", time_budget);
    if (std::isnan(target_cost)) detail::throw_invalid(where, "target_cost", target_cost, "must not be NaN");
  }
};

enum class SearchStop : std::uint8_t {
  Exhausted,       ///< every admissible triplet was visited (exhaustive search)
  IterationLimit,  ///< the iteration or evaluation limit
  TargetCost,      ///< a triplet reached the target cost
  Stagnation,      ///< the best did not improve for the stagnation limit
  Deadline,        ///< the time budget ran out: the best so far
  TooFewContacts,  ///< fewer than 3 contacts
};

inline const char* to_string(SearchStop s) {
  switch (s) {
    case SearchStop::Exhausted: return "exhausted";
    case SearchStop::IterationLimit: return "iteration limit";
    case SearchStop::TargetCost: return "target cost reached";
    case SearchStop::Stagnation: return "stagnation";
    case SearchStop::Deadline: return "deadline";
    case SearchStop::TooFewContacts: return "too few contacts";
  }
  return "unknown";
}

struct ScoredTriplet {
  std::array<PointIndex, 3> indices{};  ///< into the ContactSet, ascending
  TripletEvaluation evaluation;
};

struct SearchResult {
  std::vector<ScoredTriplet> best;  ///< ascending cost (ties: ascending indices), distinct, feasible only
  SearchStop stop = SearchStop::TooFewContacts;
  int desired_shape = 0;
  std::size_t evaluations = 0;           ///< triplets evaluated
  std::size_t feasible_evaluations = 0;  ///< of which force closure and within spacing
  std::size_t iterations = 0;            ///< swarm iterations (0 for the others)
  std::size_t restarts = 0;              ///< swarm restarts after a collapse
  double seconds = 0.0;                  ///< wall clock

  bool found() const { return !best.empty(); }
  /// Why nothing was found (empty when something was).
  std::string reason() const {
    if (found()) return {};
    if (stop == SearchStop::TooFewContacts) return "fewer than 3 contacts with a valid normal";
    return std::string("no force-closure triplet within the hand's spacing among the ") + std::to_string(evaluations) +
           " triplets evaluated (stopped by " + to_string(stop) + ")";
  }
};

namespace detail {

/// The K best distinct feasible triplets seen, in a deterministic order. With a separation
/// (metres), kept triplets are pairwise farther apart than it (triplet_distance): an offer near
/// a kept triplet replaces every kept one near it if it is better than all of them, and is
/// refused otherwise, so the front is always the best seen.
class BestTriplets {
 public:
  explicit BestTriplets(std::size_t k, double separation = 0.0, const ContactSet* contacts = nullptr)
      : k_(k), separation_(contacts ? separation : 0.0), contacts_(contacts) {}

  static std::array<PointIndex, 3> sorted(std::array<PointIndex, 3> idx) {
    std::sort(idx.begin(), idx.end());
    return idx;
  }
  static bool before(const ScoredTriplet& a, const ScoredTriplet& b) {
    if (a.evaluation.cost != b.evaluation.cost) return a.evaluation.cost < b.evaluation.cost;
    return a.indices < b.indices;
  }
  /// Hausdorff distance (metres) between two triplets' contact positions.
  static double triplet_distance(const ContactSet& contacts, const std::array<PointIndex, 3>& a, const std::array<PointIndex, 3>& b) {
    auto directed = [&](const std::array<PointIndex, 3>& from, const std::array<PointIndex, 3>& to) {
      double worst = 0.0;
      for (PointIndex i : from) {
        double nearest = std::numeric_limits<double>::infinity();
        for (PointIndex j : to) nearest = std::min(nearest, (contacts[i].position - contacts[j].position).norm());
        worst = std::max(worst, nearest);
      }
      return worst;
    };
    return std::max(directed(a, b), directed(b, a));
  }
  /// Offers a feasible triplet (indices ascending); returns true when it became the best.
  bool offer(const std::array<PointIndex, 3>& idx, const TripletEvaluation& e) {
    const ScoredTriplet s{idx, e};
    // Not better than the worst kept: with a separation too, since every kept one near it would
    // then be at least as good (most offers end here, before any distance).
    if (items_.size() == k_ && !before(s, items_.back())) return false;
    for (const auto& it : items_) {
      if (it.indices == idx) return false;
    }
    if (separation_ > 0.0) {
      bool any_near = false;
      for (const auto& it : items_) {
        if (triplet_distance(*contacts_, it.indices, idx) > separation_) continue;
        if (!before(s, it)) return false;  // a kept triplet near it is at least as good
        any_near = true;
      }
      // Only a new best of its neighbourhood gets here, rarely: the distances again are cheap.
      if (any_near) std::erase_if(items_, [&](const ScoredTriplet& it) { return triplet_distance(*contacts_, it.indices, idx) <= separation_; });
    }
    items_.insert(std::upper_bound(items_.begin(), items_.end(), s, before), s);
    if (items_.size() > k_) items_.pop_back();
    return items_.front().indices == idx;
  }
  double best_cost() const {
    return items_.empty() ? std::numeric_limits<double>::infinity() : items_.front().evaluation.cost;
  }
  std::vector<ScoredTriplet> take() { return std::move(items_); }

 private:
  std::size_t k_;
  double separation_;
  const ContactSet* contacts_;
  std::vector<ScoredTriplet> items_;
};

/// Shared book-keeping: evaluation through the objective, counts, best-K, deadline.
template <class Objective>
class SearchState {
 public:
  SearchState(const ContactSet& contacts, const Objective& objective, const SearchOptions& options)
      : contacts_(contacts),
        objective_(objective),
        options_(options),
        best_(options.keep, options.keep_separation, &contacts),
        start_(SearchClock::now()),
        deadline_(std::min(options.not_after, start_ + std::chrono::duration_cast<SearchClock::duration>(
                                                           std::chrono::duration<double>(options.time_budget)))) {}

  /// Evaluates the triplet (any order of distinct indices); returns its cost (+inf if infeasible).
  double evaluate(std::array<PointIndex, 3> idx, bool* improved = nullptr) {
    ++evaluations_;
    idx = BestTriplets::sorted(idx);
    const TripletEvaluation e = objective_.evaluate(contacts_.triplet(idx));
    if (!e.feasible()) return e.cost;
    ++feasible_;
    const bool better = best_.offer(idx, e);
    if (improved) *improved = better;
    return e.cost;
  }
  bool deadline_passed() const { return SearchClock::now() >= deadline_; }
  bool target_reached() const { return best_.best_cost() <= options_.target_cost; }
  double best_cost() const { return best_.best_cost(); }
  std::size_t evaluations() const { return evaluations_; }

  SearchResult finish(SearchStop stop, std::size_t iterations = 0, std::size_t restarts = 0) {
    SearchResult r;
    r.best = best_.take();
    r.stop = stop;
    r.desired_shape = objective_.desired_shape;
    r.evaluations = evaluations_;
    r.feasible_evaluations = feasible_;
    r.iterations = iterations;
    r.restarts = restarts;
    r.seconds = std::chrono::duration<double>(SearchClock::now() - start_).count();
    return r;
  }

 private:
  const ContactSet& contacts_;
  const Objective& objective_;
  const SearchOptions& options_;
  BestTriplets best_;
  std::size_t evaluations_ = 0;
  std::size_t feasible_ = 0;
  SearchClock::time_point start_;
  SearchClock::time_point deadline_;
};

template <class Objective>
SearchResult too_few_contacts(const Objective& objective) {
  SearchResult r;
  r.stop = SearchStop::TooFewContacts;
  r.desired_shape = objective.desired_shape;
  return r;
}

/// Every searcher's first step: throws on bad options or objective; false when there are fewer
/// than 3 contacts (the caller then returns too_few_contacts).
template <class Objective>
bool start_search(const char* where, const ContactSet& contacts, const Objective& objective,
                  const SearchOptions& options) {
  options.validate(where);
  objective.validate();
  return contacts.size() >= 3;
}

}  // namespace detail

/// The exact optimum: every triplet whose pairs are all within `objective.spacing.max_pair`,
/// found from each point's radius neighbourhood, each visited once. Stops early only on the
/// deadline or the target cost.
struct ExhaustiveSearch {
  template <class Objective>
  SearchResult run(const ContactSet& contacts, const Objective& objective, const SearchOptions& options) const {
    if (!detail::start_search("ExhaustiveSearch", contacts, objective, options)) return detail::too_few_contacts(objective);
    detail::SearchState state(contacts, objective, options);
    const double reach = objective.spacing.max_pair;
    std::vector<PointIndex> later;
    for (PointIndex i = 0; i < contacts.size(); ++i) {
      later.clear();
      contacts.tree().for_each_in_radius(contacts[i].position, reach, [&](PointIndex j, double) {
        if (j > i) later.push_back(j);
      });
      std::sort(later.begin(), later.end());  // by index: each triplet once, in a fixed order
      for (std::size_t a = 0; a < later.size(); ++a) {
        for (std::size_t b = a + 1; b < later.size(); ++b) {
          const PointIndex j = later[a], k = later[b];
          if ((contacts[j].position - contacts[k].position).squaredNorm() > reach * reach) continue;
          state.evaluate({i, j, k});
          if ((state.evaluations() & 4095U) == 0 && state.deadline_passed()) return state.finish(SearchStop::Deadline);
        }
      }
      if (state.target_reached()) return state.finish(SearchStop::TargetCost);
    }
    return state.finish(SearchStop::Exhausted);
  }
};

/// Uniform random triplets of distinct contacts (the paper's baseline), until the evaluation
/// limit, the target cost or the deadline.
struct RandomSearch {
  template <class Objective>
  SearchResult run(const ContactSet& contacts, const Objective& objective, const SearchOptions& options) const {
    if (!detail::start_search("RandomSearch", contacts, objective, options)) return detail::too_few_contacts(objective);
    detail::SearchState state(contacts, objective, options);
    Rng rng(options.seed);
    const std::uint64_t n = contacts.size();
    while (state.evaluations() < options.max_evaluations) {
      const auto i = static_cast<PointIndex>(rng.below(n));
      auto j = static_cast<PointIndex>(rng.below(n - 1));
      if (j >= i) ++j;
      auto k = static_cast<PointIndex>(rng.below(n - 2));
      for (PointIndex lo : {std::min(i, j), std::max(i, j)}) {
        if (k >= lo) ++k;
      }
      state.evaluate({i, j, k});
      if (state.target_reached()) return state.finish(SearchStop::TargetCost);
      if ((state.evaluations() & 255U) == 0 && state.deadline_passed()) return state.finish(SearchStop::Deadline);
    }
    return state.finish(SearchStop::IterationLimit);
  }
};

}  // namespace trigrasp
