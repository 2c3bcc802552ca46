// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A 3-D kd-tree (nanoflann) over the caller's cloud, read in place through cloud_traits.
// Points with a NaN or infinite coordinate are left out of the tree and counted; all indices
// the tree returns are indices into the caller's cloud. Built once, it is shared read-only by
// the normals, the sampling and the search: queries are const and safe from many threads.
#pragma once

#include "cloud_traits.hpp"

#include <nanoflann.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace trigrasp {

/// Index of a point in the caller's cloud. 32 bits: clouds of up to 4,294,967,295 points.
using PointIndex = std::uint32_t;

template <class Cloud>
class KdTree {
 public:
  /// Builds the tree over every finite point of `cloud`, which must outlive the tree and not
  /// change while it lives. Throws std::invalid_argument when the cloud has more points than
  /// PointIndex can count.
  explicit KdTree(const Cloud& cloud, std::size_t leaf_size = 16)
      : adaptor_(std::make_unique<Adaptor>(Adaptor{&cloud, {}})) {
    require_point_cloud<Cloud>();
    const std::size_t n = cloud_size(cloud);
    if (n > std::numeric_limits<PointIndex>::max()) {
      throw std::invalid_argument("trigrasp::KdTree: cloud has " + std::to_string(n) +
                                  " points, more than a 32-bit PointIndex can count");
    }
    std::vector<PointIndex> finite;
    for (std::size_t i = 0; i < n; ++i) {
      if (cloud_point_finite(cloud, i)) {
        finite.push_back(static_cast<PointIndex>(i));
      }
    }
    non_finite_ = n - finite.size();
    // Only when something was dropped do queries pay for the indirection.
    if (non_finite_ > 0) {
      adaptor_->remap = std::move(finite);
    }
    finite_count_ = n - non_finite_;
    index_ = std::make_unique<Index>(3, *adaptor_, nanoflann::KDTreeSingleIndexAdaptorParams(leaf_size));
  }

  // Movable (the tree refers to heap state that moves with it), not copyable.
  KdTree(KdTree&&) noexcept = default;
  KdTree& operator=(KdTree&&) noexcept = default;
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  const Cloud& cloud() const { return *adaptor_->cloud; }
  /// Points in the tree (the finite ones).
  std::size_t size() const { return finite_count_; }
  /// Points of the cloud left out because a coordinate was NaN or infinite.
  std::size_t non_finite_count() const { return non_finite_; }

  /// Calls `visit(cloud_index, squared_distance)` for every point within `radius` metres of
  /// `query` (boundary included), in an order fixed by the tree (so results are reproducible).
  template <class Visitor>
  void for_each_in_radius(const Eigen::Vector3d& query, double radius, Visitor&& visit) const {
    CallbackResultSet<std::remove_reference_t<Visitor>> set{radius * radius, adaptor_.get(), &visit};
    index_->findNeighbors(set, query.data(), nanoflann::SearchParams(32, 0.0F, false));
  }

  /// Cloud indices of the points within `radius` metres of `query`, sorted by distance.
  std::vector<PointIndex> radius_search(const Eigen::Vector3d& query, double radius) const {
    std::vector<std::pair<double, PointIndex>> found;
    for_each_in_radius(query, radius, [&](PointIndex i, double d2) { found.emplace_back(d2, i); });
    std::sort(found.begin(), found.end());
    std::vector<PointIndex> out;
    out.reserve(found.size());
    for (const auto& f : found) out.push_back(f.second);
    return out;
  }

  /// Cloud indices of the (up to) k points nearest to `query`, nearest first.
  std::vector<PointIndex> knn(const Eigen::Vector3d& query, std::size_t k) const {
    k = std::min(k, finite_count_);
    if (k == 0) return {};
    std::vector<std::size_t> local(k);
    std::vector<double> d2(k);
    k = knn_into(query, k, local.data(), d2.data());
    std::vector<PointIndex> out;
    out.reserve(k);
    for (std::size_t i = 0; i < k; ++i) out.push_back(static_cast<PointIndex>(local[i]));
    return out;
  }

  /// The same without allocating, for hot loops: writes the cloud indices and squared distances
  /// of the (up to) k nearest points, nearest first, into the caller's arrays (room for k each)
  /// and returns how many it wrote.
  std::size_t knn_into(const Eigen::Vector3d& query, std::size_t k, std::size_t* index, double* squared_distance) const {
    k = std::min(k, finite_count_);
    if (k == 0) return 0;
    nanoflann::KNNResultSet<double, std::size_t> set(k);
    set.init(index, squared_distance);
    index_->findNeighbors(set, query.data(), nanoflann::SearchParams());
    const std::size_t found = set.size();
    for (std::size_t i = 0; i < found; ++i) index[i] = adaptor_->to_cloud(index[i]);
    return found;
  }

  /// Cloud index of the point nearest to `query` and its squared distance; an empty tree
  /// returns {max PointIndex, +inf}.
  std::pair<PointIndex, double> nearest(const Eigen::Vector3d& query) const {
    if (finite_count_ == 0) return {std::numeric_limits<PointIndex>::max(), std::numeric_limits<double>::infinity()};
    std::size_t local = 0;
    double d2 = 0.0;
    nanoflann::KNNResultSet<double, std::size_t> set(1);
    set.init(&local, &d2);
    index_->findNeighbors(set, query.data(), nanoflann::SearchParams());
    return {adaptor_->to_cloud(local), d2};
  }

 private:
  struct Adaptor {
    const Cloud* cloud;
    std::vector<PointIndex> remap;  // tree-local -> cloud index; empty means identity

    PointIndex to_cloud(std::size_t local) const {
      return remap.empty() ? static_cast<PointIndex>(local) : remap[local];
    }
    std::size_t kdtree_get_point_count() const {
      return remap.empty() ? cloud_size(*cloud) : remap.size();
    }
    double kdtree_get_pt(std::size_t local, std::size_t axis) const {
      return cloud_traits<Cloud>::coord(*cloud, to_cloud(local), static_cast<int>(axis));
    }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;
    }
  };

  // A nanoflann result set that hands each neighbour to a callback instead of storing it.
  template <class Visitor>
  struct CallbackResultSet {
    double radius_sq;
    const Adaptor* adaptor;
    Visitor* visit;

    void init() {}
    void clear() {}
    std::size_t size() const { return 0; }
    bool full() const { return true; }
    double worstDist() const { return radius_sq; }
    bool addPoint(double d2, std::size_t local) {
      if (d2 <= radius_sq) (*visit)(adaptor->to_cloud(local), d2);
      return true;
    }
  };

  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>, Adaptor, 3,
                                                    std::size_t>;

  std::unique_ptr<Adaptor> adaptor_;
  std::size_t non_finite_ = 0;
  std::size_t finite_count_ = 0;
  std::unique_ptr<Index> index_;
};

}  // namespace trigrasp
