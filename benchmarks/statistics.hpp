// Small statistics for the benchmarks' tables.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace trigrasp::bench {

/// The median of `v` (NaN when empty).
inline double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// The largest value of `v` (NaN when empty).
inline double maximum(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
}

}  // namespace trigrasp::bench
