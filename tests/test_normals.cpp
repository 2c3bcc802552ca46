// Normals checked against analytic shapes rendered from one viewpoint, against a brute-force
// PCA, and across point types and thread counts.
#include "support/clouds.hpp"

#include <trigrasp/normals.hpp>
#include <trigrasp/random.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>

#include <limits>
#include <numbers>
#include <string>
#include <vector>

using namespace trigrasp;
using namespace trigrasp::test;

namespace {

const Eigen::Vector3d kObject(-0.32, 0.0, -0.05);  // in front of the iCub, root frame

sensor::Camera camera() { return sensor::icub_eyes_looking_at(kObject); }

// Like a real depth sensor (and the shared views), pixels seen at over 80 degrees are dropped:
// at the silhouette the side a normal faces is ambiguous from the viewpoint alone.
sensor::NoiseModel noise_model(double depth_sigma) {
  sensor::NoiseModel nm;
  nm.depth_sigma = depth_sigma;
  nm.max_incidence = 80.0 * std::numbers::pi / 180.0;
  return nm;
}

sensor::View plane_view(double noise = 0.0) {
  sensor::Rectangle r;
  r.centre = kObject;
  r.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  r.half_size = {0.05, 0.05};
  const auto nm = noise_model(noise);
  return sensor::render({r}, camera(), nm, 3);
}
sensor::View sphere_view(double noise = 0.0) {
  const auto nm = noise_model(noise);
  return sensor::render({sensor::Sphere{kObject, 0.04}}, camera(), nm, 4);
}
sensor::View cylinder_view(double noise = 0.0) {
  sensor::Cylinder c;
  c.base = kObject - Eigen::Vector3d(0, 0, 0.05);
  c.axis = Eigen::Vector3d(0.2, 0.1, 1.0).normalized();
  c.radius = 0.035;
  c.height = 0.10;
  const auto nm = noise_model(noise);
  return sensor::render({c}, camera(), nm, 5);
}

struct ErrorStats {
  double mean_deg = 0;
  std::size_t valid = 0;
  std::size_t wrong_side = 0;  // valid normals facing away from the true one
};

// Mean angle between estimated and true normals over valid points at least `margin` metres
// inside the shape's visible patch (edges and creases are not one smooth surface).
ErrorStats compare(const sensor::View& view, const Normals& est, const std::vector<bool>& interior) {
  ErrorStats s;
  double sum = 0;
  std::size_t counted = 0;
  for (std::size_t i = 0; i < view.points.size(); ++i) {
    if (!est.valid(i)) continue;
    ++s.valid;
    if (!interior[i]) continue;
    if (est.normal[i].dot(view.normals[i]) <= 0.0) ++s.wrong_side;
    sum += degrees(angle_between(est.normal[i], view.normals[i]));
    ++counted;
  }
  s.mean_deg = counted ? sum / static_cast<double>(counted) : 180.0;
  return s;
}

// Points whose true normal differs from every neighbour's within `radius` by less than
// `max_deg`: away from box-like creases and cylinder rims.
std::vector<bool> smooth_interior(const sensor::View& view, double radius, double max_deg) {
  const KdTree tree(view.points);
  std::vector<bool> ok(view.points.size(), true);
  for (std::size_t i = 0; i < view.points.size(); ++i) {
    tree.for_each_in_radius(view.points[i], radius, [&](PointIndex j, double) {
      if (degrees(angle_between(view.normals[i], view.normals[j])) > max_deg) ok[i] = false;
    });
  }
  return ok;
}

}  // namespace

TEST_CASE("normals of analytic single views: noise-free error below 1 degree, noisy error bounded") {
  struct Case {
    std::string name;
    sensor::View (*make)(double);
    double noisy_bound_deg;  // mean error allowed with 1 mm depth noise at r = 10 mm
  };
  // Measured here: 0.91, 1.14 and 0.87 degrees; the bounds leave room for other compilers.
  const Case cases[] = {{"plane", plane_view, 1.5}, {"sphere", sphere_view, 2.0}, {"cylinder", cylinder_view, 1.5}};
  const Eigen::Vector3d eye = camera().position;
  for (const auto& c : cases) {
    CAPTURE(c.name);
    NormalOptions o;
    o.radius = 0.01;
    o.viewpoint = eye;
    const auto clean = c.make(0.0);
    REQUIRE(clean.points.size() > 2000);
    const auto interior = smooth_interior(clean, o.radius, 20.0);
    const auto est = estimate_normals(clean.points, o);
    const auto s = compare(clean, est, interior);
    MESSAGE(c.name << ": noise-free mean error " << s.mean_deg << " deg over " << s.valid << " valid of "
                   << clean.points.size());
    CHECK(s.mean_deg < 1.0);
    CHECK(s.wrong_side == 0);
    CHECK(est.valid_count > clean.points.size() * 95 / 100);

    const auto noisy = c.make(0.001);
    const auto est_noisy = estimate_normals(noisy.points, o);
    const auto sn = compare(noisy, est_noisy, interior);  // same pixels, same interior mask
    MESSAGE(c.name << ": 1 mm noise mean error " << sn.mean_deg << " deg");
    CHECK(sn.mean_deg < c.noisy_bound_deg);
    CHECK(sn.mean_deg > s.mean_deg);  // noise must cost something: the comparison is live
  }
}

