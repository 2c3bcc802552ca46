// Point-type traits, cloud views and the kd-tree, checked against brute force.
#include "support/clouds.hpp"

#include <trigrasp/cloud/kdtree.hpp>
#include <trigrasp/detail/parallel.hpp>
#include <trigrasp/random.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <stdexcept>
#include <limits>
#include <span>
#include <vector>

using namespace trigrasp;
using namespace trigrasp::test;

namespace {
std::vector<Eigen::Vector3d> random_points(std::size_t n, std::uint64_t seed, double extent = 0.2) {
  Rng rng(seed);
  std::vector<Eigen::Vector3d> p;
  for (std::size_t i = 0; i < n; ++i) {
    p.emplace_back(rng.uniform(-extent, extent), rng.uniform(-extent, extent), rng.uniform(-extent, extent));
  }
  return rounded_to_float(p);
}
struct NotACloud {
  int value;
};
}  // namespace

// What compiles and what does not: checked by the compiler, and by the compile-fail ctest.
static_assert(Point3<Eigen::Vector3f> && Point3<Eigen::Vector3d> && Point3<std::array<float, 3>>);
static_assert(Point3<PclLikePoint>);
static_assert(!Point3<int> && !Point3<std::array<float, 2>>);
static_assert(PointCloud<std::vector<Eigen::Vector3f>> && PointCloud<Eigen::Matrix3Xd>);
static_assert(PointCloud<RowMajorN3f> && PointCloud<StridedCloudView<double>> && PointCloud<PointCloud2View>);
static_assert(PointCloud<std::span<const PclLikePoint>> && PointCloud<Eigen::Map<const Eigen::Matrix3Xf>>);
static_assert(!PointCloud<NotACloud> && !PointCloud<std::vector<int>> && !PointCloud<Eigen::Matrix2Xf>);

TEST_CASE_TEMPLATE("every cloud representation reads the same coordinates in place", C, TRIGRASP_TEST_CLOUD_TYPES) {
  const auto points = random_points(257, 7);
  const C rep = Make<C>::from(points);
  const auto& cloud = as_cloud(rep);
  REQUIRE(cloud_size(cloud) == points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    CHECK(cloud_point(cloud, i) == points[i]);
  }
  // The tree keeps a reference, not a copy.
  const KdTree tree(cloud);
  CHECK(&tree.cloud() == &cloud);
}

TEST_CASE("an Eigen::Map and a std::span over the caller's memory are read without a copy") {
  std::vector<float> raw = {0.1F, 0.2F, 0.3F, 0.4F, 0.5F, 0.6F};
  const Eigen::Map<const Eigen::Matrix3Xf> map(raw.data(), 3, 2);
  CHECK(cloud_size(map) == 2);
  CHECK(cloud_point(map, 1).isApprox(Eigen::Vector3d(0.4, 0.5, 0.6), 1e-7));
  raw[3] = 9.0F;  // the map sees the change: it reads the caller's memory
  CHECK(cloud_point(map, 1).x() == doctest::Approx(9.0));

  std::vector<Eigen::Vector3d> pts = {{1, 2, 3}, {4, 5, 6}};
  const std::span<const Eigen::Vector3d> span(pts);
  CHECK(cloud_point(span, 1) == Eigen::Vector3d(4, 5, 6));
}

TEST_CASE("a column-major N x 3 matrix is read one row per point") {
  Eigen::MatrixX3d m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  CHECK(cloud_size(m) == 2);
  CHECK(cloud_point(m, 1) == Eigen::Vector3d(4, 5, 6));
}

TEST_CASE("a strided view reads packed triples with a stride") {
  const std::vector<double> xyzw = {1, 2, 3, 99, 4, 5, 6, 99};
  const auto view = StridedCloudView<double>::packed(xyzw.data(), 2, 4 * sizeof(double));
  CHECK(cloud_point(view, 1) == Eigen::Vector3d(4, 5, 6));
}

