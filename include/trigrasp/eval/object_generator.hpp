// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Generated objects for the evaluation corpus: closed, outward-oriented triangle meshes of ten
// families (superquadrics, bottles and jars, cups and bowls, standing extrusions, flat objects,
// sticks lying down, cones and frustums, rings, random convex hulls, unions of two primitives),
// each drawn from its family and a seed alone (the same seed gives the same mesh, on any
// machine: trigrasp::Rng and no floating-point state beyond the draws), set down on a table in a
// stable resting pose, and placed in front of the iCub as the shared views place theirs.
//
// The split: seeds below kValidationFirstSeed are for tuning, the others for validation. A
// SeedRange is made for one split and throws when asked to reach into the other, so a tuning
// run cannot be handed validation objects (benchmarks/README.md says which figures are which).
//
// Frames and units: metres. An object is designed upright in its design frame (z up); the rest
// pose turns it onto the face of its convex hull that a quasi-static drop from that orientation,
// slightly tilted, ends on, into the resting frame: the table is z = 0, the centre of mass above
// the origin. `mesh_to_root` then places it on the table (z = table_height in the root frame,
// x back, y right) at a random heading.
//
// Needs qhull (the convex hulls): link trigrasp::quality.
#pragma once

#include "../geometry/polygon.hpp"
#include "../io/obj.hpp"
#include "../random.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <libqhull_r/qhull_ra.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace trigrasp::eval {

enum class ObjectFamily { superquadric, bottle, cup, extrusion, flat, stick, cone, ring, hull, compound };

inline constexpr std::array<ObjectFamily, 10> kObjectFamilies = {
    ObjectFamily::superquadric, ObjectFamily::bottle, ObjectFamily::cup,  ObjectFamily::extrusion, ObjectFamily::flat,
    ObjectFamily::stick,        ObjectFamily::cone,   ObjectFamily::ring, ObjectFamily::hull,      ObjectFamily::compound};

inline const char* to_string(ObjectFamily f) {
  switch (f) {
    case ObjectFamily::superquadric: return "superquadric";
    case ObjectFamily::bottle: return "bottle";
    case ObjectFamily::cup: return "cup";
    case ObjectFamily::extrusion: return "extrusion";
    case ObjectFamily::flat: return "flat";
    case ObjectFamily::stick: return "stick";
    case ObjectFamily::cone: return "cone";
    case ObjectFamily::ring: return "ring";
    case ObjectFamily::hull: return "hull";
    case ObjectFamily::compound: return "compound";
  }
  return "?";
}

