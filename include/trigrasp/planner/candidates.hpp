// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Stage 3's material: the contact sets the searches run over (the view off its edges, with the
// hidden back's mirrors, with the edges), the hands grouped by what the search asks of them
// (area limit and spacing), each group's objective, and the candidate triplets the searches
// give. The sources of candidates, first search and fallbacks, are the ladder in planner.hpp.
#pragma once

#include "../costs.hpp"
#include "../detail/tuple.hpp"
#include "../search/contact_set.hpp"
#include "../search/search.hpp"
#include "../spacing.hpp"
#include "completion.hpp"
#include "contacts.hpp"
#include "options.hpp"

#include <algorithm>
#include <array>
#include <concepts>
#include <cstddef>
#include <limits>
#include <numeric>
#include <optional>
#include <vector>
#include <utility>

namespace trigrasp::detail {

/// A triplet to solve: indices into SearchSets::searched(), or into with_edges().
struct Candidate {
  std::array<PointIndex, 3> indices{};
  int desired_shape = 0;
  TripletEvaluation evaluation;
  bool near_top = false;    ///< found by the search near the top
  bool with_edges = false;  ///< indices into SearchSets::with_edges()
  std::size_t hand_group = 0;
};

/// The contact sets the searches choose from. The seen set leaves the edges out (when at least 3
/// contacts are off them); with the hidden back, the seen contacts come first, then the possible
/// mirrors that add something (farther than 3/4 of a voxel from every seen contact); the set
/// with the edges (made on first use) holds every contact, then those mirrors of every one.
class SearchSets {
 public:
  SearchSets(const FrontEnd& front, const HiddenSide& hidden, bool hidden_contacts, double voxel_leaf)
      : front_(&front), hidden_(&hidden), too_close2_(0.75 * 0.75 * voxel_leaf * voxel_leaf), every_contact_(front.contacts.size()) {
    std::iota(every_contact_.begin(), every_contact_.end(), std::size_t{0});
    const std::size_t edges = static_cast<std::size_t>(std::count(front.on_edge.begin(), front.on_edge.end(), char{1}));
    if (edges > 0 && front.contacts.size() - edges >= 3)
      off_edges_.emplace(gather([&](std::size_t k) { return !front.on_edge[k]; }, [](std::size_t) { return false; }, &off_edges_source_));
    if (hidden_contacts && hidden.trusted) {
      auto searched_contact = [&](std::size_t k) { return !off_edges_ || !front.on_edge[k]; };
      with_hidden_.emplace(gather(searched_contact, [&](std::size_t k) { return searched_contact(k) && mirror_adds(k); }, &with_hidden_source_));
    }
  }

  /// The view's own contacts the search may choose.
  const ContactSet& seen() const { return off_edges_ ? *off_edges_ : front_->contacts; }
  /// The seen contacts and the hidden back's (when FallbackOptions::hidden_contacts and the
  /// mirror is trusted), or none.
  const ContactSet* with_hidden() const { return with_hidden_ ? &*with_hidden_ : nullptr; }
  /// The set the first search's candidates index into (and the near-top search's).
  const ContactSet& searched() const { return with_hidden_ ? *with_hidden_ : seen(); }
  bool edges_left_out() const { return off_edges_.has_value(); }
  bool with_edges_made() const { return with_edges_.has_value(); }
  /// Every contact, then (with the hidden back) the mirrors of every one; made on first call.
  const ContactSet& with_edges() {
    if (!with_edges_)
      with_edges_.emplace(gather([](std::size_t) { return true; }, [&](std::size_t k) { return with_hidden_ && mirror_adds(k); }, &with_edges_source_));
    return *with_edges_;
  }
  /// Whether entry i of with_edges() is, or mirrors, an edge contact.
  bool with_edges_on_edge(PointIndex i) const { return front_->on_edge[with_edges_source_[i]] != 0; }

