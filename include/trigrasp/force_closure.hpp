// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Exact force closure of three hard-finger contacts with Coulomb friction: the condition of
// Li, Liu and Cai (IEEE T-RA 19(1), 2003), as the paper (sec. III-B.1) states it. No cone is
// linearised.
//
// Why it is exact. Three forces at non-collinear points that balance (zero force and zero
// moment) must lie in the contacts' plane S. So the grasp is force closure iff (i) the points
// are not collinear (then the contact forces can make any wrench), and (ii) there are balancing
// forces strictly inside the friction cones, that is, inside each cone's intersection with S.
// An open circular cone of half-angle atan(mu) about -n meets S, when the angle b between -n and
// S is below atan(mu), in an open planar sector about the projection e of -n, of half-angle
// acos(cos(atan mu) / cos b), bounded by two unit vectors n_i1, n_i2. A planar sector is
// exactly the positive hull of its two edges, so (ii) holds iff the six planar wrenches
// (n_ij, q_i x n_ij) in R^3 (force in S, moment about S's normal) positively span R^3: the
// 2-D force closure of the sectors. That is decided exactly by checking that no plane through
// the origin spanned by two of the six leaves all six on one closed side.
//
// Invalid input never throws and never yields NaN: collinear or coincident points, non-finite
// values, normals that are not unit (|n| off by more than 1e-6), and mu <= 0 or NaN are all
// "not force closure".
#pragma once

#include "contact.hpp"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <numbers>