inline std::optional<ObjectFamily> family_from_string(std::string_view name) {
  for (const ObjectFamily f : kObjectFamilies) {
    if (name == to_string(f)) return f;
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------
// The split.

enum class Split { tuning, validation };
inline const char* to_string(Split s) { return s == Split::tuning ? "tuning" : "validation"; }

/// Seeds [0, kValidationFirstSeed) are the tuning split, [kValidationFirstSeed, ...) validation.
inline constexpr std::uint64_t kValidationFirstSeed = 1'000'000;
inline Split split_of(std::uint64_t seed) { return seed < kValidationFirstSeed ? Split::tuning : Split::validation; }

/// `count` consecutive seeds of one split. Throws std::invalid_argument when any of them
/// belongs to the other split: validation seeds cannot be passed as tuning ones.
class SeedRange {
 public:
  SeedRange(Split split, std::uint64_t first, std::uint64_t count) : split_(split), first_(first), count_(count) {
    const bool ok = split == Split::tuning ? first + count <= kValidationFirstSeed && first + count >= first
                                           : first >= kValidationFirstSeed && first + count >= first;
    if (!ok) {
      throw std::invalid_argument("trigrasp::eval::SeedRange: seeds " + std::to_string(first) + " to " + std::to_string(first + count - 1) +
                                  " are not all " + to_string(split) + " seeds (tuning: 0 to " + std::to_string(kValidationFirstSeed - 1) +
                                  ", validation: from " + std::to_string(kValidationFirstSeed) + ")");
    }
  }
  /// The standard validation objects: the first `count` validation seeds.
  static SeedRange validation(std::uint64_t count) { return {Split::validation, kValidationFirstSeed, count}; }
  /// The standard tuning objects: the first `count` tuning seeds.
  static SeedRange tuning(std::uint64_t count) { return {Split::tuning, 0, count}; }

  Split split() const { return split_; }
  std::uint64_t first() const { return first_; }
  std::uint64_t count() const { return count_; }
  std::uint64_t operator[](std::uint64_t i) const { return first_ + i; }

 private:
  Split split_;
  std::uint64_t first_, count_;
};

// ---------------------------------------------------------------------------------------------
// Mesh building blocks (each returns a closed, consistently oriented mesh, outward).

namespace detail {

inline double signed_power(double x, double e) { return std::copysign(std::pow(std::abs(x), e), x); }

/// Flips every triangle when the mesh's signed volume is negative (its triangles already agree).
inline void orient_outward(io::TriangleMesh& m) {
  if (m.signed_volume() < 0.0) {
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  }
}

inline void append(io::TriangleMesh& to, const io::TriangleMesh& part, const Eigen::Affine3d& placed = Eigen::Affine3d::Identity()) {
  const int offset = static_cast<int>(to.vertices.size());
  for (const auto& v : part.vertices) to.vertices.push_back(placed * v);
  const bool mirrored = placed.linear().determinant() < 0.0;
  for (const auto& t : part.triangles) {
    to.triangles.emplace_back(t[0] + offset, mirrored ? t[2] + offset : t[1] + offset, mirrored ? t[1] + offset : t[2] + offset);
  }
}

inline io::TriangleMesh transformed(io::TriangleMesh m, const Eigen::Affine3d& a) {
  io::TriangleMesh out;
  append(out, m, a);
  return out;
}

/// Rings of `columns` vertices joined into a band; `closed_rows` also joins the last row to the
/// first (a torus); a row of one vertex is a pole. Orientation fixed afterwards.
inline io::TriangleMesh grid_surface(const std::vector<std::vector<Eigen::Vector3d>>& rows, bool closed_rows) {
  io::TriangleMesh m;
  std::vector<int> start;
  for (const auto& row : rows) {
    start.push_back(static_cast<int>(m.vertices.size()));
    m.vertices.insert(m.vertices.end(), row.begin(), row.end());
  }
  const std::size_t n = rows.size();
  for (std::size_t i = 0; i + (closed_rows ? 0 : 1) < n; ++i) {
    const std::size_t k = (i + 1) % n;
    const int a = start[i], b = start[k];
    const int na = static_cast<int>(rows[i].size()), nb = static_cast<int>(rows[k].size());
    if (na == 1 && nb == 1) continue;
    const int columns = std::max(na, nb);
    for (int j = 0; j < columns; ++j) {
      const int j1 = (j + 1) % columns;
      if (na == 1) {
        m.triangles.emplace_back(a, b + j, b + j1);
      } else if (nb == 1) {
        m.triangles.emplace_back(a + j, b, a + j1);
      } else {
        m.triangles.emplace_back(a + j, b + j, b + j1);
        m.triangles.emplace_back(a + j, b + j1, a + j1);
      }
    }
  }
  orient_outward(m);
  return m;
}

/// The surface of revolution about z of a profile of (radius, z) points: points at radius 0
/// (only first or last) are poles; `closed_profile` joins the last point to the first (rings).
inline io::TriangleMesh revolve(const std::vector<Eigen::Vector2d>& profile, int segments, bool closed_profile = false) {
  std::vector<std::vector<Eigen::Vector3d>> rows;
  for (const auto& p : profile) {
    if (p.x() <= 1e-9) {
      rows.push_back({Eigen::Vector3d(0.0, 0.0, p.y())});
      continue;
    }
    std::vector<Eigen::Vector3d> row;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / segments;
      row.emplace_back(p.x() * std::cos(phi), p.x() * std::sin(phi), p.y());
    }
    rows.push_back(std::move(row));
  }
  return grid_surface(rows, closed_profile);
}

/// The superquadric |x/a|^(2/e2) + |y/b|^(2/e2))^(e2/e1) + |z/c|^(2/e1) = 1 (radii a, b, c,
/// exponents e1 north-south and e2 east-west), on `rings` x `segments` parameter lines.
inline io::TriangleMesh superquadric(double a, double b, double c, double e1, double e2, int rings = 48, int segments = 96) {
  std::vector<std::vector<Eigen::Vector3d>> rows;
  rows.push_back({Eigen::Vector3d(0.0, 0.0, -c)});
  for (int i = 1; i < rings; ++i) {
    const double eta = -0.5 * std::numbers::pi + std::numbers::pi * i / rings;
    std::vector<Eigen::Vector3d> row;
    for (int j = 0; j < segments; ++j) {
      const double omega = -std::numbers::pi + 2.0 * std::numbers::pi * j / segments;
      const double ce = signed_power(std::cos(eta), e1);
      row.emplace_back(a * ce * signed_power(std::cos(omega), e2), b * ce * signed_power(std::sin(omega), e2), c * signed_power(std::sin(eta), e1));
    }
    rows.push_back(std::move(row));
  }
  rows.push_back({Eigen::Vector3d(0.0, 0.0, c)});
  return grid_surface(rows, false);
}

inline double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Triangles of a simple counter-clockwise polygon (ear clipping), as indices into it.
inline std::vector<Eigen::Vector3i> triangulate_polygon(const std::vector<Eigen::Vector2d>& poly) {
  std::vector<int> left(poly.size());
  for (std::size_t i = 0; i < poly.size(); ++i) left[i] = static_cast<int>(i);
  std::vector<Eigen::Vector3i> out;
  auto inside = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
    return cross2(b - a, p - a) > 0.0 && cross2(c - b, p - b) > 0.0 && cross2(a - c, p - c) > 0.0;
  };
  while (left.size() > 3) {
    bool clipped = false;
    for (std::size_t i = 0; i < left.size() && !clipped; ++i) {
      const int ia = left[(i + left.size() - 1) % left.size()], ib = left[i], ic = left[(i + 1) % left.size()];
      const auto &a = poly[ia], &b = poly[ib], &c = poly[ic];
      if (cross2(b - a, c - b) <= 1e-15) continue;  // reflex or flat: not an ear
      bool empty = true;
      for (const int k : left) {
        if (k != ia && k != ib && k != ic && inside(poly[k], a, b, c)) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.emplace_back(ia, ib, ic);
      left.erase(left.begin() + static_cast<std::ptrdiff_t>(i));
      clipped = true;
    }
    if (!clipped) throw std::invalid_argument("trigrasp::eval::triangulate_polygon: not a simple counter-clockwise polygon");
  }
  out.emplace_back(left[0], left[1], left[2]);
  return out;
}

/// A prism: the counter-clockwise polygon (x, y) extruded from z = 0 to z = thickness.
inline io::TriangleMesh extrude(const std::vector<Eigen::Vector2d>& poly, double thickness) {
  io::TriangleMesh m;
  const int n = static_cast<int>(poly.size());
  for (const auto& p : poly) m.vertices.emplace_back(p.x(), p.y(), 0.0);
  for (const auto& p : poly) m.vertices.emplace_back(p.x(), p.y(), thickness);
  for (const auto& t : triangulate_polygon(poly)) {
    m.triangles.emplace_back(t[0], t[2], t[1]);           // bottom, facing down
    m.triangles.emplace_back(t[0] + n, t[1] + n, t[2] + n);  // top, facing up
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    m.triangles.emplace_back(i, j, j + n);
    m.triangles.emplace_back(i, j + n, i + n);
  }
  return m;
}

/// A tube of radius `tube` along the arc of radius `radius` about the origin in the x-z plane,
/// from angle a0 to a1 (radians, from +x toward +z), with flat end caps.
inline io::TriangleMesh arc_tube(double radius, double tube, double a0, double a1, int steps = 24, int around = 16) {
  std::vector<std::vector<Eigen::Vector3d>> rows;
  auto centre = [&](double a) { return Eigen::Vector3d(radius * std::cos(a), 0.0, radius * std::sin(a)); };
  rows.push_back({centre(a0)});
  for (int i = 0; i <= steps; ++i) {
    const double a = a0 + (a1 - a0) * i / steps;
    const Eigen::Vector3d c = centre(a), out(std::cos(a), 0.0, std::sin(a)), side = Eigen::Vector3d::UnitY();
    std::vector<Eigen::Vector3d> row;
    for (int j = 0; j < around; ++j) {
      const double phi = 2.0 * std::numbers::pi * j / around;
      row.push_back(c + tube * (std::cos(phi) * out + std::sin(phi) * side));
    }
    rows.push_back(std::move(row));
  }
  rows.push_back({centre(a1)});
  return grid_surface(rows, false);
}

struct HullFacet {
  Eigen::Vector3d normal;      ///< outward unit normal
  double offset = 0.0;         ///< normal . x + offset = 0 on the facet
  std::vector<int> vertices;   ///< indices into the points (unordered; with `triangulated`, three in order)
};

/// The convex hull of `points` (qhull): merged coplanar facets, or with `triangulated` triangles
/// wound counter-clockwise seen from outside. Throws std::runtime_error when qhull fails.
inline std::vector<HullFacet> convex_hull_facets(const std::vector<Eigen::Vector3d>& points, bool triangulated) {
  std::vector<coordT> coords;
  coords.reserve(3 * points.size());
  for (const auto& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  std::FILE* sink = std::fopen("/dev/null", "w");
  std::FILE* messages = sink ? sink : stderr;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, messages);
  char flags_merged[] = "qhull";
  char flags_triangles[] = "qhull Qt";
  const int exitcode = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False,
                                    triangulated ? flags_triangles : flags_merged, nullptr, messages);
  std::vector<HullFacet> facets;
  if (exitcode == 0) {
    facetT* facet;
    FORALLfacets {
      HullFacet f;
      f.normal = Eigen::Vector3d(facet->normal[0], facet->normal[1], facet->normal[2]);
      f.offset = facet->offset;
      vertexT* vertex;
      vertexT** vertexp;
      FOREACHvertex_(facet->vertices) f.vertices.push_back(qh_pointid(qh, vertex->point));
      if (triangulated && f.vertices.size() == 3) {
        const Eigen::Vector3d& a = points[static_cast<std::size_t>(f.vertices[0])];
        const Eigen::Vector3d& b = points[static_cast<std::size_t>(f.vertices[1])];
        const Eigen::Vector3d& c = points[static_cast<std::size_t>(f.vertices[2])];
        if ((b - a).cross(c - a).dot(f.normal) < 0.0) std::swap(f.vertices[1], f.vertices[2]);
      }
      facets.push_back(std::move(f));
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  if (sink) std::fclose(sink);
  if (exitcode != 0) throw std::runtime_error("trigrasp::eval::convex_hull_facets: qhull failed");
  return facets;
}

/// The convex hull of `points` as a closed mesh of its hull vertices.
inline io::TriangleMesh convex_hull_mesh(const std::vector<Eigen::Vector3d>& points) {
  io::TriangleMesh m;
  std::vector<int> index(points.size(), -1);
  for (const auto& f : convex_hull_facets(points, true)) {
    if (f.vertices.size() != 3) continue;
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      int& i = index[static_cast<std::size_t>(f.vertices[static_cast<std::size_t>(k)])];
      if (i < 0) {
        i = static_cast<int>(m.vertices.size());
        m.vertices.push_back(points[static_cast<std::size_t>(f.vertices[static_cast<std::size_t>(k)])]);
      }
      t[k] = i;
    }
    m.triangles.push_back(t);
  }
  return m;
}

}  // namespace detail

/// The centre of mass of the solid a closed mesh bounds (uniform density), its frame. Overlapping
/// parts count twice; the generator's parts touch without overlapping, except a cup's handle ends.
inline Eigen::Vector3d centre_of_mass(const io::TriangleMesh& m) {
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d &a = m.vertices[static_cast<std::size_t>(t[0])], &b = m.vertices[static_cast<std::size_t>(t[1])],
                          &c = m.vertices[static_cast<std::size_t>(t[2])];
    const double v = a.dot(b.cross(c)) / 6.0;  // the tetrahedron (origin, a, b, c)
    volume += v;
    moment += v * (a + b + c) / 4.0;
  }
  return volume != 0.0 ? Eigen::Vector3d(moment / volume) : Eigen::Vector3d::Zero();
}