  const ContactSet& set_of(const Candidate& c) const { return c.with_edges ? *with_edges_ : searched(); }
  /// Contact f of `c` is a mirror on the hidden back.
  bool hidden(const Candidate& c, std::size_t f) const {
    return c.indices[f] >= (c.with_edges ? front_->contacts.size() : seen().size());
  }
  /// Contact f of `c` is, or mirrors, an edge contact.
  bool on_edge(const Candidate& c, std::size_t f) const {
    const std::vector<std::size_t>& source =
        c.with_edges ? with_edges_source_ : (with_hidden_ ? with_hidden_source_ : (off_edges_ ? off_edges_source_ : every_contact_));
    return front_->on_edge[source[c.indices[f]]] != 0;
  }

 private:
  // The contacts that take_contact admits, then the mirrors that take_mirror admits (both by
  // contact index), each with its seen point's cloud index; `source` gets the contact each entry is or mirrors.
  template <class TakeContact, class TakeMirror>
  ContactSet gather(TakeContact take_contact, TakeMirror take_mirror, std::vector<std::size_t>* source) const {
    const ContactSet& contacts = front_->contacts;
    std::vector<Contact> picked;
    std::vector<PointIndex> picked_index;
    auto add = [&](const Contact& c, std::size_t k) {
      picked.push_back(c);
      picked_index.push_back(contacts.cloud_index(k));
      source->push_back(k);
    };
    for (std::size_t k = 0; k < contacts.size(); ++k)
      if (take_contact(k)) add(contacts[k], k);
    for (std::size_t k = 0; k < contacts.size(); ++k)
      if (take_mirror(k)) add(hidden_->mirrors[k], k);
    return ContactSet(std::move(picked), std::move(picked_index));
  }
  bool mirror_adds(std::size_t k) const {
    const ContactSet& contacts = front_->contacts;
    const Contact& m = hidden_->mirrors[k];
    return hidden_->possible[k] && (contacts[contacts.nearest(m.position)].position - m.position).squaredNorm() >= too_close2_;
  }

