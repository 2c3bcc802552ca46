// PCD reader and writer: round trips in all three encodings, organised clouds with NaN pixels,
// and every kind of broken file (empty, wrong magic, truncated, lying header, corrupt LZF).
#include <trigrasp/io/pcd.hpp>

#include <doctest/doctest.h>

#include <limits>
#include <string>

using trigrasp::io::CloudFile;
using trigrasp::io::PcdEncoding;

namespace {

CloudFile sample_cloud(bool normals, bool colour) {
  CloudFile c;
  for (int i = 0; i < 257; ++i) {
    const float t = static_cast<float>(i);
    c.points.emplace_back(0.001f * t, -0.5f + 1e-7f * t * t, 0.3f + std::sin(t));
    if (normals) c.normals.emplace_back(Eigen::Vector3f(std::cos(t), std::sin(t), 0.5f).normalized());
    if (colour) {
      c.rgb.push_back(static_cast<std::uint32_t>(i * 65537) & 0x00FFFFFFu);
      c.labels.push_back(static_cast<std::uint32_t>(i % 7));
    }
  }
  trigrasp::io::Viewpoint vp;
  vp.position = Eigen::Vector3d(-0.06, 0.0, 0.36);
  vp.orientation = Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5);
  c.viewpoint = vp;
  return c;
}

std::string replace_once(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("PCD round trip: every encoding gives back the same points, normals, colours, labels and viewpoint") {
  for (const bool extras : {false, true}) {
    const CloudFile original = sample_cloud(extras, extras);
    for (const PcdEncoding e : {PcdEncoding::Ascii, PcdEncoding::Binary, PcdEncoding::BinaryCompressed}) {
      CAPTURE(static_cast<int>(e));
      CAPTURE(extras);
      const CloudFile back = trigrasp::io::parse_pcd(trigrasp::io::format_pcd(original, e));
      REQUIRE(back.points.size() == original.points.size());
      for (std::size_t i = 0; i < original.points.size(); ++i) {
        CHECK(back.points[i] == original.points[i]);  // bit-exact, ascii included (9 digits)
        CHECK(back.source_index[i] == i);
        if (extras) {
          CHECK(back.normals[i] == original.normals[i]);
          CHECK(back.rgb[i] == original.rgb[i]);
          CHECK(back.labels[i] == original.labels[i]);
        }
      }
      CHECK(back.has_normals() == extras);
      CHECK(back.dropped_non_finite == 0);
      REQUIRE(back.viewpoint.has_value());
      CHECK((back.viewpoint->position - original.viewpoint->position).norm() < 1e-15);
      CHECK(back.viewpoint->orientation.angularDistance(original.viewpoint->orientation) < 1e-12);
    }
  }
}

TEST_CASE("PCD: an organised cloud's NaN pixels are dropped and counted (also COUNT > 1 and old headers)") {
  const std::string text =
      "VERSION .7\nFIELDS x y z intensity hist\nSIZE 4 4 4 2 4\nTYPE F F F U F\nCOUNT 1 1 1 1 3\n"
      "WIDTH 3\nHEIGHT 2\nDATA ascii\n"
      "1 2 3 7 0 0 0\nnan nan nan 0 0 0 0\n4 5 6 1 1 1 1\n7 8 9 2 2 2 2\n1 inf 1 0 0 0 0\n0.5 0.25 -1e-3 9 9 9 9\n";
  const CloudFile c = trigrasp::io::parse_pcd(text);
  CHECK(c.width == 3);
  CHECK(c.height == 2);
  CHECK(c.points.size() == 4);
  CHECK(c.dropped_non_finite == 2);
  CHECK(c.source_index == std::vector<std::size_t>{0, 2, 3, 5});
  CHECK(c.points[3] == Eigen::Vector3f(0.5f, 0.25f, -1e-3f));
  CHECK_FALSE(c.viewpoint.has_value());
  CHECK(c.fields.size() == 5);
}

TEST_CASE("PCD: broken files get a clear error, never a crash") {
  const std::string good = trigrasp::io::format_pcd(sample_cloud(false, false), PcdEncoding::BinaryCompressed);
  const std::string good_binary = trigrasp::io::format_pcd(sample_cloud(false, false), PcdEncoding::Binary);
  const std::string good_ascii = trigrasp::io::format_pcd(sample_cloud(false, false), PcdEncoding::Ascii);
  auto fails_with = [](const std::string& bytes, const std::string& what) {
    CAPTURE(what);
    try {
      (void)trigrasp::io::parse_pcd(bytes, "test.pcd");
      FAIL("no error");
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      CAPTURE(msg);
      CHECK(msg.find("test.pcd") != std::string::npos);
      CHECK(msg.find(what) != std::string::npos);
    }
  };
  fails_with("", "not a PCD file");
  fails_with("ply\nformat ascii 1.0\nend_header\n", "not a PCD header line");
  fails_with(good.substr(0, good.size() - 10), "truncated");
  fails_with(good_binary.substr(0, good_binary.size() - 1), "truncated");
  fails_with(good_ascii.substr(0, good_ascii.size() - 40), "truncated");  // drops whole lines (and cuts one)
  fails_with(replace_once(good_binary, "POINTS 257", "POINTS 300"), "POINTS (300) is not WIDTH x HEIGHT");
  fails_with(replace_once(replace_once(good_binary, "POINTS 257", "POINTS 300"), "WIDTH 257", "WIDTH 300"), "truncated");
  fails_with(replace_once(replace_once(good, "POINTS 257", "POINTS 200"), "WIDTH 257", "WIDTH 200"), "uncompressed size");
  fails_with(replace_once(good_ascii, "POINTS 257", "POINTS 256").replace(good_ascii.find("WIDTH 257"), 9, "WIDTH 256"),
             "over-long");
  // An ascii header promising half a billion points over one data line: "truncated", without
  // first reserving gigabytes for them (found by the readers fuzzer).
  fails_with("VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 555555553\nHEIGHT 1\nDATA ascii\n0 0 1\n", "truncated");
  fails_with(replace_once(good, "SIZE 4 4 4", "SIZE 4 4 3"), "impossible SIZE");
  fails_with(replace_once(good, "TYPE F F F", "TYPE F F Q"), "TYPE must be");
  fails_with(replace_once(good, "FIELDS x y z", "FIELDS x y w"), "no 'z' field");
  fails_with(replace_once(good, "SIZE 4 4 4", "SIZE 4 4"), "different lengths");
  fails_with(replace_once(good, "DATA binary_compressed", "DATA zip"), "unknown DATA encoding");
  fails_with(replace_once(good_ascii, "\n0 -0.5", "\n0 -0.5 1"), "values");
  fails_with(replace_once(good_ascii, "\n0 -0.5", "\n0 -0.5x"), "bad number");
  fails_with(replace_once(good, "WIDTH 257", "WIDTH 99999999999999999"), "sane point count");
  {
    std::string corrupt = good;  // keep the sizes, scramble the LZF stream
    const std::size_t data = corrupt.find("binary_compressed\n") + 18 + 8;
    for (std::size_t i = data; i < corrupt.size(); i += 3) corrupt[i] = static_cast<char>(0xFF);
    fails_with(corrupt, "LZF data");
  }
  CHECK_THROWS_AS((void)trigrasp::io::read_pcd("/nonexistent/cloud.pcd"), std::runtime_error);
}