namespace {
// Shaped as ROS's sensor_msgs/PointCloud2 and PointField (ROS 1 and 2 have these members).
struct FakeField {
  std::string name;
  std::uint32_t offset;
  std::uint8_t datatype;
  std::uint32_t count;
};
struct FakeCloud2 {
  std::uint32_t height = 1, width = 0;
  std::vector<FakeField> fields;
  std::uint8_t is_bigendian = 0;
  std::uint32_t point_step = 0, row_step = 0;
  std::vector<std::uint8_t> data;
};
}  // namespace

TEST_CASE("a PointCloud2 view reads a message's fields in place: any offset and type, padded rows, either byte order") {
  // 3 x 2 organised points, little-endian: x int16 (millimetres would be scaled by the caller;
  // here the raw value), y uint8, z float64, a float32 intensity first; rows padded by 4 bytes.
  FakeCloud2 msg;
  msg.width = 3;
  msg.height = 2;
  msg.point_step = 16;
  msg.row_step = 3 * 16 + 4;
  msg.fields = {{"intensity", 0, 7, 1}, {"x", 4, 3, 1}, {"y", 6, 2, 1}, {"z", 8, 8, 1}};
  msg.data.assign(std::size_t(msg.row_step) * msg.height, 0xEE);
  std::vector<Eigen::Vector3d> copied;
  for (std::uint32_t row = 0; row < 2; ++row) {
    for (std::uint32_t col = 0; col < 3; ++col) {
      const std::int16_t x = static_cast<std::int16_t>(-100 * (row * 3 + col) - 7);
      const std::uint8_t y = static_cast<std::uint8_t>(200 + col);
      const double z = 0.25 * row - 0.125 * col;
      std::uint8_t* p = msg.data.data() + row * msg.row_step + col * msg.point_step;
      std::memcpy(p + 4, &x, 2);
      std::memcpy(p + 6, &y, 1);
      std::memcpy(p + 8, &z, 8);
      copied.emplace_back(x, y, z);
    }
  }
  if (std::endian::native == std::endian::big) msg.is_bigendian = 1;
  const PointCloud2View view = PointCloud2View::of(msg);
  REQUIRE(cloud_size(view) == copied.size());
  for (std::size_t i = 0; i < copied.size(); ++i) CHECK(cloud_point(view, i) == copied[i]);
  // In place: a change to the buffer is seen.
  const double moved = 0.5;
  std::memcpy(msg.data.data() + msg.row_step + 8, &moved, 8);
  CHECK(cloud_point(view, 3).z() == 0.5);

  // The big-endian buffer of the point-type tests, against the points it was made from.
  const std::vector<Eigen::Vector3d> points{{0.1, -0.2, 0.3}, {1.5, 2.5, -3.5}, {-0.0625, 0.125, 4.0}, {7, 8, 9}};
  const auto big = test::Make<test::BigEndianCloud2>::from(points);
  const PointCloud2View big_view = big.view();
  REQUIRE(cloud_size(big_view) == points.size());
  for (std::size_t i = 0; i < points.size(); ++i) CHECK(cloud_point(big_view, i) == points[i].cast<float>().cast<double>());
}

