// The PCD reader on the real files in ../shared/data, checked against the facts their README
// states (point counts, extents, frames) and against a second encoding of the same points.
#include "support/data.hpp"

#include <trigrasp/io/pcd.hpp>

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

using trigrasp::io::CloudFile;
using trigrasp::test::data_file;

namespace {
Eigen::AlignedBox3f bounds(const CloudFile& c) {
  Eigen::AlignedBox3f b;
  for (const auto& p : c.points) b.extend(p);
  return b;
}
void same_points_in_every_encoding(const CloudFile& c) {
  for (const auto e : {trigrasp::io::PcdEncoding::Ascii, trigrasp::io::PcdEncoding::Binary,
                       trigrasp::io::PcdEncoding::BinaryCompressed}) {
    const CloudFile back = trigrasp::io::parse_pcd(trigrasp::io::format_pcd(c, e));
    REQUIRE(back.points.size() == c.points.size());
    CHECK(std::equal(back.points.begin(), back.points.end(), c.points.begin()));
  }
}
}  // namespace

TEST_CASE("milk.pcd (binary_compressed, LZF): 13,704 points in the camera frame, 0.71-0.89 m ahead") {
  const CloudFile c = trigrasp::io::read_pcd(data_file("clouds/milk.pcd"));
  CHECK(c.points.size() + c.dropped_non_finite == 13704);
  CHECK(c.dropped_non_finite == 0);
  const auto b = bounds(c);
  MESSAGE("milk.pcd extent " << b.sizes().transpose() << " m, z " << b.min().z() << ".." << b.max().z());
  CHECK(b.min().z() == doctest::Approx(0.71).epsilon(0.02));
  CHECK(b.max().z() == doctest::Approx(0.89).epsilon(0.02));
  CHECK(b.sizes().maxCoeff() < 0.3f);
  CHECK(b.sizes().minCoeff() > 0.1f);
  same_points_in_every_encoding(c);
}

TEST_CASE("table_mug.pcd (ascii) and krylon.pcd (old header, rgb) read whole") {
  const CloudFile mug = trigrasp::io::read_pcd(data_file("clouds/table_mug.pcd"));
  CHECK(mug.points.size() + mug.dropped_non_finite == 104444);
  const CloudFile krylon = trigrasp::io::read_pcd(data_file("clouds/krylon.pcd"));
  CHECK(krylon.points.size() == 4467);
  CHECK(krylon.rgb.size() == 4467);
  CHECK_FALSE(krylon.viewpoint.has_value());
  same_points_in_every_encoding(krylon);
}

TEST_CASE("every view: the point count and camera position its JSON states") {
  const std::filesystem::path dir = std::filesystem::path(data_file("views"));
  int views = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".pcd") continue;
    CAPTURE(entry.path().string());
    const CloudFile c = trigrasp::io::read_pcd(entry.path().string());
    std::ifstream json(std::filesystem::path(entry.path()).replace_extension(".json"));
    const std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
    // The JSON's "points": N (found by hand: GCC 12 warns falsely inside std::regex under the sanitizers).
    const auto key = text.find("\"points\":");
    REQUIRE(key != std::string::npos);
    CHECK(c.points.size() == std::stoul(text.substr(text.find_first_of("0123456789", key))));
    REQUIRE(c.viewpoint.has_value());
    CHECK((c.viewpoint->position - Eigen::Vector3d(-0.06, 0.0, 0.36)).norm() < 1e-9);  // the iCub's eyes
    // Objects rest on a table at z = -0.10 m about 0.3 m in front of the robot (negative x).
    const auto b = bounds(c);
    CHECK(b.min().z() > -0.11f);
    CHECK(b.max().x() < -0.1f);
    ++views;
  }
  CHECK(views >= 18);
}
