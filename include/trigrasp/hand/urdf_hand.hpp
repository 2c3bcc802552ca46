// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A hand read from a URDF (urdfdom; link trigrasp::urdf): the user names the palm link and the
// three fingertip links (or frames), and where on each tip link the pad centre sits and which way
// it pushes. Joint coupling comes from the URDF's <mimic> where present; the user may add or
// override couplings (joint = offset + ratio * driver), hold a joint at a value, and override
// limits (some published URDFs carry placeholder limits). Every other movable joint on the three
// chains is an actuated joint, in order of appearance (finger 0, 1, 2, root to tip).
// The result satisfies HandModel with kActuatedJoints = Eigen::Dynamic; its forward kinematics
// walks the chains (revolute, continuous and prismatic joints) with analytic Jacobians.
// Errors (unreadable or empty URDF, a link or joint that does not exist, a tip not below the palm,
// a coupling to a joint that is itself coupled) throw std::invalid_argument naming what is wrong.
#pragma once

#include "../icub_constants.hpp"
#include "hand_model.hpp"

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace trigrasp {

namespace detail {
/// A URDF joint's origin (parent link frame to joint frame) as an isometry.
inline Eigen::Isometry3d urdf_origin(const urdf::JointConstSharedPtr& j) {
  const auto& o = j->parent_to_joint_origin_transform;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(o.position.x, o.position.y, o.position.z);
  return t;
}
/// True for well-formed UTF-8 without NUL or other control bytes (tab, CR and LF aside).
inline bool plain_utf8(const std::string& s) {
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      if (c < 0x20 && c != '\t' && c != '\n' && c != '\r') return false;
      ++i;
      continue;
    }
    const int extra = (c >> 5) == 0x6 ? 1 : (c >> 4) == 0xE ? 2 : (c >> 3) == 0x1E ? 3 : -1;
    if (extra < 0 || i + static_cast<std::size_t>(extra) >= s.size() + (extra == 0 ? 1 : 0)) return false;
    for (int k = 1; k <= extra; ++k) {
      if ((static_cast<unsigned char>(s[i + static_cast<std::size_t>(k)]) >> 6) != 0x2) return false;
    }
    i += static_cast<std::size_t>(extra) + 1;
  }
  return true;
}
/// Parses URDF text, throwing std::invalid_argument (naming `who` and `where`) on empty or invalid text.
/// The text must be plain UTF-8: urdfdom's XML parser (TinyXML 2.6) reads past the end of a
/// truncated multi-byte sequence, so such input is refused before it gets there.
inline urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const std::string& who, const std::string& where) {
  if (xml.find_first_not_of(" \t\r\n") == std::string::npos) throw std::invalid_argument(who + ": " + where + ": the URDF is empty");
  if (!plain_utf8(xml)) throw std::invalid_argument(who + ": " + where + ": not a valid URDF (not plain UTF-8 text)");
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) throw std::invalid_argument(who + ": " + where + ": not a valid URDF (urdfdom could not parse it)");
  return model;
}
inline std::string read_text_file(const std::string& path, const std::string& who) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(who + ": cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace detail

namespace detail {
/// `name` matches `pattern`, in which each '*' stands for any run of characters (none included).
inline bool matches_pattern(std::string_view pattern, std::string_view name) {
  const std::size_t star = pattern.find('*');
  if (star == std::string_view::npos) return pattern == name;
  if (name.substr(0, star) != pattern.substr(0, star)) return false;
  const std::string_view rest = pattern.substr(star + 1);
  for (std::size_t k = star; k <= name.size(); ++k)
    if (matches_pattern(rest, name.substr(k))) return true;
  return false;
}
}  // namespace detail

struct UrdfHandOptions {
  std::string name = "urdf-hand";
  std::string palm_link;                  ///< the palm frame of the IK
  std::array<std::string, 3> tip_links;   ///< one per finger, below palm_link
  std::array<Eigen::Vector3d, 3> pad_in_tip{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 3> push_in_tip{Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ()};
  std::array<const char*, 3> finger_names{"finger0", "finger1", "finger2"};

  struct Coupling {
    std::string joint;   ///< the coupled joint
    std::string driver;  ///< an actuated joint; empty: the joint is held at `offset`
    double ratio = 1.0;
    double offset = 0.0;  ///< radians (or metres, prismatic)
  };
  std::vector<Coupling> couplings;  ///< override or complete the URDF's <mimic>
  struct Limit {
    std::string joint;  ///< a joint's name, or a pattern in which '*' stands for any characters ("finger_*_joint_1")
    double lower = 0.0, upper = 0.0;
  };
  std::vector<Limit> limits;  ///< override the URDF's limits of actuated joints (the last that matches wins); each must match a joint

  double fingertip_radius = 0.0065;
  double max_triangle_area = kIcubMaxTriangleArea;
  SpacingLimits spacing{};
  std::array<bool, 4> shapes{false, true, true, false};  ///< realisable shapes 0..3
  double phalanx_radius = 0.008;                          ///< capsules along the chains
  double palm_radius = 0.02;                              ///< the palm capsule
};

class UrdfHand {
 public:
  static constexpr int kActuatedJoints = Eigen::Dynamic;
  using Joints = Eigen::VectorXd;

  static UrdfHand from_file(const std::string& path, const UrdfHandOptions& options) {
    return from_string(detail::read_text_file(path, "trigrasp::UrdfHand"), options, path);
  }

  static UrdfHand from_string(const std::string& xml, const UrdfHandOptions& options, const std::string& where = "<string>") {
    auto fail = [&](const std::string& what) -> void { throw std::invalid_argument("trigrasp::UrdfHand: " + where + ": " + what); };
    const urdf::ModelInterfaceSharedPtr model = detail::parse_urdf(xml, "trigrasp::UrdfHand", where);
    if (!model->getLink(options.palm_link)) fail("no link named '" + options.palm_link + "' (palm_link)");
    detail::require_positive("UrdfHand", "fingertip_radius", options.fingertip_radius);
    detail::require_positive("UrdfHand", "max_triangle_area", options.max_triangle_area);
    options.spacing.validate();

    UrdfHand hand;
    hand.options_ = options;
    // The palm need not be the chains' root: it may hang rigidly (fixed joints) below it, as the
    // iCub's r_hand_dh_frame does beside the fingers. Its rigid ancestors, with the palm's pose in each.
    std::map<std::string, Eigen::Isometry3d> palm_in_ancestor;
    {
      urdf::LinkConstSharedPtr link = model->getLink(options.palm_link);
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      palm_in_ancestor[link->name] = pose;
      while (link->parent_joint && link->parent_joint->type == urdf::Joint::FIXED && palm_in_ancestor.size() <= model->links_.size()) {
        pose = detail::urdf_origin(link->parent_joint) * pose;
        link = model->getLink(link->parent_joint->parent_link_name);
        if (!link) break;
        palm_in_ancestor[link->name] = pose;
      }
    }
    // Chains, root to tip.
    std::vector<urdf::JointConstSharedPtr> movable;
    for (std::size_t f = 0; f < 3; ++f) {
      urdf::LinkConstSharedPtr link = model->getLink(options.tip_links[f]);
      if (!link) fail("no link named '" + options.tip_links[f] + "' (tip link of finger " + std::to_string(f) + ")");
      if (!options.pad_in_tip[f].allFinite() || !options.push_in_tip[f].allFinite() || options.push_in_tip[f].norm() < 1e-9)
        fail("pad_in_tip and push_in_tip must be finite, push_in_tip non-zero");
      std::vector<urdf::JointConstSharedPtr> chain;
      while (!palm_in_ancestor.count(link->name)) {
        if (chain.size() > model->links_.size()) fail("the links above '" + options.tip_links[f] + "' form a cycle");
        if (!link->parent_joint)
          fail("tip link '" + options.tip_links[f] + "' is not below palm link '" + options.palm_link +
               "' (nor below a link the palm is rigidly attached to)");
        chain.push_back(link->parent_joint);
        link = model->getLink(link->parent_joint->parent_link_name);
        if (!link) fail("broken chain above '" + options.tip_links[f] + "'");
      }
      std::reverse(chain.begin(), chain.end());
      Joint root;  // from the palm to the chain's root
      root.name = "(palm)";
      root.origin = palm_in_ancestor[link->name].inverse();
      hand.fingers_[f].joints.push_back(root);
      for (const auto& j : chain) {
        Joint joint;
        joint.name = j->name;
        joint.origin = detail::urdf_origin(j);
        joint.kind = j->type == urdf::Joint::PRISMATIC ? Kind::Prismatic
                     : (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) ? Kind::Revolute
                                                                                              : Kind::Fixed;
        if (j->type == urdf::Joint::FLOATING || j->type == urdf::Joint::PLANAR) fail("joint '" + j->name + "' is floating or planar");
        if (joint.kind != Kind::Fixed) {
          joint.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
          if (joint.axis.norm() < 1e-9) fail("joint '" + j->name + "' has a zero axis");
          joint.axis.normalize();
          movable.push_back(j);
        }
        hand.fingers_[f].joints.push_back(joint);
      }
      hand.fingers_[f].pad = options.pad_in_tip[f];
      hand.fingers_[f].push = options.push_in_tip[f].normalized();
    }
    // Couplings: the user's, else <mimic>, else actuated.
    std::map<std::string, UrdfHandOptions::Coupling> coupled;
    for (const auto& j : movable) {
      if (j->mimic) {
        if (!model->getJoint(j->mimic->joint_name)) fail("joint '" + j->name + "' mimics '" + j->mimic->joint_name + "', which does not exist");
        if (!std::isfinite(j->mimic->multiplier) || !std::isfinite(j->mimic->offset)) fail("joint '" + j->name + "' has a non-finite <mimic>");
        coupled[j->name] = {j->name, j->mimic->joint_name, j->mimic->multiplier, j->mimic->offset};
      }
    }
    for (const auto& c : options.couplings) {
      if (!model->getJoint(c.joint)) fail("coupling names joint '" + c.joint + "', which does not exist");
      if (!c.driver.empty() && !model->getJoint(c.driver)) fail("coupling of '" + c.joint + "' names driver '" + c.driver + "', which does not exist");
      if (!std::isfinite(c.ratio) || !std::isfinite(c.offset)) fail("coupling of '" + c.joint + "' is not finite");
      coupled[c.joint] = c;
    }
    auto actuated_index = [&](const std::string& name) -> int {
      for (std::size_t k = 0; k < hand.actuated_names_.size(); ++k)
        if (hand.actuated_names_[k] == name) return static_cast<int>(k);
      const urdf::JointConstSharedPtr j = model->getJoint(name);
      if (!j) fail("no joint named '" + name + "'");
      hand.actuated_names_.push_back(name);
      double lo = -std::numbers::pi, hi = std::numbers::pi;
      if (j->type != urdf::Joint::CONTINUOUS && j->limits) {
        lo = j->limits->lower;
        hi = j->limits->upper;
      }
      for (const auto& l : options.limits) {
        if (detail::matches_pattern(l.joint, name)) {
          lo = l.lower;
          hi = l.upper;
        }
      }
      if (!(lo <= hi) || !std::isfinite(lo) || !std::isfinite(hi)) fail("joint '" + name + "' has invalid limits");
      hand.lower_.conservativeResize(static_cast<Eigen::Index>(hand.actuated_names_.size()));
      hand.upper_.conservativeResize(hand.lower_.size());
      hand.lower_[hand.lower_.size() - 1] = lo;
      hand.upper_[hand.upper_.size() - 1] = hi;
      return static_cast<int>(hand.actuated_names_.size() - 1);
    };
    for (const auto& l : options.limits) {
      const bool any = std::any_of(model->joints_.begin(), model->joints_.end(), [&](const auto& j) { return detail::matches_pattern(l.joint, j.first); });
      if (!any) fail("limit override names joint '" + l.joint + "', which matches no joint");
    }
    for (auto& finger : hand.fingers_) {
      for (auto& joint : finger.joints) {
        if (joint.kind == Kind::Fixed) continue;
        const auto it = coupled.find(joint.name);
        if (it == coupled.end()) {
          joint.driver = actuated_index(joint.name);
        } else if (it->second.driver.empty()) {
          joint.driver = -1;  // held
          joint.offset = it->second.offset;
        } else {
          if (coupled.count(it->second.driver)) fail("joint '" + joint.name + "' is coupled to '" + it->second.driver + "', which is itself coupled");
          joint.driver = actuated_index(it->second.driver);
          joint.ratio = it->second.ratio;
          joint.offset = it->second.offset;
        }
        hand.kinematic_names_.push_back(joint.name);
      }
    }
    if (hand.actuated_names_.empty()) fail("the three chains have no actuated joint");
    return hand;
  }

  std::string name() const { return options_.name; }
  std::array<const char*, 3> finger_names() const { return options_.finger_names; }
  Joints lower_limits() const { return lower_; }
  Joints upper_limits() const { return upper_; }
  double fingertip_radius() const { return options_.fingertip_radius; }
  double max_triangle_area() const { return options_.max_triangle_area; }
  SpacingLimits spacing() const { return options_.spacing; }
  bool can_realise(int shape) const { return shape >= 0 && shape <= 3 && options_.shapes[static_cast<std::size_t>(shape)]; }
  const std::vector<std::string>& actuated_joint_names() const { return actuated_names_; }
  const std::vector<std::string>& kinematic_joint_names() const { return kinematic_names_; }

  HandState<Eigen::Dynamic> fingertips(const Joints& q) const {
    check_size(q);
    HandState<Eigen::Dynamic> out;
    for (std::size_t f = 0; f < 3; ++f) out[f] = finger_state(fingers_[f], q);
    return out;
  }
  Eigen::VectorXd kinematic_joints(const Joints& q) const {
    check_size(q);
    Eigen::VectorXd k(static_cast<Eigen::Index>(kinematic_names_.size()));
    Eigen::Index i = 0;
    for (const auto& finger : fingers_)
      for (const auto& j : finger.joints)
        if (j.kind != Kind::Fixed) k[i++] = value(j, q);
    return k;
  }
  /// Palm: a capsule from the palm origin to the centroid of the finger bases; phalanges along the chains.
  std::vector<Capsule> capsules(const Joints& q) const {
    check_size(q);
    std::vector<Capsule> out;
    Eigen::Vector3d bases = Eigen::Vector3d::Zero();
    std::array<std::vector<Eigen::Vector3d>, 3> points;
    for (std::size_t f = 0; f < 3; ++f) {
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      for (const auto& j : fingers_[f].joints) {
        t = t * j.origin;
        points[f].push_back(t.translation());
        t = t * motion(j, value(j, q));
      }
      points[f].push_back(t * fingers_[f].pad);
      bases += points[f].front() / 3.0;
    }
    out.push_back(Capsule{Eigen::Vector3d::Zero(), bases, options_.palm_radius, "palm"});
    for (std::size_t f = 0; f < 3; ++f) {
      for (std::size_t k = 1; k < points[f].size(); ++k) {
        if ((points[f][k] - points[f][k - 1]).norm() > 1e-4)
          out.push_back(Capsule{points[f][k - 1], points[f][k], options_.phalanx_radius, options_.finger_names[f]});
      }
    }
    return out;
  }

 private:
  enum class Kind : std::uint8_t { Fixed, Revolute, Prismatic };
  struct Joint {
    std::string name;
    Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();
    Kind kind = Kind::Fixed;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
    int driver = -1;  // actuated index; -1: held at offset
    double ratio = 1.0, offset = 0.0;
  };
  struct Finger {
    std::vector<Joint> joints;
    Eigen::Vector3d pad = Eigen::Vector3d::Zero(), push = Eigen::Vector3d::UnitZ();
  };

  void check_size(const Joints& q) const {
    if (q.size() != lower_.size())
      detail::throw_invalid("UrdfHand", "q.size()", q.size(), "must equal the number of actuated joints");
  }
  static double value(const Joint& j, const Joints& q) { return j.offset + (j.driver >= 0 ? j.ratio * q[j.driver] : 0.0); }
  static Eigen::Isometry3d motion(const Joint& j, double v) {
    Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
    if (j.kind == Kind::Revolute) m.linear() = Eigen::AngleAxisd(v, j.axis).toRotationMatrix();
    else if (j.kind == Kind::Prismatic) m.translation() = v * j.axis;
    return m;
  }
  FingertipState<Eigen::Dynamic> finger_state(const Finger& finger, const Joints& q) const {
    struct Axis { Eigen::Vector3d axis, origin; const Joint* joint; };
    std::vector<Axis> axes;
    axes.reserve(finger.joints.size());
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (const auto& j : finger.joints) {
      t = t * j.origin;
      if (j.kind != Kind::Fixed) axes.push_back({t.linear() * j.axis, t.translation(), &j});
      t = t * motion(j, value(j, q));
    }
    FingertipState<Eigen::Dynamic> s;
    s.position = t * finger.pad;
    s.push = t.linear() * finger.push;
    s.d_position = Eigen::Matrix3Xd::Zero(3, q.size());
    s.d_push = Eigen::Matrix3Xd::Zero(3, q.size());
    for (const auto& a : axes) {
      if (a.joint->driver < 0) continue;
      if (a.joint->kind == Kind::Revolute) {
        s.d_position.col(a.joint->driver) += a.joint->ratio * a.axis.cross(s.position - a.origin);
        s.d_push.col(a.joint->driver) += a.joint->ratio * a.axis.cross(s.push);
      } else {
        s.d_position.col(a.joint->driver) += a.joint->ratio * a.axis;
      }
    }
    return s;
  }

  UrdfHandOptions options_;
  std::array<Finger, 3> fingers_{};
  std::vector<std::string> actuated_names_, kinematic_names_;
  Joints lower_, upper_;
};

}  // namespace trigrasp
