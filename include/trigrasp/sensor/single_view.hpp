// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A single-view depth sensor for analytic shapes: a pinhole camera casts one ray per pixel,
// keeps the nearest hit, and returns the visible surface as a point cloud with the true
// outward normals, so tests can compare estimated normals against exact ones. A stereo-like
// noise model perturbs depth (sigma = z^2 * disparity_sigma / (focal_px * baseline)) and
// drops pixels seen at grazing angles, as the views in shared/data were made.
//
// Frames and units: everything in one world frame (for trigrasp, the robot's root frame),
// metres and radians. The camera's rotation has as columns the camera's x (image right),
// y (image down) and z (optical axis, forward) axes in the world frame.
#pragma once

#include "../random.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <variant>
#include <vector>

namespace trigrasp::sensor {

struct RayHit {
  double t;                 ///< distance along the unit ray, metres
  Eigen::Vector3d normal;   ///< outward unit normal at the hit
};

/// A sphere of centre `centre` and radius `radius` (metres).
struct Sphere {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 0.04;

  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const Eigen::Vector3d oc = o - centre;
    const double b = oc.dot(d);
    const double c = oc.squaredNorm() - radius * radius;
    const double disc = b * b - c;
    if (disc < 0.0) return std::nullopt;
    const double s = std::sqrt(disc);
    double t = -b - s;
    if (t <= 0.0) t = -b + s;
    if (t <= 0.0) return std::nullopt;
    return RayHit{t, (o + t * d - centre) / radius};
  }
};

/// A closed cylinder: base centre `base`, unit axis `axis`, `radius` and `height` (metres).
struct Cylinder {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius = 0.035;
  double height = 0.1;

  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    std::optional<RayHit> best;
    auto keep = [&](double t, const Eigen::Vector3d& n) {
      if (t > 0.0 && (!best || t < best->t)) best = RayHit{t, n};
    };
    const Eigen::Vector3d u = axis.normalized();
    const Eigen::Vector3d w = o - base;
    // Side: |(w + t d) - ((w + t d).u) u|^2 = r^2.
    const Eigen::Vector3d dp = d - d.dot(u) * u;
    const Eigen::Vector3d wp = w - w.dot(u) * u;
    const double a = dp.squaredNorm();
    if (a > 1e-15) {
      const double b = dp.dot(wp);
      const double c = wp.squaredNorm() - radius * radius;
      const double disc = b * b - a * c;
      if (disc >= 0.0) {
        for (const double t : {(-b - std::sqrt(disc)) / a, (-b + std::sqrt(disc)) / a}) {
          const double h = (w + t * d).dot(u);
          if (h >= 0.0 && h <= height) keep(t, (wp + t * dp) / radius);
        }
      }
    }
    // Caps.
    const double du = d.dot(u);
    if (std::abs(du) > 1e-15) {
      for (const double h : {0.0, height}) {
        const double t = (h - w.dot(u)) / du;
        if ((w + t * d - h * u).squaredNorm() <= radius * radius) keep(t, h == 0.0 ? Eigen::Vector3d(-u) : u);
      }
    }
    return best;
  }
};

/// A box of centre `centre`, orientation `rotation` (columns: the box axes in the world) and
/// half side lengths `half_extents` (metres).
struct Box {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d half_extents = Eigen::Vector3d(0.03, 0.03, 0.03);

  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const Eigen::Vector3d ol = rotation.transpose() * (o - centre);
    const Eigen::Vector3d dl = rotation.transpose() * d;
    double t_near = -std::numeric_limits<double>::infinity();
    double t_far = std::numeric_limits<double>::infinity();
    int axis_near = -1;
    double sign_near = 0.0;
    for (int a = 0; a < 3; ++a) {
      if (std::abs(dl[a]) < 1e-15) {
        if (std::abs(ol[a]) > half_extents[a]) return std::nullopt;
        continue;
      }
      double t1 = (-half_extents[a] - ol[a]) / dl[a];
      double t2 = (half_extents[a] - ol[a]) / dl[a];
      double s = -1.0;  // the face at -half is hit first when t1 < t2
      if (t1 > t2) {
        std::swap(t1, t2);
        s = 1.0;
      }
      if (t1 > t_near) {
        t_near = t1;
        axis_near = a;
        sign_near = s;
      }
      t_far = std::min(t_far, t2);
    }
    if (t_near > t_far || t_near <= 0.0 || axis_near < 0) return std::nullopt;
    Eigen::Vector3d nl = Eigen::Vector3d::Zero();
    nl[axis_near] = sign_near;
    return RayHit{t_near, rotation * nl};
  }
};