TEST_CASE("every valid normal faces the viewpoint, and flipping the viewpoint flips it") {
  const auto view = sphere_view(0.0005);
  NormalOptions o;
  o.viewpoint = camera().position;
  const auto est = estimate_normals(view.points, o);
  REQUIRE(est.valid_count > 0);
  for (std::size_t i = 0; i < view.points.size(); ++i) {
    if (est.valid(i)) CHECK(est.normal[i].dot(o.viewpoint - view.points[i]) >= 0.0);
  }
  // A viewpoint behind the object (the sphere's far side) flips every normal.
  NormalOptions behind = o;
  behind.viewpoint = kObject + (kObject - o.viewpoint) * 10.0;
  const auto flipped = estimate_normals(view.points, behind);
  for (std::size_t i = 0; i < view.points.size(); ++i) {
    if (est.valid(i)) CHECK((flipped.normal[i] + est.normal[i]).norm() < 1e-12);
  }
}

TEST_CASE("the PCA matches a brute-force covariance and an iterative eigen-solver") {
  const auto view = cylinder_view(0.001);
  NormalOptions o;
  o.radius = 0.008;
  o.viewpoint = camera().position;
  for (const auto centre : {CovarianceCentre::Centroid, CovarianceCentre::QueryPoint}) {
    o.centre = centre;
    const auto est = estimate_normals(view.points, o);
    for (std::size_t i = 0; i < view.points.size(); i += 97) {
      std::vector<Eigen::Vector3d> nb;
      for (const auto& q : view.points) {
        if ((q - view.points[i]).squaredNorm() <= o.radius * o.radius) nb.push_back(q);
      }
      CHECK(est.neighbours[i] == nb.size());
      if (nb.size() < o.min_neighbours) {
        CHECK(est.status[i] == NormalStatus::TooFewNeighbours);
        continue;
      }
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (const auto& q : nb) mean += q;
      mean /= static_cast<double>(nb.size());
      const Eigen::Vector3d about = centre == CovarianceCentre::Centroid ? mean : view.points[i];
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (const auto& q : nb) cov += (q - about) * (q - about).transpose();
      cov /= static_cast<double>(nb.size());
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // QR iterations, not the closed form
      const Eigen::Vector3d n = eig.eigenvectors().col(0);
      REQUIRE(est.valid(i));
      CHECK(std::abs(std::abs(n.dot(est.normal[i])) - 1.0) < 1e-6);
      CHECK(est.curvature[i] == doctest::Approx(eig.eigenvalues()[0] / eig.eigenvalues().sum()).epsilon(1e-4));
    }
  }
}

TEST_CASE_TEMPLATE("normals are identical for every point type", C, TRIGRASP_TEST_CLOUD_TYPES) {
  const auto points = rounded_to_float(sphere_view(0.001).points);
  NormalOptions o;
  o.viewpoint = camera().position;
  const auto reference = estimate_normals(points, o);
  const C rep = Make<C>::from(points);
  const auto& cloud = as_cloud(rep);
  const auto est = estimate_normals(cloud, o);
  REQUIRE(est.size() == reference.size());
  CHECK(est.valid_count == reference.valid_count);
  for (std::size_t i = 0; i < points.size(); ++i) {
    CHECK(est.normal[i] == reference.normal[i]);
    CHECK(est.curvature[i] == reference.curvature[i]);
  }
}