/// The stable resting pose of a closed mesh dropped quasi-statically with `down` (its frame)
/// pointing at the table: of the faces of its convex hull over which the centre of mass lies
/// (at least `margin` metres inside the face: a local minimum of its height, not the balance on
/// a point of a symmetric shape), the one whose outward normal is nearest `down`. Returns the
/// rigid transform to the resting frame: that face on z = 0, the centre of mass on the z axis.
/// With no face stable by the margin, the face the centre of mass is least outside.
inline Eigen::Isometry3d resting_pose(const io::TriangleMesh& m, const Eigen::Vector3d& down, double margin = 1e-4) {
  const Eigen::Vector3d com = centre_of_mass(m);
  const auto facets = detail::convex_hull_facets(m.vertices, false);
  double best_score = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_normal = down.normalized();
  for (const auto& f : facets) {
    // The face's polygon in its plane, and how far inside it the centre of mass projects.
    const Eigen::Vector3d u = f.normal.unitOrthogonal(), v = f.normal.cross(u);
    std::vector<Eigen::Vector2d> flat;
    for (const int i : f.vertices) {
      const Eigen::Vector3d& p = m.vertices[static_cast<std::size_t>(i)];
      flat.emplace_back(p.dot(u), p.dot(v));
    }
    const auto polygon = trigrasp::detail::convex_hull_2d(flat);
    if (polygon.size() < 3) continue;
    const Eigen::Vector2d c(com.dot(u), com.dot(v));
    double inside = std::numeric_limits<double>::infinity();  // distance to the nearest edge, negative outside
    for (std::size_t k = 0; k < polygon.size(); ++k) {
      const Eigen::Vector2d a = polygon[k], b = polygon[(k + 1) % polygon.size()];
      inside = std::min(inside, detail::cross2(b - a, c - a) / (b - a).norm());
    }
    // Stable faces first, nearest `down` among them; else the least unstable.
    const double score = inside >= margin ? 2.0 + f.normal.dot(down.normalized()) : inside - 10.0;
    if (score > best_score) {
      best_score = score;
      best_normal = f.normal;
    }
  }
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(best_normal, -Eigen::Vector3d::UnitZ());
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = turn.toRotationMatrix();
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& p : m.vertices) lowest = std::min(lowest, (pose.linear() * p).z());
  const Eigen::Vector3d c = pose.linear() * com;
  pose.translation() = Eigen::Vector3d(-c.x(), -c.y(), -lowest);
  return pose;
}

