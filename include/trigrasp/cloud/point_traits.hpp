// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// How trigrasp reads one point of the caller's own type, without copying it.
//
// A point type P is usable when `trigrasp::point_traits<P>` has a static member
//
//     static Scalar coord(const P& p, int axis);   // axis 0 = x, 1 = y, 2 = z, in metres
//
// Specialisations ship for Eigen 3-vectors (float and double), std::array<S, 3>, and every
// struct with public `x`, `y`, `z` data members (PCL's PointXYZ, PointNormal, ... without
// including PCL). For anything else, write one specialisation:
//
//     template <> struct trigrasp::point_traits<MyPoint> {
//       static double coord(const MyPoint& p, int axis) { return p.pos[axis]; }
//     };
#pragma once

#include <Eigen/Core>

#include <array>
#include <concepts>
#include <type_traits>

namespace trigrasp {

/// Primary template, deliberately undefined: see the comment at the top of this file.
template <class P, class Enable = void>
struct point_traits;

/// Eigen fixed-size 3-vectors (Vector3f, Vector3d, and maps of them).
template <class S, int Options, int MaxRows, int MaxCols>
struct point_traits<Eigen::Matrix<S, 3, 1, Options, MaxRows, MaxCols>> {
  static S coord(const Eigen::Matrix<S, 3, 1, Options, MaxRows, MaxCols>& p, int axis) {
    return p[axis];
  }
};

/// std::array<S, 3> with an arithmetic S.
template <class S>
  requires std::is_arithmetic_v<S>
struct point_traits<std::array<S, 3>> {
  static S coord(const std::array<S, 3>& p, int axis) {
    return p[static_cast<std::size_t>(axis)];
  }
};

namespace detail {
template <class P>
concept HasXyzMembers = requires(const P& p) {
  requires std::is_arithmetic_v<std::remove_cvref_t<decltype(p.x)>>;
  requires std::is_arithmetic_v<std::remove_cvref_t<decltype(p.y)>>;
  requires std::is_arithmetic_v<std::remove_cvref_t<decltype(p.z)>>;
};
}  // namespace detail

/// Any struct with arithmetic data members x, y and z (PCL point types among them).
template <class P>
  requires detail::HasXyzMembers<P>
struct point_traits<P> {
  static auto coord(const P& p, int axis) { return axis == 0 ? p.x : (axis == 1 ? p.y : p.z); }
};

/// A point type trigrasp can read: `point_traits<P>::coord(p, axis)` gives an arithmetic value.
template <class P>
concept Point3 = requires(const P& p) {
  { point_traits<std::remove_cvref_t<P>>::coord(p, 0) } -> std::convertible_to<double>;
};

/// The point's position in metres, as a double vector (the geometry works in double).
template <Point3 P>
inline Eigen::Vector3d to_vector3d(const P& p) {
  using T = point_traits<std::remove_cvref_t<P>>;
  return {static_cast<double>(T::coord(p, 0)), static_cast<double>(T::coord(p, 1)),
          static_cast<double>(T::coord(p, 2))};
}

}  // namespace trigrasp
