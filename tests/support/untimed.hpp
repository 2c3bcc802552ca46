// Test support: plan options whose deadlines are never reached, so that the answer depends on
// the options and the seed alone. A sanitizer build runs the planner ten to thirty times slower
// than a Release one, beside other tests on two cores; with 30 s budgets the fallbacks of a plan
// that finds nothing clear were cut there, and two plans that should agree did not.
#pragma once

#include <trigrasp/planner/options.hpp>

namespace trigrasp::test {

/// Seconds of every budget that `lift_deadlines` sets: far beyond any test plan's time.
inline constexpr double kUntimedBudget = 600.0;

/// The whole plan's budget and the IK's own per-triplet and per-arm budgets set out of reach.
inline void lift_deadlines(PlanOptions& o) {
  o.time_budget = kUntimedBudget;
  o.hand_ik.time_budget = kUntimedBudget;
  o.arm.ik.time_budget = kUntimedBudget;
}

}  // namespace trigrasp::test