struct GeneratedObject {
  std::string name;                 ///< "<family>-<seed>"
  ObjectFamily family = ObjectFamily::superquadric;
  std::uint64_t seed = 0;
  std::string description;          ///< what was drawn, in words and millimetres
  io::TriangleMesh mesh;            ///< in the resting frame: on z = 0, centre of mass over the origin
  /// The design frame (upright, as drawn) to the resting frame.
  Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
  /// Extents along the design frame's axes, metres: as drawn (superquadrics, bottles, cups
  /// without a handle, sticks, cones, rings), else measured on the mesh.
  Eigen::Vector3d dimensions = Eigen::Vector3d::Zero();
  /// The resting frame to the root frame: on the table, at a random heading, about 0.3 m in front.
  Eigen::Isometry3d mesh_to_root = Eigen::Isometry3d::Identity();
  double table_height = -0.10;      ///< root z of the table's top, metres
  /// False when the object was drawn wider than a hand spans in every direction: the planner must
  /// then answer "no grasp", with a reason.
  bool graspable = true;
};

struct ObjectPlacement {
  double table_height = -0.10;               ///< root z, metres, as the shared views
  Eigen::Vector2d x_range{-0.34, -0.26};     ///< root x of the centre of mass (in front: negative)
  Eigen::Vector2d y_range{-0.09, 0.09};      ///< root y
  double max_tilt = 15.0 * std::numbers::pi / 180.0;  ///< the drop's tilt away from upright, radians
};

