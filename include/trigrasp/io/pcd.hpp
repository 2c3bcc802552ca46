// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// PCD (Point Cloud Library) reader and writer: DATA ascii, binary and binary_compressed (LZF,
// through Debian's liblzf: link trigrasp::io). Header versions 0.5-0.7 (`VERSION .7` too);
// COUNT defaults to 1, POINTS to WIDTH*HEIGHT, VIEWPOINT to the identity pose.
// Reads x y z (required), normal_x/y/z, rgb or rgba (packed, float or integer typed) and label;
// other fields are skipped. Points with a NaN/Inf coordinate are dropped and counted.
// Every inconsistency between the header and the data (missing keys, sizes that do not match the
// type, counts that do not match the data, truncated or over-long data, a failed decompression)
// throws std::runtime_error naming the file and what is wrong; nothing reads out of bounds, and
// every size is checked in 64-bit arithmetic against the data actually there before anything is
// allocated for it. A coordinate that is finite as a double but not as a float (1e39) counts as
// non-finite.
#pragma once

#include "cloud_file.hpp"
#include "output_file.hpp"

#include <lzf.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string_view>

namespace trigrasp::io {

enum class PcdEncoding : std::uint8_t { Ascii, Binary, BinaryCompressed };

namespace detail {

struct PcdField {
  std::string name;
  std::size_t size = 0;   // bytes per element
  char type = 'F';        // F float, I signed, U unsigned
  std::size_t count = 1;  // elements
  std::size_t offset = 0; // bytes from the start of a point record (binary)
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::size_t width = 0, height = 1, points = 0;
  bool has_width = false, has_points = false;
  std::optional<Viewpoint> viewpoint;
  PcdEncoding encoding = PcdEncoding::Ascii;
  std::size_t record_bytes = 0;  // bytes per point (binary)
  std::size_t record_values = 0; // numbers per point (ascii)

