// Voxel sampling checked by brute force: one representative per voxel, every point within a
// voxel diagonal of one, the representative nearest the centroid, across point types.
#include "support/clouds.hpp"

#include <trigrasp/sampling.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <tuple>
#include <vector>

using namespace trigrasp;
using namespace trigrasp::test;

namespace {

std::vector<Eigen::Vector3d> can_view() {
  return rounded_to_float(sensor::default_object_view(9).points);
}

// Brute-force voxel of p, computed independently from the library's packing.
std::tuple<long, long, long> voxel_of(const Eigen::Vector3d& p, const Eigen::Vector3d& origin, double leaf) {
  return {std::lround(std::floor((p.x() - origin.x()) / leaf)), std::lround(std::floor((p.y() - origin.y()) / leaf)),
          std::lround(std::floor((p.z() - origin.z()) / leaf))};
}

}  // namespace

TEST_CASE_TEMPLATE("voxel sampling: one representative per voxel, and every point near one", C,
                   TRIGRASP_TEST_CLOUD_TYPES) {
  const auto points = can_view();
  const C rep = Make<C>::from(points);
  const auto& cloud = as_cloud(rep);
  for (double leaf : {0.004, 0.01, 0.02}) {
    CAPTURE(leaf);
    const auto s = voxel_sample(cloud, leaf);
    // The grid origin is the minimum corner of the points' bounding box.
    Eigen::Vector3d lo = points[0];
    for (const auto& p : points) lo = lo.cwiseMin(p);
    CHECK(s.grid_origin == lo);

    std::map<std::tuple<long, long, long>, std::vector<std::size_t>> members;
    for (std::size_t i = 0; i < points.size(); ++i) members[voxel_of(points[i], lo, leaf)].push_back(i);
    REQUIRE(s.size() == members.size());

    std::set<std::tuple<long, long, long>> seen;
    std::size_t total = 0;
    for (std::size_t k = 0; k < s.size(); ++k) {
      const auto& p = points[s.indices[k]];
      const auto v = voxel_of(p, lo, leaf);
      CHECK(seen.insert(v).second);  // at most one representative per voxel
      const auto& m = members.at(v);
      CHECK(s.points_in_voxel[k] == m.size());
      total += s.points_in_voxel[k];
      // The representative is the member nearest the members' centroid.
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      for (auto i : m) centroid += points[i];
      centroid /= static_cast<double>(m.size());
      double best = std::numeric_limits<double>::infinity();
      for (auto i : m) best = std::min(best, (points[i] - centroid).squaredNorm());
      CHECK((p - centroid).squaredNorm() == doctest::Approx(best).epsilon(1e-9));
    }
    CHECK(total == points.size());

    // Every input point lies within one voxel diagonal of some representative (brute force).
    const double diagonal = std::sqrt(3.0) * leaf;
    std::size_t far = 0;
    for (const auto& q : points) {
      double nearest = std::numeric_limits<double>::infinity();
      for (auto idx : s.indices) nearest = std::min(nearest, (points[idx] - q).norm());
      if (nearest > diagonal) ++far;
    }
    CHECK(far == 0);
  }
}

TEST_CASE("voxel sampling returns the same representatives for every point type") {
  const auto points = can_view();
  const auto reference = voxel_sample(points, 0.01);
  CHECK(voxel_sample(Make<Eigen::Matrix3Xf>::from(points), 0.01).indices == reference.indices);
  CHECK(voxel_sample(Make<std::vector<PclLikePoint>>::from(points), 0.01).indices == reference.indices);
  CHECK(voxel_sample(Make<InterleavedBuffer>::from(points).view(), 0.01).indices == reference.indices);
}

