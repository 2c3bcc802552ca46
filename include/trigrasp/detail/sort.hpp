// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A stable sort for elements that hold fixed-size Eigen members. std::stable_sort takes its
// scratch space from std::get_temporary_buffer, which in libstdc++ 12 (Debian 12's g++)
// ignores over-alignment: built with AVX (-march=native), a Matrix<double, 8, 1> inside the
// element wants 32 or 64 bytes and the aligned loads on the scratch buffer crash. Sorting
// indices and then moving the elements through a std::vector (whose allocator honours
// alignment since C++17) gives the same order with no such buffer.
#pragma once

#include <algorithm>
#include <cstddef>
#include <iterator>
#include <numeric>
#include <utility>
#include <vector>

namespace trigrasp::detail {

/// The order std::stable_sort(first, last, less) gives, safe for over-aligned element types.
template <class RandomIt, class Less>
void stable_sort_aligned(RandomIt first, RandomIt last, Less less) {
  using T = typename std::iterator_traits<RandomIt>::value_type;
  const auto n = static_cast<std::size_t>(last - first);
  if (n < 2) return;
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return less(first[static_cast<std::ptrdiff_t>(a)], first[static_cast<std::ptrdiff_t>(b)]);
  });
  std::vector<T> sorted;
  sorted.reserve(n);
  for (const std::size_t i : order) sorted.push_back(std::move(first[static_cast<std::ptrdiff_t>(i)]));
  std::move(sorted.begin(), sorted.end(), first);
}

}  // namespace trigrasp::detail
