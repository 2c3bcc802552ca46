// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The library's one thread pool: a parallel loop over a shared queue of indices, on std::thread.
// Each index is handled by exactly one call whatever the thread count, so per-index results do
// not depend on scheduling. A thread the system refuses to start (too many threads, no memory
// for its stack) is no error: the threads that did start, and the calling thread, share the
// work, and every thread started is joined on every path, exceptions included.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <new>
#include <system_error>
#include <thread>
#include <vector>

namespace trigrasp::detail {

/// The most worker threads any loop starts: a larger request is clamped to it.
inline constexpr unsigned kMaxThreads = 256;

/// Thread count to use: `requested` when > 0 (at most kMaxThreads), otherwise the hardware's
/// (at least 1).
inline unsigned resolve_threads(unsigned requested) {
  if (requested > 0) return std::min(requested, kMaxThreads);
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1U : std::min(hw, kMaxThreads);
}

/// Calls `body(i)` for every i in [0, n) on up to `threads` threads (the calling thread is one),
/// each thread taking the next index not yet taken: tasks of uneven length keep every thread
/// busy. The first exception thrown (in index order) is rethrown here once every thread has
/// ended; indices not yet taken when one is thrown are skipped.
template <class Body>
void parallel_for_each_index(std::size_t n, unsigned threads, Body&& body) {
  if (n == 0) return;
  const std::size_t workers = std::min<std::size_t>(std::clamp(threads, 1U, kMaxThreads), n);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::size_t error_index = n;
  std::exception_ptr error;
  auto work = [&]() noexcept {
    for (std::size_t i = next.fetch_add(1); i < n && !failed.load(); i = next.fetch_add(1)) {
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_index) {
          error_index = i;
          error = std::current_exception();
        }
        failed = true;
      }
    }
  };
  {
    std::vector<std::thread> pool;
    struct JoinAll {
      std::vector<std::thread>& pool;
      ~JoinAll() {
        for (auto& t : pool) t.join();
      }
    } join_all{pool};
    try {
      pool.reserve(workers - 1);
      for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work);
    } catch (const std::system_error&) {
      // Fewer threads than asked for: those started and this one do the work.
    } catch (const std::bad_alloc&) {
    }
    work();
  }
  if (error) std::rethrow_exception(error);
}

/// Calls `body(begin, end)` on `threads` contiguous chunks covering [0, n), on up to that many
/// threads (the calling thread is one). The chunks depend on `threads` and n only, never on how
/// many threads did start. The first exception thrown is rethrown here.
template <class Body>
void parallel_for_chunks(std::size_t n, unsigned threads, Body&& body) {
  if (n == 0) return;
  const std::size_t chunks = std::min<std::size_t>(std::clamp(threads, 1U, kMaxThreads), n);
  const std::size_t size = (n + chunks - 1) / chunks;
  parallel_for_each_index(chunks, static_cast<unsigned>(chunks), [&](std::size_t c) {
    const std::size_t begin = c * size, end = std::min(n, begin + size);
    if (begin < end) body(begin, end);
  });
}

}  // namespace trigrasp::detail