TEST_CASE("a PointCloud2 view refuses a buffer it cannot read, naming what is wrong") {
  const std::vector<std::uint8_t> bytes(64, 0);
  const std::vector<PointField> xyz{{"x", 0, PointFieldType::Float32, 1}, {"y", 4, PointFieldType::Float32, 1}, {"z", 8, PointFieldType::Float32, 1}};
  auto make = [&](std::size_t size, std::uint32_t width, std::uint32_t height, std::uint32_t step, std::uint32_t row, std::vector<PointField> f) {
    return PointCloud2View(bytes.data(), size, width, height, step, row, false, f);
  };
  CHECK_NOTHROW(make(64, 4, 1, 16, 64, xyz));
  CHECK_THROWS_WITH_AS(make(63, 4, 1, 16, 64, xyz), doctest::Contains("data_bytes"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(make(64, 4, 1, 16, 60, xyz), doctest::Contains("row_step"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(make(64, 4, 1, 10, 64, xyz), doctest::Contains("point_step"), std::invalid_argument);
  auto no_z = xyz;
  no_z.pop_back();
  CHECK_THROWS_WITH_AS(make(64, 4, 1, 16, 64, no_z), doctest::Contains("z"), std::invalid_argument);
  auto counted = xyz;
  counted[1].count = 3;
  CHECK_THROWS_WITH_AS(make(64, 4, 1, 16, 64, counted), doctest::Contains("count"), std::invalid_argument);
  auto unknown = xyz;
  unknown[0].datatype = static_cast<PointFieldType>(9);
  CHECK_THROWS_WITH_AS(make(64, 4, 1, 16, 64, unknown), doctest::Contains("datatype"), std::invalid_argument);
}

TEST_CASE_TEMPLATE("kd-tree radius search and nearest neighbour agree with brute force", C, TRIGRASP_TEST_CLOUD_TYPES) {
  auto points = random_points(2000, 11);
  // Non-finite points must be left out of the tree, and counted.
  points[5] = Eigen::Vector3d(std::numeric_limits<double>::quiet_NaN(), 0, 0);
  points[77] = Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0);
  const C rep = Make<C>::from(points);
  const auto& cloud = as_cloud(rep);
  const KdTree tree(cloud);
  CHECK(tree.non_finite_count() == 2);
  CHECK(tree.size() == points.size() - 2);

  Rng rng(3);
  for (int q = 0; q < 50; ++q) {
    const Eigen::Vector3d query(rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2));
    const double radius = rng.uniform(0.005, 0.05);
    std::vector<PointIndex> brute;
    PointIndex nearest = 0;
    double nearest_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < points.size(); ++i) {
      if (!points[i].allFinite()) continue;
      const double d2 = (points[i] - query).squaredNorm();
      if (d2 <= radius * radius) brute.push_back(static_cast<PointIndex>(i));
      if (d2 < nearest_d2) {
        nearest_d2 = d2;
        nearest = static_cast<PointIndex>(i);
      }
    }
    auto found = tree.radius_search(query, radius);
    std::sort(found.begin(), found.end());
    CHECK(found == brute);
    const auto [index, d2] = tree.nearest(query);
    CHECK(index == nearest);
    CHECK(d2 == doctest::Approx(nearest_d2));
  }
}

TEST_CASE("a kd-tree is movable and keeps answering after the move") {
  const auto points = random_points(300, 5);
  KdTree<std::vector<Eigen::Vector3d>> a(points);
  const auto before = a.radius_search(points[0], 0.05);
  KdTree<std::vector<Eigen::Vector3d>> b(std::move(a));
  CHECK(b.radius_search(points[0], 0.05) == before);
}

TEST_CASE("the random generator is reproducible and its distributions are sane") {
  Rng a(42), b(42), c(43);
  for (int i = 0; i < 100; ++i) CHECK(a() == b());
  CHECK(a() != c());
  Rng r(1);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    sum += x;
    sum2 += x * x;
  }
  CHECK(std::abs(sum / n) < 0.01);
  CHECK(std::abs(sum2 / n - 1.0) < 0.01);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) ++counts[r.below(7)];
  for (int k : counts) CHECK(std::abs(k - 10000) < 400);
}

// The two parallel loops the library runs its stages on: every index exactly once, whatever the
// thread count, and an exception from a worker reaches the caller.
TEST_CASE("parallel loops visit every index exactly once and pass exceptions on") {
  for (const unsigned threads : {1U, 2U, 3U, 8U}) {
    for (const std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{100}}) {
      std::vector<std::atomic<int>> chunks(n), queue(n);
      detail::parallel_for_chunks(n, threads, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) ++chunks[i];
      });
      detail::parallel_for_each_index(n, threads, [&](std::size_t i) { ++queue[i]; });
      for (std::size_t i = 0; i < n; ++i) {
        CHECK(chunks[i] == 1);
        CHECK(queue[i] == 1);
      }
    }
    CHECK_THROWS_AS(detail::parallel_for_each_index(50, threads,
                                                    [](std::size_t i) {
                                                      if (i == 17) throw std::runtime_error("task 17");
                                                    }),
                    std::runtime_error);
  }
}