TEST_CASE("the voxel-centre policy returns the centres and the points nearest them") {
  const auto points = can_view();
  const double leaf = 0.01;
  const auto s = voxel_sample<VoxelCentre>(points, leaf);
  REQUIRE(s.centres.size() == s.size());
  for (std::size_t k = 0; k < s.size(); ++k) {
    const Eigen::Vector3d lo_corner = s.grid_origin + s.voxels[k].cast<double>() * leaf;
    CHECK(((s.centres[k] - lo_corner).array() - 0.5 * leaf).abs().maxCoeff() < 1e-12);
    // The index is the member of the voxel nearest the centre.
    const auto v = voxel_of(points[s.indices[k]], s.grid_origin, leaf);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : points) {
      if (voxel_of(p, s.grid_origin, leaf) == v) best = std::min(best, (p - s.centres[k]).squaredNorm());
    }
    CHECK((points[s.indices[k]] - s.centres[k]).squaredNorm() == doctest::Approx(best).epsilon(1e-9));
    CHECK(representative_position(points, s, k) == s.centres[k]);
  }
  // The default policy keeps the original points.
  const auto d = voxel_sample(points, leaf);
  CHECK(d.centres.empty());
  CHECK(representative_position(points, d, 0) == points[d.indices[0]]);
}

TEST_CASE("voxel sampling is deterministic and independent of the input order") {
  auto points = can_view();
  const auto a = voxel_sample(points, 0.01);
  const auto b = voxel_sample(points, 0.01);
  CHECK(a.indices == b.indices);
  // Reversing the cloud gives the same voxels, represented by the same positions.
  std::vector<Eigen::Vector3d> reversed(points.rbegin(), points.rend());
  const auto r = voxel_sample(reversed, 0.01);
  REQUIRE(r.size() == a.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    CHECK(r.voxels[k] == a.voxels[k]);
    CHECK(r.points_in_voxel[k] == a.points_in_voxel[k]);
  }
}

TEST_CASE("bad input to the sampling: a clear error, or skipped and reported") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto points = can_view();
  SUBCASE("leaf zero, negative, NaN or infinite") {
    for (double leaf : {0.0, -0.01, nan, std::numeric_limits<double>::infinity()}) {
      CHECK_THROWS_WITH_AS(voxel_sample(points, leaf), doctest::Contains("leaf"), std::invalid_argument);
    }
  }
  SUBCASE("empty or all-NaN cloud") {
    CHECK_THROWS_AS(voxel_sample(std::vector<Eigen::Vector3d>{}, 0.01), std::invalid_argument);
    CHECK_THROWS_AS(voxel_sample(std::vector<Eigen::Vector3d>(4, Eigen::Vector3d(nan, 0, 0)), 0.01),
                    std::invalid_argument);
  }
  SUBCASE("NaN points are skipped and counted, the rest sampled as before") {
    const auto clean = voxel_sample(points, 0.01);
    auto dirty = points;
    dirty.insert(dirty.begin() + 10, Eigen::Vector3d(nan, 1, 1));
    const auto s = voxel_sample(dirty, 0.01);
    CHECK(s.non_finite_count == 1);
    REQUIRE(s.size() == clean.size());
    for (std::size_t k = 0; k < s.size(); ++k) CHECK(dirty[s.indices[k]] == points[clean.indices[k]]);
  }
  SUBCASE("duplicates collapse into one voxel; a single point is its own voxel") {
    const auto s = voxel_sample(std::vector<Eigen::Vector3d>(100, Eigen::Vector3d(1, 2, 3)), 0.01);
    CHECK(s.size() == 1);
    CHECK(s.points_in_voxel[0] == 100);
    CHECK(s.indices[0] == 0);
    CHECK(voxel_sample(std::vector<Eigen::Vector3d>{{1, 2, 3}}, 0.01).size() == 1);
  }
  SUBCASE("a leaf absurdly small for the extent (a cloud in millimetres, say)") {
    std::vector<Eigen::Vector3d> mm;
    for (const auto& p : points) mm.push_back(p * 1000.0);
    mm.emplace_back(0, 0, 0);
    CHECK_THROWS_WITH_AS(voxel_sample(mm, 1e-6), doctest::Contains("units"), std::invalid_argument);
  }
}
