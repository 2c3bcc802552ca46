// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The single-view sensor of single_view.hpp for a triangle mesh: a z-buffer over the camera's
// pixels. Each triangle is projected, and every pixel centre inside its projection casts its
// ray against the triangle's plane exactly, so a mesh of a box renders the same points as the
// analytic box. The nearest hit per pixel is kept; the same grazing-angle dropout and stereo-
// like depth noise as the analytic renderer are applied, in the same pixel order.
//
// Frames and units: the mesh's vertices are in its own frame, placed in the world (for trigrasp,
// the robot's root frame) by `mesh_to_world`; metres. Triangles may wind either way: the outward
// side is taken from the sign of the mesh's volume (closed meshes).
#pragma once

#include "single_view.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace trigrasp::sensor {

/// Renders the visible surface of a triangle mesh (vertex positions in the mesh frame, triangles
/// as vertex indices) seen by `camera`. `View::shape_index` holds the triangle of each point.
/// Throws std::invalid_argument for a vertex index out of range.
inline View render_mesh(const std::vector<Eigen::Vector3d>& vertices, const std::vector<Eigen::Vector3i>& triangles,
                        const Eigen::Isometry3d& mesh_to_world, const Camera& camera, const NoiseModel& noise = {},
                        std::uint64_t seed = 1) {
  const int n_vertices = static_cast<int>(vertices.size());
  std::vector<Eigen::Vector3d> world(vertices.size()), cam(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    world[i] = mesh_to_world * vertices[i];
    cam[i] = camera.rotation.transpose() * (world[i] - camera.position);
  }
  double volume = 0.0;
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= n_vertices) throw std::invalid_argument("trigrasp::sensor::render_mesh: vertex index out of range");
    }
    volume += world[t[0]].dot(world[t[1]].cross(world[t[2]]));
  }
  const double outward = volume >= 0.0 ? 1.0 : -1.0;

  const int w = camera.width, h = camera.height;
  const double f = camera.focal_px(), cx = 0.5 * (w - 1), cy = 0.5 * (h - 1);
  constexpr double kNear = 1e-3;  // metres in front of the camera
  std::vector<double> depth(static_cast<std::size_t>(w) * static_cast<std::size_t>(h), std::numeric_limits<double>::infinity());
  std::vector<int> hit(depth.size(), -1);
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    const Eigen::Vector3d& a = cam[triangles[k][0]];
    const Eigen::Vector3d& b = cam[triangles[k][1]];
    const Eigen::Vector3d& c = cam[triangles[k][2]];
    if (a.z() < kNear || b.z() < kNear || c.z() < kNear) continue;  // behind or through the camera
    const Eigen::Vector3d e1 = b - a, e2 = c - a;
    const double u0 = std::min({a.x() / a.z(), b.x() / b.z(), c.x() / c.z()}) * f + cx;
    const double u1 = std::max({a.x() / a.z(), b.x() / b.z(), c.x() / c.z()}) * f + cx;
    const double v0 = std::min({a.y() / a.z(), b.y() / b.z(), c.y() / c.z()}) * f + cy;
    const double v1 = std::max({a.y() / a.z(), b.y() / b.z(), c.y() / c.z()}) * f + cy;
    const int ulo = std::max(0, static_cast<int>(std::ceil(u0))), uhi = std::min(w - 1, static_cast<int>(std::floor(u1)));
    const int vlo = std::max(0, static_cast<int>(std::ceil(v0))), vhi = std::min(h - 1, static_cast<int>(std::floor(v1)));
    for (int v = vlo; v <= vhi; ++v) {
      for (int u = ulo; u <= uhi; ++u) {
        // Moller-Trumbore in the camera frame, along the pixel's (unnormalised) ray.
        const Eigen::Vector3d d((u - cx) / f, (v - cy) / f, 1.0);
        const Eigen::Vector3d p = d.cross(e2);
        const double det = e1.dot(p);
        if (std::abs(det) < 1e-18) continue;
        const double inv = 1.0 / det;
        const double s = -a.dot(p) * inv;
        if (s < 0.0 || s > 1.0) continue;
        const Eigen::Vector3d q = (-a).cross(e1);
        const double r = d.dot(q) * inv;
        if (r < 0.0 || s + r > 1.0) continue;
        const double z = e2.dot(q) * inv;  // the ray's parameter is its depth, as d.z() = 1
        const std::size_t pixel = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
        if (z > kNear && z < depth[pixel]) {
          depth[pixel] = z;
          hit[pixel] = static_cast<int>(k);
        }
      }
    }
  }

  View view;
  Rng rng(seed);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t pixel = static_cast<std::size_t>(v) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u);
      if (hit[pixel] < 0) continue;
      const Eigen::Vector3i& t = triangles[static_cast<std::size_t>(hit[pixel])];
      Eigen::Vector3d normal = (world[t[1]] - world[t[0]]).cross(world[t[2]] - world[t[0]]);
      if (normal.norm() == 0.0) continue;
      normal = outward * normal.normalized();
      const Eigen::Vector3d d = detail::pixel_ray(camera, u, v);
      const double range = depth[pixel] / d.dot(camera.rotation.col(2));
      detail::record_hit(view, camera, noise, rng, d, range, normal, hit[pixel]);
    }
  }
  return view;
}

}  // namespace trigrasp::sensor