/// A flat rectangle: centre, orientation (columns: in-plane u, in-plane v, normal) and half
/// sizes along u and v (metres). Seen from either side; the normal returned faces the ray.
struct Rectangle {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector2d half_size = Eigen::Vector2d(0.1, 0.1);

  std::optional<RayHit> intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const Eigen::Vector3d n = rotation.col(2);
    const double dn = d.dot(n);
    if (std::abs(dn) < 1e-15) return std::nullopt;
    const double t = (centre - o).dot(n) / dn;
    if (t <= 0.0) return std::nullopt;
    const Eigen::Vector3d q = o + t * d - centre;
    if (std::abs(q.dot(rotation.col(0))) > half_size.x() || std::abs(q.dot(rotation.col(1))) > half_size.y()) {
      return std::nullopt;
    }
    return RayHit{t, dn < 0.0 ? n : Eigen::Vector3d(-n)};
  }
};

using Shape = std::variant<Sphere, Cylinder, Box, Rectangle>;

/// A pinhole camera.
struct Camera {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< world frame, metres
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< columns: x right, y down, z forward
  int width = 640;                                         ///< pixels
  int height = 480;                                        ///< pixels
  double horizontal_fov = 60.0 * std::numbers::pi / 180.0; ///< radians

  double focal_px() const { return 0.5 * width / std::tan(0.5 * horizontal_fov); }

  /// A camera at `position` looking at `target`, with image "up" as close to `up` as possible.
  static Camera looking_at(const Eigen::Vector3d& position, const Eigen::Vector3d& target,
                           const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
    Camera c;
    c.position = position;
    const Eigen::Vector3d z = (target - position).normalized();
    Eigen::Vector3d x = z.cross(up);
    if (x.norm() < 1e-9) x = z.unitOrthogonal();
    x.normalize();
    const Eigen::Vector3d y = z.cross(x);
    c.rotation.col(0) = x;
    c.rotation.col(1) = y;
    c.rotation.col(2) = z;
    return c;
  }
};

/// Stereo-like depth noise. Zero sigma and a 90 degree grazing limit give a perfect sensor.
struct NoiseModel {
  double disparity_sigma_px = 0.0;  ///< disparity noise, pixels (0.3 for the shared views)
  double baseline = 0.068;          ///< stereo baseline, metres (iCub eyes)
  double depth_sigma = 0.0;         ///< additional depth noise independent of range, metres
  double max_incidence = std::numbers::pi / 2.0;  ///< drop pixels seen at a larger angle, radians
};

struct View {
  std::vector<Eigen::Vector3d> points;   ///< world frame, metres
  std::vector<Eigen::Vector3d> normals;  ///< true outward unit normal at each point's noise-free hit
  std::vector<int> shape_index;          ///< which shape each point lies on
  std::size_t dropped_grazing = 0;       ///< pixels dropped for grazing incidence
};

