// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Small parallel loops on std::thread: a static partition into chunks, and a shared queue of
// indices for tasks of uneven length. Either way each index is handled by exactly one call,
// whatever the thread count, so per-index results do not depend on scheduling.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace trigrasp::detail {

/// Thread count to use: `requested` when > 0, otherwise the hardware's (at least 1).
inline unsigned resolve_threads(unsigned requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1U : hw;
}

/// Calls `body(begin, end)` on contiguous chunks covering [0, n), on up to `threads` threads
/// (the calling thread takes the first chunk). The first exception thrown is rethrown here.
template <class Body>
void parallel_for_chunks(std::size_t n, unsigned threads, Body&& body) {
  if (n == 0) return;
  const std::size_t workers = std::min<std::size_t>(std::max(1U, threads), n);
  if (workers == 1) {
    body(std::size_t{0}, n);
    return;
  }
  const std::size_t chunk = (n + workers - 1) / workers;
  std::vector<std::exception_ptr> errors(workers);
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t w = 1; w < workers; ++w) {
    const std::size_t begin = w * chunk;
    const std::size_t end = std::min(n, begin + chunk);
    pool.emplace_back([&, w, begin, end] {
      try {
        if (begin < end) body(begin, end);
      } catch (...) {
        errors[w] = std::current_exception();
      }
    });
  }
  try {
    body(std::size_t{0}, std::min(n, chunk));
  } catch (...) {
    errors[0] = std::current_exception();
  }
  for (auto& t : pool) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

/// Calls `body(i)` for every i in [0, n) on up to `threads` threads (the calling thread is one),
/// each thread taking the next index not yet taken: tasks of uneven length keep every thread
/// busy. The first exception thrown is rethrown here (indices not yet taken are then skipped).
template <class Body>
void parallel_for_each_index(std::size_t n, unsigned threads, Body&& body) {
  if (n == 0) return;
  const std::size_t workers = std::min<std::size_t>(std::max(1U, threads), n);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::vector<std::exception_ptr> errors(workers);
  auto work = [&](std::size_t w) {
    try {
      for (std::size_t i = next.fetch_add(1); i < n && !failed.load(); i = next.fetch_add(1)) body(i);
    } catch (...) {
      errors[w] = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace trigrasp::detail
