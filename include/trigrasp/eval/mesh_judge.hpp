// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Judging a planned grasp on the complete object the planner never saw: a closed triangle mesh
// in the root frame. The hand is put where the arm actually takes it (the arm's forward
// kinematics at the returned joints, not the palm pose the hand IK asked for: the arm may
// reach it only within its tolerance), and then:
//   - each fingertip pad must touch the true surface: the distance from the pad centre to the
//     mesh, less the fingertip radius, within `pad_tolerance` (5 mm), the centre outside;
//   - no capsule of the palm or the phalanges may go into the mesh deeper than
//     `max_penetration` (2 mm); the distal capsules end at the pads, which touch by design;
//   - the grasp must be force closure with the mesh's own normals at the actual contacts (the
//     mesh points nearest the pad centres): the direction from that point to the pad centre,
//     which is the face's normal on a face and, on an edge or a vertex of the mesh, the normal
//     the round pad actually pushes along (the nearest triangle's would be one face's of two);
//   - hand and arm joints within their limits, the arm reaching the palm pose within the
//     planner's tolerances, and its Jacobian not singular (sqrt(det(J J^T)) above
//     `min_manipulability`).
//
// MeshDistance answers nearest-point and inside queries exactly, by brute force over the
// triangles with bounding-box pruning: a judge should be simple enough to trust.
// Units: metres and radians; frames: root.
#pragma once

#include "../force_closure.hpp"
#include "../planner/planner.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace trigrasp::eval {

/// Nearest points, normals and inside tests on a closed triangle mesh (root frame).
class MeshDistance {
 public:
  struct Nearest {
    Eigen::Vector3d point = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< outward unit normal of the nearest triangle
    double distance = std::numeric_limits<double>::infinity();
    std::size_t triangle = 0;
  };

  /// `vertices` in the mesh frame, placed by `mesh_to_root`. Degenerate triangles are skipped.
  MeshDistance(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>& triangles,
               const Eigen::Isometry3d& mesh_to_root = Eigen::Isometry3d::Identity()) {
    const int n = static_cast<int>(vertices.size());
    double volume = 0.0;
    for (const auto& t : triangles) {
      for (int k = 0; k < 3; ++k) {
        if (t[k] < 0 || t[k] >= n) throw std::invalid_argument("trigrasp::eval::MeshDistance: vertex index out of range");
      }
      Tri tri{mesh_to_root * vertices[t[0]], mesh_to_root * vertices[t[1]], mesh_to_root * vertices[t[2]], {}, {}};
      const Eigen::Vector3d cross = (tri.b - tri.a).cross(tri.c - tri.a);
      volume += tri.a.dot(tri.b.cross(tri.c));
      if (cross.norm() < 1e-18) continue;
      tri.normal = cross.normalized();
      tri.box.extend(tri.a);
      tri.box.extend(tri.b);
      tri.box.extend(tri.c);
      box_.extend(tri.box);
      tris_.push_back(tri);
    }
    if (tris_.empty()) throw std::invalid_argument("trigrasp::eval::MeshDistance: the mesh has no triangle");
    if (volume < 0.0) {
      for (auto& t : tris_) t.normal = -t.normal;
    }
  }

