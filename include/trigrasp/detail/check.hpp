// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Argument checks shared by the public entries: each throws std::invalid_argument naming the
// function, the parameter and the offending value, before any work is done.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace trigrasp::detail {

template <class T>
[[noreturn]] inline void throw_invalid(std::string_view where, std::string_view name, const T& value,
                                       std::string_view requirement) {
  std::ostringstream os;
  os << "trigrasp::" << where << ": " << name << " = " << value << " is invalid (" << requirement << ")";
  throw std::invalid_argument(os.str());
}

/// `value` must be finite and strictly positive.
inline void require_positive(std::string_view where, std::string_view name, double value) {
  if (!(std::isfinite(value) && value > 0.0)) throw_invalid(where, name, value, "must be finite and > 0");
}

/// `value` must be finite and >= 0.
inline void require_non_negative(std::string_view where, std::string_view name, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) throw_invalid(where, name, value, "must be finite and >= 0");
}

/// The longest time budget any stage takes (seconds): longer ones would overflow the clock's
/// arithmetic (nanoseconds in 64 bits) when added to the time now.
inline constexpr double kMaxSeconds = 1e6;

/// `value` must be a time budget: finite, > 0 and at most kMaxSeconds.
inline void require_duration(std::string_view where, std::string_view name, double value) {
  if (!(std::isfinite(value) && value > 0.0 && value <= kMaxSeconds))
    throw_invalid(where, name, value, "must be a number of seconds in (0, 1e6]");
}

/// `value` must be finite.
inline void require_finite(std::string_view where, std::string_view name, double value) {
  if (!std::isfinite(value)) throw_invalid(where, name, value, "must be finite");
}

}  // namespace trigrasp::detail