TEST_CASE("normals are bit-identical for 1, 2 and 3 threads, and at a subset of points") {
  const auto view = cylinder_view(0.001);
  NormalOptions o;
  o.viewpoint = camera().position;
  o.threads = 1;
  const KdTree tree(view.points);
  const auto one = estimate_normals(tree, o);
  for (unsigned t : {2U, 3U}) {
    o.threads = t;
    const auto many = estimate_normals(tree, o);
    CHECK(many.normal == one.normal);
    CHECK(many.curvature == one.curvature);
    CHECK(many.status == one.status);
  }
  std::vector<PointIndex> subset;
  for (PointIndex i = 0; i < view.points.size(); i += 13) subset.push_back(i);
  const auto some = estimate_normals(tree, std::span<const PointIndex>(subset), o);
  REQUIRE(some.size() == subset.size());
  for (std::size_t k = 0; k < subset.size(); ++k) {
    CHECK(some.normal[k] == one.normal[subset[k]]);
    CHECK(some.status[k] == one.status[subset[k]]);
  }
}

TEST_CASE("bad input to the normals: a clear error or a flagged point, never NaN") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto points = plane_view().points;
  NormalOptions o;
  o.viewpoint = camera().position;

  SUBCASE("empty cloud") {
    CHECK_THROWS_AS(estimate_normals(std::vector<Eigen::Vector3d>{}, o), std::invalid_argument);
  }
  SUBCASE("fewer than 3 points") {
    CHECK_THROWS_WITH_AS(estimate_normals(std::vector<Eigen::Vector3d>{{0, 0, 0}, {0.001, 0, 0}}, o),
                         doctest::Contains("at least 3"), std::invalid_argument);
  }
  SUBCASE("radius zero, negative or NaN") {
    for (double r : {0.0, -0.01, nan, inf}) {
      o.radius = r;
      CHECK_THROWS_WITH_AS(estimate_normals(points, o), doctest::Contains("radius"), std::invalid_argument);
    }
  }
  SUBCASE("bad viewpoint or neighbour count") {
    o.viewpoint = Eigen::Vector3d(nan, 0, 0);
    CHECK_THROWS_AS(estimate_normals(points, o), std::invalid_argument);
    o.viewpoint = Eigen::Vector3d::Zero();
    o.min_neighbours = 2;
    CHECK_THROWS_WITH_AS(estimate_normals(points, o), doctest::Contains("min_neighbours"), std::invalid_argument);
  }
  SUBCASE("NaN and Inf points are skipped and reported; the rest are unchanged") {
    const auto clean = estimate_normals(points, o);
    auto dirty = points;
    dirty.emplace_back(nan, 0, 0);
    dirty.emplace_back(0, inf, 0);
    dirty.emplace_back(0, 0, -inf);
    const auto est = estimate_normals(dirty, o);
    CHECK(est.non_finite_count == 3);
    for (std::size_t i = points.size(); i < dirty.size(); ++i) {
      CHECK(est.status[i] == NormalStatus::NonFinitePoint);
      CHECK(est.normal[i] == Eigen::Vector3d::Zero());
    }
    for (std::size_t i = 0; i < points.size(); ++i) CHECK(est.normal[i] == clean.normal[i]);
  }
  SUBCASE("duplicate points: a pile of one point is degenerate, not NaN") {
    std::vector<Eigen::Vector3d> pile(50, Eigen::Vector3d(0.1, 0.2, 0.3));
    const auto est = estimate_normals(pile, o);
    CHECK(est.degenerate_count == pile.size());
    for (const auto& n : est.normal) CHECK(n.allFinite());
    // Duplicates inside a surface change nothing but the weights.
    auto doubled = points;
    doubled.insert(doubled.end(), points.begin(), points.end());
    const auto d = estimate_normals(doubled, o);
    CHECK(d.valid_count == doubled.size());
    for (std::size_t i = 0; i < points.size(); ++i) CHECK((d.normal[i] - d.normal[i + points.size()]).norm() == 0.0);
  }
  SUBCASE("collinear points are degenerate") {
    std::vector<Eigen::Vector3d> line;
    for (int i = 0; i < 100; ++i) line.emplace_back(0.001 * i, 0.0005 * i, 0.0);
    const auto est = estimate_normals(line, o);
    CHECK(est.degenerate_count == line.size());
  }
  SUBCASE("isolated points have too few neighbours") {
    std::vector<Eigen::Vector3d> sparse;
    for (int i = 0; i < 10; ++i) sparse.emplace_back(0.1 * i, 0.0, 0.0);
    const auto est = estimate_normals(sparse, o);
    CHECK(est.too_few_neighbours_count == sparse.size());
    for (const auto& c : est.curvature) CHECK(c == 0.0);
  }
  SUBCASE("an index outside the cloud") {
    const KdTree tree(points);
    const std::vector<PointIndex> at = {0, static_cast<PointIndex>(points.size())};
    CHECK_THROWS_WITH_AS(estimate_normals(tree, std::span<const PointIndex>(at), o), doctest::Contains("at[1]"),
                         std::invalid_argument);
  }
}

