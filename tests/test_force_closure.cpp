// Exact force closure: hand-made cases with known answers, analytic critical friction, and
// agreement with the wrench-space oracle on random triplets on spheres, boxes and cylinders.
#include "support/oracle.hpp"

#include <trigrasp/contact.hpp>
#include <trigrasp/force_closure.hpp>
#include <trigrasp/quality.hpp>

#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <numbers>
#include <algorithm>
#include <string>
#include <thread>
#include <vector>

using namespace trigrasp;
using namespace trigrasp::test;

namespace {

constexpr double kPi = std::numbers::pi;

/// Three contacts on the equator of a 4 cm sphere, at the given angles (degrees).
Triplet equator(double a0, double a1, double a2) { return circle_triplet(a0, a1, a2, 0.04); }

/// Applies a rigid motion to a triplet.
Triplet moved(const Triplet& t, const Eigen::Isometry3d& m) {
  Triplet out = t;
  for (auto& c : out) {
    c.position = m * c.position;
    c.normal = m.linear() * c.normal;
  }
  return out;
}

}  // namespace

TEST_CASE("three contacts 120 degrees apart on a sphere's equator are force closure for any mu > 0") {
  const Triplet t = equator(0, 120, 240);
  for (double mu : {1e-6, 1e-3, 0.01, 0.1, 0.6, 1.0, 10.0, 1e6}) {
    CAPTURE(mu);
    CHECK(is_force_closure(t, mu));
  }
  // ... and wherever the sphere is, however it is turned.
  const Eigen::Isometry3d m = Eigen::Translation3d(-0.3, 0.1, -0.05) * Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized());
  CHECK(is_force_closure(moved(t, m), 0.01));
}

TEST_CASE("collinear and coincident contacts are never force closure") {
  for (double mu : {0.1, 1.0, 1e6}) {
    Triplet line = {Contact{{0, 0, 0}, {0, 1, 0}}, Contact{{0.02, 0, 0}, {0, -1, 0}}, Contact{{0.05, 0, 0}, {0, 1, 0}}};
    CHECK_FALSE(is_force_closure(line, mu));
    Triplet same = equator(0, 120, 240);
    same[1].position = same[0].position;
    CHECK_FALSE(is_force_closure(same, mu));
    CHECK_FALSE(planar_friction_sectors(line, mu).valid);
  }
}

TEST_CASE("normals all parallel, on one side, are never force closure") {
  const Eigen::Vector3d up(0, 0, 1);
  const Triplet t = {Contact{{0, 0, 0}, up}, Contact{{0.03, 0, 0}, up}, Contact{{0, 0.03, 0}, up}};
  for (double mu : {0.1, 1.0, 100.0}) CHECK_FALSE(is_force_closure(t, mu));
  // Parallel in-plane normals on one side: all fingers push the same way.
  const Eigen::Vector3d x(1, 0, 0);
  const Triplet s = {Contact{{0, 0, 0}, x}, Contact{{0.03, 0, 0}, x}, Contact{{0, 0.03, 0}, x}};
  for (double mu : {0.1, 1.0, 100.0}) CHECK_FALSE(is_force_closure(s, mu));
}

TEST_CASE("the four shape classes (paper Fig. 3) with their counter-overlap counts") {
  // shape_0: 120 degrees apart, small cones: no pair of cones faces the other.
  CHECK(is_force_closure(equator(0, 120, 240), 0.3));
  CHECK(counter_overlap_count(equator(0, 120, 240), 0.3) == 0);
  // shape_1: an antipodal pair and a third finger at 90 degrees.
  CHECK(is_force_closure(equator(0, 90, 180), 0.6));
  CHECK(counter_overlap_count(equator(0, 90, 180), 0.6) == 1);
  // shape_2: a thumb opposing two close fingers.
  CHECK(is_force_closure(equator(0, 150, 210), 0.6));
  CHECK(counter_overlap_count(equator(0, 150, 210), 0.6) == 2);
  // shape_3: 120 degrees apart with wide cones (2 atan(1) = 90 > 60 degrees for every pair).
  CHECK(is_force_closure(equator(0, 120, 240), 1.0));
  CHECK(shape_class(equator(0, 120, 240), 1.0) == 3);
  // The pair test itself at the boundary: theta = pi - acos(n_i.n_j) against 2 atan(mu).
  const Eigen::Vector3d a(1, 0, 0);
  const Eigen::Vector3d b(-std::cos(0.5), std::sin(0.5), 0);  // theta = 0.5 rad
  CHECK(opposition_angle(a, b) == doctest::Approx(0.5));
  CHECK(counter_overlap(a, b, std::tan(0.26)));
  CHECK_FALSE(counter_overlap(a, b, std::tan(0.24)));
}

