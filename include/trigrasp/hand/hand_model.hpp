// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// What a hand is to the search and the hand IK (paper sec. IV): three fingers driven by N
// actuated joints, each fingertip's pad centre and pushing direction in the palm frame with
// their analytic Jacobians, joint limits, the fingertip radius, the hand-size and spacing limits
// of the search, the grasp shapes it can realise, and a coarse collision model (capsules).
//
// Hands are types (no virtual calls): the compiled-in IcubHand<Side> and BarrettHand, a user's
// own type, or the runtime UrdfHand. `HandModel` is the concept that the IK is templated on;
// `require_hand_model<H>()` fails to compile with a message that lists what to provide.
//
// Frames and units: the palm frame is the hand's own (for the iCub, the arm's end-effector
// frame, `r_hand_dh_frame` in the URDF); metres and radians throughout.
#pragma once

#include "../kinematics/capsule.hpp"
#include "../detail/joint_names.hpp"
#include "../detail/zero_or_empty.hpp"
#include "../kinematics/dh.hpp"
#include "../spacing.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <concepts>
#include <string>
#include <string_view>
#include <vector>

namespace trigrasp {

/// One fingertip in the palm frame: the pad centre, the unit direction the pad pushes along
/// (z_i in the paper), and their derivatives with respect to the N actuated joints.
template <int N>
struct FingertipState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d push = Eigen::Vector3d::UnitZ();
  Eigen::Matrix<double, 3, N> d_position = detail::zero_or_empty<3, N>();
  Eigen::Matrix<double, 3, N> d_push = detail::zero_or_empty<3, N>();
};

template <int N>
using HandState = std::array<FingertipState<N>, 3>;

/// True when `p` (palm frame, metres) is one of the pad centres of `tips`: the ends of the distal
/// capsules, which touch the object by design and are left out of collision checks.
template <int N>
bool is_pad_centre(const Eigen::Vector3d& p, const HandState<N>& tips) {
  for (const auto& t : tips) {
    if ((t.position - p).norm() < 1e-6) return true;
  }
  return false;
}

// Capsule (kinematics/capsule.hpp), palm frame: the coarse collision model of palm and phalanges.

template <class H>
concept HandModel = requires(const H& hand, const Eigen::Matrix<double, H::kActuatedJoints, 1>& q) {
  { H::kActuatedJoints } -> std::convertible_to<int>;
  { hand.name() } -> std::convertible_to<std::string>;
  { hand.finger_names() } -> std::convertible_to<std::array<const char*, 3>>;
  { hand.lower_limits() } -> std::convertible_to<Eigen::Matrix<double, H::kActuatedJoints, 1>>;
  { hand.upper_limits() } -> std::convertible_to<Eigen::Matrix<double, H::kActuatedJoints, 1>>;
  { hand.fingertips(q) } -> std::convertible_to<HandState<H::kActuatedJoints>>;
  { hand.fingertip_radius() } -> std::convertible_to<double>;
  { hand.max_triangle_area() } -> std::convertible_to<double>;
  { hand.spacing() } -> std::convertible_to<SpacingLimits>;
  { hand.can_realise(int{}) } -> std::convertible_to<bool>;
  { hand.capsules(q) } -> std::convertible_to<std::vector<Capsule>>;
  { hand.kinematic_joints(q) } -> std::convertible_to<Eigen::VectorXd>;
};

/// The Jacobians of a capsule's two ends in the actuated joints (palm frame, metres per radian).
template <int N>
struct CapsuleJacobian {
  Eigen::Matrix<double, 3, N> a, b;
};

/// Optional, for speed: a hand that also gives capsule_jacobians(q), one per capsule of
/// capsules(q) and in the same order. The hand IK's phalanx clearance then uses them; otherwise
/// it differentiates capsules(q) numerically (two calls per joint).
template <class H>
concept HasCapsuleJacobians = HandModel<H> && requires(const H& hand, const Eigen::Matrix<double, H::kActuatedJoints, 1>& q) {
  { hand.capsule_jacobians(q) } -> std::convertible_to<std::vector<CapsuleJacobian<H::kActuatedJoints>>>;
};

