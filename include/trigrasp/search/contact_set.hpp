// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The search space of the triplet search: the sampled points that have a valid normal, as
// contacts (position and outward normal, metres, cloud frame), each remembering its index in
// the caller's cloud, with a kd-tree over them for snapping and radius queries.
#pragma once

#include "../cloud/kdtree.hpp"
#include "../contact.hpp"
#include "../force_closure.hpp"
#include "../normals.hpp"
#include "../sampling.hpp"

#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace trigrasp {

class ContactSet {
 public:
  ContactSet() = default;

  /// Contacts from positions and outward unit normals (same length); `cloud_index` optional.
  ContactSet(std::vector<Contact> contacts, std::vector<PointIndex> cloud_index = {})
      : contacts_(std::move(contacts)), cloud_index_(std::move(cloud_index)) {
    if (!cloud_index_.empty() && cloud_index_.size() != contacts_.size()) {
      throw std::invalid_argument("trigrasp::ContactSet: " + std::to_string(cloud_index_.size()) +
                                  " cloud indices for " + std::to_string(contacts_.size()) + " contacts");
    }
    for (std::size_t k = 0; k < contacts_.size(); ++k) {
      const auto& c = contacts_[k];
      if (!c.position.allFinite() || !detail::unit_and_finite(c.normal)) {
        throw std::invalid_argument("trigrasp::ContactSet: contact " + std::to_string(k) +
                                    " has a non-finite position or a normal that is not unit");
      }
    }
    positions_ = std::make_unique<std::vector<Eigen::Vector3d>>();
    positions_->reserve(contacts_.size());
    for (const auto& c : contacts_) positions_->push_back(c.position);
    tree_ = std::make_unique<KdTree<std::vector<Eigen::Vector3d>>>(*positions_);
  }

  /// The representatives of `sample` whose normals (estimated at exactly those points, in the
  /// same order) are valid.
  template <class Cloud>
  static ContactSet from_sample(const Cloud& cloud, const VoxelSample& sample, const Normals& normals) {
    if (normals.size() != sample.size()) {
      throw std::invalid_argument("trigrasp::ContactSet::from_sample: " + std::to_string(normals.size()) +
                                  " normals for " + std::to_string(sample.size()) + " sampled points");
    }
    std::vector<Contact> contacts;
    std::vector<PointIndex> index;
    for (std::size_t k = 0; k < sample.size(); ++k) {
      if (!normals.valid(k)) continue;
      contacts.push_back({representative_position(cloud, sample, k), normals.normal[k]});
      index.push_back(sample.indices[k]);
    }
    return ContactSet(std::move(contacts), std::move(index));
  }

  ContactSet(ContactSet&&) noexcept = default;
  ContactSet& operator=(ContactSet&&) noexcept = default;

  std::size_t size() const { return contacts_.size(); }
  const Contact& operator[](std::size_t k) const { return contacts_[k]; }
  const std::vector<Contact>& contacts() const { return contacts_; }
  /// Index in the caller's cloud of contact k (k itself when none was given).
  PointIndex cloud_index(std::size_t k) const {
    return cloud_index_.empty() ? static_cast<PointIndex>(k) : cloud_index_[k];
  }
  /// Nearest contact to a point (metres, cloud frame).
  PointIndex nearest(const Eigen::Vector3d& p) const { return tree_->nearest(p).first; }
  const KdTree<std::vector<Eigen::Vector3d>>& tree() const { return *tree_; }
  Triplet triplet(const std::array<PointIndex, 3>& idx) const {
    return {contacts_[idx[0]], contacts_[idx[1]], contacts_[idx[2]]};
  }

 private:
  std::vector<Contact> contacts_;
  std::vector<PointIndex> cloud_index_;
  // The tree's cloud, on the heap so that moving the set leaves the tree's reference valid.
  std::unique_ptr<std::vector<Eigen::Vector3d>> positions_;
  std::unique_ptr<KdTree<std::vector<Eigen::Vector3d>>> tree_;
};

}  // namespace trigrasp