namespace detail {
/// Records the hit at distance `t` along the unit ray `d` from the camera, with outward unit
/// `normal`: dropped (and counted) at a grazing angle, otherwise moved along its own ray by the
/// depth noise. Shared by every renderer so that all of them see alike.
inline void record_hit(View& view, const Camera& camera, const NoiseModel& noise, Rng& rng, const Eigen::Vector3d& d, double t,
                       const Eigen::Vector3d& normal, int shape) {
  if (-d.dot(normal) < std::cos(noise.max_incidence) - 1e-12) {
    ++view.dropped_grazing;
    return;
  }
  // Depth along the optical axis, and its noise.
  const double z = t * d.dot(camera.rotation.col(2));
  double sigma_z = noise.depth_sigma;
  if (noise.disparity_sigma_px > 0.0) {
    sigma_z = std::hypot(sigma_z, z * z * noise.disparity_sigma_px / (camera.focal_px() * noise.baseline));
  }
  const double noisy_t = sigma_z > 0.0 ? t * (z + rng.normal(0.0, sigma_z)) / z : t;
  view.points.push_back(camera.position + noisy_t * d);
  view.normals.push_back(normal);
  view.shape_index.push_back(shape);
}

/// The unit ray, world frame, through the centre of pixel (u, v).
inline Eigen::Vector3d pixel_ray(const Camera& camera, int u, int v) {
  const double f = camera.focal_px();
  const Eigen::Vector3d ray_cam((u - 0.5 * (camera.width - 1)) / f, (v - 0.5 * (camera.height - 1)) / f, 1.0);
  return (camera.rotation * ray_cam).normalized();
}
}  // namespace detail

/// Renders the visible surface of `shapes` seen by `camera`. `stride_px` casts every k-th pixel.
inline View render(const std::vector<Shape>& shapes, const Camera& camera, const NoiseModel& noise = {},
                   std::uint64_t seed = 1, int stride_px = 1) {
  View view;
  Rng rng(seed);
  for (int v = 0; v < camera.height; v += stride_px) {
    for (int u = 0; u < camera.width; u += stride_px) {
      const Eigen::Vector3d d = detail::pixel_ray(camera, u, v);
      std::optional<RayHit> best;
      int best_shape = -1;
      for (std::size_t s = 0; s < shapes.size(); ++s) {
        const auto hit = std::visit([&](const auto& shape) { return shape.intersect(camera.position, d); }, shapes[s]);
        if (hit && (!best || hit->t < best->t)) {
          best = hit;
          best_shape = static_cast<int>(s);
        }
      }
      if (best) detail::record_hit(view, camera, noise, rng, d, best->t, best->normal, best_shape);
    }
  }
  return view;
}

/// The iCub's eyes in its root frame (x backwards, y right, z up), as in shared/data/views:
/// a camera at (-0.06, 0, 0.36) m looking at `target`.
inline Camera icub_eyes_looking_at(const Eigen::Vector3d& target) {
  return Camera::looking_at(Eigen::Vector3d(-0.06, 0.0, 0.36), target);
}

/// The embedded default object's can (radius 34 mm, height 102 mm, like YCB's 005) standing on
/// a table at z = -0.10 m, 0.32 m in front of the iCub (root frame, metres).
inline Cylinder default_object() {
  Cylinder can;
  can.base = Eigen::Vector3d(-0.32, 0.0, -0.10);
  can.axis = Eigen::Vector3d::UnitZ();
  can.radius = 0.034;
  can.height = 0.102;
  return can;
}

/// The camera that sees the default object: the iCub's eyes looking at the can's centre. Its
/// position is the viewpoint a plan of default_object_view() orients the normals toward.
inline Camera default_object_camera() {
  const Cylinder can = default_object();
  return icub_eyes_looking_at(can.base + 0.5 * can.height * can.axis);
}

/// The embedded default object, seen from default_object_camera() with the stereo-like noise of
/// the shared views. The table is not included.
inline View default_object_view(std::uint64_t seed = 1) {
  NoiseModel noise;
  noise.disparity_sigma_px = 0.3;
  noise.max_incidence = 78.0 * std::numbers::pi / 180.0;
  return render({default_object()}, default_object_camera(), noise, seed);
}

}  // namespace trigrasp::sensor
