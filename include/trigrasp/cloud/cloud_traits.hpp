// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// How trigrasp reads the caller's whole cloud in place. Every algorithm takes `const Cloud&`
// and reads it through `cloud_traits<Cloud>`:
//
//     static std::size_t size(const Cloud& c);                    // number of points
//     static double coord(const Cloud& c, std::size_t i, int axis); // metres
//
// Shipped specialisations:
//   - any random-access sized range of a Point3 type (std::vector<Eigen::Vector3f>, std::span,
//     std::vector<std::array<float,3>>, std::vector<pcl::PointXYZ>, pcl::PointCloud<...>);
//   - Eigen dense expressions with 3 rows (Matrix3Xf/d: one column per point) or with a dynamic
//     number of rows and 3 columns (N x 3, row- or column-major: one row per point), including
//     Eigen::Map and Eigen::Ref;
//   - StridedCloudView, a raw pointer with a byte stride and per-axis byte offsets (a ROS
//     sensor_msgs/PointCloud2 buffer, an interleaved xyzrgb array, ...).
// The algorithms never copy the cloud: they keep a reference (so the cloud must outlive them).
#pragma once

#include "point_traits.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstring>
#include <ranges>
#include <type_traits>

namespace trigrasp {

/// Primary template, deliberately undefined: see the comment at the top of this file.
template <class Cloud, class Enable = void>
struct cloud_traits;

namespace detail {
template <class T>
concept EigenDense = std::is_base_of_v<Eigen::DenseBase<std::remove_cvref_t<T>>, std::remove_cvref_t<T>>;

template <class T>
concept PointRange = !EigenDense<T> && std::ranges::random_access_range<const T> &&
                     std::ranges::sized_range<const T> && Point3<std::ranges::range_value_t<const T>>;
}  // namespace detail

/// Random-access ranges of points: std::vector, std::span, std::array, pcl::PointCloud, ...
template <class Cloud>
  requires detail::PointRange<Cloud>
struct cloud_traits<Cloud> {
  using point_type = std::ranges::range_value_t<const Cloud>;
  static std::size_t size(const Cloud& c) { return static_cast<std::size_t>(std::ranges::size(c)); }
  static double coord(const Cloud& c, std::size_t i, int axis) {
    return static_cast<double>(
        point_traits<point_type>::coord(std::ranges::begin(c)[static_cast<std::ptrdiff_t>(i)], axis));
  }
};

/// Eigen expressions with three rows: one column per point (Matrix3Xf, Matrix3Xd, maps, refs).
template <class Cloud>
  requires(detail::EigenDense<Cloud> && Cloud::RowsAtCompileTime == 3)
struct cloud_traits<Cloud> {
  static std::size_t size(const Cloud& c) { return static_cast<std::size_t>(c.cols()); }
  static double coord(const Cloud& c, std::size_t i, int axis) {
    return static_cast<double>(c.coeff(axis, static_cast<Eigen::Index>(i)));
  }
};

/// Eigen expressions with three columns and a dynamic number of rows: one row per point (N x 3).
template <class Cloud>
  requires(detail::EigenDense<Cloud> && Cloud::RowsAtCompileTime != 3 && Cloud::ColsAtCompileTime == 3)
struct cloud_traits<Cloud> {
  static std::size_t size(const Cloud& c) { return static_cast<std::size_t>(c.rows()); }
  static double coord(const Cloud& c, std::size_t i, int axis) {
    return static_cast<double>(c.coeff(static_cast<Eigen::Index>(i), axis));
  }
};

/// A view of points in a raw buffer: point i's axis a is the Scalar at byte
/// `i * stride_bytes + offset_bytes[a]` from `data`. Reads with memcpy, so any alignment works.
template <class Scalar>
  requires std::is_arithmetic_v<Scalar>
struct StridedCloudView {
  const std::byte* data = nullptr;
  std::size_t count = 0;
  std::size_t stride_bytes = 3 * sizeof(Scalar);
  std::size_t offset_bytes[3] = {0, sizeof(Scalar), 2 * sizeof(Scalar)};