namespace detail {

/// A simple counter-clockwise outline of one of the extrusion kinds, sx by sy metres, about its
/// vertices' mean; `kind` names it.
inline std::vector<Eigen::Vector2d> random_outline(Rng& rng, double sx, double sy, const char*& kind) {
  std::vector<Eigen::Vector2d> p;
  const int which = static_cast<int>(rng.uniform(0.0, 5.0));
  if (which == 0) {  // convex
    kind = "convex";
    const int n = 5 + static_cast<int>(rng.uniform(0.0, 5.0));
    for (int i = 0; i < n; ++i) {
      const double a = 2.0 * std::numbers::pi * (i + rng.uniform(0.0, 0.7)) / n;
      const double r = rng.uniform(0.75, 1.0);
      p.emplace_back(0.5 * sx * r * std::cos(a), 0.5 * sy * r * std::sin(a));
    }
    p = trigrasp::detail::convex_hull_2d(p);
  } else if (which == 1) {  // L
    kind = "L";
    const double t = rng.uniform(0.3, 0.5);
    p = {{0, 0}, {sx, 0}, {sx, t * sy}, {t * sx, t * sy}, {t * sx, sy}, {0, sy}};
  } else if (which == 2) {  // T
    kind = "T";
    const double t = rng.uniform(0.3, 0.45) * sy, s = rng.uniform(0.25, 0.45) * sx;
    p = {{-s / 2, 0}, {s / 2, 0}, {s / 2, sy - t}, {sx / 2, sy - t}, {sx / 2, sy}, {-sx / 2, sy}, {-sx / 2, sy - t}, {-s / 2, sy - t}};
  } else if (which == 3) {  // star
    kind = "star";
    const int k = 4 + static_cast<int>(rng.uniform(0.0, 3.0));
    const double inner = rng.uniform(0.45, 0.7);
    for (int i = 0; i < 2 * k; ++i) {
      const double a = std::numbers::pi * i / k, r = i % 2 ? inner : 1.0;
      p.emplace_back(0.5 * sx * r * std::cos(a), 0.5 * sy * r * std::sin(a));
    }
  } else {  // clamp-like C
    kind = "C";
    const double t = rng.uniform(0.25, 0.4);
    p = {{0, 0}, {sx, 0}, {sx, t * sy}, {t * sx, t * sy}, {t * sx, (1 - t) * sy}, {sx, (1 - t) * sy}, {sx, sy}, {0, sy}};
  }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const auto& q : p) centre += q;
  centre /= static_cast<double>(p.size());
  for (auto& q : p) q -= centre;
  return p;
}

inline std::string mm(double metres) { return std::to_string(static_cast<int>(std::lround(1e3 * metres))); }

inline Eigen::Affine3d translation(double x, double y, double z) { return Eigen::Affine3d(Eigen::Translation3d(x, y, z)); }

/// A cylinder of `radius` from z = 0 to `height` (a revolution, `segments` around).
inline io::TriangleMesh cylinder(double radius, double height, int segments = 64) {
  return revolve({{0.0, 0.0}, {radius, 0.0}, {radius, height}, {0.0, height}}, segments);
}

