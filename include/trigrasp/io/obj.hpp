// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A Wavefront OBJ triangle-mesh reader (no dependency). Reads `v x y z` vertices and `f`
// faces in every index form (`a`, `a/b`, `a//c`, `a/b/c`, negative = relative); polygons are
// fanned into triangles. Everything else (normals, texture coordinates, groups, materials,
// a missing .mtl) is ignored. Units are the file's (the YCB meshes are in metres).
// Errors (unreadable file, malformed numbers, indices out of range, no triangles) throw
// std::runtime_error with the file name and line.
#pragma once

#include "cloud_file.hpp"

#include <Eigen/Core>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace trigrasp::io {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;  ///< vertex indices, counter-clockwise seen from outside (as stored)

  /// Signed volume (positive when the triangles wind counter-clockwise seen from outside).
  double signed_volume() const {
    double v = 0.0;
    for (const auto& t : triangles) v += vertices[t[0]].dot(vertices[t[1]].cross(vertices[t[2]])) / 6.0;
    return v;
  }
  /// Unit normal of triangle k, by its winding (zero for a degenerate triangle).
  Eigen::Vector3d face_normal(std::size_t k) const {
    const auto& t = triangles[k];
    const Eigen::Vector3d n = (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]);
    const double len = n.norm();
    return len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
  }
  double face_area(std::size_t k) const {
    const auto& t = triangles[k];
    return 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  }
};

namespace detail {
[[noreturn]] inline void obj_error(const std::string& where, std::size_t line, const std::string& what) {
  throw std::runtime_error("trigrasp::io::read_obj: " + where + ":" + std::to_string(line) + ": " + what);
}
}  // namespace detail

/// Parses OBJ text; `where` names the source in error messages.
inline TriangleMesh parse_obj(std::istream& in, const std::string& where = "<stream>") {
  TriangleMesh mesh;
  std::string line;
  std::size_t line_no = 0;
  std::vector<int> face;
  while (std::getline(in, line)) {
    ++line_no;
    std::istringstream ls(line);
    std::string tag;
    if (!(ls >> tag)) continue;
    if (tag == "v") {
      Eigen::Vector3d p;
      if (!(ls >> p.x() >> p.y() >> p.z()) || !p.allFinite()) detail::obj_error(where, line_no, "bad vertex");
      mesh.vertices.push_back(p);
    } else if (tag == "f") {
      face.clear();
      std::string token;
      while (ls >> token) {
        const std::string_view idx(token.data(), token.find('/') == std::string::npos ? token.size() : token.find('/'));
        long long value = 0;
        const auto [ptr, ec] = std::from_chars(idx.data(), idx.data() + idx.size(), value);
        if (ec != std::errc() || ptr != idx.data() + idx.size() || value == 0) {
          detail::obj_error(where, line_no, "bad face index '" + token + "'");
        }
        const long long n = static_cast<long long>(mesh.vertices.size());
        const long long zero_based = value > 0 ? value - 1 : n + value;
        if (zero_based < 0 || zero_based >= n) {
          detail::obj_error(where, line_no, "face index " + token + " outside the " + std::to_string(n) + " vertices so far");
        }
        face.push_back(static_cast<int>(zero_based));
      }
      if (face.size() < 3) detail::obj_error(where, line_no, "a face needs at least 3 vertices");
      for (std::size_t k = 1; k + 1 < face.size(); ++k) mesh.triangles.emplace_back(face[0], face[k], face[k + 1]);
    }
  }
  if (mesh.triangles.empty()) detail::obj_error(where, line_no, "no triangles");
  return mesh;
}

/// Reads an OBJ file.
inline TriangleMesh read_obj(const std::string& path) {
  std::istringstream in(read_input_file("read_obj", path));
  return parse_obj(in, path);
}

}  // namespace trigrasp::io