  int find(std::string_view name) const {
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
};

/// Most fields a PCD header may declare (PCL's own clouds have a few dozen).
inline constexpr std::size_t kMaxPcdFields = 65536;

/// The whitespace-separated tokens of `s`, at most `max_tokens` + 1 of them (one more than
/// allowed tells the caller there are too many, without storing a hostile line's every token).
inline std::vector<std::string_view> split_ws(std::string_view s, std::size_t max_tokens = kMaxPcdFields + 1) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size() && out.size() <= max_tokens) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != '\r') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

/// The number of bytes an LZF stream (liblzf's format) expands to, or SIZE_MAX when it is
/// malformed (a back-reference before the start, a run past the end): one pass, no output.
inline std::size_t lzf_output_length(const unsigned char* in, std::size_t size) {
  std::size_t i = 0, out = 0;
  while (i < size) {
    const unsigned ctrl = in[i++];
    if (ctrl < 32) {  // a literal run of ctrl + 1 bytes
      if (size - i < ctrl + 1) return std::numeric_limits<std::size_t>::max();
      i += ctrl + 1;
      out += ctrl + 1;
      continue;
    }
    std::size_t length = ctrl >> 5;  // a back-reference of length + 2 bytes
    if (length == 7) {
      if (i >= size) return std::numeric_limits<std::size_t>::max();
      length += in[i++];
    }
    if (i >= size) return std::numeric_limits<std::size_t>::max();
    const std::size_t offset = ((ctrl & 0x1fU) << 8) + in[i++] + 1;
    if (offset > out) return std::numeric_limits<std::size_t>::max();
    out += length + 2;
  }
  return out;
}

inline bool parse_size(std::string_view s, std::size_t& v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Parses a decimal number; also "nan", "inf" (either sign), which std::from_chars accepts.
inline bool parse_double(std::string_view s, double& v) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

/// Reads the header from `text`; `data_start` receives the offset of the first data byte.
inline PcdHeader parse_pcd_header(std::string_view text, const std::string& where, std::size_t& data_start) {
  PcdHeader h;
  std::vector<std::size_t> sizes, counts;
  std::vector<char> types;
  std::size_t pos = 0;
  bool have_data = false, have_fields = false;
  while (pos < text.size() && !have_data) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = std::min(end + 1, text.size());
    const auto tok = split_ws(line);
    if (tok.empty() || tok[0].front() == '#') continue;
    const std::string_view key = tok[0];
    auto sizes_of = [&](std::vector<std::size_t>& out) {
      out.clear();
      for (std::size_t i = 1; i < tok.size(); ++i) {
        std::size_t v = 0;
        if (!parse_size(tok[i], v)) io_error("read_pcd", where, "bad number '" + std::string(tok[i]) + "' in " + std::string(key));
        out.push_back(v);
      }
    };
    if (key == "VERSION") {
    } else if (key == "FIELDS" || key == "COLUMNS") {
      if (tok.size() - 1 > kMaxPcdFields) io_error("read_pcd", where, "more than " + std::to_string(kMaxPcdFields) + " FIELDS");
      h.fields.clear();
      for (std::size_t i = 1; i < tok.size(); ++i) h.fields.push_back(PcdField{std::string(tok[i])});
      have_fields = true;
    } else if (key == "SIZE") {
      sizes_of(sizes);
    } else if (key == "COUNT") {
      sizes_of(counts);
    } else if (key == "TYPE") {
      types.clear();
      for (std::size_t i = 1; i < tok.size(); ++i) {
        if (tok[i].size() != 1 || (tok[i][0] != 'F' && tok[i][0] != 'I' && tok[i][0] != 'U'))
          io_error("read_pcd", where, "TYPE must be F, I or U, not '" + std::string(tok[i]) + "'");
        types.push_back(tok[i][0]);
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      std::size_t v = 0;
      if (tok.size() != 2 || !parse_size(tok[1], v)) io_error("read_pcd", where, "bad " + std::string(key) + " line");
      if (key == "WIDTH") { h.width = v; h.has_width = true; }
      else if (key == "HEIGHT") h.height = v;
      else { h.points = v; h.has_points = true; }
    } else if (key == "VIEWPOINT") {
      std::array<double, 7> v{};
      if (tok.size() != 8) io_error("read_pcd", where, "VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
      for (int i = 0; i < 7; ++i) {
        if (!parse_double(tok[static_cast<std::size_t>(i) + 1], v[static_cast<std::size_t>(i)]) || !std::isfinite(v[static_cast<std::size_t>(i)]))
          io_error("read_pcd", where, "bad VIEWPOINT number");
      }
      Viewpoint vp;
      vp.position = Eigen::Vector3d(v[0], v[1], v[2]);
      Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      if (q.norm() < 1e-9) io_error("read_pcd", where, "VIEWPOINT quaternion is zero");
      vp.orientation = q.normalized();
      h.viewpoint = vp;
    } else if (key == "DATA") {
      if (tok.size() != 2) io_error("read_pcd", where, "bad DATA line");
      if (tok[1] == "ascii") h.encoding = PcdEncoding::Ascii;
      else if (tok[1] == "binary") h.encoding = PcdEncoding::Binary;
      else if (tok[1] == "binary_compressed") h.encoding = PcdEncoding::BinaryCompressed;
      else io_error("read_pcd", where, "unknown DATA encoding '" + std::string(tok[1]) + "'");
      have_data = true;
    } else {
      io_error("read_pcd", where, "not a PCD header line: '" + std::string(line.substr(0, 40)) + "'");
    }
  }
  if (!have_fields || !have_data) io_error("read_pcd", where, "not a PCD file (no FIELDS or DATA line in the header)");
  const std::size_t nf = h.fields.size();
  if (nf == 0) io_error("read_pcd", where, "FIELDS is empty");
  if (sizes.size() != nf || types.size() != nf) io_error("read_pcd", where, "FIELDS, SIZE and TYPE have different lengths");
  if (!counts.empty() && counts.size() != nf) io_error("read_pcd", where, "FIELDS and COUNT have different lengths");
  if (!h.has_width) io_error("read_pcd", where, "no WIDTH");
  for (std::size_t i = 0; i < nf; ++i) {
    PcdField& f = h.fields[i];
    f.size = sizes[i];
    f.type = types[i];
    f.count = counts.empty() ? 1 : counts[i];
    const bool ok = f.type == 'F' ? (f.size == 4 || f.size == 8) : (f.size == 1 || f.size == 2 || f.size == 4 || f.size == 8);
    if (!ok || f.count == 0 || f.count > 1u << 20)
      io_error("read_pcd", where, "field '" + f.name + "' has an impossible SIZE/TYPE/COUNT");
    f.offset = h.record_bytes;
    h.record_bytes = checked_sum("read_pcd", where, h.record_bytes, f.size * f.count, "the point record's size");
    h.record_values = checked_sum("read_pcd", where, h.record_values, f.count, "the point record's value count");
  }
  constexpr std::size_t kMaxPoints = std::size_t{1} << 34;
  if (h.height == 0 || h.width > kMaxPoints || h.height > kMaxPoints)
    io_error("read_pcd", where, "WIDTH x HEIGHT is not a sane point count");
  const std::size_t declared = checked_product("read_pcd", where, h.width, h.height, "WIDTH x HEIGHT");
  if (declared > kMaxPoints) io_error("read_pcd", where, "WIDTH x HEIGHT (" + std::to_string(declared) + ") is not a sane point count");
  if (!h.has_points) h.points = declared;
  if (h.points != declared)
    io_error("read_pcd", where, "POINTS (" + std::to_string(h.points) + ") is not WIDTH x HEIGHT (" + std::to_string(declared) + ")");
  for (const char* c : {"x", "y", "z"}) {
    if (h.find(c) < 0) io_error("read_pcd", where, std::string("no '") + c + "' field");
  }
  data_start = pos;
  return h;
}

/// One element of a binary field as a double, and its raw 32 bits (for packed rgb).
inline double binary_value(const unsigned char* p, char type, std::size_t size) {
  switch (type) {
    case 'F':
      if (size == 4) { float f; std::memcpy(&f, p, 4); return f; }
      { double d; std::memcpy(&d, p, 8); return d; }
    case 'I':
      switch (size) {
        case 1: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
        case 2: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
        case 4: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
        default: { std::int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      }
    default:
      switch (size) {
        case 1: return *p;
        case 2: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
        case 4: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
        default: { std::uint64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      }
  }
}
inline std::uint32_t packed_rgb(const unsigned char* p, const PcdField& f) {
  if (f.size == 4) { std::uint32_t v; std::memcpy(&v, p, 4); return v & 0x00FFFFFFu; }
  return to_uint32_or_zero(binary_value(p, f.type, f.size)) & 0x00FFFFFFu;
}
inline std::uint32_t packed_rgb(double value, const PcdField& f) {
  if (f.type == 'F' && f.size == 4) return std::bit_cast<std::uint32_t>(static_cast<float>(value)) & 0x00FFFFFFu;
  return to_uint32_or_zero(value) & 0x00FFFFFFu;
}

/// Fills `out` from per-point accessors; `value(field, point)` gives the field's first element.
template <class Value, class Rgb>
void fill_cloud(const PcdHeader& h, CloudFile& out, Value value, Rgb rgb) {
  const int fx = h.find("x"), fy = h.find("y"), fz = h.find("z");
  const int nx = h.find("normal_x"), ny = h.find("normal_y"), nz = h.find("normal_z");
  const bool normals = nx >= 0 && ny >= 0 && nz >= 0;
  int frgb = h.find("rgb");
  if (frgb < 0) frgb = h.find("rgba");
  const int flabel = h.find("label");
  out.points.reserve(h.points);  // the callers checked that the data holds h.points records
  for (std::size_t i = 0; i < h.points; ++i) {
    const Eigen::Vector3d p(value(fx, i), value(fy, i), value(fz, i));
    if (!finite_as_float(p)) {
      ++out.dropped_non_finite;
      continue;
    }
    out.points.push_back(p.cast<float>());
    out.source_index.push_back(i);
    if (normals) out.normals.emplace_back(float(value(nx, i)), float(value(ny, i)), float(value(nz, i)));
    if (frgb >= 0) out.rgb.push_back(rgb(frgb, i));
    if (flabel >= 0) {
      const double l = value(flabel, i);
      out.labels.push_back(to_uint32_or_zero(l));
    }
  }
}

}  // namespace detail

/// Parses PCD bytes; `where` names the source in error messages.
inline CloudFile parse_pcd(std::string_view bytes, const std::string& where = "<memory>") {
  std::size_t data_start = 0;
  const detail::PcdHeader h = detail::parse_pcd_header(bytes, where, data_start);
  CloudFile out;
  out.width = h.width;
  out.height = h.height;
  out.viewpoint = h.viewpoint;
  for (const auto& f : h.fields) out.fields.push_back(f.name);
  const std::string_view data = bytes.substr(data_start);

  if (h.encoding == PcdEncoding::Ascii) {
    // Parse all numbers first (so that a short or over-long file fails before any point is kept).
    // The data lines are counted before anything is allocated: a header may promise far more
    // points than the file has, and the values are then reserved exactly.
    std::size_t lines = 0;
    for (std::size_t pos = 0; pos < data.size();) {
      std::size_t end = data.find('\n', pos);
      if (end == std::string_view::npos) end = data.size();
      if (data.substr(pos, end - pos).find_first_not_of(" \t\r") != std::string_view::npos) ++lines;
      pos = end + 1;
    }
    if (lines > h.points) detail::io_error("read_pcd", where, "over-long: " + std::to_string(lines) + " data lines, POINTS says " + std::to_string(h.points));
    if (lines < h.points) detail::io_error("read_pcd", where, "truncated: " + std::to_string(lines) + " data lines, POINTS says " + std::to_string(h.points));
    std::vector<double> values;
    values.reserve(detail::checked_product("read_pcd", where, lines, h.record_values, "the data lines x the values per point"));
    std::size_t pos = 0, line_no = 0;
    while (pos < data.size()) {
      std::size_t end = data.find('\n', pos);
      if (end == std::string_view::npos) end = data.size();
      const auto tok = detail::split_ws(data.substr(pos, end - pos), h.record_values);
      pos = end + 1;
      if (tok.empty()) continue;
      ++line_no;
      if (tok.size() != h.record_values)
        detail::io_error("read_pcd", where, "data line " + std::to_string(line_no) + " has " + (tok.size() > h.record_values ? "more than " + std::to_string(h.record_values) : std::to_string(tok.size())) +
                                                " values, the header declares " + std::to_string(h.record_values));
      for (const auto t : tok) {
        double v = 0.0;
        if (!detail::parse_double(t, v))
          detail::io_error("read_pcd", where, "data line " + std::to_string(line_no) + ": bad number '" + std::string(t) + "'");
        values.push_back(v);
      }
    }
    std::vector<std::size_t> first(h.fields.size());
    for (std::size_t f = 0, c = 0; f < h.fields.size(); c += h.fields[f].count, ++f) first[f] = c;
    auto value = [&](int f, std::size_t i) { return values[i * h.record_values + first[static_cast<std::size_t>(f)]]; };
    auto rgb = [&](int f, std::size_t i) { return detail::packed_rgb(value(f, i), h.fields[static_cast<std::size_t>(f)]); };
    detail::fill_cloud(h, out, value, rgb);
    return out;
  }

  const std::size_t payload = detail::checked_product("read_pcd", where, h.points, h.record_bytes, "POINTS x the point record's size");
  const auto* raw = reinterpret_cast<const unsigned char*>(data.data());
  if (h.encoding == PcdEncoding::Binary) {
    // Numbers written as text where bytes were promised (DATA binary over an ASCII body) are
    // refused even when their length happens to be the payload's: binary coordinates whose every
    // byte is a digit, sign, point, 'e', space or newline do not occur in a real cloud.
    const bool all_float = std::all_of(h.fields.begin(), h.fields.end(), [](const auto& f) { return f.type == 'F'; });
    const bool numeric_text = all_float && data.find('\n') != std::string_view::npos && data.find_first_of("0123456789") != std::string_view::npos &&
                              data.find_first_not_of("0123456789.+-eE \t\r\n") == std::string_view::npos;
    if (data.size() == payload && numeric_text)
      detail::io_error("read_pcd", where, "the binary data is numbers written as text: should the header say DATA ascii?");
    if (data.size() != payload) {
      // Text where bytes were promised (DATA binary over an ASCII body) is named as such.
      const bool text = std::all_of(data.begin(), data.end(), [](char c) {
        return c == '\n' || c == '\r' || c == '\t' || (c >= ' ' && c <= '~');
      });
      detail::io_error("read_pcd", where,
                       std::string(data.size() < payload ? "truncated: " : "over-long: ") + std::to_string(data.size()) +
                           " data bytes, the header's POINTS x record size is " + std::to_string(payload) +
                           (text ? " (the data is text: should the header say DATA ascii?)" : ""));
    }
    auto at = [&](int f, std::size_t i) { return raw + i * h.record_bytes + h.fields[static_cast<std::size_t>(f)].offset; };
    auto value = [&](int f, std::size_t i) { const auto& fd = h.fields[static_cast<std::size_t>(f)]; return detail::binary_value(at(f, i), fd.type, fd.size); };
    auto rgb = [&](int f, std::size_t i) { return detail::packed_rgb(at(f, i), h.fields[static_cast<std::size_t>(f)]); };
    detail::fill_cloud(h, out, value, rgb);
    return out;
  }

  // binary_compressed: uint32 compressed size, uint32 uncompressed size, LZF data; the
  // uncompressed bytes hold each field for all points in turn (structure of arrays).
  if (data.size() < 8) detail::io_error("read_pcd", where, "truncated: no compressed-size words");
  std::uint32_t compressed = 0, uncompressed = 0;
  std::memcpy(&compressed, raw, 4);
  std::memcpy(&uncompressed, raw + 4, 4);
  if (uncompressed != payload)
    detail::io_error("read_pcd", where, "the uncompressed size (" + std::to_string(uncompressed) + " bytes) does not match POINTS x record (" +
                                            std::to_string(payload) + ")");
  // Zero bytes after the compressed block are padding (depth-camera clouds saved by PCL have
  // thousands); anything else there is data the header does not account for.
  const std::string_view after_block = data.size() - 8 > compressed ? data.substr(8 + std::size_t{compressed}) : std::string_view{};
  const bool zero_padding = !after_block.empty() && after_block.find_first_not_of('\0') == std::string_view::npos;
  if (data.size() - 8 != compressed && !zero_padding)
    detail::io_error("read_pcd", where,
                     std::string(data.size() - 8 < compressed ? "truncated: " : "over-long: ") + std::to_string(data.size() - 8) +
                         " compressed bytes, the size word says " + std::to_string(compressed));
  // The LZF stream's own length, walked before the output is allocated (one pass, no output):
  // a size word claiming more than the stream holds is refused before it is allocated.
  if (detail::lzf_output_length(raw + 8, compressed) != uncompressed)
    detail::io_error("read_pcd", where, "the LZF data do not expand to the uncompressed size (" + std::to_string(uncompressed) + " bytes)");
  std::vector<unsigned char> soa(payload);
  if (payload > 0) {
    const unsigned got = lzf_decompress(raw + 8, compressed, soa.data(), static_cast<unsigned>(payload));
    if (got != payload) detail::io_error("read_pcd", where, "LZF decompression failed or gave the wrong size");
  }
  std::vector<std::size_t> base(h.fields.size());
  for (std::size_t f = 0, b = 0; f < h.fields.size(); ++f) {
    base[f] = b;
    b += h.fields[f].size * h.fields[f].count * h.points;
  }
  auto at = [&](int f, std::size_t i) {
    const auto& fd = h.fields[static_cast<std::size_t>(f)];
    return soa.data() + base[static_cast<std::size_t>(f)] + i * fd.size * fd.count;
  };
  auto value = [&](int f, std::size_t i) { const auto& fd = h.fields[static_cast<std::size_t>(f)]; return detail::binary_value(at(f, i), fd.type, fd.size); };
  auto rgb = [&](int f, std::size_t i) { return detail::packed_rgb(at(f, i), h.fields[static_cast<std::size_t>(f)]); };
  detail::fill_cloud(h, out, value, rgb);
  return out;
}

/// Reads a PCD file (see parse_pcd).
inline CloudFile read_pcd(const std::string& path) { return parse_pcd(read_input_file("read_pcd", path), path); }

/// Writes `cloud` as PCD 0.7 (x y z as F4, then normal_x/y/z, rgb (F4, packed), label (U4) when
/// present), unorganised (WIDTH = points, HEIGHT = 1), with the viewpoint when set.
inline std::string format_pcd(const CloudFile& cloud, PcdEncoding encoding = PcdEncoding::BinaryCompressed) {
  const std::size_t n = cloud.points.size();
  auto check = [&](std::size_t size, const char* what) {
    if (size != 0 && size != n) throw std::invalid_argument(std::string("trigrasp::io::format_pcd: ") + what + " has a different count from points");
  };
  check(cloud.normals.size(), "normals");
  check(cloud.rgb.size(), "rgb");
  check(cloud.labels.size(), "labels");
  std::vector<std::pair<std::string, char>> cols = {{"x", 'F'}, {"y", 'F'}, {"z", 'F'}};
  if (!cloud.normals.empty()) cols.insert(cols.end(), {{"normal_x", 'F'}, {"normal_y", 'F'}, {"normal_z", 'F'}});
  if (!cloud.rgb.empty()) cols.push_back({"rgb", 'F'});
  if (!cloud.labels.empty()) cols.push_back({"label", 'U'});
  // Raw 32 bits of column c at point i.
  auto bits = [&](std::size_t c, std::size_t i) -> std::uint32_t {
    if (c < 3) return std::bit_cast<std::uint32_t>(cloud.points[i][static_cast<Eigen::Index>(c)]);
    std::size_t k = 3;
    if (!cloud.normals.empty()) {
      if (c < 6) return std::bit_cast<std::uint32_t>(cloud.normals[i][static_cast<Eigen::Index>(c - 3)]);
      k = 6;
    }
    if (!cloud.rgb.empty()) {
      if (c == k) return cloud.rgb[i] & 0x00FFFFFFu;
      ++k;
    }
    return cloud.labels[i];
  };
  std::ostringstream os;
  os << "# .PCD v0.7 - Point Cloud Data file format (written by trigrasp)\nVERSION 0.7\nFIELDS";
  for (const auto& c : cols) os << ' ' << c.first;
  os << "\nSIZE";
  for (std::size_t c = 0; c < cols.size(); ++c) os << " 4";
  os << "\nTYPE";
  for (const auto& c : cols) os << ' ' << c.second;
  os << "\nCOUNT";
  for (std::size_t c = 0; c < cols.size(); ++c) os << " 1";
  const Viewpoint vp = cloud.viewpoint.value_or(Viewpoint{});
  os.precision(17);
  os << "\nWIDTH " << n << "\nHEIGHT 1\nVIEWPOINT " << vp.position.x() << ' ' << vp.position.y() << ' ' << vp.position.z() << ' '
     << vp.orientation.w() << ' ' << vp.orientation.x() << ' ' << vp.orientation.y() << ' ' << vp.orientation.z() << "\nPOINTS " << n
     << "\nDATA " << (encoding == PcdEncoding::Ascii ? "ascii" : encoding == PcdEncoding::Binary ? "binary" : "binary_compressed") << '\n';
  if (encoding == PcdEncoding::Ascii) {
    os.precision(9);  // round-trips a float
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t c = 0; c < cols.size(); ++c) {
        if (c) os << ' ';
        const std::uint32_t b = bits(c, i);
        if (cols[c].second == 'U') os << b;
        else os << std::bit_cast<float>(b);
      }
      os << '\n';
    }
    return os.str();
  }
  std::string out = os.str();
  std::vector<unsigned char> buf(n * cols.size() * 4);
  for (std::size_t c = 0; c < cols.size(); ++c) {
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t b = bits(c, i);
      const std::size_t at = encoding == PcdEncoding::Binary ? (i * cols.size() + c) * 4 : (c * n + i) * 4;
      std::memcpy(buf.data() + at, &b, 4);
    }
  }
  if (encoding == PcdEncoding::Binary) {
    out.append(reinterpret_cast<const char*>(buf.data()), buf.size());
    return out;
  }
  if (buf.size() > std::numeric_limits<std::uint32_t>::max() / 2)
    throw std::invalid_argument("trigrasp::io::format_pcd: too large for binary_compressed (over 2 GB)");
  std::vector<unsigned char> packed(buf.size() + buf.size() / 16 + 64);
  std::uint32_t compressed = buf.empty() ? 0u
                                         : lzf_compress(buf.data(), static_cast<unsigned>(buf.size()), packed.data(),
                                                        static_cast<unsigned>(packed.size()));
  if (!buf.empty() && compressed == 0) throw std::runtime_error("trigrasp::io::format_pcd: LZF compression failed");
  const std::uint32_t uncompressed = static_cast<std::uint32_t>(buf.size());
  char words[8];
  std::memcpy(words, &compressed, 4);
  std::memcpy(words + 4, &uncompressed, 4);
  out.append(words, 8);
  out.append(reinterpret_cast<const char*>(packed.data()), compressed);
  return out;
}

inline void write_pcd(const std::string& path, const CloudFile& cloud, PcdEncoding encoding = PcdEncoding::BinaryCompressed) {
  write_file_atomically(path, format_pcd(cloud, encoding));
}

}  // namespace trigrasp::io
