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
#include <filesystem>
#include <fstream>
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

/// a * b, or an error naming `what` when the product does not fit in 64 bits (a header's
/// counts multiplied must never wrap round to a small size).
inline std::size_t checked_product(const char* reader, const std::string& where, std::size_t a, std::size_t b, const std::string& what) {
  std::size_t out = 0;
  if (__builtin_mul_overflow(a, b, &out)) io_error(reader, where, what + " overflows 64 bits (" + std::to_string(a) + " x " + std::to_string(b) + ")");
  return out;
}
inline std::size_t checked_sum(const char* reader, const std::string& where, std::size_t a, std::size_t b, const std::string& what) {
  std::size_t out = 0;
  if (__builtin_add_overflow(a, b, &out)) io_error(reader, where, what + " overflows 64 bits");
  return out;
}

/// Whether a point stored as doubles is finite once converted to the float a CloudFile keeps:
/// 1e39 is a finite double and an infinite float.
inline bool finite_as_float(const Eigen::Vector3d& p) { return p.cast<float>().allFinite(); }

}  // namespace detail

/// The largest input file the readers load (bytes): 4 GiB. A regular file is read by its size,
/// and one larger than this is refused before anything is allocated; a stream without a size (a
/// pipe) is read up to this and refused beyond it.
inline constexpr std::uintmax_t kMaxInputBytes = std::uintmax_t{4} << 30;

/// The whole of the file at `path`, for the reader named `reader` (in error messages). Refuses,
/// with the path: a missing file, a directory, a device or socket (a device such as /dev/zero
/// never ends), a file larger than `max_bytes`, an empty file, and a read that comes short.
inline std::string read_input_file(const char* reader, const std::string& path, std::uintmax_t max_bytes = kMaxInputBytes) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory) detail::io_error(reader, path, "cannot open: " + ec.message());
  if (!fs::exists(status)) detail::io_error(reader, path, "cannot open (no such file)");
  if (fs::is_directory(status)) detail::io_error(reader, path, "is a directory, not a file");
  const bool regular = fs::is_regular_file(status);
  if (!regular && !fs::is_fifo(status)) detail::io_error(reader, path, "is not a regular file (a device or a socket)");
  std::ifstream in(path, std::ios::binary);
  if (!in) detail::io_error(reader, path, "cannot open (permission denied?)");
  std::string bytes;
  if (regular) {
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) detail::io_error(reader, path, "cannot tell its size: " + ec.message());
    if (size > max_bytes)
      detail::io_error(reader, path, "is " + std::to_string(size) + " bytes, more than the readers' limit of " + std::to_string(max_bytes));
    bytes.resize(static_cast<std::size_t>(size));
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (static_cast<std::uintmax_t>(in.gcount()) != size)
      detail::io_error(reader, path, "read " + std::to_string(in.gcount()) + " of its " + std::to_string(size) + " bytes");
  } else {
    std::string chunk(std::size_t{1} << 16, '\0');
    while (in.read(chunk.data(), static_cast<std::streamsize>(chunk.size())) || in.gcount() > 0) {
      bytes.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
      if (bytes.size() > max_bytes) detail::io_error(reader, path, "is longer than the readers' limit of " + std::to_string(max_bytes) + " bytes");
    }
  }
  if (bytes.empty()) detail::io_error(reader, path, "empty file");
  return bytes;
}

}  // namespace trigrasp::io
