// Plane geometry (trigrasp/geometry/polygon.hpp) against brute force.
#include <trigrasp/geometry/polygon.hpp>
#include <trigrasp/geometry/support_plane.hpp>
#include <trigrasp/random.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <numbers>
#include <limits>
#include <vector>

using namespace trigrasp;

TEST_CASE("convex_hull_2d and smallest_rectangle agree with brute force") {
  Rng rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector2d> points;
    const int n = 5 + 10 * trial;
    const Eigen::Vector2d centre(rng.uniform(-1, 1), rng.uniform(-1, 1));
    const double turn = rng.uniform(0, std::numbers::pi), w = rng.uniform(0.02, 0.09), h = rng.uniform(0.02, 0.09);
    const Eigen::Rotation2Dd rotation(turn);
    // A turned rectangle's corners and points inside it: the rectangle is its own smallest one.
    for (const double sx : {-1.0, 1.0})
      for (const double sy : {-1.0, 1.0}) points.push_back(centre + rotation * Eigen::Vector2d(sx * w / 2, sy * h / 2));
    for (int i = 0; i < n; ++i)
      points.push_back(centre + rotation * Eigen::Vector2d(rng.uniform(-w / 2, w / 2), rng.uniform(-h / 2, h / 2)));
    // And points on an ellipse about it, so that the hull has more than the corners.
    std::vector<Eigen::Vector2d> blob = points;
    for (int i = 0; i < n; ++i) {
      const double a = rng.uniform(0, 2 * std::numbers::pi);
      blob.push_back(centre + rotation * Eigen::Vector2d(0.8 * w * std::cos(a), 0.8 * h * std::sin(a)));
    }
    const auto rect = detail::smallest_rectangle(detail::convex_hull_2d(points));
    CHECK((rect.centre - centre).norm() < 1e-9);
    CHECK(rect.area == doctest::Approx(w * h).epsilon(1e-9));
    CHECK(rect.polygon_area == doctest::Approx(w * h).epsilon(1e-9));

    const auto hull = detail::convex_hull_2d(blob);
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const Eigen::Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
      for (const auto& q : blob)
        CHECK(e.x() * (q - hull[i]).y() - e.y() * (q - hull[i]).x() >= -1e-12);  // left of every edge
    }
    for (int k = 0; k < 720; ++k) {
      const Eigen::Vector2d d(std::cos(k * std::numbers::pi / 360), std::sin(k * std::numbers::pi / 360));
      const auto far =
          std::max_element(blob.begin(), blob.end(), [&](const auto& a, const auto& b) { return a.dot(d) < b.dot(d); });
      CHECK(std::any_of(hull.begin(), hull.end(), [&](const auto& v) { return (v - *far).norm() == 0.0; }));
    }
    double swept = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 9000; ++k) {  // turns of 0.01 degrees over a quarter turn
      const Eigen::Rotation2Dd r(k * std::numbers::pi / 18000);
      Eigen::AlignedBox2d box;
      for (const auto& q : blob) box.extend(r * q);
      swept = std::min(swept, box.volume());
    }
    const auto blob_rect = detail::smallest_rectangle(hull);
    CHECK(blob_rect.area <= swept * (1 + 1e-12));
    CHECK(blob_rect.area >= swept * (1 - 1e-3));
  }
  // Degenerate outlines: points all alike have no rectangle, collinear ones a flat one.
  const std::vector<Eigen::Vector2d> alike(5, Eigen::Vector2d(0.1, 0.2));
  CHECK(std::isinf(detail::smallest_rectangle(detail::convex_hull_2d(alike)).area));
  const std::vector<Eigen::Vector2d> line{{0, 0}, {0.01, 0.01}, {0.03, 0.03}, {0.02, 0.02}};
  const auto flat = detail::smallest_rectangle(detail::convex_hull_2d(line));
  CHECK(flat.area == doctest::Approx(0.0));
  CHECK((flat.centre - Eigen::Vector2d(0.015, 0.015)).norm() < 1e-12);
  // A disc's hull fills pi/4 of its smallest rectangle: not a rectangular top.
  std::vector<Eigen::Vector2d> disc;
  for (int k = 0; k < 360; ++k)
    disc.emplace_back(0.03 * std::cos(k * std::numbers::pi / 180), 0.03 * std::sin(k * std::numbers::pi / 180));
  const auto disc_rect = detail::smallest_rectangle(detail::convex_hull_2d(disc));
  CHECK(disc_rect.polygon_area / disc_rect.area == doctest::Approx(std::numbers::pi / 4).epsilon(1e-3));
}

// The top's outline against analytic shapes at 8 headings: a lying box's and a standing can's
// top are flat and their outline's middle lies over the true axis; a sphere's cap is not flat.
// With the contacts' own weighting the box's and the can's axes erred by 2.3 mm (mean), against
// 1.1 and 0.4 mm with the outline's trimmed extents, and 0.43 and 0.42 mm with the box's
// smallest rectangle (rectangular_top_middle; its outline middle at most 0.73 mm off, 1.38 mm
// with the trimmed extents).

TEST_CASE("fit_support_plane: a tilted table under a ball, with noise and clutter, found and turned toward the sensor") {
  trigrasp::Rng rng(7);
  const Eigen::Vector3d normal = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const Eigen::Vector3d on_table(0.3, 0.1, -0.1);
  const Eigen::Vector3d u = normal.unitOrthogonal(), w = normal.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 3000; ++i)  // the table, 2 mm of noise
    points.push_back(on_table + rng.uniform(-0.3, 0.3) * u + rng.uniform(-0.3, 0.3) * w + 0.002 * rng.normal() * normal);
  for (int i = 0; i < 1500; ++i) {  // a ball on it
    Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
    points.push_back(on_table + 0.05 * normal + 0.05 * d.normalized());
  }
  for (int i = 0; i < 500; ++i) points.push_back(Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)));
  points.push_back(Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  const Eigen::Vector3d sensor = on_table + 0.6 * normal + 0.3 * u;
  const auto fit = trigrasp::fit_support_plane(points, sensor);
  REQUIRE(fit);
  CHECK(fit->plane.normal().dot(normal) > std::cos(0.01));  // within 0.6 degrees, pointing up
  CHECK(std::abs(fit->plane.signedDistance(on_table)) < 5e-4);
  CHECK(fit->inliers >= 2900);
  CHECK(fit->inliers < 3300);
  // Seen from below, the same plane with its normal turned down.
  const auto under = trigrasp::fit_support_plane(points, on_table - 0.6 * normal);
  REQUIRE(under);
  CHECK(under->plane.normal().dot(normal) < -std::cos(0.01));
  // The same seed, the same plane.
  const auto again = trigrasp::fit_support_plane(points, sensor);
  CHECK(again->plane.coeffs() == fit->plane.coeffs());
  // A ball alone: a slab of 2 band through its middle holds band / radius = 10% of its surface
  // (Archimedes), so none holds 15%.
  const std::vector<Eigen::Vector3d> ball(points.begin() + 3000, points.begin() + 4500);
  trigrasp::SupportPlaneFitOptions strict;
  strict.min_fraction = 0.15;
  CHECK_FALSE(trigrasp::fit_support_plane(ball, sensor, strict));

}