TEST_CASE("critical friction matches the analytic answer: contacts on a small circle of a sphere") {
  // Three contacts 120 degrees apart on the circle at latitude b of a sphere: the normals leave
  // the contacts' plane at angle b, so the cones meet it iff atan(mu) > b; they then point at the
  // circle's centre: force closure iff atan(mu) > b, and the margin is atan(mu) - b.
  for (double b : {0.1, 0.4, 0.9, 1.3}) {
    Triplet t;
    for (int i = 0; i < 3; ++i) {
      const double a = 2 * kPi * i / 3;
      const Eigen::Vector3d n(std::cos(b) * std::cos(a), std::cos(b) * std::sin(a), std::sin(b));
      t[i] = {0.05 * n, n};
    }
    CAPTURE(b);
    CHECK(is_force_closure(t, std::tan(b + 1e-6)));
    CHECK_FALSE(is_force_closure(t, std::tan(b - 1e-6)));
    CHECK(force_closure_margin(t, 0.8) == doctest::Approx(std::atan(0.8) - b).epsilon(1e-6));
    const auto sectors = planar_friction_sectors(t, std::tan(b + 0.1));
    REQUIRE(sectors.valid);
    for (const auto& s : sectors.sectors) {
      CHECK(s.meets_plane);
      // The sector's half-angle: cos(phi) = cos(atan mu) / cos(b).
      CHECK(std::cos(s.half_angle) == doctest::Approx(std::cos(b + 0.1) / std::cos(b)));
      for (const auto& e : s.edges) CHECK(std::abs(e.dot(sectors.plane_normal)) < 1e-12);
    }
  }
}

TEST_CASE("critical friction matches the analytic answer: twisted normals in the plane") {
  // 120 degrees apart on a circle, every normal turned in the plane by g: the pushes make a net
  // moment that friction must cancel, so force closure iff atan(mu) > g.
  for (double g : {0.05, 0.3, 0.7, 1.2}) {
    Triplet t;
    for (int i = 0; i < 3; ++i) {
      const double a = 2 * kPi * i / 3;
      t[i] = {0.04 * Eigen::Vector3d(std::cos(a), std::sin(a), 0), Eigen::Vector3d(std::cos(a + g), std::sin(a + g), 0)};
    }
    CAPTURE(g);
    CHECK(is_force_closure(t, std::tan(g + 1e-6)));
    CHECK_FALSE(is_force_closure(t, std::tan(g - 1e-6)));
    CHECK(force_closure_margin(t, 3.0) == doctest::Approx(std::atan(3.0) - g).epsilon(1e-6));
  }
}

TEST_CASE("invalid input is 'not force closure': never NaN, never a throw") {
  const Triplet good = equator(0, 120, 240);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK(is_force_closure(good, 0.5));
  for (double mu : {0.0, -0.5, nan, std::numeric_limits<double>::infinity()}) {
    CHECK_FALSE(is_force_closure(good, mu));
    CHECK(std::isfinite(force_closure_margin(good, mu)));
  }
  Triplet t = good;
  t[1].normal = Eigen::Vector3d::Zero();
  CHECK_FALSE(is_force_closure(t, 0.5));
  t = good;
  t[2].normal *= 1.1;  // not unit
  CHECK_FALSE(is_force_closure(t, 0.5));
  t = good;
  t[0].position.x() = nan;
  CHECK_FALSE(is_force_closure(t, 0.5));
  t = good;
  t[0].normal.y() = std::numeric_limits<double>::infinity();
  CHECK_FALSE(is_force_closure(t, 0.5));
  CHECK_FALSE(grasp_wrench_space(t, 0.5).valid);
  CHECK(counter_overlap_count(good, 0.5) >= 0);
}

