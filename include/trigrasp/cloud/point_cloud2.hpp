// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A view of a buffer laid out as a ROS sensor_msgs/PointCloud2 (data, width, height, point_step,
// row_step, is_bigendian, named fields), read in place: no copy and no ROS dependency. From a
// message of your own ROS version, `PointCloud2View::of(msg)` reads those members by name; or
// give them one by one. x, y and z may sit at any offset, with any of PointField's types; a
// big-endian buffer is read on a little-endian machine (and the reverse); rows may be padded
// (row_step > width * point_step). Points whose bytes hold NaN are skipped by the planner like
// any non-finite point (an unorganised cloud's invalid points; height > 1 for an organised one).
#pragma once

#include "../detail/check.hpp"
#include "cloud_traits.hpp"

#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace trigrasp {

/// sensor_msgs/PointField's datatype numbers.
enum class PointFieldType : std::uint8_t { Int8 = 1, UInt8 = 2, Int16 = 3, UInt16 = 4, Int32 = 5, UInt32 = 6, Float32 = 7, Float64 = 8 };

/// One field of a point (sensor_msgs/PointField): its name, byte offset in the point, type and count.
struct PointField {
  std::string name;
  std::uint32_t offset = 0;
  PointFieldType datatype = PointFieldType::Float32;
  std::uint32_t count = 1;
};

inline std::size_t point_field_size(PointFieldType t) {
  switch (t) {
    case PointFieldType::Int8:
    case PointFieldType::UInt8: return 1;
    case PointFieldType::Int16:
    case PointFieldType::UInt16: return 2;
    case PointFieldType::Int32:
    case PointFieldType::UInt32:
    case PointFieldType::Float32: return 4;
    case PointFieldType::Float64: return 8;
  }
  return 0;
}

class PointCloud2View {
 public:
  /// `data`: `data_bytes` bytes holding `height` rows of `width` points, `row_step` bytes per row
  /// and `point_step` per point. Throws std::invalid_argument, naming the member, when x, y or z
  /// is missing, of an unknown type or with a count other than 1, when a field or a row does not
  /// fit its step, or when the buffer is shorter than the rows it promises.
  PointCloud2View(const void* data, std::size_t data_bytes, std::uint32_t width, std::uint32_t height, std::uint32_t point_step,
                  std::uint32_t row_step, bool is_bigendian, const std::vector<PointField>& fields)
      : data_(static_cast<const std::byte*>(data)), width_(width), height_(height), point_step_(point_step), row_step_(row_step) {
    const char* w = "PointCloud2View";
    swap_ = is_bigendian != (std::endian::native == std::endian::big);
    for (int axis = 0; axis < 3; ++axis) {
      const std::string_view name = std::array<std::string_view, 3>{"x", "y", "z"}[static_cast<std::size_t>(axis)];
      const PointField* found = nullptr;
      for (const PointField& f : fields) {
        if (f.name == name) found = &f;
      }
      if (!found) detail::throw_invalid(w, "fields", std::string(name), "has no field of this name (x, y and z are needed)");
      const std::size_t size = point_field_size(found->datatype);
      if (size == 0) detail::throw_invalid(w, "fields", static_cast<int>(found->datatype), "has an unknown datatype (PointField's are 1 to 8)");
      if (found->count != 1) detail::throw_invalid(w, "fields", found->count, "x, y and z must each have count 1");
      if (std::size_t(found->offset) + size > point_step) {
        std::string why = "is too short for field ";  // appended: GCC 12 warns falsely on "literal" + string
        why += name;
        why += " at its offset";
        detail::throw_invalid(w, "point_step", point_step, why);
      }
      offset_[axis] = found->offset;
      type_[axis] = found->datatype;
    }
    if (width > 0 && std::uint64_t(row_step) < std::uint64_t(width) * point_step)
      detail::throw_invalid(w, "row_step", row_step, "is shorter than width * point_step");
    const std::uint64_t needed = height == 0 || width == 0 ? 0 : std::uint64_t(height - 1) * row_step + std::uint64_t(width) * point_step;
    if (needed > data_bytes) {
      std::string why = "is shorter than the rows promise (";
      why += std::to_string(needed);
      why += " bytes)";
      detail::throw_invalid(w, "data_bytes", data_bytes, why);
    }
    if (needed > 0 && data == nullptr) detail::throw_invalid(w, "data", "null", "must point at the buffer");
  }

  /// A view of any message with PointCloud2's members (data, width, height, point_step, row_step,
  /// is_bigendian, fields with name, offset, datatype and count): ROS 1 and ROS 2 messages alike.
  template <class Message>
  static PointCloud2View of(const Message& msg) {
    std::vector<PointField> fields;
    for (const auto& f : msg.fields)
      fields.push_back(PointField{std::string(f.name), static_cast<std::uint32_t>(f.offset), static_cast<PointFieldType>(f.datatype),
                                  static_cast<std::uint32_t>(f.count)});
    return PointCloud2View(msg.data.data(), msg.data.size(), msg.width, msg.height, msg.point_step, msg.row_step, msg.is_bigendian != 0,
                           fields);
  }

  std::size_t size() const { return std::size_t(width_) * height_; }
  /// Point i (row-major: row i / width, column i % width), axis 0..2, as a double.
  double coord(std::size_t i, int axis) const {
    const std::byte* p = data_ + (i / width_) * row_step_ + (i % width_) * point_step_ + offset_[axis];
    switch (type_[axis]) {
      case PointFieldType::Int8: return read<std::int8_t>(p);
      case PointFieldType::UInt8: return read<std::uint8_t>(p);
      case PointFieldType::Int16: return read<std::int16_t>(p);
      case PointFieldType::UInt16: return read<std::uint16_t>(p);
      case PointFieldType::Int32: return read<std::int32_t>(p);
      case PointFieldType::UInt32: return read<std::uint32_t>(p);
      case PointFieldType::Float32: return read<float>(p);
      case PointFieldType::Float64: return read<double>(p);
    }
    return 0.0;
  }

 private:
  template <class T>
  double read(const std::byte* p) const {
    std::array<std::byte, sizeof(T)> bytes;
    std::memcpy(bytes.data(), p, sizeof(T));
    if (swap_) {
      for (std::size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(bytes[k], bytes[sizeof(T) - 1 - k]);
    }
    T value;
    std::memcpy(&value, bytes.data(), sizeof(T));
    return static_cast<double>(value);
  }

  const std::byte* data_ = nullptr;
  std::uint32_t width_ = 0, height_ = 0, point_step_ = 0, row_step_ = 0;
  bool swap_ = false;
  std::array<std::uint32_t, 3> offset_{};
  std::array<PointFieldType, 3> type_{};
};

template <>
struct cloud_traits<PointCloud2View> {
  static std::size_t size(const PointCloud2View& c) { return c.size(); }
  static double coord(const PointCloud2View& c, std::size_t i, int axis) { return c.coord(i, axis); }
};

}  // namespace trigrasp