namespace trigrasp {

/// A friction cone's intersection with the contacts' plane S: empty, or an open sector
/// bounded by two unit vectors in S (3-D, cloud frame).
struct PlanarSector {
  bool meets_plane = false;
  Eigen::Vector3d bisector = Eigen::Vector3d::Zero();  ///< unit: -n projected on S
  double half_angle = 0.0;                             ///< radians, in [0, pi/2)
  std::array<Eigen::Vector3d, 2> edges{};              ///< n_i1, n_i2
};

/// The contacts' plane and the three planar sectors; `valid` is false for invalid input.
struct PlanarGrasp {
  bool valid = false;
  Eigen::Vector3d plane_normal = Eigen::Vector3d::Zero();  ///< unit, (p1-p0) x (p2-p0) direction
  std::array<PlanarSector, 3> sectors{};
};

namespace detail {

inline bool unit_and_finite(const Eigen::Vector3d& n) {
  return n.allFinite() && std::abs(n.squaredNorm() - 1.0) <= 2e-6;
}

/// The checks shared by every entry: finite positions, unit normals, mu > 0.
inline bool triplet_input_ok(const Triplet& t, double mu) {
  if (!(mu > 0.0) || !std::isfinite(mu)) return false;
  for (const auto& c : t) {
    if (!c.position.allFinite() || !unit_and_finite(c.normal)) return false;
  }
  return true;
}

// Plane frame of the triplet: origin p0, unit axes u (along p1 - p0), v, and normal k.
// Returns false when the points are collinear or coincident (relative to their spread).
struct PlaneFrame {
  Eigen::Vector3d u, v, k;
  double length;  // the longest side, metres: the moment scale
};

inline bool plane_frame(const Triplet& t, PlaneFrame& f) {
  const Eigen::Vector3d e1 = t[1].position - t[0].position;
  const Eigen::Vector3d e2 = t[2].position - t[0].position;
  const Eigen::Vector3d k = e1.cross(e2);
  const double longest2 = std::max({e1.squaredNorm(), e2.squaredNorm(), (e2 - e1).squaredNorm()});
  const double k2 = k.squaredNorm();
  // |e1 x e2| = 2 * area; collinear when the triangle's height is below 1e-9 of its longest side.
  if (!(longest2 > 0.0) || !(k2 > 1e-18 * longest2 * longest2)) return false;
  f.k = k / std::sqrt(k2);
  f.u = e1.normalized();
  f.v = f.k.cross(f.u);
  f.length = std::sqrt(longest2);
  return true;
}

// The open cone about -normal, of cosine cos_cone, cut by the plane of `f`: the sector's
// bisector (bx, by) in the plane's (u, v) axes and its half-angle's cosine and sine.
// `meets` is false when the cone misses the plane.
struct SectorInPlane {
  bool meets = false;
  double bx = 0, by = 0, cos_phi = 1, sin_phi = 0;
};

inline SectorInPlane sector_in_plane(const Eigen::Vector3d& normal, const PlaneFrame& f, double cos_cone) {
  SectorInPlane s;
  const double ex = -normal.dot(f.u);
  const double ey = -normal.dot(f.v);
  const double cos_b2 = ex * ex + ey * ey;  // squared cosine of the angle between the cone axis and the plane
  if (!(cos_b2 > cos_cone * cos_cone)) return s;
  const double cos_b = std::sqrt(cos_b2);
  s.meets = true;
  s.cos_phi = cos_cone / cos_b;
  s.sin_phi = std::sqrt(std::max(0.0, 1.0 - s.cos_phi * s.cos_phi));
  s.bx = ex / cos_b;
  s.by = ey / cos_b;
  return s;
}

/// True when the six vectors positively span R^3 (the origin is strictly inside their convex hull).
inline bool positively_span_r3(const std::array<Eigen::Vector3d, 6>& w) {
  bool any_plane = false;
  for (int a = 0; a < 6; ++a) {
    for (int b = a + 1; b < 6; ++b) {
      const Eigen::Vector3d c = w[a].cross(w[b]);
      if (c.squaredNorm() <= 1e-30) continue;  // parallel pair: spans no plane
      any_plane = true;
      bool above = false, below = false;
      for (int m = 0; m < 6; ++m) {
        if (m == a || m == b) continue;
        const double s = c.dot(w[m]);
        above |= s > 0.0;
        below |= s < 0.0;
      }
      if (!(above && below)) return false;  // all six in one closed half-space
    }
  }
  return any_plane;  // some plane had vectors on both sides: the six span R^3
}

}  // namespace detail

/// The contacts' plane S and the intersection of each friction cone with it.
inline PlanarGrasp planar_friction_sectors(const Triplet& t, double mu) {
  PlanarGrasp g;
  detail::PlaneFrame f{};
  if (!detail::triplet_input_ok(t, mu) || !detail::plane_frame(t, f)) return g;
  g.valid = true;
  g.plane_normal = f.k;
  const double cos_cone = 1.0 / std::sqrt(1.0 + mu * mu);  // cos(atan(mu))
  for (int i = 0; i < 3; ++i) {
    const detail::SectorInPlane c = detail::sector_in_plane(t[i].normal, f, cos_cone);
    PlanarSector& s = g.sectors[i];
    if (!c.meets) continue;  // the open cone misses S
    s.meets_plane = true;
    s.bisector = c.bx * f.u + c.by * f.v;
    s.half_angle = std::atan2(c.sin_phi, c.cos_phi);
    const Eigen::Vector3d side = f.k.cross(s.bisector);
    s.edges = {c.cos_phi * s.bisector + c.sin_phi * side, c.cos_phi * s.bisector - c.sin_phi * side};
  }
  return g;
}

/// Exact force closure of three hard-finger contacts with friction coefficient mu (> 0).
inline bool is_force_closure(const Triplet& t, double mu) {
  if (!detail::triplet_input_ok(t, mu)) return false;
  detail::PlaneFrame f{};
  if (!detail::plane_frame(t, f)) return false;
  const double cos_cone = 1.0 / std::sqrt(1.0 + mu * mu);
  const double inv_len = 1.0 / f.length;  // moments in units of the triangle's size
  std::array<Eigen::Vector3d, 6> w;
  for (int i = 0; i < 3; ++i) {
    const detail::SectorInPlane c = detail::sector_in_plane(t[i].normal, f, cos_cone);
    if (!c.meets) return false;  // this cone misses the plane
    const Eigen::Vector3d d = t[i].position - t[0].position;
    const double qx = d.dot(f.u) * inv_len, qy = d.dot(f.v) * inv_len;
    for (int s = 0; s < 2; ++s) {
      // The sector's edges, bisector turned by +-phi in the plane (k x u = v, k x v = -u).
      const double sign = s == 0 ? 1.0 : -1.0;
      const double fx = c.cos_phi * c.bx - sign * c.sin_phi * c.by;
      const double fy = c.cos_phi * c.by + sign * c.sin_phi * c.bx;
      w[2 * i + s] = Eigen::Vector3d(fx, fy, qx * fy - qy * fx);
    }
  }
  return detail::positively_span_r3(w);
}

/// How far a triplet is from changing its verdict, radians of cone half-angle:
/// atan(mu) - alpha*, where alpha* is the smallest half-angle at which the triplet is force
/// closure (pi/2 when none is). Positive exactly for force-closure triplets; its size is the
/// friction angle the grasp can lose (or must gain). Found by bisection to `tolerance`.
inline double force_closure_margin(const Triplet& t, double mu, double tolerance = 1e-9) {
  if (!detail::triplet_input_ok(t, mu)) return -std::numbers::pi / 2.0;
  double lo = 0.0;                       // never force closure without friction
  double hi = std::numbers::pi / 2.0;   // the limit of a cone
  if (!is_force_closure(t, std::tan(hi - 1e-12))) return std::atan(mu) - hi;
  while (hi - lo > tolerance) {
    const double mid = 0.5 * (lo + hi);
    (is_force_closure(t, std::tan(mid)) ? hi : lo) = mid;
  }
  return std::atan(mu) - 0.5 * (lo + hi);
}

}  // namespace trigrasp