TEST_CASE("the exact test agrees with the wrench-space oracle away from the boundary (spheres, boxes, cylinders)") {
  struct Shape {
    std::string name;
    std::function<Contact(Rng&)> contact;
  };
  const Shape shapes[] = {
      {"sphere", [](Rng& r) { return sphere_contact(r, 0.04); }},
      {"box", [](Rng& r) { return box_contact(r, Eigen::Vector3d(0.04, 0.03, 0.02)); }},
      {"cylinder", [](Rng& r) { return cylinder_contact(r, 0.035, 0.10); }},
  };
  std::size_t total = 0;
  for (std::size_t s = 0; s < 3; ++s) {
    const auto r = compare_with_oracle(shapes[s].contact, 50000, 100 + s);
    MESSAGE(shapes[s].name << ": " << describe(r));
    total += r.triplets;
    CHECK(r.disagreements_outside == 0);
    CHECK(r.exact_force_closure > r.triplets / 20);  // the sample must exercise both verdicts
    CHECK(r.exact_force_closure < r.triplets);
    for (std::size_t k = 1; k < r.disagreements_by_edges.size(); ++k) {
      CHECK(r.disagreements_by_edges[k] <= r.disagreements_by_edges[k - 1]);
    }
    if (r.disagreements_by_edges.front() > 0) CHECK(r.disagreements_by_edges.back() < r.disagreements_by_edges.front());
  }
  CHECK(total == 150000);  // and 50,000 more on the YCB mug in the data tests
}

TEST_CASE("epsilon quality: zero without force closure, invariant to rigid motion, growing with edges and mu") {
  const Triplet t = equator(0, 100, 230);
  const auto q = grasp_wrench_space(t, 0.5);
  REQUIRE(q.valid);
  CHECK(q.force_closure);
  CHECK(q.epsilon > 0.0);
  CHECK(q.volume > 0.0);
  const Eigen::Isometry3d m = Eigen::Translation3d(0.2, -0.1, 0.3) * Eigen::AngleAxisd(1.1, Eigen::Vector3d(0, 1, 1).normalized());
  const auto qm = grasp_wrench_space(moved(t, m), 0.5);
  // The tangent basis turns differently with the normals, so compare with many edges.
  WrenchSpaceOptions many;
  many.edges = 64;
  CHECK(grasp_wrench_space(moved(t, m), 0.5, many).epsilon ==
        doctest::Approx(grasp_wrench_space(t, 0.5, many).epsilon).epsilon(0.02));
  CHECK(qm.force_closure);
  // Nested pyramids: epsilon never shrinks when the edges double.
  double previous = 0;
  for (int edges : {4, 8, 16, 32}) {
    WrenchSpaceOptions o;
    o.edges = edges;
    const double e = grasp_wrench_space(t, 0.5, o).epsilon;
    CHECK(e >= previous - 1e-12);
    previous = e;
  }
  CHECK(grasp_wrench_space(t, 0.8).epsilon > q.epsilon);
  // Not force closure: zero epsilon; collinear: a flat hull, zero volume.
  const Eigen::Vector3d up(0, 0, 1);
  const Triplet flat = {Contact{{0, 0, 0}, up}, Contact{{0.03, 0, 0}, up}, Contact{{0, 0.03, 0}, up}};
  const auto qf = grasp_wrench_space(flat, 0.5);
  CHECK(qf.valid);
  CHECK_FALSE(qf.force_closure);
  CHECK(qf.epsilon == 0.0);
  Triplet line = {Contact{{0, 0, 0}, {0, 1, 0}}, Contact{{0.02, 0, 0}, {0, -1, 0}}, Contact{{0.05, 0, 0}, {0, 1, 0}}};
  CHECK(grasp_wrench_space(line, 0.5).volume == 0.0);
}

TEST_CASE("the quality hull is thread-safe: four threads give the serial answers") {
  std::vector<Triplet> ts;
  Rng rng(77);
  for (int k = 0; k < 64; ++k) ts.push_back({sphere_contact(rng, 0.04), sphere_contact(rng, 0.04), sphere_contact(rng, 0.04)});
  std::vector<double> serial(ts.size()), parallel(ts.size());
  for (std::size_t k = 0; k < ts.size(); ++k) serial[k] = grasp_wrench_space(ts[k], 0.7).epsilon;
  std::vector<std::thread> pool;
  for (std::size_t w = 0; w < 4; ++w) {
    pool.emplace_back([&, w] {
      for (std::size_t k = w; k < ts.size(); k += 4) parallel[k] = grasp_wrench_space(ts[k], 0.7).epsilon;
    });
  }
  for (auto& t : pool) t.join();
  CHECK(parallel == serial);
  CHECK(std::count_if(serial.begin(), serial.end(), [](double e) { return e > 0; }) > 10);
}
