// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// One reader for every cloud format trigrasp knows (PCD, PLY, XYZ), chosen by the file's
// content: a PLY file starts with the line "ply", a PCD header with one of its keys (after
// any '#' comments), and anything else is read as plain-text XYZ. The name's extension is not
// trusted: `.PLY`, a PCD saved as `.txt` or a file with no extension read the same.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "cloud_file.hpp"
#include "pcd.hpp"
#include "ply.hpp"
#include "xyz.hpp"

namespace trigrasp::io {

enum class CloudFormat : std::uint8_t { Pcd, Ply, Xyz };

inline const char* to_string(CloudFormat f) {
  switch (f) {
    case CloudFormat::Pcd:
      return "PCD";
    case CloudFormat::Ply:
      return "PLY";
    case CloudFormat::Xyz:
      return "XYZ";
  }
  return "unknown";
}

/// The format of a cloud file's bytes (see above).
inline CloudFormat detect_cloud_format(std::string_view bytes) {
  if (bytes.substr(0, 4) == "ply\n" || bytes.substr(0, 5) == "ply\r\n") return CloudFormat::Ply;
  static constexpr std::array<std::string_view, 11> kPcdKeys = {
      "VERSION", "FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    const std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') continue;
    const std::string_view rest = line.substr(first);
    const std::string_view key = rest.substr(0, rest.find_first_of(" \t\r"));
    for (const auto k : kPcdKeys) {
      if (key == k) return CloudFormat::Pcd;
    }
    return CloudFormat::Xyz;
  }
  return CloudFormat::Xyz;
}

/// Parses a cloud file's bytes in whichever format they are (see above); `path` names the
/// source in errors, `xyz` applies when the bytes are plain text.
inline CloudFile parse_cloud(std::string_view bytes, const std::string& path = "<memory>", const XyzOptions& xyz = {}) {
  switch (detect_cloud_format(bytes)) {
    case CloudFormat::Ply:
      return parse_ply(bytes, path);
    case CloudFormat::Pcd:
      return parse_pcd(bytes, path);
    case CloudFormat::Xyz:
      break;
  }
  if (bytes.find_first_not_of(" \t\r\n") == std::string_view::npos) detail::io_error("read_cloud", path, "empty file");
  return parse_xyz(bytes, xyz, path);
}

/// Reads the cloud at `path` in whichever format its content is (see above). Errors throw
/// std::runtime_error naming the path (read_input_file's refusals included: a directory, a
/// device, a file over kMaxInputBytes).
inline CloudFile read_cloud(const std::string& path, const XyzOptions& xyz = {}) {
  return parse_cloud(read_input_file("read_cloud", path), path, xyz);
}

}  // namespace trigrasp::io