  const FrontEnd* front_;
  const HiddenSide* hidden_;
  double too_close2_;
  std::optional<ContactSet> off_edges_, with_hidden_, with_edges_;
  std::vector<std::size_t> off_edges_source_, with_hidden_source_, with_edges_source_, every_contact_;
};

/// Hands the search treats alike: the same area limit and spacing. Each group is searched with
/// its own objective, and its candidates are solved with its hands only, so the order in which
/// the hands are given does not change what is searched for each.
struct HandGroup {
  double max_triangle_area = 0.0;  ///< m^2
  SpacingLimits spacing;
  std::vector<std::size_t> manipulators;  ///< indices, ascending
  std::vector<int> shapes;                ///< the shapes searched for it
};

/// The groups of `manipulators` (a tuple), in the order of their first hand. `shapes`: the
/// shapes asked for (empty: those the group's hands realise).
template <class Manipulators>
std::vector<HandGroup> group_hands(const Manipulators& manipulators, const std::vector<int>& shapes) {
  std::vector<HandGroup> groups;
  std::vector<std::array<bool, 4>> realised;
  detail::for_each_indexed(manipulators, [&](std::size_t m, const auto& man) {
    const double area = man.hand.max_triangle_area();
    const SpacingLimits spacing = man.hand.spacing();
    auto it = std::find_if(groups.begin(), groups.end(), [&](const HandGroup& g) { return g.max_triangle_area == area && g.spacing == spacing; });
    if (it == groups.end()) {
      groups.push_back(HandGroup{area, spacing, {}, {}});
      realised.push_back({false, false, false, false});
      it = groups.end() - 1;
    }
    it->manipulators.push_back(m);
    for (int s = 0; s <= 3; ++s) realised[static_cast<std::size_t>(it - groups.begin())][static_cast<std::size_t>(s)] |= man.hand.can_realise(s);
  });
  for (std::size_t g = 0; g < groups.size(); ++g) {
    groups[g].shapes = shapes;
    if (!shapes.empty()) continue;
    for (int s = 0; s <= 3; ++s)
      if (realised[g][static_cast<std::size_t>(s)]) groups[g].shapes.push_back(s);
  }
  return groups;
}

/// The size cost for a hand: a policy that offers with_area_limit(a) (HandSizeCost does) is given
/// the hand's area limit, `area` m^2; any other is used as the caller made it.
template <class SizeCost>
SizeCost size_cost_for(const SizeCost& cost, double area) {
  if constexpr (requires { { cost.with_area_limit(area) } -> std::convertible_to<SizeCost>; }) return cost.with_area_limit(area);
  else return cost;
}

/// The search objective of one hand group.
template <class SizeCost, class ShapeCost>
GraspObjective<SizeCost, ShapeCost> group_objective(const HandGroup& group, const PlanOptions& options, const SizeCost& size_cost,
                                                    const ShapeCost& shape_cost) {
  GraspObjective<SizeCost, ShapeCost> objective;
  objective.mu = options.mu;
  objective.normal_error = options.search.normal_error;
  objective.weight = options.search.shape_weight;
  objective.size_cost = size_cost_for(size_cost, group.max_triangle_area * options.search.area_fraction);
  objective.shape_cost = shape_cost;
  objective.spacing = group.spacing;
  return objective;
}

/// `objective` with its shape cost wrapped in `policy` (a NearTopPreference or an
/// EdgePreference, whose own `shape` and `shape_weight` it sets): w moves into the policy, so
/// that the policy's penalty stays with w = 0.
template <class Policy, class SizeCost, class ShapeCost>
GraspObjective<SizeCost, Policy> with_shape_policy(const GraspObjective<SizeCost, ShapeCost>& objective, Policy policy) {
  GraspObjective<SizeCost, Policy> wrapped;
  wrapped.mu = objective.mu;
  wrapped.weight = 1.0;
  wrapped.size_cost = objective.size_cost;
  wrapped.spacing = objective.spacing;
  wrapped.normal_error = objective.normal_error;
  wrapped.fragile_penalty = objective.fragile_penalty;
  policy.shape = objective.shape_cost;
  policy.shape_weight = objective.weight;
  wrapped.shape_cost = std::move(policy);
  return wrapped;
}

/// The near-top search's objective: `objective` with each triplet's cost raised by
/// near_top_weight per metre that its contacts' mean height lies below the highest contact less
/// near_top_band (NearTopPreference). `up`: unit, root frame.
template <class SizeCost, class ShapeCost>
GraspObjective<SizeCost, NearTopPreference<ShapeCost>> near_top_objective(const GraspObjective<SizeCost, ShapeCost>& objective,
                                                                         const FallbackOptions& options, const Eigen::Vector3d& up,
                                                                         const ContactSet& contacts) {
  NearTopPreference<ShapeCost> near_top;
  near_top.up = up;
  near_top.top = -std::numeric_limits<double>::infinity();
  for (const Contact& c : contacts.contacts()) near_top.top = std::max(near_top.top, c.position.dot(up));
  near_top.band = options.near_top_band;
  near_top.weight = options.near_top_weight;
  return with_shape_policy(objective, std::move(near_top));
}

/// The edge search's objective: `objective` with the triplets that have none of `edges`
/// (positions, root frame) ranked after those that have one (EdgePreference).
template <class SizeCost, class ShapeCost>
GraspObjective<SizeCost, EdgePreference<ShapeCost>> edge_objective(const GraspObjective<SizeCost, ShapeCost>& objective,
                                                                   std::vector<Eigen::Vector3d> edges) {
  EdgePreference<ShapeCost> with_edge;
  with_edge.edges = std::move(edges);
  return with_shape_policy(objective, std::move(with_edge));
}

}  // namespace trigrasp::detail
