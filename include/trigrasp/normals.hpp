// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Surface normals by principal component analysis over a fingertip-sized neighbourhood
// (paper eq. 1), oriented toward the viewpoint.
//
// For a point p, every cloud point within `radius` of p (p included) forms the neighbourhood.
// The normal is the eigenvector of the smallest eigenvalue of the neighbourhood's 3x3
// covariance, flipped so that it points toward the viewpoint (for a single view, the camera:
// outward from the object). Curvature is the surface variation l0 / (l0 + l1 + l2), in [0, 1/3].
// The plane offset is the neighbourhood mean's height above p along the normal: p moved by it
// along the normal lies on the plane fitted through the mean, which averages a single point's
// depth noise away (on a smooth convex surface it lies a little inside: rho^2 / (4 R) on a sphere
// of radius R sampled evenly, rho the radius).
// A point gets no normal (status != Valid, normal = 0, curvature = 0, never NaN) when its
// coordinates are not finite, it has fewer than `min_neighbours` neighbours, or its
// neighbourhood is degenerate (all coincident, or collinear).
//
// Frames and units: the viewpoint is in the cloud's frame; radius in metres.
// Threads: points are split into fixed chunks, and each point's result depends only on the
// cloud and the options, so the output is bit-identical for any thread count.
#pragma once