  Nearest nearest(const Eigen::Vector3d& p) const {
    Nearest best;
    double best2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < tris_.size(); ++k) {
      const Tri& t = tris_[k];
      if (t.box.squaredExteriorDistance(p) >= best2) continue;
      const Eigen::Vector3d q = closest_on_triangle(p, t.a, t.b, t.c);
      const double d2 = (q - p).squaredNorm();
      if (d2 < best2) {
        best2 = d2;
        best.point = q;
        best.normal = t.normal;
        best.triangle = k;
      }
    }
    best.distance = std::sqrt(best2);
    return best;
  }

  /// The outward normal at the contact of a sphere centred at `p` (outside) with the mesh: the
  /// direction from the nearest point to p, the gradient of the distance. On a face it is the
  /// face's normal; on an edge or a vertex, where the nearest triangle's normal is one of several,
  /// it is the one the sphere actually pushes along. `near` is nearest(p); for p on or inside the
  /// surface the nearest triangle's normal is returned.
  static Eigen::Vector3d contact_normal(const Eigen::Vector3d& p, const Nearest& near, bool p_inside) {
    if (p_inside || near.distance < 1e-9) return near.normal;
    return (p - near.point) / near.distance;
  }

  /// True when p is inside the closed mesh: the majority of three votes, each the winding number
  /// along a ray (its crossings counted +1 leaving, -1 entering), at least 1. For a closed mesh
  /// of parts that do not overlap this is the ray's parity; where closed parts overlap (a mug's
  /// handle ending in its wall) it still says inside. Three skew rays, so that one grazing an
  /// edge is outvoted.
  bool inside(const Eigen::Vector3d& p) const {
    if (!box_.contains(p)) return false;
    static const Eigen::Vector3d kDirections[3] = {Eigen::Vector3d(0.5773, 0.5774, 0.5775).normalized(),
                                                   Eigen::Vector3d(-0.6, 0.3, 0.7416).normalized(),
                                                   Eigen::Vector3d(0.2, -0.9, -0.3873).normalized()};
    int votes = 0;
    for (const auto& d : kDirections) votes += winding_along(p, d) >= 1 ? 1 : 0;
    return votes >= 2;
  }

  /// Distance to the surface, negative inside.
  double signed_distance(const Eigen::Vector3d& p) const {
    const double d = nearest(p).distance;
    return inside(p) ? -d : d;
  }

  const Eigen::AlignedBox3d& bounds() const { return box_; }
  std::size_t triangles() const { return tris_.size(); }

  /// The nearest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection 5.1.5).
  static Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                             const Eigen::Vector3d& c) {
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0.0 && d2 <= 0.0) return a;
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0.0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + ab * (d1 / (d1 - d3));
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0.0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
  }

 private:
  struct Tri {
    Eigen::Vector3d a, b, c, normal;
    Eigen::AlignedBox3d box;
  };

  int winding_along(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    int count = 0;
    for (const Tri& t : tris_) {
      const Eigen::Vector3d e1 = t.b - t.a, e2 = t.c - t.a;
      const Eigen::Vector3d p = d.cross(e2);
      const double det = e1.dot(p);
      if (std::abs(det) < 1e-18) continue;
      const double inv = 1.0 / det;
      const Eigen::Vector3d s = o - t.a;
      const double u = s.dot(p) * inv;
      if (u < 0.0 || u > 1.0) continue;
      const Eigen::Vector3d q = s.cross(e1);
      const double v = d.dot(q) * inv;
      if (v < 0.0 || u + v > 1.0) continue;
      if (e2.dot(q) * inv > 0.0) count += d.dot(t.normal) > 0.0 ? 1 : -1;
    }
    return count;
  }

  std::vector<Tri> tris_;
  Eigen::AlignedBox3d box_;
};

struct JudgeOptions {
  double pad_tolerance = 0.005;     ///< metres: |pad centre to surface - fingertip radius|
  double max_penetration = 0.002;   ///< metres: deepest a capsule may go into the mesh
  double capsule_step = 0.001;      ///< metres between the points checked along a capsule
  double mu = 0.6;                  ///< friction for the force-closure check on the mesh
  double min_manipulability = 1e-4; ///< sqrt(det(J J^T)) of the arm at the joints returned
  ArmIkOptions arm{};               ///< the reach tolerances
  /// The table the object stands on (root frame, normal up): no capsule of the hand (pads
  /// included) or of the arm (HasArmCapsules: the iCub's forearm) may go deeper below it than
  /// max_below_table. Empty: not checked.
  std::optional<Eigen::Hyperplane<double, 3>> table;
  double max_below_table = 0.002;   ///< metres
};

struct Judgement {
  bool pads_on_surface = false, no_penetration = false, force_closure = false, joint_limits = false, arm_reaches = false,
       not_singular = false;
  std::array<double, 3> pad_gap{};          ///< metres: pad centre to surface, less the fingertip radius (a pad aimed short by Grasp::pad_standoff shows it here)
  std::array<Contact, 3> actual_contacts{};  ///< the mesh points nearest the pads, with the contact normals there
  double worst_penetration = 0.0;           ///< metres, of any capsule
  std::string deepest_part;                 ///< the capsule that went deepest
  double manipulability = 0.0;              ///< sqrt(det(J J^T)) at the returned arm joints (1 without an arm)
  bool above_table = true;                  ///< no capsule deeper below JudgeOptions::table than max_below_table
  double table_depth = -std::numeric_limits<double>::infinity();  ///< metres the lowest capsule goes below it
  std::string lowest_part;                  ///< that capsule

  bool success() const {
    return pads_on_surface && no_penetration && above_table && force_closure && joint_limits && arm_reaches && not_singular;
  }
  /// The first criterion that failed, without its numbers ("" on success): for grouping.
  std::string failure_kind() const {
    if (!joint_limits) return "joint limits";
    if (!arm_reaches) return "arm does not reach";
    if (!not_singular) return "singular arm";
    if (!pads_on_surface) return "pad off the surface";
    if (!no_penetration) return "penetration (" + deepest_part + ")";
    if (!above_table) return "below the table (" + lowest_part + ")";
    if (!force_closure) return "not force closure on the mesh";
    return "";
  }
  /// The first criterion that failed, in the order above, with its numbers ("" on success).
  std::string failure() const {
    if (!joint_limits) return "joint limits";
    if (!arm_reaches) return "arm does not reach";
    if (!not_singular) return "singular arm";
    if (!pads_on_surface) {
      const double worst = std::max({std::abs(pad_gap[0]), std::abs(pad_gap[1]), std::abs(pad_gap[2])});
      return "pad off the surface (" + std::to_string(static_cast<int>(std::lround(worst * 1e3))) + " mm)";
    }
    if (!no_penetration) return "penetration (" + deepest_part + ", " + std::to_string(static_cast<int>(std::lround(worst_penetration * 1e3))) + " mm)";
    if (!above_table) return "below the table (" + lowest_part + ", " + std::to_string(static_cast<int>(std::lround(table_depth * 1e3))) + " mm)";
    if (!force_closure) return "not force closure on the mesh";
    return "";
  }
};

