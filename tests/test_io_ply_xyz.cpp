// PLY and XYZ readers and writers: round trips in every format, faces skipped, and broken files.
#include <trigrasp/io/ply.hpp>
#include <trigrasp/io/xyz.hpp>

#include <doctest/doctest.h>

using trigrasp::io::CloudFile;
using trigrasp::io::PlyFormat;

namespace {
CloudFile sample(bool normals, bool colour) {
  CloudFile c;
  for (int i = 0; i < 300; ++i) {
    const float t = static_cast<float>(i);
    c.points.emplace_back(0.001f * t, std::sin(t), -0.25f + 1e-7f * t * t);
    if (normals) c.normals.emplace_back(Eigen::Vector3f(std::cos(t), 0.3f, std::sin(t)).normalized());
    if (colour) c.rgb.push_back(static_cast<std::uint32_t>(i * 40503) & 0x00FFFFFFu);
  }
  return c;
}
void fails_with(auto parse, const std::string& what) {
  CAPTURE(what);
  try {
    (void)parse();
    FAIL("no error");
  } catch (const std::runtime_error& e) {
    CAPTURE(e.what());
    CHECK(std::string(e.what()).find(what) != std::string::npos);
  }
}
}  // namespace

TEST_CASE("PLY round trip: ascii, binary little and big endian give back points, normals and colours") {
  for (const bool extras : {false, true}) {
    const CloudFile original = sample(extras, extras);
    for (const PlyFormat f : {PlyFormat::Ascii, PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian}) {
      CAPTURE(static_cast<int>(f));
      const CloudFile back = trigrasp::io::parse_ply(trigrasp::io::format_ply(original, f));
      REQUIRE(back.points.size() == original.points.size());
      CHECK(back.points == original.points);
      CHECK(back.normals == original.normals);
      CHECK(back.rgb == original.rgb);
    }
  }
}

TEST_CASE("PLY: faces and unknown properties are skipped, NaN vertices are dropped and counted") {
  const std::string text =
      "ply\nformat ascii 1.0\ncomment a tetrahedron\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
      "property float confidence\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0 1\n1 0 0 1\n0 1 0 1\nnan 0 0 1\n0 0 1 0.5\n3 0 1 2\n4 0 1 2 4\n";
  const CloudFile c = trigrasp::io::parse_ply(text);
  CHECK(c.points.size() == 4);
  CHECK(c.dropped_non_finite == 1);
  CHECK(c.points[3] == Eigen::Vector3f(0, 0, 1));
  CHECK(c.source_index == std::vector<std::size_t>{0, 1, 2, 4});
}

TEST_CASE("PLY: labels and colours outside their integer range read as 0, not as an overflow") {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "property double label\nproperty double red\nproperty double green\nproperty double blue\nend_header\n"
      "0 0 0 4.7e30 nan 300 -5\n1 0 0 -1 1 2 3\n0 1 0 7 255 0 0\n";
  const CloudFile c = trigrasp::io::parse_ply(text);
  REQUIRE(c.points.size() == 3);
  CHECK(c.labels == std::vector<std::uint32_t>{0, 0, 7});
  CHECK(c.rgb == std::vector<std::uint32_t>{0x00FF00u, 0x010203u, 0xFF0000u});
}

TEST_CASE("PLY: broken files get a clear error") {
  const std::string binary = trigrasp::io::format_ply(sample(true, true), PlyFormat::BinaryLittleEndian);
  const std::string ascii = trigrasp::io::format_ply(sample(false, false), PlyFormat::Ascii);
  auto parse = [](std::string s) { return [s] { return trigrasp::io::parse_ply(s, "test.ply"); }; };
  fails_with(parse(""), "no 'ply' magic");
  fails_with(parse("# .PCD v0.7\nVERSION 0.7\n"), "no 'ply' magic");
  fails_with(parse(binary.substr(0, binary.size() - 5)), "truncated");
  fails_with(parse(binary + "xx"), "more data");
  // A binary list whose count is negative (a signed char of -67) or runs past the end.
  const std::string face_header = "ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list char int vertex_indices\nend_header\n";
  fails_with(parse(face_header + std::string(1, static_cast<char>(-67)) + std::string(12, '\0')), "negative or runs past the end");
  fails_with(parse(face_header + std::string(1, static_cast<char>(100)) + std::string(12, '\0')), "negative or runs past the end");
  // Five billion records of an element without properties, or of more than the data holds: no
  // endless loop (found by the readers fuzzer).
  fails_with(parse("ply\nformat binary_big_endian 1.0\nelement extra 5006000600\nelement vertex 1\nproperty float x\n"
                   "property float y\nproperty float z\nend_header\n" + std::string(12, '\0') + "x"), "more data");
  fails_with(parse("ply\nformat binary_big_endian 1.0\nelement vertex 5006000600\nproperty float x\nproperty float y\n"
                   "property float z\nend_header\n" + std::string(12, '\0')), "more than the data holds");
  fails_with(parse(ascii.substr(0, ascii.size() - 30)), "");  // a cut line or a missing one: either error
  fails_with(parse(std::string(ascii).replace(ascii.find("element vertex 300"), 18, "element vertex 301")), "truncated");
  fails_with(parse(std::string(ascii).replace(ascii.find("element vertex 300"), 18, "element vertex 299")), "more data");
  fails_with(parse(std::string(ascii).replace(ascii.find("property float z"), 16, "property float w")), "no x, y and z");
  fails_with(parse(std::string(ascii).replace(ascii.find("format ascii"), 12, "format zipped")), "unknown format");
  fails_with(parse(std::string(ascii).replace(ascii.find("property float x"), 16, "property quad x")), "unknown property type");
  fails_with(parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"), "no end_header");
  CHECK_THROWS_AS((void)trigrasp::io::read_ply("/nonexistent.ply"), std::runtime_error);
}

TEST_CASE("XYZ: round trip, comments, commas, normals, and broken lines") {
  const CloudFile original = sample(true, false);
  const CloudFile back = trigrasp::io::parse_xyz(trigrasp::io::format_xyz(original), {true});
  CHECK(back.points == original.points);
  CHECK(back.normals == original.normals);
  const CloudFile c = trigrasp::io::parse_xyz("# a comment\n\n1,2,3\n4 5 6 # trailing\nnan 0 0\n");
  CHECK(c.points.size() == 2);
  CHECK(c.dropped_non_finite == 1);
  CHECK(c.points[1] == Eigen::Vector3f(4, 5, 6));
  auto parse = [](std::string s) { return [s] { return trigrasp::io::parse_xyz(s, {}, "test.xyz"); }; };
  fails_with(parse("1 2\n"), "at least 3");
  fails_with(parse("1 2 3\n1 2 3 4\n"), "columns, the first data line 3");
  fails_with(parse("1 2 x\n"), "bad number");
  CHECK_THROWS_AS((void)trigrasp::io::read_xyz("/nonexistent.xyz"), std::runtime_error);
}
