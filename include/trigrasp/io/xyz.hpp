// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Plain-text point clouds (no dependency): one point per line, "x y z" and optionally more
// columns, separated by spaces, tabs or commas; '#' starts a comment; blank lines are skipped.
// With `normals_in_columns_4_to_6` the next three columns are read as a normal. Every data line
// must have the same number of columns. Points with a NaN/Inf coordinate are dropped and counted.
// Errors throw std::runtime_error naming the file and the line.
#pragma once

#include "cloud_file.hpp"

#include <charconv>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string_view>

namespace trigrasp::io {

struct XyzOptions {
  bool normals_in_columns_4_to_6 = false;
};

/// Most numbers an XYZ line may hold (x y z, a normal, colours and a few more in practice).
inline constexpr std::size_t kMaxXyzColumns = 1024;

inline CloudFile parse_xyz(std::string_view text, const XyzOptions& options = {}, const std::string& where = "<memory>") {
  CloudFile out;
  out.fields = {"x", "y", "z"};
  if (options.normals_in_columns_4_to_6) out.fields.insert(out.fields.end(), {"nx", "ny", "nz"});
  std::size_t pos = 0, line_no = 0, columns = 0, rows = 0;
  std::vector<double> v;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    v.clear();
    std::size_t p = 0;
    while (p < line.size()) {
      while (p < line.size() && (line[p] == ' ' || line[p] == '\t' || line[p] == ',' || line[p] == '\r')) ++p;
      if (p >= line.size()) break;
      std::size_t q = p;
      while (q < line.size() && line[q] != ' ' && line[q] != '\t' && line[q] != ',' && line[q] != '\r') ++q;
      std::string_view t = line.substr(p, q - p);
      if (!t.empty() && t.front() == '+') t.remove_prefix(1);
      double x = 0.0;
      const auto r = std::from_chars(t.data(), t.data() + t.size(), x);
      if (r.ec != std::errc() || r.ptr != t.data() + t.size())
        detail::io_error("read_xyz", where, "line " + std::to_string(line_no) + ": bad number '" + std::string(line.substr(p, q - p)) + "'");
      v.push_back(x);
      if (v.size() > kMaxXyzColumns)
        detail::io_error("read_xyz", where, "line " + std::to_string(line_no) + " has more than " + std::to_string(kMaxXyzColumns) + " columns");
      p = q;
    }
    if (v.empty()) continue;
    const std::size_t need = options.normals_in_columns_4_to_6 ? 6 : 3;
    if (v.size() < need)
      detail::io_error("read_xyz", where, "line " + std::to_string(line_no) + " has " + std::to_string(v.size()) + " columns, at least " + std::to_string(need) + " are needed");
    if (columns == 0) columns = v.size();
    if (v.size() != columns)
      detail::io_error("read_xyz", where, "line " + std::to_string(line_no) + " has " + std::to_string(v.size()) + " columns, the first data line " + std::to_string(columns));
    const Eigen::Vector3d point(v[0], v[1], v[2]);
    if (detail::finite_as_float(point)) {
      out.points.push_back(point.cast<float>());
      out.source_index.push_back(rows);
      if (options.normals_in_columns_4_to_6) out.normals.emplace_back(float(v[3]), float(v[4]), float(v[5]));
    } else {
      ++out.dropped_non_finite;
    }
    ++rows;
  }
  out.width = rows;
  return out;
}

inline CloudFile read_xyz(const std::string& path, const XyzOptions& options = {}) {
  const std::string text = read_input_file("read_xyz", path);
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) detail::io_error("read_xyz", path, "empty file");
  return parse_xyz(text, options, path);
}

inline std::string format_xyz(const CloudFile& cloud) {
  std::ostringstream os;
  os.precision(9);
  const bool normals = !cloud.normals.empty();
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    os << cloud.points[i].x() << ' ' << cloud.points[i].y() << ' ' << cloud.points[i].z();
    if (normals) os << ' ' << cloud.normals[i].x() << ' ' << cloud.normals[i].y() << ' ' << cloud.normals[i].z();
    os << '\n';
  }
  return os.str();
}

}  // namespace trigrasp::io
