// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Walking a tuple of manipulators (or anything else) by index.
#pragma once

#include <cstddef>
#include <tuple>
#include <type_traits>
#include <utility>

namespace trigrasp::detail {

/// Calls f(index, element) for each element of `t`, in order. The index is a
/// std::integral_constant: a std::size_t to f, and a constant (decltype(index)::value) where f
/// needs one, as in std::get of a parallel tuple.
template <class Tuple, class F>
void for_each_indexed(Tuple&& t, F&& f) {
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    (f(std::integral_constant<std::size_t, I>{}, std::get<I>(t)), ...);
  }(std::make_index_sequence<std::tuple_size_v<std::remove_cvref_t<Tuple>>>{});
}

/// Calls f(element) for the element at `index` of `t` (nothing when out of range).
template <class Tuple, class F>
void visit_at(Tuple&& t, std::size_t index, F&& f) {
  for_each_indexed(t, [&](std::size_t i, auto&& element) {
    if (i == index) f(element);
  });
}

}  // namespace trigrasp::detail
