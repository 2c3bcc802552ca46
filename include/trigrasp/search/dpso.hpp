// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The discrete particle swarm of the paper (sec. III-C, eq. 6). A particle is a triplet: three
// 3-D positions, a vector p in R^9, with a velocity v in R^9 (metres per iteration). Each
// iteration
//     v <- alpha v + c1 r1 (l* - p) + c2 r2 (g* - p),   each coordinate clamped to max_velocity,
//     p <- p + v, then each of the three positions snaps to its nearest contact (kd-tree),
// with r1, r2 uniform in [0, 1] per coordinate, l* the particle's best and g* the swarm's best.
// A snapped triplet that repeats a contact re-draws the repeat at random. The fitness is the
// objective's d + w s, infinite for infeasible triplets (not force closure, outside spacing).
// alpha decays linearly from inertia_start to inertia_end over max_iterations.
//
// Beyond the paper, and why:
//   - particles start (and restart) where the hand fits: one random contact and two random
//     contacts within max_pair of it, since uniform triplets almost never fit the hand;
//   - a swarm collapsed onto its best (every particle within `collapse_radius` of g*), or whose
//     best has not improved for `restart_iterations`, restarts at random, keeping g*: such a
//     swarm explores nothing more;
//   - every new g* is polished by a discrete local search that tries, for each finger, its
//     `polish_neighbours` nearest contacts: near the optimum the swarm's snapping steps are
//     coarse, and a few dozen evaluations finish the job (set polish_neighbours = 0 to run
//     the plain swarm).
// Defaults are the authors' constants (20 particles, c1 = c2 = 0.3, 0.3 m clamp, 800
// iterations, inertia 1 decaying to 0).
#pragma once

#include "search.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace trigrasp {

struct DpsoParameters {
  std::size_t particles = 20;
  std::size_t max_iterations = 800;
  double inertia_start = 1.0;  ///< alpha at the first iteration
  double inertia_end = 0.0;    ///< alpha at the last
  double c1 = 0.3;             ///< pull toward the particle's best
  double c2 = 0.3;             ///< pull toward the swarm's best
  double max_velocity = 0.3;   ///< metres per coordinate per iteration
  std::size_t stagnation_iterations = 150;  ///< stop when g* has not improved for this many (the hand and arm IK need the time)
  std::size_t restart_iterations = 30;      ///< re-scatter the swarm (keeping g*) after this many without improvement
  double collapse_radius = 1e-3;            ///< metres: restart when every particle is this close to g*
  std::size_t polish_neighbours = 24;       ///< local search around each new g* (0: off)
  bool guide_infeasible = true;             ///< rank infeasible particles by the objective's violation()
  bool forget_on_restart = true;            ///< a restarted swarm is not drawn back to the old g*
  bool polish_personal_bests = true;        ///< also polish each particle's new personal best
  bool run_until_deadline = false;          ///< at the iteration or stagnation limit, start a new epoch (keeping g*) until the deadline or target

  void validate() const {
    if (particles < 1) detail::throw_invalid("Dpso", "particles", particles, "must be at least 1");
    if (max_iterations < 1) detail::throw_invalid("Dpso", "max_iterations", max_iterations, "must be at least 1");
    if (restart_iterations < 1) {
      detail::throw_invalid("Dpso", "restart_iterations", restart_iterations, "must be at least 1");
    }
    detail::require_non_negative("Dpso", "c1", c1);
    detail::require_non_negative("Dpso", "c2", c2);
    detail::require_positive("Dpso", "max_velocity", max_velocity);
    detail::require_finite("Dpso", "inertia_start", inertia_start);
    detail::require_finite("Dpso", "inertia_end", inertia_end);
    detail::require_non_negative("Dpso", "collapse_radius", collapse_radius);
  }
};

struct Dpso {
  DpsoParameters parameters{};
  /// Fitness of an infeasible triplet: this plus its violation (above any feasible cost).
  static constexpr double kInfeasibleFitness = 1e10;