template <class H>
constexpr void require_hand_model() {
  static_assert(HandModel<H>,
                "trigrasp: this type is not a hand model. Provide: static constexpr int kActuatedJoints; "
                "name(); finger_names() -> std::array<const char*, 3>; lower_limits() and upper_limits() -> "
                "Eigen::Matrix<double, kActuatedJoints, 1> (radians); fingertips(q) -> HandState<kActuatedJoints> "
                "(palm frame, with Jacobians); fingertip_radius(); max_triangle_area(); spacing() -> SpacingLimits; "
                "can_realise(shape); capsules(q) -> std::vector<Capsule>; kinematic_joints(q) -> Eigen::VectorXd. "
                "See trigrasp/hand/icub_hand.hpp for a complete example.");
}


/// The shapes (0..3) a hand can realise, in order.
template <class H>
std::vector<int> realisable_shapes(const H& hand) {
  std::vector<int> shapes;
  for (int m = 0; m <= 3; ++m) {
    if (hand.can_realise(m)) shapes.push_back(m);
  }
  return shapes;
}

// ---- a serial finger in standard Denavit-Hartenberg form, with linear joint coupling ----------


/// A finger: base transform (palm to the first joint's frame), up to kMaxLinks DH links whose
/// angles are offset + coupling row . q (q the hand's N actuated joints), and the pad in the last
/// frame (its centre and its pushing axis).
template <int N>
struct DhFinger {
  static constexpr int kMaxLinks = 6;
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  std::array<DhLink, kMaxLinks> links{};
  int link_count = 0;
  Eigen::Matrix<double, kMaxLinks, N> coupling = Eigen::Matrix<double, kMaxLinks, N>::Zero();
  Eigen::Vector3d pad_in_last = Eigen::Vector3d::Zero();
  Eigen::Vector3d push_in_last = Eigen::Vector3d::UnitZ();

  void add_link(const DhLink& l, std::initializer_list<std::pair<int, double>> drive = {}) {
    links[static_cast<std::size_t>(link_count)] = l;
    for (const auto& [joint, ratio] : drive) coupling(link_count, joint) = ratio;
    ++link_count;
  }

  Eigen::Matrix<double, kMaxLinks, 1> angles(const Eigen::Matrix<double, N, 1>& q) const {
    Eigen::Matrix<double, kMaxLinks, 1> theta = coupling * q;
    for (int k = 0; k < link_count; ++k) theta[k] += links[static_cast<std::size_t>(k)].offset;
    return theta;
  }

  /// The frames' origins (for capsules): base, after each link, and the pad centre.
  std::vector<Eigen::Vector3d> joint_origins(const Eigen::Matrix<double, N, 1>& q) const {
    std::vector<Eigen::Vector3d> out;
    walk(q, nullptr, nullptr, &out);
    return out;
  }