/// The designed object of `family` from `rng`: its mesh in the design frame (upright), the down
/// direction it is dropped with, and whether a hand can span it somewhere.
inline void design(ObjectFamily family, Rng& rng, GeneratedObject& o, Eigen::Vector3d& down) {
  down = -Eigen::Vector3d::UnitZ();
  constexpr double pi = std::numbers::pi;
  switch (family) {
    case ObjectFamily::superquadric: {
      // One in ten is too large for any hand: 22-30 cm across everywhere.
      o.graspable = rng.uniform() >= 0.1;
      const double lo = o.graspable ? 0.02 : 0.11, hi = o.graspable ? 0.045 : 0.15;
      const double a = rng.uniform(lo, hi), b = rng.uniform(lo, hi), c = rng.uniform(lo, o.graspable ? 0.06 : hi);
      const double e1 = rng.uniform(0.1, 2.0), e2 = rng.uniform(0.1, 2.0);
      o.mesh = superquadric(a, b, c, e1, e2);
      o.dimensions = Eigen::Vector3d(2 * a, 2 * b, 2 * c);
      o.description = "superquadric " + mm(2 * a) + " x " + mm(2 * b) + " x " + mm(2 * c) + " mm, exponents " + std::to_string(e1).substr(0, 4) + " " +
                      std::to_string(e2).substr(0, 4);
      break;
    }
    case ObjectFamily::bottle: {
      // Bottles with necks and jars with wide ones; half of them oval (squashed across y).
      const bool jar = rng.uniform() < 0.4;
      const double r = rng.uniform(0.022, 0.04), h = jar ? rng.uniform(0.07, 0.12) : rng.uniform(0.12, 0.2);
      const double neck = r * (jar ? rng.uniform(0.75, 0.95) : rng.uniform(0.3, 0.5));
      const double shoulder = h * (jar ? rng.uniform(0.8, 0.9) : rng.uniform(0.55, 0.75));
      const double neck_start = shoulder + (h - shoulder) * (jar ? 0.5 : rng.uniform(0.3, 0.6));
      const double round = std::min(0.006, 0.2 * r);
      std::vector<Eigen::Vector2d> profile = {{0.0, 0.0}, {r - round, 0.0}, {r - 0.3 * round, 0.3 * round}, {r, round}, {r, shoulder}};
      for (int k = 1; k <= 6; ++k) {  // the shoulder: a cosine from r to the neck
        const double s = k / 6.0;
        profile.emplace_back(neck + (r - neck) * 0.5 * (1.0 + std::cos(pi * s)), shoulder + (neck_start - shoulder) * s);
      }
      profile.emplace_back(neck, h);
      profile.emplace_back(0.0, h);
      o.mesh = revolve(profile, 64);
      const double squash = rng.uniform() < 0.5 ? rng.uniform(0.55, 0.9) : 1.0;
      if (squash < 1.0) o.mesh = transformed(o.mesh, Eigen::Affine3d(Eigen::Scaling(1.0, squash, 1.0)));
      o.dimensions = Eigen::Vector3d(2 * r, 2 * r * squash, h);
      o.description = std::string(jar ? "jar" : "bottle") + " radius " + mm(r) + " mm" + (squash < 1.0 ? " (oval, " + mm(squash * r) + " across)" : "") +
                      ", height " + mm(h) + " mm, neck " + mm(neck) + " mm";
      break;
    }
    case ObjectFamily::cup: {
      const bool bowl = rng.uniform() < 0.35;
      const double wall = rng.uniform(0.003, 0.006);
      std::vector<Eigen::Vector2d> profile;
      double r_top, h;
      io::TriangleMesh handle_mesh;
      Eigen::Vector3d handle_at = Eigen::Vector3d::Zero();
      std::string handle;
      if (bowl) {
        r_top = rng.uniform(0.045, 0.075);
        h = rng.uniform(0.035, 0.065);
        const double r_foot = r_top * rng.uniform(0.4, 0.6);
        profile.emplace_back(0.0, 0.0);
        for (int k = 0; k <= 8; ++k) {  // outer wall: a quarter ellipse from the foot to the rim
          const double a = 0.5 * pi * k / 8.0;
          profile.emplace_back(r_foot + (r_top - r_foot) * std::sin(a), h * (1.0 - std::cos(a)));
        }
        for (int k = 8; k >= 0; --k) {  // inner wall, `wall` inside
          const double a = 0.5 * pi * k / 8.0;
          profile.emplace_back(r_foot - wall + (r_top - r_foot) * std::sin(a), wall + (h - wall) * (1.0 - std::cos(a)));
        }
        profile.emplace_back(0.0, wall);
      } else {
        // Mugs (a handle, straight walls, so that its ends sit inside the wall) and tapered cups.
        const bool mug = rng.uniform() < 0.6;
        const double r_bottom = rng.uniform(0.03, 0.042);
        r_top = mug ? r_bottom : r_bottom * rng.uniform(1.0, 1.2);
        h = rng.uniform(0.07, 0.11);
        profile = {{0.0, 0.0}, {r_bottom, 0.0}, {r_top, h}, {r_top - wall, h}, {r_bottom - wall, 1.5 * wall}, {0.0, 1.5 * wall}};
        if (mug) {  // a half torus whose flat ends are inside the wall, at mid-wall
          const double hr = std::min(rng.uniform(0.022, 0.032), 0.4 * h), tube = rng.uniform(0.004, 0.007), bend = 0.15;
          handle_mesh = arc_tube(hr, tube, -0.5 * pi - bend, 0.5 * pi + bend);
          handle_at = Eigen::Vector3d(r_top - 0.5 * wall + hr * std::sin(bend), 0.0, 0.5 * h);
          handle = ", handle " + mm(2 * hr) + " mm";
        }
      }
      o.mesh = revolve(profile, 64);
      o.dimensions = Eigen::Vector3d(2 * r_top, 2 * r_top, h);
      if (!handle_mesh.triangles.empty()) {
        detail::append(o.mesh, handle_mesh, Eigen::Affine3d(Eigen::Translation3d(handle_at)));
        o.dimensions.setZero();  // measured: the handle's reach
      }
      o.description = std::string(bowl ? "bowl" : "cup") + " radius " + mm(r_top) + " mm, height " + mm(h) + " mm, wall " + mm(wall) + " mm" + handle;
      break;
    }
    case ObjectFamily::extrusion:
    case ObjectFamily::flat: {
      const bool flat = family == ObjectFamily::flat;
      const double sx = rng.uniform(0.05, flat ? 0.14 : 0.10), sy = rng.uniform(0.05, flat ? 0.14 : 0.10);
      const double t = flat ? rng.uniform(0.01, 0.04) : rng.uniform(0.04, 0.12);
      const char* kind = "";
      o.mesh = extrude(random_outline(rng, sx, sy, kind), t);
      o.description = std::string(kind) + " outline " + mm(sx) + " x " + mm(sy) + " mm, " + mm(t) + " mm thick";
      break;
    }
    case ObjectFamily::stick: {
      // Lying along x: sticks, markers (a cone tip) and tubes (hollow).
      const double r = rng.uniform(0.008, 0.02), length = rng.uniform(0.1, 0.2);
      const int kind = static_cast<int>(rng.uniform(0.0, 3.0));
      std::vector<Eigen::Vector2d> profile;
      bool closed = false;
      if (kind == 0) {
        profile = {{0.0, 0.0}, {r, 0.0}, {r, length}, {0.0, length}};
      } else if (kind == 1) {
        const double tip = rng.uniform(0.01, 0.025);
        profile = {{0.0, 0.0}, {r, 0.0}, {r, length - tip}, {0.3 * r, length}, {0.0, length}};
      } else {
        const double inner = r * rng.uniform(0.5, 0.8);
        profile = {{inner, 0.0}, {r, 0.0}, {r, length}, {inner, length}};
        closed = true;
      }
      o.mesh = transformed(revolve(profile, 48, closed), Eigen::Affine3d(Eigen::AngleAxisd(0.5 * pi, Eigen::Vector3d::UnitY())));
      o.dimensions = Eigen::Vector3d(length, 2 * r, 2 * r);
      o.description = std::string(kind == 0 ? "stick" : kind == 1 ? "marker" : "tube") + " radius " + mm(r) + " mm, length " + mm(length) + " mm";
      break;
    }
    case ObjectFamily::cone: {
      const double r0 = rng.uniform(0.025, 0.05), h = rng.uniform(0.05, 0.12);
      const bool cone = rng.uniform() < 0.3, inverted = !cone && rng.uniform() < 0.4;
      const double r1 = cone ? 0.0 : r0 * rng.uniform(0.3, 0.85);
      const double bottom = inverted ? r1 : r0, top = inverted ? r0 : r1;
      std::vector<Eigen::Vector2d> profile = {{0.0, 0.0}, {bottom, 0.0}};
      if (top > 0.0) profile.emplace_back(top, h);
      profile.emplace_back(0.0, h);
      o.mesh = revolve(profile, 64);
      o.dimensions = Eigen::Vector3d(2 * r0, 2 * r0, h);
      o.description = std::string(cone ? "cone" : inverted ? "inverted frustum" : "frustum") + " radii " + mm(bottom) + " to " + mm(top) +
                      " mm, height " + mm(h) + " mm";
      break;
    }
    case ObjectFamily::ring: {
      const double outer = rng.uniform(0.03, 0.06), inner = outer - rng.uniform(0.008, 0.02), t = rng.uniform(0.01, 0.04);
      o.mesh = revolve({{inner, 0.0}, {outer, 0.0}, {outer, t}, {inner, t}}, 64, true);
      o.dimensions = Eigen::Vector3d(2 * outer, 2 * outer, t);
      o.description = "ring radii " + mm(inner) + " to " + mm(outer) + " mm, " + mm(t) + " mm thick";
      break;
    }
    case ObjectFamily::hull: {
      o.graspable = rng.uniform() >= 0.1;
      const double lo = o.graspable ? 0.02 : 0.13, hi = o.graspable ? 0.05 : 0.17;
      const Eigen::Vector3d radii(rng.uniform(lo, hi), rng.uniform(lo, hi), rng.uniform(lo, hi));
      std::vector<Eigen::Vector3d> points;
      const int n = 20 + static_cast<int>(rng.uniform(0.0, 21.0));
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
        d.normalize();
        points.push_back(radii.cwiseProduct(d) * std::cbrt(rng.uniform(0.6, 1.0)));
      }
      o.mesh = convex_hull_mesh(points);
      o.description = "convex hull of " + std::to_string(n) + " points in " + mm(2 * radii.x()) + " x " + mm(2 * radii.y()) + " x " +
                      mm(2 * radii.z()) + " mm";
      break;
    }
    case ObjectFamily::compound: {
      // Two primitives that touch on a face without overlapping.
      const int kind = static_cast<int>(rng.uniform(0.0, 3.0));
      if (kind == 0) {  // a box with a cylinder standing on it
        const double bx = rng.uniform(0.05, 0.09), by = rng.uniform(0.05, 0.09), bz = rng.uniform(0.02, 0.06);
        const double r = rng.uniform(0.015, 0.5 * std::min(bx, by) - 0.003), hc = rng.uniform(0.03, 0.07);
        o.mesh = extrude({{-bx / 2, -by / 2}, {bx / 2, -by / 2}, {bx / 2, by / 2}, {-bx / 2, by / 2}}, bz);
        detail::append(o.mesh, cylinder(r, hc), translation(0.0, 0.0, bz));
        o.description = "box " + mm(bx) + " x " + mm(by) + " x " + mm(bz) + " mm with a cylinder radius " + mm(r) + " mm, height " + mm(hc) + " mm";
      } else if (kind == 1) {  // a bottle with a wider cap
        const double r = rng.uniform(0.022, 0.038), h = rng.uniform(0.1, 0.18), neck = r * rng.uniform(0.35, 0.55);
        const double cap = neck + rng.uniform(0.002, 0.006), cap_h = rng.uniform(0.012, 0.025);
        o.mesh = revolve({{0.0, 0.0}, {r, 0.0}, {r, 0.7 * h}, {neck, 0.85 * h}, {neck, h}, {0.0, h}}, 64);
        detail::append(o.mesh, cylinder(cap, cap_h), translation(0.0, 0.0, h));
        o.description = "bottle radius " + mm(r) + " mm, height " + mm(h) + " mm with a cap radius " + mm(cap) + " mm";
      } else {  // a hammer-like shape lying down: a handle along x ending on a box head's side
        const double r = rng.uniform(0.008, 0.014), length = rng.uniform(0.1, 0.16);
        const double hx = rng.uniform(0.025, 0.04), hy = rng.uniform(0.06, 0.1), hz = 2.0 * r + rng.uniform(0.0, 0.015);
        o.mesh = extrude({{0.0, -hy / 2}, {hx, -hy / 2}, {hx, hy / 2}, {0.0, hy / 2}}, hz);
        detail::append(o.mesh, transformed(cylinder(r, length, 48), Eigen::Affine3d(Eigen::AngleAxisd(-0.5 * pi, Eigen::Vector3d::UnitY()))),
                       translation(0.0, 0.0, hz / 2));
        o.description = "hammer: handle radius " + mm(r) + " mm, length " + mm(length) + " mm, head " + mm(hx) + " x " + mm(hy) + " x " + mm(hz) + " mm";
      }
      break;
    }
  }
}

}  // namespace detail

