// Test support: the same points in every cloud representation trigrasp reads, and small
// geometric helpers. Coordinates are rounded to float first, so that float and double
// representations hold identical values and every algorithm must give identical answers.
#pragma once

#include <trigrasp/cloud/cloud_traits.hpp>
#include <trigrasp/cloud/point_cloud2.hpp>

#include <Eigen/Core>

#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

namespace trigrasp::test {

/// A PCL-like point: x y z members, padding and extra fields, no PCL needed.
struct PclLikePoint {
  float x, y, z;
  float padding;
  float normal_x, normal_y, normal_z;
  float curvature;
};

/// An interleaved buffer, as in a sensor_msgs/PointCloud2 with fields x y z rgb and point_step 16.
struct InterleavedBuffer {
  std::vector<unsigned char> bytes;
  std::size_t count = 0;
  static constexpr std::size_t kStep = 16;
  StridedCloudView<float> view() const {
    return StridedCloudView<float>::fields(bytes.data(), count, kStep, 0, 4, 8);
  }
};

/// A PointCloud2-shaped buffer unlike the machine's: big-endian, z before x, y a float64, an
/// rgb field between them, two rows (when the count is even) each padded by 8 bytes.
struct BigEndianCloud2 {
  std::vector<unsigned char> bytes;
  std::uint32_t width = 0, height = 0;
  static constexpr std::uint32_t kStep = 24, kPad = 8;
  std::uint32_t row_step() const { return width * kStep + kPad; }
  PointCloud2View view() const {
    const std::vector<PointField> fields{{"z", 0, PointFieldType::Float32, 1}, {"rgb", 4, PointFieldType::Float32, 1},
                                         {"y", 8, PointFieldType::Float64, 1}, {"x", 16, PointFieldType::Float32, 1}};
    return PointCloud2View(bytes.data(), bytes.size(), width, height, kStep, row_step(), true, fields);
  }
};

/// Writes `value` at `out` in big-endian byte order.
template <class T>
void put_big_endian(unsigned char* out, T value) {
  unsigned char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::little) {
    for (std::size_t k = 0; k < sizeof(T); ++k) out[k] = b[sizeof(T) - 1 - k];
  } else {
    std::memcpy(out, b, sizeof(T));
  }
}

inline std::vector<Eigen::Vector3d> rounded_to_float(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(p.cast<float>().cast<double>());
  return out;
}

/// Builds the cloud representation C from double points (already float-rounded).
template <class C>
struct Make;

template <>
struct Make<std::vector<Eigen::Vector3d>> {
  static std::vector<Eigen::Vector3d> from(const std::vector<Eigen::Vector3d>& p) { return p; }
};
template <>
struct Make<std::vector<Eigen::Vector3f>> {
  static std::vector<Eigen::Vector3f> from(const std::vector<Eigen::Vector3d>& p) {
    std::vector<Eigen::Vector3f> out;
    for (const auto& q : p) out.push_back(q.cast<float>());
    return out;
  }
};
template <>
struct Make<std::vector<std::array<float, 3>>> {
  static std::vector<std::array<float, 3>> from(const std::vector<Eigen::Vector3d>& p) {
    std::vector<std::array<float, 3>> out;
    for (const auto& q : p) out.push_back({float(q.x()), float(q.y()), float(q.z())});
    return out;
  }
};
template <>
struct Make<std::vector<PclLikePoint>> {
  static std::vector<PclLikePoint> from(const std::vector<Eigen::Vector3d>& p) {
    std::vector<PclLikePoint> out;
    for (const auto& q : p) out.push_back({float(q.x()), float(q.y()), float(q.z()), 1.0F, 0, 0, 0, 0});
    return out;
  }
};
template <>
struct Make<Eigen::Matrix3Xf> {
  static Eigen::Matrix3Xf from(const std::vector<Eigen::Vector3d>& p) {
    Eigen::Matrix3Xf m(3, static_cast<Eigen::Index>(p.size()));
    for (std::size_t i = 0; i < p.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = p[i].cast<float>();
    return m;
  }
};
template <>
struct Make<Eigen::Matrix3Xd> {
  static Eigen::Matrix3Xd from(const std::vector<Eigen::Vector3d>& p) {
    Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(p.size()));
    for (std::size_t i = 0; i < p.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = p[i];
    return m;
  }
};
using RowMajorN3f = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;
template <>
struct Make<RowMajorN3f> {
  static RowMajorN3f from(const std::vector<Eigen::Vector3d>& p) {
    RowMajorN3f m(static_cast<Eigen::Index>(p.size()), 3);
    for (std::size_t i = 0; i < p.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = p[i].cast<float>().transpose();
    return m;
  }
};
template <>
struct Make<InterleavedBuffer> {
  static InterleavedBuffer from(const std::vector<Eigen::Vector3d>& p) {
    InterleavedBuffer b;
    b.count = p.size();
    b.bytes.assign(p.size() * InterleavedBuffer::kStep, 0xAB);  // rgb bytes: junk the reader must skip
    for (std::size_t i = 0; i < p.size(); ++i) {
      const float xyz[3] = {float(p[i].x()), float(p[i].y()), float(p[i].z())};
      std::memcpy(b.bytes.data() + i * InterleavedBuffer::kStep, xyz, sizeof(xyz));
    }
    return b;
  }
};

template <>
struct Make<BigEndianCloud2> {
  static BigEndianCloud2 from(const std::vector<Eigen::Vector3d>& p) {
    BigEndianCloud2 c;
    c.height = p.size() % 2 == 0 && !p.empty() ? 2 : 1;
    c.width = static_cast<std::uint32_t>(p.size() / c.height);
    c.bytes.assign(std::size_t(c.height) * c.row_step(), 0xCD);  // rgb and padding: junk the reader must skip
    for (std::size_t i = 0; i < p.size(); ++i) {
      unsigned char* point = c.bytes.data() + (i / c.width) * c.row_step() + (i % c.width) * BigEndianCloud2::kStep;
      put_big_endian(point + 0, float(p[i].z()));
      put_big_endian(point + 8, double(float(p[i].y())));
      put_big_endian(point + 16, float(p[i].x()));
    }
    return c;
  }
};

/// What the algorithms are given for a representation: itself, or the view of a raw buffer.
template <class C>
const C& as_cloud(const C& c) {
  return c;
}
inline StridedCloudView<float> as_cloud(const InterleavedBuffer& b) { return b.view(); }
inline PointCloud2View as_cloud(const BigEndianCloud2& c) { return c.view(); }

/// Angle between two unit vectors, radians.
inline double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

inline double degrees(double radians) { return radians * 180.0 / std::numbers::pi; }

}  // namespace trigrasp::test

// The list every TEST_CASE_TEMPLATE over point types iterates.
#define TRIGRASP_TEST_CLOUD_TYPES                                                                    \
  std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3f>, std::vector<std::array<float, 3>>,     \
      std::vector<trigrasp::test::PclLikePoint>, Eigen::Matrix3Xf, Eigen::Matrix3Xd,                 \
      trigrasp::test::RowMajorN3f, trigrasp::test::InterleavedBuffer, trigrasp::test::BigEndianCloud2