  /// `count` points of three packed Scalars each, `stride_bytes` apart (0: packed, 3 Scalars).
  static StridedCloudView packed(const Scalar* xyz, std::size_t count, std::size_t stride_bytes = 0) {
    StridedCloudView v;
    v.data = reinterpret_cast<const std::byte*>(xyz);
    v.count = count;
    v.stride_bytes = stride_bytes == 0 ? 3 * sizeof(Scalar) : stride_bytes;
    return v;
  }

  /// Fields at arbitrary byte offsets, as in a sensor_msgs/PointCloud2 (`point_step`, field offsets).
  static StridedCloudView fields(const void* data, std::size_t count, std::size_t stride_bytes,
                                 std::size_t offset_x, std::size_t offset_y, std::size_t offset_z) {
    StridedCloudView v;
    v.data = static_cast<const std::byte*>(data);
    v.count = count;
    v.stride_bytes = stride_bytes;
    v.offset_bytes[0] = offset_x;
    v.offset_bytes[1] = offset_y;
    v.offset_bytes[2] = offset_z;
    return v;
  }

  Scalar coord(std::size_t i, int axis) const {
    Scalar value;
    std::memcpy(&value, data + i * stride_bytes + offset_bytes[axis], sizeof(Scalar));
    return value;
  }
};

template <class Scalar>
struct cloud_traits<StridedCloudView<Scalar>> {
  static std::size_t size(const StridedCloudView<Scalar>& c) { return c.count; }
  static double coord(const StridedCloudView<Scalar>& c, std::size_t i, int axis) {
    return static_cast<double>(c.coord(i, axis));
  }
};

/// A cloud trigrasp can read in place. If your type fails this concept, specialise
/// `trigrasp::cloud_traits<YourCloud>` with static `size(c)` and `coord(c, i, axis)`, or make its
/// element type a Point3 by specialising `trigrasp::point_traits<YourPoint>` with static
/// `coord(p, axis)` (see cloud/point_traits.hpp).
template <class Cloud>
concept PointCloud = requires(const Cloud& c, std::size_t i, int axis) {
  { cloud_traits<std::remove_cvref_t<Cloud>>::size(c) } -> std::convertible_to<std::size_t>;
  { cloud_traits<std::remove_cvref_t<Cloud>>::coord(c, i, axis) } -> std::convertible_to<double>;
};

/// Gives a readable compiler error, naming what to add, for a type that is not a PointCloud.
template <class Cloud>
constexpr void require_point_cloud() {
  static_assert(PointCloud<Cloud>,
                "trigrasp: this type is not a point cloud trigrasp can read. Specialise "
                "trigrasp::cloud_traits<YourCloud> { static std::size_t size(const YourCloud&); static "
                "double coord(const YourCloud&, std::size_t i, int axis); }, or, for a range of your own "
                "points, trigrasp::point_traits<YourPoint> { static double coord(const YourPoint&, int "
                "axis); }. See trigrasp/cloud/cloud_traits.hpp.");
}

/// Number of points in the cloud.
template <class Cloud>
inline std::size_t cloud_size(const Cloud& cloud) {
  require_point_cloud<Cloud>();
  return cloud_traits<std::remove_cvref_t<Cloud>>::size(cloud);
}

/// Point i of the cloud, in metres, in the cloud's own frame.
template <class Cloud>
inline Eigen::Vector3d cloud_point(const Cloud& cloud, std::size_t i) {
  require_point_cloud<Cloud>();
  using T = cloud_traits<std::remove_cvref_t<Cloud>>;
  return {T::coord(cloud, i, 0), T::coord(cloud, i, 1), T::coord(cloud, i, 2)};
}

/// True when all three coordinates of point i are finite.
template <class Cloud>
inline bool cloud_point_finite(const Cloud& cloud, std::size_t i) {
  return cloud_point(cloud, i).allFinite();
}

}  // namespace trigrasp