/// The object of `family` drawn from `seed`, at rest on the table and placed in front of the iCub.
inline GeneratedObject generate_object(ObjectFamily family, std::uint64_t seed, const ObjectPlacement& placement = {}) {
  GeneratedObject o;
  o.family = family;
  o.seed = seed;
  o.name = std::string(to_string(family)) + "-" + std::to_string(seed);
  // One stream per (family, seed): the families do not shift each other's draws.
  Rng rng(seed * 16 + static_cast<std::uint64_t>(family) + 1);
  Eigen::Vector3d down;
  detail::design(family, rng, o, down);
  if (o.dimensions.isZero()) {  // a family whose extents follow from its draws only through the mesh
    Eigen::AlignedBox3d box;
    for (const auto& v : o.mesh.vertices) box.extend(v);
    o.dimensions = box.sizes();
  }
  // The drop: upright, tilted by up to max_tilt about a random horizontal axis.
  const double tilt = rng.uniform(0.0, placement.max_tilt), axis = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const Eigen::Vector3d tilted = Eigen::AngleAxisd(tilt, Eigen::Vector3d(std::cos(axis), std::sin(axis), 0.0)) * down;
  o.rest = resting_pose(o.mesh, tilted);
  for (auto& v : o.mesh.vertices) v = o.rest * v;
  const double heading = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const double x = rng.uniform(placement.x_range.x(), placement.x_range.y()), y = rng.uniform(placement.y_range.x(), placement.y_range.y());
  o.table_height = placement.table_height;
  o.mesh_to_root = Eigen::Translation3d(x, y, placement.table_height) * Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ());
  return o;
}

}  // namespace trigrasp::eval
