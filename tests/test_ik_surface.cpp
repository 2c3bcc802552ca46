// The completed surface the phalanges keep clear of (trigrasp/ik/surface.hpp): signed distances
// of a sampled sphere against the exact ones, gradients against central differences.
#include <trigrasp/ik/surface.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "support/surfaces.hpp"

using namespace trigrasp;
using test::sampled_sphere;

namespace {
struct WorstErrors {
  double distance = 0.0, gradient = 0.0;  // metres; gradient: against central differences
};
// Over 200 points drawn by `draw(rng, k)` (a point and its exact signed distance, metres), the
// worst error of `model`'s signed distance and of its gradient.
template <class Draw>
WorstErrors worst_errors(const SurfaceModel& model, Rng& rng, Draw draw) {
  WorstErrors worst;
  for (int k = 0; k < 200; ++k) {
    const auto [x, exact] = draw(rng, k);
    Eigen::Vector3d g;
    const double sd = model.signed_distance(x, &g);
    worst.distance = std::max(worst.distance, std::abs(sd - exact));
    for (int a = 0; a < 3; ++a) {
      Eigen::Vector3d xp = x, xm = x;
      xp[a] += 1e-7;
      xm[a] -= 1e-7;
      worst.gradient = std::max(worst.gradient, std::abs((model.signed_distance(xp) - model.signed_distance(xm)) / 2e-7 - g[a]));
    }
  }
  return worst;
}
}  // namespace

TEST_CASE("surface model: signed distance of a sampled sphere against the exact one, gradient against central differences") {
  const Eigen::Vector3d c(-0.3, 0.0, 0.0);
  const SurfaceModel sphere = sampled_sphere(c, 0.04, 3000);  // about 2.6 mm between samples
  Rng rng(5);
  const WorstErrors worst = worst_errors(sphere, rng, [&](Rng& r, int) {
    const Eigen::Vector3d u = Eigen::Vector3d(r.normal(), r.normal(), r.normal()).normalized();
    const double exact = -0.01 + 0.03 * r.uniform();  // 10 mm inside to 20 mm outside
    return std::pair<Eigen::Vector3d, double>(c + (0.04 + exact) * u, exact);
  });
  MESSAGE("sampled sphere: worst signed-distance error " << worst.distance * 1e3 << " mm, worst gradient error " << worst.gradient);
  CHECK(worst.distance < 3e-4);
  CHECK(worst.gradient < 1e-5);
  // Bad input.
  const std::vector<Eigen::Vector3d> one{Eigen::Vector3d::Zero()};
  CHECK_THROWS_AS(SurfaceModel({}, {}), std::invalid_argument);
  CHECK_THROWS_AS(SurfaceModel(one, {}), std::invalid_argument);
  CHECK_THROWS_AS(SurfaceModel(one, {Eigen::Vector3d(0, 0, 2)}), std::invalid_argument);
  CHECK_THROWS_AS(SurfaceModel({Eigen::Vector3d::Constant(std::nan(""))}, {Eigen::Vector3d::UnitZ()}), std::invalid_argument);
  CHECK_THROWS_AS(SurfaceModel(one, {Eigen::Vector3d::UnitZ()}, 0.0), std::invalid_argument);
  CHECK_THROWS_AS(SurfaceModel(one, {Eigen::Vector3d::UnitZ()}, 0.01, 0), std::invalid_argument);
  CHECK_THROWS_AS(SurfaceModel(one, {Eigen::Vector3d::UnitZ()}, 0.01, SurfaceModel::kMaxNeighbours + 1), std::invalid_argument);
}

