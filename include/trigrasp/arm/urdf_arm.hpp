// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// An arm read from a URDF (urdfdom; link trigrasp::urdf): the chain from `base_link` (the frame
// the cloud is planned in, e.g. the iCub's root_link) down to `tip_link` (the palm frame of the
// hand, e.g. r_hand_dh_frame). Every revolute or prismatic joint on the chain is an arm joint,
// root to tip, with the URDF's limits (continuous: [-pi, pi]); a joint may be held at a value.
// Satisfies ArmModel with kJoints = Eigen::Dynamic.
#pragma once

#include "../hand/urdf_hand.hpp"
#include "arm_model.hpp"

namespace trigrasp {

class UrdfArm {
 public:
  static constexpr int kJoints = Eigen::Dynamic;
  using Joints = Eigen::VectorXd;

  static UrdfArm from_file(const std::string& path, const std::string& base_link, const std::string& tip_link,
                           const std::vector<std::pair<std::string, double>>& held = {}) {
    return from_string(detail::read_text_file(path, "trigrasp::UrdfArm"), base_link, tip_link, held, path);
  }
  static UrdfArm from_string(const std::string& xml, const std::string& base_link, const std::string& tip_link,
                             const std::vector<std::pair<std::string, double>>& held = {}, const std::string& where = "<string>") {
    auto fail = [&](const std::string& what) { throw std::invalid_argument("trigrasp::UrdfArm: " + where + ": " + what); };
    const urdf::ModelInterfaceSharedPtr model = detail::parse_urdf(xml, "trigrasp::UrdfArm", where);
    if (!model->getLink(base_link)) fail("no link named '" + base_link + "' (base_link)");
    urdf::LinkConstSharedPtr link = model->getLink(tip_link);
    if (!link) fail("no link named '" + tip_link + "' (tip_link)");
    std::vector<urdf::JointConstSharedPtr> chain;
    while (link->name != base_link) {
      if (chain.size() > model->links_.size()) fail("the links above '" + tip_link + "' form a cycle");
      if (!link->parent_joint) fail("tip link '" + tip_link + "' is not below base link '" + base_link + "'");
      chain.push_back(link->parent_joint);
      link = model->getLink(link->parent_joint->parent_link_name);
      if (!link) fail("broken chain above '" + tip_link + "'");
    }
    std::reverse(chain.begin(), chain.end());
    UrdfArm arm;
    arm.name_ = "urdf-arm:" + base_link + "->" + tip_link;
    std::vector<double> lo, hi;
    for (const auto& j : chain) {
      Joint joint;
      joint.origin = detail::urdf_origin(j);
      if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS || j->type == urdf::Joint::PRISMATIC) {
        joint.prismatic = j->type == urdf::Joint::PRISMATIC;
        joint.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
        const auto h = std::find_if(held.begin(), held.end(), [&](const auto& p) { return p.first == j->name; });
        if (h != held.end()) {
          joint.held = h->second;
        } else {
          joint.index = static_cast<int>(arm.names_.size());
          arm.names_.push_back(j->name);
          const bool bounded = j->type != urdf::Joint::CONTINUOUS && j->limits;
          lo.push_back(bounded ? j->limits->lower : -std::numbers::pi);
          hi.push_back(bounded ? j->limits->upper : std::numbers::pi);
        }
      } else if (j->type != urdf::Joint::FIXED) {
        fail("joint '" + j->name + "' is floating or planar");
      }
      arm.joints_.push_back(joint);
    }
    for (const auto& [name, value] : held) {
      if (!model->getJoint(name)) fail("held joint '" + name + "' does not exist");
    }
    if (arm.names_.empty()) fail("the chain has no movable joint");
    arm.lower_ = Eigen::Map<const Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
    arm.upper_ = Eigen::Map<const Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
    return arm;
  }

  std::string name() const { return name_; }
  const std::vector<std::string>& joint_names() const { return names_; }
  Joints lower_limits() const { return lower_; }
  Joints upper_limits() const { return upper_; }
  Joints rest() const { return 0.5 * (lower_ + upper_); }
  std::pair<Eigen::MatrixXd, Eigen::VectorXd> linear_constraints() const { return {Eigen::MatrixXd(0, lower_.size()), Eigen::VectorXd(0)}; }

  Eigen::Isometry3d end_effector(const Joints& q) const {
    check(q);
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (const auto& j : joints_) t = t * j.origin * motion(j, q);
    return t;
  }
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Joints& q) const {
    check(q);
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> axes(names_.size());
    std::vector<bool> prismatic(names_.size());
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (const auto& j : joints_) {
      t = t * j.origin;
      if (j.index >= 0) {
        axes[static_cast<std::size_t>(j.index)] = {t.linear() * j.axis, t.translation()};
        prismatic[static_cast<std::size_t>(j.index)] = j.prismatic;
      }
      t = t * motion(j, q);
    }
    Eigen::Matrix<double, 6, Eigen::Dynamic> jac = Eigen::MatrixXd::Zero(6, q.size());
    for (std::size_t k = 0; k < axes.size(); ++k) {
      const auto& [a, o] = axes[k];
      if (prismatic[k]) {
        jac.block<3, 1>(0, static_cast<Eigen::Index>(k)) = a;
      } else {
        jac.block<3, 1>(0, static_cast<Eigen::Index>(k)) = a.cross(t.translation() - o);
        jac.block<3, 1>(3, static_cast<Eigen::Index>(k)) = a;
      }
    }
    return jac;
  }

 private:
  struct Joint {
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    int index = -1;        // arm joint; -1: fixed or held
    double held = 0.0;
    bool prismatic = false;
  };
  Eigen::Isometry3d motion(const Joint& j, const Joints& q) const {
    const bool movable = j.index >= 0 || j.held != 0.0;
    if (!movable) return Eigen::Isometry3d::Identity();
    const double v = j.index >= 0 ? q[j.index] : j.held;
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    if (j.prismatic) m.translation() = v * j.axis;
    else m.linear() = Eigen::AngleAxisd(v, j.axis).toRotationMatrix();
    return m;
  }
  void check(const Joints& q) const {
    if (q.size() != lower_.size()) detail::throw_invalid("UrdfArm", "q.size()", q.size(), "must equal the number of arm joints");
  }

  std::string name_;
  std::vector<Joint> joints_;
  std::vector<std::string> names_;
  Joints lower_, upper_;
};

}  // namespace trigrasp