// The plane offset against brute force (the neighbourhood's mean, found by scanning every point)
// and against the sphere's analytic value: the points within a ball of radius rho about a point
// of a sphere of radius R form a cap whose heights below the tangent plane, for points spread
// evenly over the area, are uniform in [0, rho^2 / (2 R)] (Archimedes), so their mean lies
// rho^2 / (4 R) inside along the radius, which is the normal. On a noisy plane, the points moved
// by it lie on the true plane to a fraction of the noise.
TEST_CASE(
    "plane_offset: brute force, rho^2 / (4 R) on an evenly sampled sphere, and a noisy plane's points moved onto it") {
  const double radius = 0.04, rho = kIcubFingertipRadius;
  const int n = 60000;
  std::vector<Eigen::Vector3d> sphere;
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
    sphere.push_back(kObject + radius * Eigen::Vector3d(r * std::cos(golden * i), r * std::sin(golden * i), z));
  }
  NormalOptions no;
  no.viewpoint = kObject + Eigen::Vector3d(0.0, 0.0, 1.0);
  const KdTree tree(sphere);
  const Normals est = estimate_normals(tree, no);
  const double analytic = -rho * rho / (4.0 * radius);
  double worst_brute = 0.0, worst_analytic = 0.0;
  int checked = 0;
  for (int i = 0; i < n; i += 97) {
    const Eigen::Vector3d& p = sphere[static_cast<std::size_t>(i)];
    if ((p - kObject).normalized().z() < 0.5) continue;  // the side facing the viewpoint
    REQUIRE(est.valid(static_cast<std::size_t>(i)));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    int count = 0;
    for (const auto& q : sphere) {
      if ((q - p).norm() <= rho) {
        mean += q;
        ++count;
      }
    }
    mean /= count;
    const double offset = est.plane_offset[static_cast<std::size_t>(i)];
    worst_brute = std::max(worst_brute, std::abs(offset - (mean - p).dot(est.normal[static_cast<std::size_t>(i)])));
    worst_analytic = std::max(worst_analytic, std::abs(offset / analytic - 1.0));
    ++checked;
  }
  MESSAGE("sphere: " << checked << " points, plane offset within " << worst_brute << " m of brute force and "
                     << 100 * worst_analytic << "% of -rho^2 / (4 R) = " << analytic * 1e3 << " mm");
  CHECK(checked > 50);
  CHECK(worst_brute < 1e-12);
  CHECK(worst_analytic < 0.03);

  const double sigma = 0.002;
  const sensor::View view = plane_view(sigma);
  const Normals noisy = estimate_normals(view.points, [] {
    NormalOptions o;
    o.viewpoint = camera().position;
    return o;
  }());
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();  // plane_view's
  double raw = 0.0, moved = 0.0;
  int interior = 0;
  for (std::size_t i = 0; i < view.points.size(); ++i) {
    const Eigen::Vector3d local = rotation.transpose() * (view.points[i] - kObject);
    if (!noisy.valid(i) || std::abs(local.x()) > 0.04 || std::abs(local.y()) > 0.04) continue;  // whole neighbourhoods
    raw += local.z() * local.z();
    const Eigen::Vector3d on_plane = view.points[i] + noisy.plane_offset[i] * noisy.normal[i];
    moved += std::pow((rotation.transpose() * (on_plane - kObject)).z(), 2);
    ++interior;
  }
  raw = std::sqrt(raw / interior);
  moved = std::sqrt(moved / interior);
  MESSAGE("plane, " << sigma * 1e3 << " mm depth noise: " << interior << " points " << raw * 1e3
                    << " mm rms off the true plane, " << moved * 1e3 << " mm moved onto their fitted planes");
  CHECK(interior > 1000);
  CHECK(moved < 0.35 * raw);
}

