// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// PLY reader and writer (no dependency): formats ascii, binary_little_endian and
// binary_big_endian 1.0. Reads the `vertex` element's x y z (required), nx ny nz (or
// normal_x/y/z), red green blue (packed into rgb) and label; every other element (faces, ...)
// and property, scalar or list, is parsed and skipped, so that a file whose counts do not match
// its data is caught. Vertices with a NaN/Inf coordinate are dropped and counted. Errors throw
// std::runtime_error naming the file and what is wrong.
#pragma once

#include "cloud_file.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>

namespace trigrasp::io {

enum class PlyFormat : std::uint8_t { Ascii, BinaryLittleEndian, BinaryBigEndian };

namespace detail {

struct PlyProperty {
  std::string name;
  int size = 4;          // bytes of a value
  char kind = 'f';       // 'f' float, 'i' signed, 'u' unsigned
  bool list = false;
  int count_size = 1;    // lists: bytes of the count
  char count_kind = 'u';
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

inline bool ply_type(std::string_view t, int& size, char& kind) {
  struct T { const char* a; const char* b; int size; char kind; };
  static constexpr T types[] = {{"char", "int8", 1, 'i'},     {"uchar", "uint8", 1, 'u'},   {"short", "int16", 2, 'i'},
                                {"ushort", "uint16", 2, 'u'}, {"int", "int32", 4, 'i'},     {"uint", "uint32", 4, 'u'},
                                {"float", "float32", 4, 'f'}, {"double", "float64", 8, 'f'}};
  for (const auto& x : types) {
    if (t == x.a || t == x.b) {
      size = x.size;
      kind = x.kind;
      return true;
    }
  }
  return false;
}

inline double ply_binary_value(const unsigned char* p, int size, char kind, bool big_endian) {
  unsigned char b[8];
  std::memcpy(b, p, static_cast<std::size_t>(size));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + size);
  switch (kind) {
    case 'f':
      if (size == 4) { float f; std::memcpy(&f, b, 4); return f; }
      { double d; std::memcpy(&d, b, 8); return d; }
    case 'i':
      if (size == 1) { std::int8_t v; std::memcpy(&v, b, 1); return v; }
      if (size == 2) { std::int16_t v; std::memcpy(&v, b, 2); return v; }
      { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    default:
      if (size == 1) return b[0];
      if (size == 2) { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
      { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
  }
}

}  // namespace detail

/// Most numbers an ASCII PLY data line may hold (its properties and lists' items).
inline constexpr std::size_t kMaxPlyLineValues = 1 << 16;

inline CloudFile parse_ply(std::string_view bytes, const std::string& where = "<memory>") {
  // Header.
  std::size_t pos = 0;
  auto next_line = [&]() -> std::string_view {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) detail::io_error("read_ply", where, "truncated header (no end_header)");
    std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    return line;
  };
  if (bytes.substr(0, 3) != "ply") detail::io_error("read_ply", where, "not a PLY file (no 'ply' magic)");
  next_line();
  PlyFormat format = PlyFormat::Ascii;
  bool have_format = false;
  std::vector<detail::PlyElement> elements;
  for (;;) {
    const std::string_view line = next_line();
    std::istringstream in{std::string(line)};
    std::string key;
    in >> key;
    if (key.empty() || key == "comment" || key == "obj_info") continue;
    if (key == "end_header") break;
    if (key == "format") {
      std::string f, version;
      in >> f >> version;
      if (f == "ascii") format = PlyFormat::Ascii;
      else if (f == "binary_little_endian") format = PlyFormat::BinaryLittleEndian;
      else if (f == "binary_big_endian") format = PlyFormat::BinaryBigEndian;
      else detail::io_error("read_ply", where, "unknown format '" + f + "'");
      have_format = true;
    } else if (key == "element") {
      detail::PlyElement e;
      long long count = -1;
      in >> e.name >> count;
      if (!in || count < 0 || count > (1LL << 34)) detail::io_error("read_ply", where, "bad element line '" + std::string(line) + "'");
      e.count = static_cast<std::size_t>(count);
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) detail::io_error("read_ply", where, "property before any element");
      detail::PlyProperty p;
      std::string type;
      in >> type;
      if (type == "list") {
        std::string count_type, value_type;
        in >> count_type >> value_type >> p.name;
        p.list = true;
        if (!detail::ply_type(count_type, p.count_size, p.count_kind) || p.count_kind == 'f' ||
            !detail::ply_type(value_type, p.size, p.kind))
          detail::io_error("read_ply", where, "bad list property '" + std::string(line) + "'");
      } else {
        in >> p.name;
        if (!detail::ply_type(type, p.size, p.kind)) detail::io_error("read_ply", where, "unknown property type '" + type + "'");
      }
      if (p.name.empty()) detail::io_error("read_ply", where, "property without a name");
      elements.back().properties.push_back(p);
    } else {
      detail::io_error("read_ply", where, "not a PLY header line: '" + std::string(line.substr(0, 40)) + "'");
    }
  }
  if (!have_format) detail::io_error("read_ply", where, "no format line");
  const auto vertex = std::find_if(elements.begin(), elements.end(), [](const auto& e) { return e.name == "vertex"; });
  if (vertex == elements.end()) detail::io_error("read_ply", where, "no vertex element");
  auto index_of = [&](std::initializer_list<const char*> names) {
    for (const char* n : names) {
      for (std::size_t k = 0; k < vertex->properties.size(); ++k)
        if (vertex->properties[k].name == n && !vertex->properties[k].list) return static_cast<int>(k);
    }
    return -1;
  };
  const int ix = index_of({"x"}), iy = index_of({"y"}), iz = index_of({"z"});
  if (ix < 0 || iy < 0 || iz < 0) detail::io_error("read_ply", where, "the vertex element has no x, y and z");
  const int inx = index_of({"nx", "normal_x"}), iny = index_of({"ny", "normal_y"}), inz = index_of({"nz", "normal_z"});
  const int ir = index_of({"red", "r"}), ig = index_of({"green", "g"}), ib = index_of({"blue", "b"});
  const int il = index_of({"label"});

