// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The paper's four searches, one per desired grasp shape m, run in parallel. Each run gets its
// own random stream, derived from the seed and m alone, so the same seed gives the same
// triplets whatever the thread count or scheduling (unless a deadline stops a run).
#pragma once

#include "search.hpp"
#include "../detail/parallel.hpp"

#include <exception>
#include <vector>

namespace trigrasp {

/// The seed of the run for shape m: a fixed mix of the caller's seed and m.
inline std::uint64_t shape_seed(std::uint64_t seed, int shape) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(shape + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// Runs `searcher` once per shape in `shapes` (0..3, e.g. those the hand can realise), on up to
/// `threads` threads (0: one per shape). Result k belongs to shapes[k]. The time budget counts
/// from this call for every run, also for runs that wait for a thread.
template <class Searcher, class Objective>
std::vector<SearchResult> search_shapes(const Searcher& searcher, const ContactSet& contacts, const Objective& objective,
                                        const std::vector<int>& shapes, const SearchOptions& options,
                                        unsigned threads = 0) {
  options.validate("search_shapes");
  std::vector<Objective> objectives(shapes.size(), objective);
  std::vector<SearchOptions> per_run(shapes.size(), options);
  const auto deadline = std::min(options.not_after, SearchClock::now() + std::chrono::duration_cast<SearchClock::duration>(
                                                                        std::chrono::duration<double>(options.time_budget)));
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    objectives[k].desired_shape = shapes[k];
    objectives[k].validate();  // a bad shape throws here, before any thread starts
    per_run[k].seed = shape_seed(options.seed, shapes[k]);
    per_run[k].not_after = deadline;  // one deadline for all runs, from this call
  }
  std::vector<SearchResult> results(shapes.size());
  std::vector<std::exception_ptr> errors(shapes.size());
  const unsigned workers = threads == 0 ? static_cast<unsigned>(shapes.size()) : threads;
  detail::parallel_for_each_index(shapes.size(), workers, [&](std::size_t k) {
    try {
      results[k] = searcher.run(contacts, objectives[k], per_run[k]);
    } catch (...) {
      errors[k] = std::current_exception();  // every run ends; the first shape's error is thrown
    }
  });
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
  return results;
}

}  // namespace trigrasp