/// Judges grasp `g` of `manipulator` (the one that planned it) on `mesh`.
template <class Hand, class Arm>
Judgement judge(const Grasp& g, const Manipulator<Hand, Arm>& manipulator, const MeshDistance& mesh, const JudgeOptions& o = {}) {
  Judgement j;
  const Hand& hand = manipulator.hand;
  const typename HandIk<Hand>::Joints q = g.hand_joints;
  j.joint_limits = q.size() == hand.lower_limits().size() && (q.array() >= hand.lower_limits().array() - 1e-9).all() &&
                   (q.array() <= hand.upper_limits().array() + 1e-9).all();
  Eigen::Isometry3d palm = g.palm_in_root;
  std::vector<Capsule> arm_capsules;  // root frame
  j.manipulability = 1.0;
  if constexpr (!std::is_same_v<Arm, NoArm>) {
    const Arm& arm = manipulator.arm;
    if (g.arm_joints.size() != Arm::kJoints) return j;
    const typename ArmIk<Arm>::Joints a = g.arm_joints;
    j.joint_limits = j.joint_limits && (a.array() >= arm.lower_limits().array() - 1e-9).all() &&
                     (a.array() <= arm.upper_limits().array() + 1e-9).all();
    const Eigen::Isometry3d reached = arm.end_effector(a) * manipulator.palm_in_end_effector;
    j.arm_reaches = (reached.translation() - g.palm_in_root.translation()).norm() <= o.arm.position_tolerance + 1e-9 &&
                    Eigen::AngleAxisd(reached.linear() * g.palm_in_root.linear().transpose()).angle() <= o.arm.orientation_tolerance + 1e-9;
    const Eigen::Matrix<double, 6, Arm::kJoints> jac = arm.jacobian(a);
    j.manipulability = std::sqrt(std::max(0.0, (jac * jac.transpose()).determinant()));
    palm = reached;  // the hand goes where the arm takes it
    arm_capsules = arm_capsules_of(arm, a);
  } else {
    j.arm_reaches = true;
  }
  j.not_singular = j.manipulability >= o.min_manipulability;
  if (!j.joint_limits) return j;

  const auto tips = hand.fingertips(q);
  Triplet actual;
  j.pads_on_surface = true;
  for (std::size_t f = 0; f < 3; ++f) {
    const Eigen::Vector3d centre = palm * tips[f].position;
    const MeshDistance::Nearest near = mesh.nearest(centre);
    const bool outside = !mesh.inside(centre);
    j.pad_gap[f] = (outside ? near.distance : -near.distance) - hand.fingertip_radius();
    j.pads_on_surface = j.pads_on_surface && outside && std::abs(j.pad_gap[f]) <= o.pad_tolerance;
    actual[f] = Contact{near.point, MeshDistance::contact_normal(centre, near, !outside)};
  }
  j.actual_contacts = actual;
  j.force_closure = is_force_closure(actual, o.mu);

  std::vector<Capsule> capsules = hand.capsules(q);
  for (Capsule& c : capsules) {
    c.a = palm * c.a;
    c.b = palm * c.b;
  }
  capsules.insert(capsules.end(), arm_capsules.begin(), arm_capsules.end());
  for (const Capsule& c : capsules) {
    if (o.table) {
      const double below = trigrasp::detail::capsule_table_depth(c.a, c.b, c.radius, *o.table);
      if (below > j.table_depth) {
        j.table_depth = below;
        j.lowest_part = c.part;
      }
    }
    const Eigen::Vector3d a = c.a, b = c.b;
    const int steps = std::max(1, static_cast<int>(std::ceil((b - a).norm() / o.capsule_step)));
    for (int s = 0; s <= steps; ++s) {
      const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(s) / steps);
      // Cheap reject: a point farther from the mesh's box than the radius cannot touch it.
      if (mesh.bounds().exteriorDistance(p) >= c.radius) continue;
      const double depth = c.radius - mesh.signed_distance(p);
      if (depth > j.worst_penetration) {
        j.worst_penetration = depth;
        j.deepest_part = c.part;
      }
    }
  }
  j.no_penetration = j.worst_penetration <= o.max_penetration;
  j.above_table = !(j.table_depth > o.max_below_table);
  return j;
}

}  // namespace trigrasp::eval