  CloudFile out;
  out.width = vertex->count;
  out.height = 1;
  for (const auto& p : vertex->properties) out.fields.push_back(p.name);
  std::vector<double> values;
  auto keep_vertex = [&](std::size_t i) {
    const Eigen::Vector3d p(values[static_cast<std::size_t>(ix)], values[static_cast<std::size_t>(iy)], values[static_cast<std::size_t>(iz)]);
    if (!detail::finite_as_float(p)) {
      ++out.dropped_non_finite;
      return;
    }
    out.points.push_back(p.cast<float>());
    out.source_index.push_back(i);
    if (inx >= 0 && iny >= 0 && inz >= 0)
      out.normals.emplace_back(float(values[static_cast<std::size_t>(inx)]), float(values[static_cast<std::size_t>(iny)]),
                               float(values[static_cast<std::size_t>(inz)]));
    if (ir >= 0 && ig >= 0 && ib >= 0) {
      // NaN fails both clamp comparisons and would pass through: it reads as 0.
      auto c = [&](int k) { return detail::to_uint32_or_zero(std::clamp(values[static_cast<std::size_t>(k)], 0.0, 255.0)); };
      out.rgb.push_back((c(ir) << 16) | (c(ig) << 8) | c(ib));
    }
    if (il >= 0) out.labels.push_back(detail::to_uint32_or_zero(values[static_cast<std::size_t>(il)]));
  };

  if (format == PlyFormat::Ascii) {
    std::size_t line_no = 0;
    auto next_data_line = [&]() {
      for (;;) {
        if (pos >= bytes.size()) detail::io_error("read_ply", where, "truncated: fewer data lines than the header's element counts");
        std::size_t end = bytes.find('\n', pos);
        if (end == std::string_view::npos) end = bytes.size();
        std::string_view line = bytes.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
        if (line.find_first_not_of(" \t\r") != std::string_view::npos) return line;
      }
    };
    for (const auto& e : elements) {
      for (std::size_t i = 0; i < e.count; ++i) {
        const std::string_view line = next_data_line();
        std::vector<double> tokens;
        std::size_t p = 0;
        while (p < line.size()) {
          while (p < line.size() && (line[p] == ' ' || line[p] == '\t' || line[p] == '\r')) ++p;
          if (p >= line.size()) break;
          std::size_t q = p;
          while (q < line.size() && line[q] != ' ' && line[q] != '\t' && line[q] != '\r') ++q;
          double v = 0.0;
          std::string_view t = line.substr(p, q - p);
          if (!t.empty() && t.front() == '+') t.remove_prefix(1);
          const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
          if (r.ec != std::errc() || r.ptr != t.data() + t.size())
            detail::io_error("read_ply", where, "data line " + std::to_string(line_no) + ": bad number '" + std::string(line.substr(p, q - p)) + "'");
          tokens.push_back(v);
          if (tokens.size() > kMaxPlyLineValues)
            detail::io_error("read_ply", where, "data line " + std::to_string(line_no) + " has more than " + std::to_string(kMaxPlyLineValues) + " numbers");
          p = q;
        }
        // Walk the properties over the tokens (lists carry their own count).
        std::size_t t = 0;
        values.assign(e.properties.size(), 0.0);
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
          if (t >= tokens.size()) detail::io_error("read_ply", where, "data line " + std::to_string(line_no) + " has too few values for element '" + e.name + "'");
          if (e.properties[k].list) {
            const double n = tokens[t++];
            if (!(n >= 0.0 && n <= 1e6) || t + static_cast<std::size_t>(n) > tokens.size())
              detail::io_error("read_ply", where, "data line " + std::to_string(line_no) + ": a list count does not match its values");
            t += static_cast<std::size_t>(n);
          } else {
            values[k] = tokens[t++];
          }
        }
        if (t != tokens.size()) detail::io_error("read_ply", where, "data line " + std::to_string(line_no) + " has more values than element '" + e.name + "' declares");
        if (&e == &*vertex) keep_vertex(i);
      }
    }
    if (bytes.substr(std::min(pos, bytes.size())).find_first_not_of(" \t\r\n") != std::string_view::npos)
      detail::io_error("read_ply", where, "more data than the header's element counts");
    return out;
  }

