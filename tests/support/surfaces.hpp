// Test support: random contacts (points with their true outward normals) on analytic shapes
// and on triangle meshes, and random triplets of them.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <trigrasp/contact.hpp>
#include <trigrasp/ik/surface.hpp>
#include <trigrasp/io/obj.hpp>
#include <trigrasp/random.hpp>
#include <vector>

namespace trigrasp::test {

/// A sphere sampled on a Fibonacci lattice, normals outward, as a SurfaceModel.
inline SurfaceModel sampled_sphere(const Eigen::Vector3d& centre, double radius, int n) {
  std::vector<Eigen::Vector3d> points, normals;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d u(r * std::cos(golden * i), r * std::sin(golden * i), z);
    points.push_back(centre + radius * u);
    normals.push_back(u);
  }
  return SurfaceModel(points, normals, 0.01);
}

inline Eigen::Vector3d random_unit(Rng& rng) {
  for (;;) {
    const Eigen::Vector3d v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double n = v.norm();
    if (n > 1e-3 && n <= 1.0) return v / n;
  }
}

/// The contact at `degrees` on the circle of `radius` metres about the origin in z = 0, with
/// its radial (outward) normal: a sphere's equator, or a cylinder's cross-section.
inline Contact circle_contact(double degrees, double radius) {
  const double a = degrees * std::numbers::pi / 180.0;
  const Eigen::Vector3d n(std::cos(a), std::sin(a), 0.0);
  return {radius * n, n};
}

/// Three such contacts.
inline Triplet circle_triplet(double a0, double a1, double a2, double radius) {
  return {circle_contact(a0, radius), circle_contact(a1, radius), circle_contact(a2, radius)};
}

inline Contact sphere_contact(Rng& rng, double radius) {
  const Eigen::Vector3d n = random_unit(rng);
  return {radius * n, n};
}

/// Uniform over the surface of a box of the given half extents.
inline Contact box_contact(Rng& rng, const Eigen::Vector3d& half) {
  const double areas[3] = {half.y() * half.z(), half.x() * half.z(), half.x() * half.y()};
  const double total = areas[0] + areas[1] + areas[2];
  double pick = rng.uniform(0, total);
  int axis = 0;
  while (axis < 2 && pick > areas[axis]) pick -= areas[axis++];
  Eigen::Vector3d p(rng.uniform(-half.x(), half.x()), rng.uniform(-half.y(), half.y()), rng.uniform(-half.z(), half.z()));
  const double side = rng.uniform() < 0.5 ? -1.0 : 1.0;
  p[axis] = side * half[axis];
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  n[axis] = side;
  return {p, n};
}

/// Uniform over a closed cylinder about z, base at z = 0.
inline Contact cylinder_contact(Rng& rng, double radius, double height) {
  const double side = 2 * std::numbers::pi * radius * height;
  const double cap = std::numbers::pi * radius * radius;
  const double pick = rng.uniform(0, side + 2 * cap);
  if (pick < side) {
    const double a = rng.uniform(0, 2 * std::numbers::pi);
    const Eigen::Vector3d n(std::cos(a), std::sin(a), 0);
    return {radius * n + Eigen::Vector3d(0, 0, rng.uniform(0, height)), n};
  }
  const double r = radius * std::sqrt(rng.uniform());
  const double a = rng.uniform(0, 2 * std::numbers::pi);
  const bool top = pick > side + cap;
  return {Eigen::Vector3d(r * std::cos(a), r * std::sin(a), top ? height : 0.0), Eigen::Vector3d(0, 0, top ? 1 : -1)};
}

/// Area-weighted random points on a mesh with their face normals, made outward.
class MeshSurface {
 public:
  explicit MeshSurface(io::TriangleMesh mesh) : mesh_(std::move(mesh)) {
    flip_ = mesh_.signed_volume() < 0.0;
    double total = 0;
    for (std::size_t k = 0; k < mesh_.triangles.size(); ++k) {
      total += mesh_.face_area(k);
      cumulative_.push_back(total);
    }
  }
  Contact sample(Rng& rng) const {
    for (;;) {
      const double pick = rng.uniform(0, cumulative_.back());
      const auto k = static_cast<std::size_t>(std::lower_bound(cumulative_.begin(), cumulative_.end(), pick) - cumulative_.begin());
      const Eigen::Vector3d n = mesh_.face_normal(std::min(k, cumulative_.size() - 1));
      if (n.isZero()) continue;
      const auto& t = mesh_.triangles[std::min(k, cumulative_.size() - 1)];
      double a = rng.uniform(), b = rng.uniform();
      if (a + b > 1) {
        a = 1 - a;
        b = 1 - b;
      }
      const Eigen::Vector3d p = mesh_.vertices[t[0]] + a * (mesh_.vertices[t[1]] - mesh_.vertices[t[0]]) +
                                b * (mesh_.vertices[t[2]] - mesh_.vertices[t[0]]);
      return {p, flip_ ? Eigen::Vector3d(-n) : n};
    }
  }
  const io::TriangleMesh& mesh() const { return mesh_; }

 private:
  io::TriangleMesh mesh_;
  std::vector<double> cumulative_;
  bool flip_ = false;
};

}  // namespace trigrasp::test
