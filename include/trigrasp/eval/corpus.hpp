// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The evaluation corpus: generated objects (object_generator.hpp) of every family, for a range of
// seeds of one split, each seen from the iCub's eyes with `HarnessOptions::seeds` noise seeds at
// its own drawn heading, planned on and judged as the harness judges the shared meshes (on the
// complete mesh and the table it rests on). An object drawn too wide for any hand passes when the
// planner answers "no grasp" with a reason (or, as any object, when its grasp holds on the mesh).
// The report: per family and overall, trials, success, failures by reason, median and
// 95th-percentile plan time.
//
// Needs qhull (link trigrasp::quality), as object_generator.hpp.
#pragma once

#include "harness.hpp"
#include "object_generator.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

namespace trigrasp::eval {

/// The trials of one generated object (its own heading; `options.views` is not used).
template <class Manipulators>
std::vector<Trial> evaluate_generated(const GeneratedObject& object, const Manipulators& manipulators, HarnessOptions options) {
  options.views = 1;
  std::vector<Trial> trials = evaluate_object(object.name, object.mesh.vertices, object.mesh.triangles, object.mesh_to_root, manipulators, options);
  for (Trial& t : trials) {
    t.family = to_string(object.family);
    t.split = to_string(split_of(object.seed));
    t.expect_no_grasp = !object.graspable;
    if (t.expect_no_grasp && !t.planned && !t.failure.empty()) {
      t.success = true;
      t.failure.clear();
      t.failure_kind.clear();
    }
  }
  return trials;
}

/// Every family's objects for the seeds of `range`, in family order.
template <class Manipulators>
std::vector<Trial> evaluate_corpus(const SeedRange& range, const Manipulators& manipulators, const HarnessOptions& options,
                                   const std::vector<ObjectFamily>& families = {kObjectFamilies.begin(), kObjectFamilies.end()},
                                   const ObjectPlacement& placement = {}) {
  std::vector<Trial> all;
  for (const ObjectFamily family : families) {
    for (std::uint64_t i = 0; i < range.count(); ++i) {
      const GeneratedObject object = generate_object(family, range[i], placement);
      const std::vector<Trial> trials = evaluate_generated(object, manipulators, options);
      all.insert(all.end(), trials.begin(), trials.end());
    }
  }
  return all;
}

/// A Markdown table, one row per family (or per object, for trials with no family) and one
/// overall: trials, objects drawn too wide for a hand, success, the planner's "no grasp"
/// answers, the three most frequent failure kinds, median and 95th-percentile plan time.
inline std::string family_table(const std::vector<Trial>& trials) {
  const auto rows = detail::table_rows(trials, [](const Trial& t) { return t.family.empty() ? t.object : t.family; });
  std::string out =
      "| family | trials | too wide | success | no grasp | most frequent failures | median plan (ms) | 95th pct (ms) |\n"
      "|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, row] : rows) {
    int n = 0, wide = 0, ok = 0, none = 0;
    std::map<std::string, int> kinds;
    std::vector<double> ms;
    for (const Trial* t : row) {
      ++n;
      wide += t->expect_no_grasp;
      ok += t->success;
      none += !t->planned;
      if (!t->success) ++kinds[t->failure_kind];
      ms.push_back(1e3 * t->seconds);
    }
    std::vector<std::pair<int, std::string>> sorted;
    for (const auto& [k, c] : kinds) sorted.emplace_back(-c, k);
    std::sort(sorted.begin(), sorted.end());
    std::string failures;
    for (std::size_t i = 0; i < sorted.size() && i < 3; ++i) failures += (i ? "; " : "") + sorted[i].second + " " + std::to_string(-sorted[i].first);
    char line[1024];
    std::snprintf(line, sizeof line, "| %s | %d | %d | %d of %d (%.0f%%) | %d | %s | %.0f | %.0f |\n", name.c_str(), n, wide, ok, n,
                  n ? 100.0 * ok / n : 0.0, none, failures.empty() ? "-" : failures.c_str(), detail::percentile(ms, 0.5),
                  detail::percentile(ms, 0.95));
    out += line;
  }
  return out;
}

}  // namespace trigrasp::eval