  const bool big = format == PlyFormat::BinaryBigEndian;
  const auto* raw = reinterpret_cast<const unsigned char*>(bytes.data());
  for (const auto& e : elements) {
    // Each record takes at least this many bytes: a count beyond what is left is a lie, found
    // before looping over it (and an element without properties has nothing to read).
    std::size_t least = 0;
    for (const auto& p : e.properties) least += static_cast<std::size_t>(p.list ? p.count_size : p.size);
    if (least == 0) continue;
    if (e.count > (bytes.size() - std::min(pos, bytes.size())) / least)
      detail::io_error("read_ply", where, "truncated: element '" + e.name + "' declares " + std::to_string(e.count) + " records, more than the data holds");
    for (std::size_t i = 0; i < e.count; ++i) {
      values.assign(e.properties.size(), 0.0);
      for (std::size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        if (p.list) {
          if (pos + static_cast<std::size_t>(p.count_size) > bytes.size()) detail::io_error("read_ply", where, "truncated in element '" + e.name + "'");
          const double n = detail::ply_binary_value(raw + pos, p.count_size, p.count_kind, big);
          pos += static_cast<std::size_t>(p.count_size);
          // Checked before any conversion: a negative, NaN or huge count is a broken file.
          const double left = static_cast<double>(bytes.size() - pos) / static_cast<double>(std::max(1, p.size));
          if (!(n >= 0.0 && n <= left)) detail::io_error("read_ply", where, "a list count in element '" + e.name + "' is negative or runs past the end");
          pos += static_cast<std::size_t>(n) * static_cast<std::size_t>(p.size);
        } else {
          if (pos + static_cast<std::size_t>(p.size) > bytes.size()) detail::io_error("read_ply", where, "truncated in element '" + e.name + "'");
          values[k] = detail::ply_binary_value(raw + pos, p.size, p.kind, big);
          pos += static_cast<std::size_t>(p.size);
        }
      }
      if (&e == &*vertex) keep_vertex(i);
    }
  }
  if (pos != bytes.size()) detail::io_error("read_ply", where, "more data than the header's element counts (" + std::to_string(bytes.size() - pos) + " bytes left)");
  return out;
}

inline CloudFile read_ply(const std::string& path) { return parse_ply(read_input_file("read_ply", path), path); }

/// Writes the points (float x y z), normals (nx ny nz) and colours (uchar red green blue) as PLY.
inline std::string format_ply(const CloudFile& cloud, PlyFormat format = PlyFormat::BinaryLittleEndian) {
  const std::size_t n = cloud.points.size();
  if ((!cloud.normals.empty() && cloud.normals.size() != n) || (!cloud.rgb.empty() && cloud.rgb.size() != n))
    throw std::invalid_argument("trigrasp::io::format_ply: normals or rgb have a different count from points");
  std::ostringstream os;
  os << "ply\nformat " << (format == PlyFormat::Ascii ? "ascii" : format == PlyFormat::BinaryLittleEndian ? "binary_little_endian" : "binary_big_endian")
     << " 1.0\ncomment written by trigrasp\nelement vertex " << n << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (!cloud.normals.empty()) os << "property float nx\nproperty float ny\nproperty float nz\n";
  if (!cloud.rgb.empty()) os << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  os << "end_header\n";
  std::string out = os.str();
  const bool big = format == PlyFormat::BinaryBigEndian;
  auto put_float = [&](float f) {
    unsigned char b[4];
    std::memcpy(b, &f, 4);
    if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + 4);
    out.append(reinterpret_cast<const char*>(b), 4);
  };
  std::ostringstream text;
  text.precision(9);
  for (std::size_t i = 0; i < n; ++i) {
    std::array<float, 6> f{cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(), 0, 0, 0};
    const int nf = cloud.normals.empty() ? 3 : 6;
    if (!cloud.normals.empty()) {
      f[3] = cloud.normals[i].x();
      f[4] = cloud.normals[i].y();
      f[5] = cloud.normals[i].z();
    }
    if (format == PlyFormat::Ascii) {
      for (int k = 0; k < nf; ++k) text << (k ? " " : "") << f[static_cast<std::size_t>(k)];
      if (!cloud.rgb.empty()) text << ' ' << ((cloud.rgb[i] >> 16) & 255u) << ' ' << ((cloud.rgb[i] >> 8) & 255u) << ' ' << (cloud.rgb[i] & 255u);
      text << '\n';
    } else {
      for (int k = 0; k < nf; ++k) put_float(f[static_cast<std::size_t>(k)]);
      if (!cloud.rgb.empty()) {
        const char c[3] = {char((cloud.rgb[i] >> 16) & 255u), char((cloud.rgb[i] >> 8) & 255u), char(cloud.rgb[i] & 255u)};
        out.append(c, 3);
      }
    }
  }
  return format == PlyFormat::Ascii ? out + text.str() : out;
}

}  // namespace trigrasp::io