  template <class Objective>
  SearchResult run(const ContactSet& contacts, const Objective& objective, const SearchOptions& options) const {
    const bool enough_contacts = detail::start_search("Dpso", contacts, objective, options);
    parameters.validate();
    if (!enough_contacts) return detail::too_few_contacts(objective);
    detail::SearchState state(contacts, objective, options);
    Rng rng(options.seed);
    const auto n = static_cast<std::uint64_t>(contacts.size());
    using Vec9 = Eigen::Matrix<double, 9, 1>;
    using Idx = std::array<PointIndex, 3>;

    auto position_of = [&](const Idx& t) {
      Vec9 p;
      for (int f = 0; f < 3; ++f) p.segment<3>(3 * f) = contacts[t[f]].position;
      return p;
    };
    auto make_distinct = [&](Idx& t) {
      for (int f = 1; f < 3; ++f) {
        while (t[f] == t[0] || (f == 2 && t[2] == t[1])) t[f] = static_cast<PointIndex>(rng.below(n));
      }
    };
    // New particles start where the hand fits: a random contact and two random contacts within
    // the hand's reach of it (on a 500-point cloud only ~1% of uniform triplets are in spacing).
    // Rejection sampling: cheaper than a radius query when, as usual, most contacts are in reach.
    const double reach2 = objective.spacing.max_pair * objective.spacing.max_pair;
    auto random_triplet = [&] {
      Idx t{static_cast<PointIndex>(rng.below(n)), 0, 0};
      for (int f = 1; f < 3; ++f) {
        for (int attempt = 0; attempt < 32; ++attempt) {
          t[f] = static_cast<PointIndex>(rng.below(n));
          if ((contacts[t[f]].position - contacts[t[0]].position).squaredNorm() <= reach2) break;
        }
      }
      make_distinct(t);
      return t;
    };
    // The swarm's fitness: the cost when feasible; otherwise a constant above every feasible
    // cost plus how infeasible the triplet is (when the objective can say), so that infeasible
    // particles are drawn toward feasibility rather than drifting on a flat plateau.
    auto fitness = [&](const Idx& t) {
      const double cost = state.evaluate(t);
      if (std::isfinite(cost)) return cost;
      if constexpr (requires { objective.violation(contacts.triplet(t)); }) {
        if (parameters.guide_infeasible) return kInfeasibleFitness + objective.violation(contacts.triplet(t));
      }
      return cost;
    };

    struct Particle {
      Idx at;
      Vec9 p, v;
      Idx best_at;
      double best_cost;
    };
    std::vector<Particle> swarm(parameters.particles);
    Idx global_at{};
    double global_cost = std::numeric_limits<double>::infinity();
    bool have_global = false;

    // Local search around a triplet: each finger tries its nearest contacts; first improvement wins.
    auto polish = [&](Idx& t, double& cost) {
      if (parameters.polish_neighbours == 0) return;
      bool improved = true;
      while (improved && !state.deadline_passed()) {
        improved = false;
        for (int f = 0; f < 3 && !improved; ++f) {
          for (PointIndex cand : contacts.tree().knn(contacts[t[f]].position, parameters.polish_neighbours + 1)) {
            if (cand == t[0] || cand == t[1] || cand == t[2]) continue;
            Idx trial = t;
            trial[f] = cand;
            const double c = state.evaluate(trial);
            if (c < cost) {
              t = trial;
              cost = c;
              improved = true;
              break;
            }
          }
        }
      }
    };
    auto offer_global = [&](const Idx& t, double cost) {
      if (cost < global_cost || !have_global) {
        global_at = t;
        global_cost = cost;
        have_global = true;
        if (cost < kInfeasibleFitness) polish(global_at, global_cost);
        return true;
      }
      return false;
    };
    auto scatter = [&](Particle& q) {
      q.at = random_triplet();
      q.p = position_of(q.at);
      q.v = Vec9::Zero();
      for (int d = 0; d < 9; ++d) q.v[d] = rng.uniform(-1.0, 1.0) * 0.1 * parameters.max_velocity;
      q.best_at = q.at;
      q.best_cost = fitness(q.at);
      offer_global(q.at, q.best_cost);
    };

    for (auto& q : swarm) scatter(q);
    // since_improvement: iterations without a better search best (stagnation stops or starts an
    // epoch); since_swarm_improvement: without a better g* for this swarm (restarts it).
    std::size_t iteration = 0, epoch_iteration = 0, restarts = 0, since_improvement = 0, since_swarm_improvement = 0;
    SearchStop stop = SearchStop::IterationLimit;
    auto restart = [&] {
      ++restarts;
      if (parameters.forget_on_restart) {  // a fresh swarm elsewhere; the search keeps its best
        have_global = false;
        global_cost = std::numeric_limits<double>::infinity();
      }
      for (auto& q : swarm) scatter(q);
      since_swarm_improvement = 0;
    };
    for (;; ++iteration, ++epoch_iteration) {
      if (epoch_iteration >= parameters.max_iterations || since_improvement >= parameters.stagnation_iterations) {
        if (!parameters.run_until_deadline) {
          stop = epoch_iteration >= parameters.max_iterations ? SearchStop::IterationLimit : SearchStop::Stagnation;
          break;
        }
        epoch_iteration = 0;  // a new epoch: inertia schedule from the start, a fresh swarm
        since_improvement = 0;
        restart();
      }
      if (state.target_reached()) {
        stop = SearchStop::TargetCost;
        break;
      }
      if (state.deadline_passed()) {
        stop = SearchStop::Deadline;
        break;
      }
      const double progress = static_cast<double>(epoch_iteration) / static_cast<double>(parameters.max_iterations);
      const double alpha = parameters.inertia_start + (parameters.inertia_end - parameters.inertia_start) * progress;
      const Vec9 g = position_of(global_at);
      const double search_best_before = state.best_cost();
      bool improved_global = false;
      bool collapsed = true;
      for (auto& q : swarm) {
        const Vec9 l = position_of(q.best_at);
        for (int d = 0; d < 9; ++d) {
          const double r1 = rng.uniform(), r2 = rng.uniform();
          q.v[d] = alpha * q.v[d] + parameters.c1 * r1 * (l[d] - q.p[d]) + parameters.c2 * r2 * (g[d] - q.p[d]);
          q.v[d] = std::clamp(q.v[d], -parameters.max_velocity, parameters.max_velocity);
        }
        const Vec9 moved = q.p + q.v;
        for (int f = 0; f < 3; ++f) q.at[f] = contacts.nearest(moved.segment<3>(3 * f));
        make_distinct(q.at);
        q.p = position_of(q.at);
        double cost = fitness(q.at);
        if (cost < q.best_cost) {
          if (parameters.polish_personal_bests && cost < kInfeasibleFitness) {
            polish(q.at, cost);
            q.p = position_of(q.at);
          }
          q.best_cost = cost;
          q.best_at = q.at;
        }
        if (cost < global_cost) improved_global |= offer_global(q.at, cost);
        collapsed = collapsed && (q.p - g).cwiseAbs().maxCoeff() <= parameters.collapse_radius;
      }
      const bool improved_search = state.best_cost() < search_best_before ||
                                   (!std::isfinite(search_best_before) && improved_global);
      since_improvement = improved_search ? 0 : since_improvement + 1;
      since_swarm_improvement = improved_global ? 0 : since_swarm_improvement + 1;
      if (since_improvement < parameters.stagnation_iterations &&
          (collapsed || since_swarm_improvement >= parameters.restart_iterations)) {
        restart();
      }
    }
    return state.finish(stop, iteration, restarts);
  }
};

}  // namespace trigrasp
