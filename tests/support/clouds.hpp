// Test support: the same points in every cloud representation trigrasp reads, and small
// geometric helpers. Coordinates are rounded to float first, so that float and double
// representations hold identical values and every algorithm must give identical answers.
#pragma once

#include <trigrasp/cloud/cloud_traits.hpp>

#include <Eigen/Core>

#include <array>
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

/// What the algorithms are given for a representation: itself, or the view of a raw buffer.
template <class C>
const C& as_cloud(const C& c) {
  return c;
}
inline StridedCloudView<float> as_cloud(const InterleavedBuffer& b) { return b.view(); }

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
      trigrasp::test::RowMajorN3f, trigrasp::test::InterleavedBuffer
