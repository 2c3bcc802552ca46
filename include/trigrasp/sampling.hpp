// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Voxel-grid sampling (paper sec. III-A). The bounding box of the finite points is cut into
// cubes of side `leaf` (metres), aligned with the box's minimum corner; every occupied cube
// yields one representative. What represents a cube is a policy:
//   - NearestToCentroid (default, as the authors' implementation did): the original point
//     nearest the centroid of the cube's points; it keeps its own normal.
//   - VoxelCentre (the paper's wording): the cube's centre; its normal is taken from the
//     original point nearest that centre, whose index is returned.
// Either way the result holds indices into the caller's cloud and copies no point data
// (VoxelCentre adds the centres, three doubles per voxel).
// Representatives are ordered by voxel (x fastest, then y, then z), so the output is
// deterministic. Points with a NaN or infinite coordinate are skipped and counted.
#pragma once

#include "cloud/cloud_traits.hpp"
#include "cloud/kdtree.hpp"
#include "detail/check.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace trigrasp {

/// Integer voxel coordinates of a representative, in the grid whose origin is `grid_origin`.
using VoxelKey = Eigen::Matrix<std::int64_t, 3, 1>;

/// Represent a voxel by the original point nearest the centroid of its points.
struct NearestToCentroid {
  static constexpr bool uses_centre_position = false;
  static Eigen::Vector3d target(const Eigen::Vector3d& centroid, const Eigen::Vector3d& /*centre*/) {
    return centroid;
  }
};

/// Represent a voxel by its geometric centre (the paper's wording); the index returned is the
/// original point nearest the centre, whose normal the centre borrows.
struct VoxelCentre {
  static constexpr bool uses_centre_position = true;
  static Eigen::Vector3d target(const Eigen::Vector3d& /*centroid*/, const Eigen::Vector3d& centre) {
    return centre;
  }
};

struct VoxelSample {
  /// Cloud index of each voxel's representative point (or of the point nearest its centre).
  std::vector<PointIndex> indices;
  /// VoxelCentre only: each voxel's centre, metres, cloud frame; empty for other policies.
  std::vector<Eigen::Vector3d> centres;
  /// Number of cloud points in each voxel.
  std::vector<std::uint32_t> points_in_voxel;
  /// Each representative's voxel coordinates.
  std::vector<VoxelKey> voxels;
  Eigen::Vector3d grid_origin = Eigen::Vector3d::Zero();  ///< minimum corner of the grid, metres
  double leaf = 0.0;                                      ///< voxel side, metres
  std::size_t input_points = 0;
  std::size_t non_finite_count = 0;  ///< input points skipped for a NaN or infinite coordinate

  std::size_t size() const { return indices.size(); }
};

/// Position of representative k: the voxel centre for VoxelCentre, the cloud point otherwise.
template <class Cloud>
Eigen::Vector3d representative_position(const Cloud& cloud, const VoxelSample& sample, std::size_t k) {
  return sample.centres.empty() ? cloud_point(cloud, sample.indices[k]) : sample.centres[k];
}

/// Voxel-grid sampling with leaf `leaf` metres. Throws std::invalid_argument when leaf is not
/// finite and positive, when the cloud has no finite point, or when the grid would need more
/// than 2^21 voxels along an axis (the leaf is absurdly small for the cloud's extent, or the
/// cloud is in the wrong units).
template <class Representative = NearestToCentroid, class Cloud>
VoxelSample voxel_sample(const Cloud& cloud, double leaf) {
  require_point_cloud<Cloud>();
  detail::require_positive("voxel_sample", "leaf", leaf);
  const std::size_t n = cloud_size(cloud);
  if (n > std::numeric_limits<PointIndex>::max()) {
    detail::throw_invalid("voxel_sample", "cloud size", n, "more points than a 32-bit PointIndex counts");
  }

  VoxelSample out;
  out.leaf = leaf;
  out.input_points = n;

  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = cloud_point(cloud, i);
    if (!p.allFinite()) {
      ++out.non_finite_count;
      continue;
    }
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (out.non_finite_count == n) {
    detail::throw_invalid("voxel_sample", "finite points in the cloud", 0, "the cloud is empty or all NaN/Inf");
  }
  out.grid_origin = lo;

  constexpr std::int64_t kMaxCellsPerAxis = std::int64_t{1} << 21;  // three axes pack into 63 bits
  const Eigen::Vector3d cells = ((hi - lo) / leaf).array().floor() + 1.0;
  if ((cells.array() > static_cast<double>(kMaxCellsPerAxis)).any()) {
    detail::throw_invalid("voxel_sample", "leaf", leaf,
                          "the grid would need more than 2^21 voxels along an axis for an extent of " +
                              std::to_string((hi - lo).maxCoeff()) + " m; check the cloud's units");
  }

  auto voxel_of = [&](const Eigen::Vector3d& p) {
    VoxelKey v;
    for (int a = 0; a < 3; ++a) {
      // Clamp: a point exactly on the far face belongs to the last cell.
      v[a] = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor((p[a] - lo[a]) / leaf)),
                                    static_cast<std::int64_t>(cells[a]) - 1);
    }
    return v;
  };
  auto pack = [](const VoxelKey& v) {
    return static_cast<std::uint64_t>(v.x()) | (static_cast<std::uint64_t>(v.y()) << 21) |
           (static_cast<std::uint64_t>(v.z()) << 42);
  };

  std::vector<std::pair<std::uint64_t, PointIndex>> keyed;
  keyed.reserve(n - out.non_finite_count);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d p = cloud_point(cloud, i);
    if (p.allFinite()) keyed.emplace_back(pack(voxel_of(p)), static_cast<PointIndex>(i));
  }
  // Sorting (key, index) pairs makes the grouping, and so the output, independent of input quirks.
  std::sort(keyed.begin(), keyed.end());

  for (std::size_t begin = 0; begin < keyed.size();) {
    std::size_t end = begin;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const Eigen::Vector3d first = cloud_point(cloud, keyed[begin].second);
    while (end < keyed.size() && keyed[end].first == keyed[begin].first) {
      sum += cloud_point(cloud, keyed[end].second) - first;  // relative sums keep precision
      ++end;
    }
    const auto count = static_cast<double>(end - begin);
    const Eigen::Vector3d centroid = first + sum / count;
    const VoxelKey v = voxel_of(first);
    const Eigen::Vector3d centre = lo + (v.cast<double>().array() + 0.5).matrix() * leaf;
    const Eigen::Vector3d target = Representative::target(centroid, centre);

    PointIndex best = keyed[begin].second;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = begin; k < end; ++k) {
      const double d2 = (cloud_point(cloud, keyed[k].second) - target).squaredNorm();
      if (d2 < best_d2) {  // ties go to the lowest index, since the run is sorted by index
        best_d2 = d2;
        best = keyed[k].second;
      }
    }
    out.indices.push_back(best);
    out.points_in_voxel.push_back(static_cast<std::uint32_t>(end - begin));
    out.voxels.push_back(v);
    if constexpr (Representative::uses_centre_position) out.centres.push_back(centre);
    begin = end;
  }
  return out;
}

}  // namespace trigrasp