#include "cloud/cloud_traits.hpp"
#include "cloud/kdtree.hpp"
#include "detail/check.hpp"
#include "detail/parallel.hpp"
#include "icub_constants.hpp"

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <chrono>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace trigrasp {


/// Where the covariance of a neighbourhood is centred.
enum class CovarianceCentre : std::uint8_t {
  Centroid,    ///< the neighbourhood's mean: classical PCA (PCL's choice; the default)
  QueryPoint,  ///< the point itself, exactly as the paper's eq. 1 writes it
};

struct NormalOptions {
  /// Neighbourhood radius, metres (> 0). Default: the iCub fingertip contact radius.
  double radius = kIcubFingertipRadius;
  /// The normals are flipped to face this point, in the cloud's frame (a single view's camera).
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
  /// Fewest neighbours (the point included) for a valid normal; at least 3.
  std::size_t min_neighbours = 5;
  /// A neighbourhood whose middle eigenvalue is below this fraction of the largest is called
  /// collinear (degenerate); in (0, 1).
  double degenerate_ratio = 1e-6;
  CovarianceCentre centre = CovarianceCentre::Centroid;
  /// Worker threads; 0 means all hardware threads.
  unsigned threads = 0;
  /// Stop by this instant (the planner's deadline): the points not reached by then are
  /// NormalStatus::NotComputed. The default never stops.
  std::chrono::steady_clock::time_point not_after = std::chrono::steady_clock::time_point::max();
};

enum class NormalStatus : std::uint8_t {
  Valid,
  NonFinitePoint,    ///< the point has a NaN or infinite coordinate
  TooFewNeighbours,  ///< fewer than min_neighbours points within radius
  Degenerate,        ///< neighbours all coincident or collinear: no plane to fit
  NotComputed,       ///< the deadline (NormalOptions::not_after) passed before this point
};

inline const char* to_string(NormalStatus s) {
  switch (s) {
    case NormalStatus::Valid: return "valid";
    case NormalStatus::NonFinitePoint: return "non-finite point";
    case NormalStatus::TooFewNeighbours: return "too few neighbours";
    case NormalStatus::Degenerate: return "degenerate neighbourhood";
    case NormalStatus::NotComputed: return "not computed before the deadline";
  }
  return "unknown";
}

/// Normals at a set of points. Entry k describes the k-th point asked for (every cloud point,
/// or the k-th of the given indices).
struct Normals {
  std::vector<Eigen::Vector3d> normal;  ///< unit, facing the viewpoint; zero when not valid
  std::vector<double> curvature;        ///< surface variation in [0, 1/3]; 0 when not valid
  /// metres along the normal from the point to its neighbourhood's fitted plane (through the
  /// neighbourhood's mean; negative: the point stands out of it); 0 when not valid
  std::vector<double> plane_offset;
  std::vector<std::uint32_t> neighbours;  ///< points within radius, the point included
  std::vector<NormalStatus> status;

  std::size_t valid_count = 0;
  std::size_t non_finite_count = 0;
  std::size_t too_few_neighbours_count = 0;
  std::size_t degenerate_count = 0;
  std::size_t not_computed_count = 0;  ///< NormalOptions::not_after passed first
  /// Valid normals that had to be flipped to face the viewpoint.
  std::size_t flipped_count = 0;

  std::size_t size() const { return status.size(); }
  bool valid(std::size_t k) const { return status[k] == NormalStatus::Valid; }
};

namespace detail {

struct NeighbourhoodMoments {
  std::uint32_t count = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();  // of (x - p)
  // Upper triangle of sum (x - p)(x - p)^T: xx xy xz yy yz zz.
  double xx = 0, xy = 0, xz = 0, yy = 0, yz = 0, zz = 0;
};

struct NormalAtPoint {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double curvature = 0.0;
  double plane_offset = 0.0;
  std::uint32_t neighbours = 0;
  NormalStatus status = NormalStatus::NonFinitePoint;
  bool flipped = false;
};

template <class Cloud>
NormalAtPoint normal_at(const KdTree<Cloud>& tree, const Eigen::Vector3d& p, const NormalOptions& o) {
  NormalAtPoint out;
  if (!p.allFinite()) return out;
  NeighbourhoodMoments m;
  const Cloud& cloud = tree.cloud();
  // Moments about p itself: small numbers, so double sums stay accurate far from the origin.
  tree.for_each_in_radius(p, o.radius, [&](PointIndex i, double) {
    const Eigen::Vector3d d = cloud_point(cloud, i) - p;
    ++m.count;
    m.sum += d;
    m.xx += d.x() * d.x();
    m.xy += d.x() * d.y();
    m.xz += d.x() * d.z();
    m.yy += d.y() * d.y();
    m.yz += d.y() * d.z();
    m.zz += d.z() * d.z();
  });
  out.neighbours = m.count;
  if (m.count < o.min_neighbours) {
    out.status = NormalStatus::TooFewNeighbours;
    return out;
  }
  const double inv = 1.0 / static_cast<double>(m.count);
  Eigen::Matrix3d c;
  c << m.xx, m.xy, m.xz, m.xy, m.yy, m.yz, m.xz, m.yz, m.zz;
  c *= inv;
  if (o.centre == CovarianceCentre::Centroid) {
    const Eigen::Vector3d mean = m.sum * inv;
    c -= mean * mean.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(c);
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);  // ascending; clamp round-off
  const double trace = lambda.sum();
  if (!(trace > 0.0) || lambda[1] <= o.degenerate_ratio * lambda[2] || !eig.eigenvectors().allFinite()) {
    out.status = NormalStatus::Degenerate;
    return out;
  }
  Eigen::Vector3d n = eig.eigenvectors().col(0).normalized();
  if (n.dot(o.viewpoint - p) < 0.0) {
    n = -n;
    out.flipped = true;
  }
  out.normal = n;
  out.curvature = lambda[0] / trace;
  out.plane_offset = (m.sum * inv).dot(n);
  out.status = NormalStatus::Valid;
  return out;
}

inline void validate(const NormalOptions& o, std::size_t finite_points) {
  require_positive("estimate_normals", "radius", o.radius);
  if (!o.viewpoint.allFinite()) {
    throw std::invalid_argument("trigrasp::estimate_normals: viewpoint must be finite");
  }
  if (o.min_neighbours < 3) {
    throw_invalid("estimate_normals", "min_neighbours", o.min_neighbours, "a plane needs at least 3 points");
  }
  if (!(o.degenerate_ratio > 0.0 && o.degenerate_ratio < 1.0)) {
    throw_invalid("estimate_normals", "degenerate_ratio", o.degenerate_ratio, "must be in (0, 1)");
  }
  if (finite_points < 3) {
    throw_invalid("estimate_normals", "finite points in the cloud", finite_points,
                  "a normal needs at least 3 points; the cloud is empty or almost all NaN/Inf");
  }
}

template <class Cloud, class PointOfEntry>
Normals estimate_normals_impl(const KdTree<Cloud>& tree, std::size_t count, PointOfEntry point_of_entry,
                              const NormalOptions& o) {
  validate(o, tree.size());
  Normals r;
  r.normal.assign(count, Eigen::Vector3d::Zero());
  r.curvature.assign(count, 0.0);
  r.plane_offset.assign(count, 0.0);
  r.neighbours.assign(count, 0);
  r.status.assign(count, NormalStatus::NonFinitePoint);
  std::vector<std::uint8_t> flipped(count, 0);
  const bool timed = o.not_after != std::chrono::steady_clock::time_point::max();
  parallel_for_chunks(count, resolve_threads(o.threads), [&](std::size_t begin, std::size_t end) {
    for (std::size_t k = begin; k < end; ++k) {
      if (timed && std::chrono::steady_clock::now() >= o.not_after) {
        for (; k < end; ++k) r.status[k] = NormalStatus::NotComputed;
        break;
      }
      const NormalAtPoint n = normal_at(tree, point_of_entry(k), o);
      r.normal[k] = n.normal;
      r.curvature[k] = n.curvature;
      r.plane_offset[k] = n.plane_offset;
      r.neighbours[k] = n.neighbours;
      r.status[k] = n.status;
      flipped[k] = n.flipped ? 1 : 0;
    }
  });
  for (std::size_t k = 0; k < count; ++k) {
    switch (r.status[k]) {
      case NormalStatus::Valid: ++r.valid_count; r.flipped_count += flipped[k]; break;
      case NormalStatus::NonFinitePoint: ++r.non_finite_count; break;
      case NormalStatus::TooFewNeighbours: ++r.too_few_neighbours_count; break;
      case NormalStatus::Degenerate: ++r.degenerate_count; break;
      case NormalStatus::NotComputed: ++r.not_computed_count; break;
    }
  }
  return r;
}

}  // namespace detail

/// Normals at every point of the tree's cloud (entry i is cloud point i).
/// Throws std::invalid_argument on bad options or a cloud with fewer than 3 finite points.
template <class Cloud>
Normals estimate_normals(const KdTree<Cloud>& tree, const NormalOptions& options = {}) {
  const Cloud& cloud = tree.cloud();
  return detail::estimate_normals_impl(
      tree, cloud_size(cloud), [&](std::size_t k) { return cloud_point(cloud, k); }, options);
}

/// Normals at the given cloud points only (entry k is cloud point `at[k]`), each from its
/// neighbourhood in the full cloud: the planner needs them at the sampled points alone.
/// Throws std::invalid_argument on an index outside the cloud.
template <class Cloud>
Normals estimate_normals(const KdTree<Cloud>& tree, std::span<const PointIndex> at,
                         const NormalOptions& options = {}) {
  const Cloud& cloud = tree.cloud();
  const std::size_t n = cloud_size(cloud);
  for (std::size_t k = 0; k < at.size(); ++k) {
    if (at[k] >= n) {
      detail::throw_invalid("estimate_normals", "at[" + std::to_string(k) + "]", at[k],
                            "index beyond the cloud's " + std::to_string(n) + " points");
    }
  }
  return detail::estimate_normals_impl(
      tree, at.size(), [&](std::size_t k) { return cloud_point(cloud, at[k]); }, options);
}

/// Convenience: builds a kd-tree over `cloud` and estimates every point's normal.
template <class Cloud>
Normals estimate_normals(const Cloud& cloud, const NormalOptions& options = {}) {
  require_point_cloud<Cloud>();
  if (cloud_size(cloud) == 0) {
    throw std::invalid_argument("trigrasp::estimate_normals: the cloud is empty");
  }
  const KdTree<Cloud> tree(cloud);
  return estimate_normals(tree, options);
}

/// Whether a fingertip pad resting on the surface at `point` with outward unit `normal` (both in
/// the tree's cloud frame, metres), its centre `pad_radius` out along the normal, keeps at least
/// pad_radius - tolerance from every point of the tree's cloud. On a plane a normal tilted by
/// theta puts the centre pad_radius |cos(theta)| from it: the pad fits while |cos(theta)| >=
/// 1 - tolerance / pad_radius (a normal flipped through a lone sheet still fits: the viewpoint
/// orients normals). It does not fit where the normal is wrong by much, as at a box's corner
/// where the neighbourhood has no one plane, nor, under sensor noise, where the point lies more
/// than `tolerance` below seen points around it: a pad pressed there stops on those first.
template <class Cloud>
bool pad_fits(const KdTree<Cloud>& tree, const Eigen::Vector3d& point, const Eigen::Vector3d& normal, double pad_radius,
              double tolerance) {
  const double room = std::max(0.0, pad_radius - tolerance);
  return tree.nearest(point + pad_radius * normal).second >= room * room;
}

}  // namespace trigrasp