  /// The Jacobians of joint_origins(q) in q, in the same order: origin k moves with the joints
  /// before it, d o / d theta_j = z_j x (o - o_j), chained through the coupling. `origins`, when
  /// given, receives joint_origins(q) from the same pass.
  std::vector<Eigen::Matrix<double, 3, N>> joint_origin_jacobians(const Eigen::Matrix<double, N, 1>& q,
                                                                  std::vector<Eigen::Vector3d>* origins = nullptr) const {
    std::array<Eigen::Vector3d, kMaxLinks> axis, origin;
    std::vector<Eigen::Vector3d> local;
    std::vector<Eigen::Vector3d>& points = origins ? *origins : local;
    points.clear();
    walk(q, &axis, &origin, &points);
    std::vector<Eigen::Matrix<double, 3, N>> out;
    out.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      // points[i] lies after links 0 .. i-1 (the pad, the last, after all of them).
      const int moved_by = std::min(static_cast<int>(i), link_count);
      Eigen::Matrix<double, 3, kMaxLinks> dp = Eigen::Matrix<double, 3, kMaxLinks>::Zero();
      for (int k = 0; k < moved_by; ++k)
        dp.col(k) = axis[static_cast<std::size_t>(k)].cross(points[i] - origin[static_cast<std::size_t>(k)]);
      out.emplace_back(dp * coupling);
    }
    return out;
  }

  /// Pad centre and pushing direction with their Jacobians: joint k turns about the z axis of
  /// frame k-1, so dp/dtheta_k = z x (p - o) and dz/dtheta_k = z x push; then chain through the coupling.
  FingertipState<N> state(const Eigen::Matrix<double, N, 1>& q) const {
    std::array<Eigen::Vector3d, kMaxLinks> axis, origin;
    const Eigen::Isometry3d t = walk(q, &axis, &origin, nullptr);
    FingertipState<N> s;
    s.position = t * pad_in_last;
    s.push = (t.linear() * push_in_last).normalized();
    Eigen::Matrix<double, 3, kMaxLinks> dp = Eigen::Matrix<double, 3, kMaxLinks>::Zero(), dz = dp;
    for (int k = 0; k < link_count; ++k) {
      const auto& z = axis[static_cast<std::size_t>(k)];
      dp.col(k) = z.cross(s.position - origin[static_cast<std::size_t>(k)]);
      dz.col(k) = z.cross(s.push);
    }
    s.d_position = dp * coupling;
    s.d_push = dz * coupling;
    return s;
  }

 private:
  /// The forward kinematics the three above share: returns the last link's frame, and fills
  /// what is asked for: each link's joint axis and origin (frame k-1's z and origin), and the
  /// frames' origins followed by the pad centre.
  Eigen::Isometry3d walk(const Eigen::Matrix<double, N, 1>& q, std::array<Eigen::Vector3d, kMaxLinks>* axis,
                         std::array<Eigen::Vector3d, kMaxLinks>* origin, std::vector<Eigen::Vector3d>* points) const {
    const auto theta = angles(q);
    Eigen::Isometry3d t = base;
    if (points) points->push_back(t.translation());
    for (int k = 0; k < link_count; ++k) {
      if (axis) (*axis)[static_cast<std::size_t>(k)] = t.linear().col(2);
      if (origin) (*origin)[static_cast<std::size_t>(k)] = t.translation();
      t = t * dh_transform(links[static_cast<std::size_t>(k)], theta[k]);
      if (points) points->push_back(t.translation());
    }
    if (points) points->push_back(t * pad_in_last);
    return t;
  }
};

/// Capsules along a finger's links (consecutive distinct joint origins).
template <int N>
void append_finger_capsules(const DhFinger<N>& finger, const Eigen::Matrix<double, N, 1>& q, double radius,
                            const char* part, std::vector<Capsule>& out) {
  const auto o = finger.joint_origins(q);
  for (std::size_t k = 1; k < o.size(); ++k) {
    if ((o[k] - o[k - 1]).norm() > 1e-4) out.push_back(Capsule{o[k - 1], o[k], radius, part});
  }
}

/// The names of a hand's actuated joints, in the order of its joint vector: the hand's own
/// (optional member actuated_joint_names()) or "joint_0", "joint_1", ...
template <class H>
std::vector<std::string> actuated_joint_names_of(const H& hand, Eigen::Index joints) {
  if constexpr (requires { hand.actuated_joint_names(); }) return detail::as_strings(hand.actuated_joint_names());
  else return detail::numbered_joint_names(joints);
}

/// The Jacobians of the capsules append_finger_capsules adds, in the same order.
template <int N>
void append_finger_capsule_jacobians(const DhFinger<N>& finger, const Eigen::Matrix<double, N, 1>& q,
                                     std::vector<CapsuleJacobian<N>>& out) {
  std::vector<Eigen::Vector3d> o;
  const auto j = finger.joint_origin_jacobians(q, &o);
  for (std::size_t k = 1; k < o.size(); ++k) {
    if ((o[k] - o[k - 1]).norm() > 1e-4) out.push_back(CapsuleJacobian<N>{j[k - 1], j[k]});
  }
}

}  // namespace trigrasp
