// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// What the cloud readers (pcd.hpp, and later PLY and XYZ) return: the finite points in the
// file's own frame and units, the optional per-point fields that were present, the viewpoint
// when the file stores one, and how many points were dropped because a coordinate was NaN or
// Inf (organised clouds mark missing pixels that way). A CloudFile is a PointCloud for the
// library (through `points`), so it plans without a copy.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace trigrasp::io {

/// The sensor pose a file records (PCD `VIEWPOINT`): position (m) and orientation in the file's frame.
struct Viewpoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

struct CloudFile {
  std::vector<Eigen::Vector3f> points;   ///< finite x y z, file frame and units
  std::vector<Eigen::Vector3f> normals;  ///< per kept point when the file has normal_x/y/z, else empty
  std::vector<std::uint32_t> rgb;        ///< packed 0x00RRGGBB per kept point when the file has rgb/rgba
  std::vector<std::uint32_t> labels;     ///< per kept point when the file has a `label` field
  std::vector<std::size_t> source_index; ///< each kept point's index in the file (row-major for organised)
  std::vector<std::string> fields;       ///< every field the file declared, in order
  std::size_t width = 0;                 ///< as declared (organised clouds: columns)
  std::size_t height = 1;                ///< as declared (1 for unorganised)
  std::size_t dropped_non_finite = 0;    ///< points with a NaN or Inf coordinate, not kept
  std::optional<Viewpoint> viewpoint;    ///< when the file states one

  std::size_t declared_points() const { return width * height; }
  bool has_normals() const { return !normals.empty(); }
};

namespace detail {
[[noreturn]] inline void io_error(const char* reader, const std::string& where, const std::string& what) {
  throw std::runtime_error(std::string("trigrasp::io::") + reader + ": " + where + ": " + what);
}
/// A stored number as an unsigned 32-bit field (label, packed colour): values that are not in
/// [0, 2^32 - 1] (negative, NaN, huge) read as 0 rather than overflowing the conversion.
inline std::uint32_t to_uint32_or_zero(double value) {
  return value >= 0.0 && value <= 4294967295.0 ? static_cast<std::uint32_t>(value) : 0u;
}
}  // namespace detail

}  // namespace trigrasp::io