TEST_CASE("surface model: the bounded signed distance keeps a sampled sphere's inside and puts points beside a patch at least their nearest sample's distance less the spacing out") {
  // Inside a closed sampled surface it is the signed distance, down to the very centre.
  const Eigen::Vector3d c(-0.3, 0.0, 0.0);
  const SurfaceModel sphere = sampled_sphere(c, 0.04, 3000);
  Rng rng(7);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d u = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Eigen::Vector3d x = c + (0.04 * rng.uniform() + 0.0001) * u;  // anywhere inside
    CHECK(sphere.bounded_signed_distance(x, sphere.bandwidth()) == sphere.signed_distance(x));
  }
  CHECK(sphere.bounded_signed_distance(c, 0.01) == doctest::Approx(-0.04).epsilon(0.02));
  // A 4 cm square patch in z = 0, sampled every 2.5 mm, normals +z. Below its middle a point is
  // inside, as deep as it lies; 6 cm to the side and 3 cm below the plane the planes still say 3
  // cm deep, but the nearest sample is sqrt(4^2 + 3^2) = 5 cm away: it lies beyond the edge.
  std::vector<Eigen::Vector3d> points, normals;
  for (int i = -8; i <= 8; ++i)
    for (int j = -8; j <= 8; ++j) {
      points.emplace_back(0.0025 * i, 0.0025 * j, 0.0);
      normals.push_back(Eigen::Vector3d::UnitZ());
    }
  const SurfaceModel patch(points, normals, 0.01);
  CHECK(patch.bounded_signed_distance(Eigen::Vector3d(0.0, 0.0, -0.003), 0.01) == doctest::Approx(-0.003).epsilon(1e-6));
  const Eigen::Vector3d beside(0.06, 0.0, -0.03);
  CHECK(patch.signed_distance(beside) == doctest::Approx(-0.03).epsilon(1e-6));
  CHECK(patch.bounded_signed_distance(beside, 0.01) == doctest::Approx(0.05 - 0.01).epsilon(1e-9));
  // 6 cm beside it and 1 cm above its plane the planes say 1 cm out; the nearest sample is
  // sqrt(4^2 + 1^2) cm away, so the surface is at least that less the spacing away.
  const Eigen::Vector3d above_beside(0.06, 0.0, 0.01);
  CHECK(patch.signed_distance(above_beside) == doctest::Approx(0.01).epsilon(1e-6));
  CHECK(patch.bounded_signed_distance(above_beside, 0.01) == doctest::Approx(std::hypot(0.04, 0.01) - 0.01).epsilon(1e-9));
  // Above the patch's middle the plane is right and is kept.
  CHECK(patch.bounded_signed_distance(Eigen::Vector3d(0.0, 0.0, 0.004), 0.01) == doctest::Approx(0.004).epsilon(1e-6));
  // Outside the sphere it never exceeds the true distance by more than the planes do.
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3d u = Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
    const double r = 0.04 + 0.06 * rng.uniform() + 0.0005;
    const double bounded = sphere.bounded_signed_distance(c + r * u, 0.01);
    CHECK(bounded > 0.0);
    CHECK(bounded <= std::max(sphere.signed_distance(c + r * u), r - 0.04) + 1e-12);
  }
}

// A wall thinner than the sampling, both faces sampled every 10 mm as the planner's voxel
// contacts are: near one face, the nearest samples of the other face are closer than that face's
// own, and their planes, facing the other way, must not pull a point outside into the wall.
TEST_CASE("surface model: beside a 4 mm wall sampled every 10 mm on both faces, the signed distance is the distance to the near face") {
  const double wall = 0.004, spacing = 0.01;
  std::vector<Eigen::Vector3d> points, normals;
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j) {
      const Eigen::Vector3d at(spacing * i, spacing * j, 0.0);
      points.push_back(at + Eigen::Vector3d(0, 0, 0.5 * wall));  // the top face, facing up
      normals.push_back(Eigen::Vector3d::UnitZ());
      points.push_back(at - Eigen::Vector3d(0, 0, 0.5 * wall));  // the bottom face, facing down
      normals.push_back(-Eigen::Vector3d::UnitZ());
    }
  const SurfaceModel plate(points, normals);
  Rng rng(11);
  const WorstErrors worst = worst_errors(plate, rng, [&](Rng& r, int k) {
    const double side = k % 2 == 0 ? 1.0 : -1.0;
    const double exact = 0.001 + 0.014 * r.uniform();  // 1 to 15 mm out of either face
    const Eigen::Vector3d x(0.03 * (2 * r.uniform() - 1), 0.03 * (2 * r.uniform() - 1), side * (0.5 * wall + exact));
    return std::pair<Eigen::Vector3d, double>(x, exact);
  });
  MESSAGE("thin wall: worst signed-distance error " << worst.distance * 1e3 << " mm, worst gradient error " << worst.gradient);
  CHECK(worst.distance < 1e-4);  // the faces are planes: only the far face's planes could make an error
  CHECK(worst.gradient < 1e-5);
  // Inside the wall, halfway between the faces, it is inside.
  CHECK(plate.signed_distance(Eigen::Vector3d(0.001, 0.002, 0.0)) < 0.0);
}
