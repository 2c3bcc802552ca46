// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Plane polygons for the view's completion: the convex hull of points and the smallest rectangle
// about it. Units are the caller's.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace trigrasp::detail {

/// The convex hull of 2-D `points` (Andrew's monotone chain), counter-clockwise.
inline std::vector<Eigen::Vector2d> convex_hull_2d(std::vector<Eigen::Vector2d> points) {
  std::sort(points.begin(), points.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  auto turn = [](const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
  };
  if (points.size() < 3) return points;
  std::vector<Eigen::Vector2d> hull(2 * points.size());
  std::size_t m = 0;
  for (const auto& q : points) {  // the lower hull
    while (m >= 2 && turn(hull[m - 2], hull[m - 1], q) <= 0.0) --m;
    hull[m++] = q;
  }
  for (std::size_t i = points.size() - 1, lower = m + 1; i-- > 0;) {  // the upper
    while (m >= lower && turn(hull[m - 2], hull[m - 1], points[i]) <= 0.0) --m;
    hull[m++] = points[i];
  }
  hull.resize(m - 1);
  return hull;
}

/// The smallest-area rectangle about a convex polygon (counter-clockwise): it has a side along
/// one of the polygon's edges (Freeman and Shapira 1975). Points all alike have no edge: an
/// infinite area; collinear points a zero one.
struct SmallestRectangle {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  double area = 0.0, polygon_area = 0.0;
};
inline SmallestRectangle smallest_rectangle(const std::vector<Eigen::Vector2d>& hull) {
  SmallestRectangle out;
  out.area = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d& p = hull[i];
    const Eigen::Vector2d& q = hull[(i + 1) % hull.size()];
    out.polygon_area += 0.5 * (p.x() * q.y() - q.x() * p.y());
    if ((q - p).norm() < 1e-12) continue;
    const Eigen::Vector2d e = (q - p).normalized(), n(-e.y(), e.x());
    double e0 = std::numeric_limits<double>::infinity(), e1 = -e0, n0 = e0, n1 = -e0;
    for (const auto& v : hull) {
      e0 = std::min(e0, v.dot(e)), e1 = std::max(e1, v.dot(e));
      n0 = std::min(n0, v.dot(n)), n1 = std::max(n1, v.dot(n));
    }
    if ((e1 - e0) * (n1 - n0) < out.area) {
      out.area = (e1 - e0) * (n1 - n0);
      out.centre = 0.5 * (e0 + e1) * e + 0.5 * (n0 + n1) * n;
    }
  }
  return out;
}

}  // namespace trigrasp::detail
