// Test support: the exact force-closure test against the wrench-space oracle (qhull hull of
// the linearised cones' primitive wrenches) on random triplets.
//
// Why the stated margin is the right one. The k-edge pyramid is inscribed in the cone, so the
// oracle can only miss force closure, never invent it, and it contains the circular cone of
// half-angle atan(mu cos(pi/k)). A triplet whose exact margin (atan(mu) - critical half-angle)
// exceeds delta_k = atan(mu) - atan(mu cos(pi/k)) is force closure with that smaller cone, so the
// oracle must say yes; one with a negative margin must get no from both. Only margins in
// [0, delta_k] may disagree: those are the near-boundary cases, counted and re-tried with
// doubled edge counts (the pyramids nest, so only they can change).
#pragma once

#include "surfaces.hpp"

#include <trigrasp/force_closure.hpp>
#include <trigrasp/quality.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

namespace trigrasp::test {

struct OracleReport {
  std::size_t triplets = 0;
  std::size_t exact_force_closure = 0;
  std::size_t near_boundary = 0;        // margin within [-tol, delta_8 + tol]
  std::size_t disagreements_outside = 0;  // must be 0
  std::vector<std::size_t> disagreements_by_edges;  // at 8, 16, 32, 64, 128 edges
};

inline double pyramid_deficit(double mu, int edges) {
  return std::atan(mu) - std::atan(mu * std::cos(std::numbers::pi / edges));
}

inline OracleReport compare_with_oracle(const std::function<Contact(Rng&)>& contact, std::size_t count,
                                        std::uint64_t seed) {
  constexpr double kTol = 1e-7;  // radians: bisection and round-off around the boundary
  Rng rng(seed);
  OracleReport r;
  r.triplets = count;
  std::vector<std::pair<Triplet, double>> disagreeing;  // (triplet, mu)
  for (std::size_t k = 0; k < count; ++k) {
    const Triplet t = {contact(rng), contact(rng), contact(rng)};
    const double mu = rng.uniform(0.2, 1.2);
    const bool exact = is_force_closure(t, mu);
    const double margin = force_closure_margin(t, mu);
    REQUIRE(exact == (margin > 0.0));  // the margin's sign is the verdict
    r.exact_force_closure += exact ? 1 : 0;
    const bool oracle = wrench_space_force_closure(t, mu, 8);
    const bool near = margin >= -kTol && margin <= pyramid_deficit(mu, 8) + kTol;
    r.near_boundary += near ? 1 : 0;
    if (oracle != exact) {
      if (!near) {
        ++r.disagreements_outside;
        MESSAGE("disagreement outside the boundary band: margin " << margin << " mu " << mu << " exact " << exact);
      } else {
        disagreeing.emplace_back(t, mu);
      }
    }
  }
  r.disagreements_by_edges.push_back(disagreeing.size());
  for (int edges : {16, 32, 64, 128}) {
    std::vector<std::pair<Triplet, double>> still;
    for (const auto& [t, mu] : disagreeing) {
      if (wrench_space_force_closure(t, mu, edges) != is_force_closure(t, mu)) still.emplace_back(t, mu);
    }
    disagreeing.swap(still);
    r.disagreements_by_edges.push_back(disagreeing.size());
  }
  return r;
}

inline std::string describe(const OracleReport& r) {
  std::ostringstream s;  // not std::string operator+: GCC 12 warns falsely on it (-Wrestrict)
  s << r.triplets << " triplets, " << r.exact_force_closure << " force closure, " << r.near_boundary
    << " near the boundary; disagreements at 8/16/32/64/128 edges:";
  for (auto d : r.disagreements_by_edges) s << ' ' << d;
  return s.str();
}

}  // namespace trigrasp::test