// pad_fits against its analytic threshold on a plane: a pad of radius r on a normal tilted by
// theta has its centre r |cos(theta)| from the plane, so it fits while |cos(theta)| >= 1 - tol / r;
// and against a brute-force nearest distance, for random normals.
TEST_CASE("pad_fits: the analytic tilt threshold on a plane, and brute force on random normals") {
  std::vector<Eigen::Vector3d> grid;  // z = 0, 0.25 mm spacing, 40 mm square (m)
  for (int i = -80; i <= 80; ++i) {
    for (int j = -80; j <= 80; ++j) grid.emplace_back(0.00025 * i, 0.00025 * j, 0.0);
  }
  const KdTree tree(grid);
  const double radius = 0.0065, tolerance = 0.002;
  const double threshold = std::acos(1.0 - tolerance / radius);  // 46.2 degrees
  for (const double degrees : {0.0, 20.0, 40.0, 44.0, 49.0, 60.0, 90.0, 135.0, 180.0}) {
    CAPTURE(degrees);
    const double theta = degrees * std::numbers::pi / 180.0;
    const Eigen::Vector3d normal(std::sin(theta), 0.0, std::cos(theta));
    CHECK(pad_fits(tree, Eigen::Vector3d::Zero(), normal, radius, tolerance) == (std::abs(std::cos(theta)) > std::cos(threshold)));
  }
  Rng rng(21);
  int fits = 0;
  for (int k = 0; k < 300; ++k) {
    const Eigen::Vector3d n = Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)).normalized();
    const Eigen::Vector3d at(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01), 0.0);
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& p : grid) nearest = std::min(nearest, (p - (at + radius * n)).norm());
    CHECK(pad_fits(tree, at, n, radius, tolerance) == (nearest >= radius - tolerance));
    fits += nearest >= radius - tolerance;
  }
  CHECK(fits > 50);  // both answers occur
  CHECK(fits < 250);
}

// On a noise-free view of a box, a pad fits on every estimated normal away from the edges (the
// PCA's neighbourhood lies on one face), and on a sphere's everywhere. With noise, the points it
// refuses on the sphere are those the noise put below the surface.
TEST_CASE("pad_fits on estimated normals: a box's face interiors and a sphere fit, and with noise the refused points lie low") {
  sensor::Box box;
  box.centre = kObject;
  box.rotation = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  box.half_extents = Eigen::Vector3d(0.026, 0.038, 0.0445);
  const sensor::View view = sensor::render({box}, camera(), noise_model(0.0), 4);
  REQUIRE(view.points.size() > 2000);
  NormalOptions o;
  o.viewpoint = camera().position;
  const KdTree tree(view.points);
  const Normals normals = estimate_normals(tree, o);
  int interior = 0, misfits = 0;
  for (std::size_t i = 0; i < view.points.size(); i += 3) {
    if (!normals.valid(i)) continue;
    const Eigen::Vector3d q = (box.rotation.transpose() * (view.points[i] - box.centre)).cwiseAbs();
    // The distance to the nearest edge: along the face, to the nearest of its other two sides.
    int face = 0;
    (q.cwiseQuotient(box.half_extents)).maxCoeff(&face);
    double to_edge = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (a != face) to_edge = std::min(to_edge, box.half_extents[a] - q[a]);
    }
    const bool fits = pad_fits(tree, view.points[i], normals.normal[i], 0.0065, 0.002);
    if (to_edge > o.radius + 0.001) {
      ++interior;
      CHECK(fits);
    } else {
      misfits += !fits;
    }
  }
  MESSAGE(interior << " face-interior points, all fit; " << misfits << " misfits within a normal radius of an edge");
  REQUIRE(interior > 300);

  for (const double noise : {0.0, 0.001}) {
    CAPTURE(noise);
    const auto sphere = sphere_view(noise);
    const KdTree sphere_tree(sphere.points);
    const Normals sphere_normals = estimate_normals(sphere_tree, o);
    int refused = 0, kept = 0;
    double refused_depth = 0.0, kept_depth = 0.0;  // metres out of the true sphere, summed
    for (std::size_t i = 0; i < sphere.points.size(); ++i) {
      if (!sphere_normals.valid(i)) continue;
      const double out = (sphere.points[i] - kObject).norm() - 0.04;
      if (pad_fits(sphere_tree, sphere.points[i], sphere_normals.normal[i], 0.0065, 0.002)) {
        ++kept;
        kept_depth += out;
      } else {
        ++refused;
        refused_depth += out;
      }
    }
    MESSAGE("sphere, depth noise " << noise * 1e3 << " mm: " << refused << " of " << refused + kept << " refused, "
                                   << (refused ? refused_depth / refused * 1e3 : 0.0) << " mm out of the sphere on average, the kept "
                                   << kept_depth / kept * 1e3 << " mm");
    if (noise == 0.0) {
      CHECK(refused == 0);
    } else {
      REQUIRE(refused > 20);
      CHECK(refused_depth / refused < -0.5 * noise);      // well below the surface
      CHECK(kept_depth / kept > refused_depth / refused);  // and the kept ones above them
    }
  }
}
