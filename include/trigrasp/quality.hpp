// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Grasp quality in wrench space, beyond the paper: the Ferrari-Canny epsilon (the radius of
// the largest ball about the origin inside the convex hull of the primitive wrenches, i.e. the
// L1 grasp wrench space of unit contact forces) and that hull's 6-D volume, as GraspIt! users
// score grasps. Optional: needs qhull (Debian libqhull-dev), CMake target trigrasp::quality.
//
// Thread safety: every call owns its qhull state (the reentrant libqhull_r), so calls may run
// on many threads at once.
#pragma once

#include "force_closure.hpp"
#include "wrench_space.hpp"

#include <Eigen/Core>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace trigrasp {

/// The origin must be this far inside every facet to count as strictly inside (wrenches are
/// of order 1): on a box, parallel faces put the origin exactly on a facet, 1e-17 from it.
inline constexpr double kInteriorTolerance = 1e-9;

struct GraspWrenchSpace {
  bool valid = false;          ///< false for invalid input (see force_closure.hpp) or a failed hull
  bool force_closure = false;  ///< the origin is strictly inside the hull (linearised cones)
  double epsilon = 0.0;        ///< Ferrari-Canny epsilon, dimensionless (unit forces, scaled torques); 0 if not FC
  double volume = 0.0;         ///< 6-D volume of the hull
  int facets = 0;
};

/// Hull of the triplet's primitive wrenches (see wrench_space.hpp for edges, reference point
/// and torque scaling). Degenerate hulls (rank < 6: collinear contacts, say) are valid, not
/// force closure, with zero epsilon and volume.
inline GraspWrenchSpace grasp_wrench_space(const Triplet& t, double mu, const WrenchSpaceOptions& o = {}) {
  GraspWrenchSpace out;
  if (!detail::triplet_input_ok(t, mu) || o.edges < 3) return out;
  const Eigen::Matrix<double, 6, Eigen::Dynamic> w = primitive_wrenches(t, mu, o);
  if (!w.allFinite()) return out;
  out.valid = true;
  if (!detail::hull_is_full_dimensional(w)) return out;  // flat: the origin cannot be interior

  std::vector<coordT> points(w.data(), w.data() + w.size());  // column-major 6 x n: point per column
  const int n = static_cast<int>(w.cols());
  std::FILE* sink = std::fopen("/dev/null", "w");  // qhull's messages; never shared between calls
  std::FILE* messages = sink ? sink : stderr;
  qhT qh_storage;
  qhT* qh = &qh_storage;
  auto release = [&] {
    qh_freeqhull(qh, !qh_ALL);
    int curlong = 0, totlong = 0;
    qh_memfreeshort(qh, &curlong, &totlong);
  };
  qh_zero(qh, messages);
  char flags[] = "qhull Qt";
  int exitcode = qh_new_qhull(qh, 6, n, points.data(), False, flags, nullptr, messages);
  if (exitcode != 0) {
    // A precision error on nearly flat input: retry with joggled input (perturbed by ~1e-11).
    release();
    qh_zero(qh, messages);
    char joggle[] = "qhull QJ";
    exitcode = qh_new_qhull(qh, 6, n, points.data(), False, joggle, nullptr, messages);
  }
  if (exitcode == 0) {
    // The mean of the wrenches lies inside the hull: the apex of the volume's simplices.
    const Eigen::Matrix<double, 6, 1> centre = w.rowwise().mean();
    double epsilon = std::numeric_limits<double>::infinity();
    double volume = 0.0;
    bool inside = true;
    facetT* facet;
    FORALLfacets {
      // Facet plane: normal . x + offset = 0, normal outward; origin distance = -offset.
      if (!(facet->offset < -kInteriorTolerance)) inside = false;
      epsilon = std::min(epsilon, -facet->offset);
      Eigen::Matrix<double, 6, 6> simplex;
      int col = 0;
      vertexT* vertex;
      vertexT** vertexp;
      FOREACHvertex_(facet->vertices) {
        if (col < 6) {
          simplex.col(col++) = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(vertex->point) - centre;
        }
      }
      if (col == 6) volume += std::abs(simplex.determinant()) / 720.0;  // 6! : simplex volume
      ++out.facets;
    }
    out.force_closure = inside && out.facets > 0;
    out.epsilon = out.force_closure ? epsilon : 0.0;
    out.volume = volume;
  } else {
    out.valid = false;
  }
  release();
  if (sink) std::fclose(sink);
  return out;
}

}  // namespace trigrasp
