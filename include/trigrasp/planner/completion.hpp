// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The unseen side of a single view. The view shows only the object's front; the planner
// completes it: an ellipsoid of the view and its point reflection, which the ranking keeps the
// palm out of, and a mirror of each seen contact onto the hidden back. When the view is of a
// prism (a top face seen from above, the seen walls standing under its edge: a box, a can, an
// extrusion of any outline, a flat object lying on the support), a wall's mirror is where its
// horizontal line into the object leaves the top's outline (TopOutline); otherwise, and for
// the top's own contacts, it is the half turn about the vertical axis through the object (when
// the support's `up` is known). Mirrors are checked against the view's depth image, whose free
// space also corrects the half turn's axis. The mirrors give the hidden contacts and the
// surface the phalanges keep clear of. Root frame, metres.
#pragma once

#include "../cloud/cloud_traits.hpp"
#include "../cloud/kdtree.hpp"
#include "../contact.hpp"
#include "../geometry/ellipsoid.hpp"
#include "../geometry/polygon.hpp"
#include "../search/contact_set.hpp"
#include "options.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <unordered_map>
#include <vector>

namespace trigrasp::detail {

/// The symmetry that completes a single view: a point p of the visible front stands for its
/// mirror on the hidden back. With an `axis` (unit, root frame: the support's upward normal) the
/// mirror is the half turn about the line through `centre` along it, which keeps every point's
/// height: exact for a body of revolution standing on the support (a can, a mug's body, a
/// fruit) and for a box, whatever the centre's height. With a zero axis it is the point
/// reflection through `centre` (exact for a sphere, a cylinder or a box in any pose).
struct ViewSymmetry {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();

  Eigen::Vector3d mirror_direction(const Eigen::Vector3d& d) const { return -d + 2.0 * d.dot(axis) * axis; }
  Eigen::Vector3d mirror(const Eigen::Vector3d& p) const { return centre + mirror_direction(p - centre); }
  /// A contact's mirror, moved `outset` metres out along its mirrored normal (CompletionOptions::mirror_outset).
  Contact mirror(const Contact& c, double outset = 0.0) const {
    const Eigen::Vector3d normal = mirror_direction(c.normal);
    return {mirror(c.position) + outset * normal, normal};
  }
};

/// The view as the sensor saw it: for each direction from the viewpoint (cells of `cell` metres
/// at the view's mean range), the nearest range seen. It tells a point that could lie on the
/// object's hidden side (behind the seen surface) from one the view contradicts: in front of
/// the surface the sensor saw (free space), or off the object's silhouette, where the sensor
/// would have seen it. A mirror of the view that puts many points there is the wrong mirror.
class ViewDepth {
 public:
  ViewDepth() = default;
  /// `points`, `viewpoint` in one frame (root); `toward` the unit direction the sensor looks.
  ViewDepth(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& viewpoint, const Eigen::Vector3d& toward, double cell)
      : viewpoint_(viewpoint), toward_(toward), across_(toward.unitOrthogonal()), up_(toward.cross(across_)) {
    if (points.empty() || !(cell > 0.0)) return;
    double range = 0.0;
    for (const auto& p : points) range += (p - viewpoint).norm();
    range /= static_cast<double>(points.size());
    angle_ = cell / std::max(range, 1e-6);
    for (const auto& p : points) {
      const auto key = cell_of(p);
      if (!key) continue;
      keep_nearest(seen_, *key, (p - viewpoint).norm());
    }
    // Each cell keeps the nearest range of its 3 x 3 neighbourhood, so that a query reads one cell.
    nearest_.reserve(4 * seen_.size());
    for (const auto& [key, r] : seen_) {
      for (std::int64_t da = -1; da <= 1; ++da)
        for (std::int64_t db = -1; db <= 1; ++db) keep_nearest(nearest_, key + da * kStride + db, r);
    }
  }

  /// True unless the view contradicts a surface point at p: p more than `tolerance` (metres) in
  /// front of the nearest surface seen around its direction (the cell and its 8 neighbours, so
  /// that a gap of a pixel or two is not read as the silhouette; on a steep surface this widens
  /// the band by the slope times a cell), or no surface seen there at all.
  bool could_be_hidden(const Eigen::Vector3d& p, double tolerance) const { return behind(nearest_, p, tolerance); }

  /// could_be_hidden from p's own cell alone: sharper at the silhouette and in front of a steep
  /// surface, but a pixel the sensor missed reads as free space (for scoring many points, where
  /// such misses fall alike on every candidate; free_space_centre).
  bool could_be_hidden_in_cell(const Eigen::Vector3d& p, double tolerance) const { return behind(seen_, p, tolerance); }

  bool empty() const { return nearest_.empty(); }

 private:
  static constexpr std::int64_t kStride = std::int64_t{1} << 32;
  bool behind(const std::unordered_map<std::int64_t, double>& map, const Eigen::Vector3d& p, double tolerance) const {
    const auto key = cell_of(p);
    if (!key) return false;
    const auto it = map.find(*key);
    return it != map.end() && (p - viewpoint_).norm() >= it->second - tolerance;
  }
  static void keep_nearest(std::unordered_map<std::int64_t, double>& map, std::int64_t key, double r) {
    const auto [it, added] = map.try_emplace(key, r);
    if (!added) it->second = std::min(it->second, r);
  }
  // The cell of p's direction (tangent coordinates over the viewing direction); none behind the sensor.
  std::optional<std::int64_t> cell_of(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - viewpoint_;
    const double ahead = d.dot(toward_);
    if (!(ahead > 1e-9) || !(angle_ > 0.0)) return std::nullopt;
    const double a = std::floor(d.dot(across_) / ahead / angle_), b = std::floor(d.dot(up_) / ahead / angle_);
    if (std::abs(a) > 1e9 || std::abs(b) > 1e9) return std::nullopt;
    return static_cast<std::int64_t>(a) * kStride + static_cast<std::int64_t>(b);
  }

  Eigen::Vector3d viewpoint_ = Eigen::Vector3d::Zero(), toward_ = Eigen::Vector3d::UnitZ(), across_ = Eigen::Vector3d::UnitX(),
                  up_ = Eigen::Vector3d::UnitY();
  double angle_ = 0.0;
  std::unordered_map<std::int64_t, double> seen_;     // each cell's nearest range
  std::unordered_map<std::int64_t, double> nearest_;  // the nearest of each cell's 3 x 3 neighbourhood
};

/// How many of `points` (root frame) the half turn about the vertical line through `centre`
/// (axis `up`, unit) puts where the view contradicts them (ViewDepth::could_be_hidden_in_cell,
/// within `tolerance` metres): in front of the seen surface or off its silhouette.
inline std::size_t contradicted_mirrors(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& centre, const Eigen::Vector3d& up,
                                        const ViewDepth& depth, double tolerance) {
  const ViewSymmetry s{centre, up};
  std::size_t n = 0;
  for (const auto& p : points) n += !depth.could_be_hidden_in_cell(s.mirror(p), tolerance);
  return n;
}

/// The half turn's centre checked against the view's free space (Bohg et al., "Mind the Gap",
/// ICRA 2011): a mirror that puts seen points in front of the seen surface or off the
/// silhouette is the wrong one. For a body the half turn maps onto itself, the true axis maps
/// the silhouette's two sides onto each other, so a centre off to one side puts mirrors off the
/// silhouette, and one too near the sensor puts them in front of its edges; one too far away
/// lifts the mirrored top above the top's silhouette when the sensor looks down on it (as the
/// iCub's eyes do), and is not contradicted when it looks level. Horizontal centres on a square
/// grid reaching kFreeSpaceReach along and across the view from `fitted` (the fit of
/// complete_view) are scored by contradicted_mirrors over at most kFreeSpaceSamples of `points`
/// (every k-th); of those within kFreeSpaceSlack of the grid's fewest contradictions, the one
/// nearest `fitted` is kept, and a finer grid about it, one coarse step across, does the same, so a
/// fit the view does not contradict stays where it is. When every centre leaves more than
/// kFreeSpaceHolds of the points contradicted, no half turn holds (a cone lying on its side, a
/// mug's handle, an irregular outline): the least contradicted centre says little about the
/// object, and the fit stays too. `along`, `across`: unit, horizontal.
inline constexpr double kFreeSpaceReach = 0.02;      ///< metres
inline constexpr std::size_t kFreeSpaceSamples = 256;
inline constexpr double kFreeSpaceSlack = 0.01;      ///< of the points scored (and at least one point)
inline constexpr double kFreeSpaceHolds = 0.05;      ///< of the points scored
inline constexpr double kFreeSpaceTolerance = 0.5;   ///< of the depth image's cell: how far in front of the seen surface a mirror may be
inline Eigen::Vector3d free_space_centre(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& fitted, const Eigen::Vector3d& up,
                                         const Eigen::Vector3d& along, const Eigen::Vector3d& across, const ViewDepth& depth,
                                         double tolerance) {
  if (depth.empty() || points.empty()) return fitted;
  std::vector<Eigen::Vector3d> sample;
  const std::size_t step = (points.size() + kFreeSpaceSamples - 1) / kFreeSpaceSamples;
  for (std::size_t i = 0; i < points.size(); i += step) sample.push_back(points[i]);
  const auto slack = static_cast<std::size_t>(std::max(1.0, kFreeSpaceSlack * static_cast<double>(sample.size())));
  // Of the grid about `from` (2 half + 1 steps of `spacing` each way), the centre kept, and the
  // fewest contradictions on it.
  auto best_on_grid = [&](const Eigen::Vector3d& from, int half, double spacing) {
    std::vector<std::pair<Eigen::Vector3d, std::size_t>> scored;
    std::size_t fewest = sample.size();
    for (int i = -half; i <= half; ++i) {
      for (int j = -half; j <= half; ++j) {
        const Eigen::Vector3d c = from + (i * spacing) * along + (j * spacing) * across;
        scored.emplace_back(c, contradicted_mirrors(sample, c, up, depth, tolerance));
        fewest = std::min(fewest, scored.back().second);
      }
    }
    Eigen::Vector3d kept = from;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& [c, n] : scored) {
      const double d = (c - fitted).squaredNorm();
      if (n <= fewest + slack && d < nearest) {
        nearest = d;
        kept = c;
      }
    }
    return std::pair{kept, fewest};
  };
  constexpr int kCoarse = 8, kFine = 5;
  const auto [coarse, fewest] = best_on_grid(fitted, kCoarse, kFreeSpaceReach / kCoarse);
  if (static_cast<double>(fewest) > kFreeSpaceHolds * static_cast<double>(sample.size())) return fitted;
  return best_on_grid(coarse, kFine, kFreeSpaceReach / kCoarse / kFine).first;
}

/// The contact moved `plane_offset` metres along its normal (Normals::plane_offset: onto the plane
/// fitted to its neighbourhood), where mirror_contacts mirrors it from: the seen point's depth
/// noise would go to the back whole, the fitted plane averages it away.
inline Contact on_fitted_plane(const Contact& c, double plane_offset) {
  return {c.position + plane_offset * c.normal, c.normal};
}

/// complete_view's weight of a top face's points against a side's. A box's side faces hold its
/// axis only along each face, and a face seen at a grazing angle (its pixels thinned, its edge
/// voxels cut) holds it off by millimetres; its top, seen whole from above, holds it at its
/// middle. Hence a top face weighs three times a side's, which moves a box's mirrored back onto
/// its true back and leaves a round object's, whose top holds its axis as well as its sides do.
inline constexpr double kTopFaceWeight = 3.0;

/// A flat top's outline (FlatTop): the view's points within kFlatTopBand (metres) of its top
/// (the 99.5th percentile of heights), their extent trimmed by kFlatTopTrim at each end (a
/// rectangular top's middle: rectangular_top_middle), and
/// the band counts as flat when doubling it widens the outline by less than kFlatTopFlat (a
/// box's, a can's or a mug's rim stays within about 10%; a sphere's cap grows by sqrt 2). There
/// the top face weighs kFlatTopWeight per unit of
/// (n.up)^8 instead of kTopFaceWeight, at the outline's middle instead of its contacts'.
inline constexpr double kFlatTopBand = 0.005, kFlatTopTrim = 0.005, kFlatTopWeight = 6.0;
inline constexpr double kFlatTopFlat = 1.1, kFlatTopRound = 1.2;  ///< fully flat below, not at all above

inline constexpr double kFlatTopSmoothing = 0.005;  ///< metres: neighbourhood of flat_top's smoothing along the rays
/// A rectangular top's outline: its convex hull fills at least this share of its smallest
/// rectangle (a box's top all of it, a disc's pi/4).
inline constexpr double kFlatTopRectangular = 0.9;

/// v's horizontal part: across the unit `up`.
inline Eigen::Vector3d horizontal_part(const Eigen::Vector3d& v, const Eigen::Vector3d& up) { return v - v.dot(up) * up; }

/// The sensor's direction `view` made horizontal (unit, across the unit `up`), or some
/// horizontal direction when the sensor looks straight along `up`.
inline Eigen::Vector3d horizontal_direction(const Eigen::Vector3d& view, const Eigen::Vector3d& up) {
  const Eigen::Vector3d along = horizontal_part(view, up);
  return along.norm() > 1e-6 ? Eigen::Vector3d(along.normalized()) : up.unitOrthogonal();
}

/// The k-th smallest of x (x reordered).
inline double kth_smallest(std::vector<double>& x, std::size_t k) {
  std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(k), x.end());
  return x[k];
}

/// A flat top's height (metres along `up`) from its points' heights: their 99.5th percentile,
/// above the odd stray point (`height` non-empty, reordered).
inline double top_height(std::vector<double>& height) {
  return kth_smallest(height, static_cast<std::size_t>(0.995 * static_cast<double>(height.size() - 1)));
}

/// The horizontal middle of a rectangular top (a box's; none for another outline, a disc's: its
/// convex hull fills less than kFlatTopRectangular of its smallest rectangle), from the points
/// within kFlatTopBand of its height `top` (metres along `up`), as (along, across) coordinates
/// mapped back to root. A trimmed extent along the view errs on a box: the outline's near end
/// holds the seen sides' top strips, dense with points, its far end only the top's last pixels,
/// thinning to a corner when the box is turned, so trimming a share of the points cuts deeper at
/// the far end (the gelatin box's middle 1.4 mm toward the camera with a noise-free sensor).
/// The smallest rectangle about the outline needs no trimming, but takes each point's noise
/// whole: a stereo camera's noise lies along the pixel's ray, so each point is first moved along
/// its own ray to its neighbourhood's mean range (kFlatTopSmoothing), which keeps the outline
/// the rays draw and averages the noise away.
inline std::optional<Eigen::Vector3d> rectangular_top_middle(std::span<const Eigen::Vector3d> points,
                                                             const Eigen::Vector3d& up, const Eigen::Vector3d& along,
                                                             const Eigen::Vector3d& across, double top,
                                                             const Eigen::Vector3d& viewpoint) {
  auto in_plane = [&](const Eigen::Vector3d& q) { return Eigen::Vector2d(q.dot(along), q.dot(across)); };
  std::vector<Eigen::Vector2d> band;
  for (const auto& q : points)
    if (q.dot(up) >= top - kFlatTopBand) band.push_back(in_plane(q));
  const SmallestRectangle rough = smallest_rectangle(convex_hull_2d(std::move(band)));
  // A line or a point has no area: no rectangular top.
  if (!(rough.area > 0.0 && std::isfinite(rough.area) && rough.polygon_area >= kFlatTopRectangular * rough.area))
    return std::nullopt;
  // The smoothing's neighbours reach below the band, so that its lowest points have whole
  // neighbourhoods.
  std::vector<Eigen::Vector3d> near_top;
  for (const auto& q : points)
    if (q.dot(up) >= top - 3.0 * kFlatTopBand) near_top.push_back(q);
  const KdTree<std::vector<Eigen::Vector3d>> tree(near_top);
  std::vector<Eigen::Vector3d> smoothed;
  for (const auto& q : near_top) {
    if (q.dot(up) < top - 2.0 * kFlatTopBand) continue;
    const Eigen::Vector3d ray = (q - viewpoint).normalized();
    double range_sum = 0.0;
    int count = 0;
    tree.for_each_in_radius(q, kFlatTopSmoothing, [&](PointIndex i, double) {
      range_sum += (near_top[i] - viewpoint).dot(ray);
      ++count;
    });
    if (count >= 3) smoothed.push_back(viewpoint + (range_sum / count) * ray);  // fewer: a stray pixel
  }
  if (smoothed.size() < 10) return std::nullopt;
  std::vector<double> height(smoothed.size());
  for (std::size_t i = 0; i < smoothed.size(); ++i) height[i] = smoothed[i].dot(up);
  const double smoothed_top = top_height(height);
  std::vector<Eigen::Vector2d> outline;
  for (const auto& q : smoothed)
    if (q.dot(up) >= smoothed_top - kFlatTopBand) outline.push_back(in_plane(q));
  if (outline.size() < 3) return std::nullopt;
  const SmallestRectangle smoothed_rect = smallest_rectangle(convex_hull_2d(std::move(outline)));
  if (!std::isfinite(smoothed_rect.area)) return std::nullopt;  // every point the same: no outline
  const Eigen::Vector2d& m = smoothed_rect.centre;
  return Eigen::Vector3d(m.x() * along + m.y() * across + top * up);
}

/// The horizontal middle of a view's top face, from its outline rather than from its contacts.
/// The contacts' normals are estimated over a fingertip-sized neighbourhood: along the top's
/// front edge the neighbourhood takes in the front face and the normals bend toward the camera,
/// while along its back edge (whose back face is hidden) they stay upright. Weighted by their
/// normals, the contacts put the middle behind the true one, and the mirrored back beyond the
/// true back by twice as much; the outline's two ends are both sharp, and a box's smallest
/// rectangle (rectangular_top_middle) holds its middle best.
struct FlatTop {
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();  ///< root frame, metres, at the top's height
  double flatness = 0.0;                             ///< 1: flat (kFlatTopFlat), 0: round (kFlatTopRound)
};

/// `points` (root frame), `up` (unit), `view` (unit, the sensor's direction), `viewpoint` (root
/// frame, metres: the sensor's position, whose rays the smoothing follows); none for fewer than
/// 20 points, or when fewer than 10 lie in the band.
inline std::optional<FlatTop> flat_top(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& up,
                                       const Eigen::Vector3d& view, const Eigen::Vector3d& viewpoint) {
  if (points.size() < 20) return std::nullopt;
  std::vector<double> height(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) height[i] = points[i].dot(up);
  const double top = top_height(height);
  // Along the viewing direction (where the bias lies) and across it, both horizontal.
  const Eigen::Vector3d along = horizontal_direction(view, up);
  const Eigen::Vector3d across = up.cross(along);
  std::vector<double> x_along, x_across, x_across_deeper;
  for (const auto& q : points) {
    const double h = q.dot(up);
    if (h >= top - 2.0 * kFlatTopBand) x_across_deeper.push_back(q.dot(across));
    if (h < top - kFlatTopBand) continue;
    x_along.push_back(q.dot(along));
    x_across.push_back(q.dot(across));
  }
  if (x_along.size() < 10) return std::nullopt;
  auto extent = [](std::vector<double>& x) {
    const auto lo = static_cast<std::size_t>(kFlatTopTrim * static_cast<double>(x.size() - 1));
    const double low = kth_smallest(x, lo);
    return std::pair{low, kth_smallest(x, x.size() - 1 - lo)};
  };
  const auto [a0, a1] = extent(x_along);
  const auto [c0, c1] = extent(x_across);
  const auto [d0, d1] = extent(x_across_deeper);
  const double widening = (d1 - d0) / std::max(1e-6, c1 - c0);
  FlatTop out;
  out.middle = 0.5 * (a0 + a1) * along + 0.5 * (c0 + c1) * across + top * up;
  if (const auto middle = rectangular_top_middle(points, up, along, across, top, viewpoint)) out.middle = *middle;
  out.flatness = std::clamp((kFlatTopRound - widening) / (kFlatTopRound - kFlatTopFlat), 0.0, 1.0);
  return out;
}

/// A prism's top outline (TopOutline): its points are those within kFlatTopBand of the top,
/// flattened onto the support's plane; a place is under the top when one lies within
/// kOutlineReach (the top's pixels seen obliquely lie a few millimetres apart). A seen wall
/// stands under the top's edge when the top reaches no further than kOutlineEdge beyond it
/// toward the sensor and begins within kOutlineEdge behind it; the object is taken for a prism
/// when at least kOutlinePrism of the seen walls do, and it is then at least kOutlineDepth deep
/// across each wall used.
inline constexpr double kOutlineReach = 0.003, kOutlineStep = 0.0015, kOutlineEdge = 0.006, kOutlineDepth = 0.005;
inline constexpr double kOutlineWindow = 0.006;  ///< metres: how far back from the edge its points are averaged
inline constexpr double kOutlineNormalRadius = 0.008;  ///< metres: the outline's points an edge normal is taken from
inline constexpr double kOutlinePrism = 0.8;
/// Metres: a wall placed by the outline is moved this far out along its normal, where a half
/// turn's mirror is moved CompletionOptions::mirror_outset. The outline places a wall within
/// 1-2 mm (tests/test_completion.cpp), a half turn by twice its axis' error.
inline constexpr double kOutlineOutset = 0.001;

/// A wall's contact for the outline has a normal whose horizontal part is at least this long
/// (within about 73 degrees of up); a more upright one is the top's.
inline constexpr double kMinWallLevel = 0.3;
inline bool is_wall(const Eigen::Vector3d& normal, const Eigen::Vector3d& up) { return horizontal_part(normal, up).norm() >= kMinWallLevel; }

/// The view's top face, for completing a prism: a box, a can, an extrusion standing on the
/// support, a flat object lying on it. Its walls stand under its top's outline, so the wall
/// hidden behind a seen one lies where a horizontal line from the seen wall into the object
/// leaves the top, at the seen point's height: the view itself says where the back is, for any
/// outline (an L, a star), where a half turn holds only for outlines that have one. Known false
/// prisms: a stick lying down, whose top band ends at its silhouette as a prism's ends at its
/// rim, and the mirror then lies inside it. Root frame, metres; `up` the support's upward normal (normalised here).
class TopOutline {
 public:
  TopOutline() = default;
  TopOutline(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& up, double top) {
    auto data = std::make_shared<Data>();
    data->up = up.normalized();
    data->along = data->up.unitOrthogonal();
    data->across = data->up.cross(data->along);
    data_ = data;
    for (const auto& p : points)
      if (p.dot(data->up) >= top - kFlatTopBand) data->flat.push_back(flatten(p));
    data->tree = std::make_unique<KdTree<std::vector<Eigen::Vector3d>>>(data->flat);
  }

  bool empty() const { return !data_ || data_->flat.empty(); }
  void clear() { data_.reset(); }

  /// The wall hidden across the top from the seen contact `c` (outward unit normal): none when
  /// c's normal is upright, c's wall does not stand under the top's edge, or the top is less
  /// than kOutlineDepth deep behind it.
  std::optional<Contact> opposite(const Contact& c) const {
    if (empty()) return std::nullopt;
    const Data& g = *data_;
    const Eigen::Vector3d level = horizontal_part(c.normal, g.up);
    if (level.norm() < kMinWallLevel) return std::nullopt;  // a top's contact: not is_wall
    const Eigen::Vector3d start = flatten(c.position), into = flatten(-level).normalized();
    if (covered(start - kOutlineEdge * into)) return std::nullopt;  // the top reaches beyond the wall: not under its edge
    double entry = -kOutlineEdge;
    while (entry <= kOutlineEdge && !covered(start + entry * into)) entry += kOutlineStep;
    if (entry > kOutlineEdge) return std::nullopt;  // the wall stands off the top
    double last = entry;
    while (covered(start + (last + kOutlineStep) * into)) last += kOutlineStep;
    // The outline's edge e, from the top's points in a strip along the line (kOutlineReach
    // either side) reaching back kOutlineWindow from the last place under the top: spread evenly
    // from there to e, their mean lies halfway. The farthest point would put e beyond the true
    // edge by the points' noise.
    const Eigen::Vector3d back = start + (last - kOutlineWindow) * into;
    double sum = 0.0;
    int strip = 0;
    g.tree->for_each_in_radius(start + last * into, kOutlineWindow, [&](PointIndex i, double) {
      const Eigen::Vector3d e = g.flat[i] - back;
      const double s = e.dot(into);
      if (s < 0.0 || (e - s * into).norm() > kOutlineReach) return;
      sum += s;
      ++strip;
    });
    const double edge = strip >= 5 ? last - kOutlineWindow + 2.0 * sum / strip : last;
    if (edge - entry < kOutlineDepth) return std::nullopt;
    const Eigen::Vector3d at = start + edge * into;
    // The edge's outward normal: away from the middle of the outline's points about it.
    Eigen::Vector3d middle = Eigen::Vector3d::Zero();
    int count = 0;
    g.tree->for_each_in_radius(at, kOutlineNormalRadius, [&](PointIndex i, double) {
      middle += g.flat[i];
      ++count;
    });
    Eigen::Vector3d out = into;
    if (count >= 3 && (at - middle / count).norm() > 1e-6) {
      const Eigen::Vector3d away = (at - middle / count).normalized();
      if (away.dot(into) > 0.5) out = away;
    }
    return Contact{lift(at, c.position.dot(g.up)), lift(out, 0.0).normalized()};
  }

 private:
  struct Data {
    Eigen::Vector3d up, along, across;
    std::vector<Eigen::Vector3d> flat;  // (along, across, 0)
    std::unique_ptr<KdTree<std::vector<Eigen::Vector3d>>> tree;  // refers to `flat`: Data never moves
  };
  Eigen::Vector3d flatten(const Eigen::Vector3d& p) const { return {p.dot(data_->along), p.dot(data_->across), 0.0}; }
  Eigen::Vector3d lift(const Eigen::Vector3d& f, double height) const {
    return f.x() * data_->along + f.y() * data_->across + height * data_->up;
  }
  bool covered(const Eigen::Vector3d& f) const { return data_->tree->nearest(f).second <= kOutlineReach * kOutlineReach; }
  std::shared_ptr<const Data> data_;
};

/// A single view completed, root frame: the top outline and the mirror for the hidden back's surface
/// (the clearance's SurfaceModel, FallbackOptions::hidden_contacts), the ellipsoid of the view and
/// its point reflection (their mean and covariance), which the ranking keeps the palm out of,
/// and the view's depth image, against which a mirrored point is checked.
struct CompletedView {
  ViewSymmetry symmetry;
  Ellipsoid ellipsoid;
  ViewDepth depth;
  /// When the view is of a prism (complete_view): its top's outline, which places the hidden
  /// walls (mirror_contacts) instead of the half turn.
  TopOutline outline;
};

/// The top outline of `points` (root frame) when the view is of a prism: a top face seen (at
/// least three of the contacts `normals_root` upright within two bands of the top height `top`,
/// metres along the unit `up`), and at least kOutlinePrism of at least five seen walls standing
/// under its edge (TopOutline::opposite). Otherwise empty: a bowl's inside, a mug's handle, a
/// frustum's sloping side, a sphere's cap.
inline TopOutline prism_outline(std::span<const Eigen::Vector3d> points, std::span<const Contact> normals_root, const Eigen::Vector3d& up,
                                double top) {
  std::size_t upright = 0, walls = 0, under = 0;
  TopOutline outline(points, up, top);
  for (const Contact& c : normals_root) {
    if (c.normal.dot(up) > 0.9 && c.position.dot(up) >= top - 2.0 * kFlatTopBand) ++upright;
    if (!is_wall(c.normal, up)) continue;
    ++walls;
    under += outline.opposite(c).has_value();
  }
  if (upright < 3 || walls < 5 || static_cast<double>(under) < kOutlinePrism * static_cast<double>(walls)) outline.clear();
  return outline;
}

/// Completes a single view (paper: the view shows only the object's front; a palm kept outside
/// the front's own ellipsoid, flat and in front of the true centre, can sit inside the unseen
/// back). `up` (root frame) is the support's upward normal.
///
/// The ellipsoid: the view and its point reflection through a centre c, which fills the unseen
/// bottom as well as the back (a half turn keeps heights, and a view from above shows little of
/// the lower half, so that its ellipsoid would be too small and count grasps clear that are
/// not). The centre c:
///   - where surface normals are given (the contacts, root frame), the point nearest all their
///     lines in the least-squares sense: a convex object's normals point away from its middle
///     (a sphere's all pass through its centre; a can's side normals through its axis and its
///     top's along it), softly pulled toward the rim estimate below where they leave it free;
///   - otherwise, and when the normals put it in front of the view, the rim estimate: behind
///     the view's mean along the viewing direction, at the depth of the deepest visible points
///     (the 99th percentile, against outliers), which is right for a sphere and too deep for a
///     can seen from above (the back of its top).
/// Regularised by (1 mm)^2 so that a flat patch still has volume.
///
/// The mirror (`symmetry`): with `up` zero, that point reflection. With `up` a unit vector, the
/// half turn about the vertical line through a centre fitted across it: the contacts' normal
/// lines projected onto the support's plane, each weighing as much as its normal lies across
/// `up` (a body of revolution's all pass through its axis), plus, for normals along `up` (a top
/// face), their points' horizontal middle, weighted by kTopFaceWeight (n.up)^8 so that a
/// sphere's oblique upper normals, whose visible points lean toward the camera, count little;
/// pulled toward the rim estimate ten times more softly than the 3-D fit. A flat top (FlatTop:
/// a box's, a can's lid) weighs at its outline's middle instead. In 3-D the lines of a
/// standing can's rim (leaning 45 degrees) meet the axis higher than its side's, and the
/// silhouette's normals lean toward the camera, so that a point reflection puts a can's mirrored
/// back millimetres off where the half turn puts it on the true surface. With the depth image
/// (`depth_cell` > 0), the half turn's centre is then moved where the view's free space does not
/// contradict it (free_space_centre): an oval's normal lines miss its axis, and a box seen at a
/// grazing angle holds it off by millimetres.
///
/// The top outline (`outline`, with `up` a unit vector and a flat top): prism_outline, which
/// mirror_contacts prefers to the half turn for the walls it places.
template <class Cloud>
CompletedView complete_view(const Cloud& cloud, const Eigen::Isometry3d& to_root, const Eigen::Vector3d& viewpoint_root,
                            std::span<const Contact> normals_root = {}, const Eigen::Vector3d& up = Eigen::Vector3d::Zero(),
                            double depth_cell = 0.0) {
  std::vector<Eigen::Vector3d> points;
  const std::size_t size = cloud_size(cloud);
  points.reserve(size);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < size; ++i) {
    if (cloud_point_finite(cloud, i)) {
      points.push_back(to_root * cloud_point(cloud, i));
      mean += points.back();
    }
  }
  mean /= static_cast<double>(points.size());
  Eigen::Vector3d view = mean - viewpoint_root;
  view = view.norm() > 1e-9 ? Eigen::Vector3d(view.normalized()) : Eigen::Vector3d::UnitZ();
  std::vector<double> depth(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) depth[i] = (points[i] - mean).dot(view);
  const std::size_t k99 = std::min(depth.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(depth.size())));
  std::nth_element(depth.begin(), depth.begin() + static_cast<std::ptrdiff_t>(k99), depth.end());
  const Eigen::Vector3d rim_centre = mean + std::max(0.0, depth[k99]) * view;
  const Eigen::Vector3d u = up.norm() > 1e-12 ? Eigen::Vector3d(up.normalized()) : Eigen::Vector3d::Zero();

  const std::optional<FlatTop> top = u.norm() > 0.0 ? flat_top(points, u, view, viewpoint_root) : std::nullopt;
  const double flatness = top ? top->flatness : 0.0;
  // min sum_i |(I - n_i n_i^T)(c - p_i)|^2 + pull |c - rim_centre|^2 in 3-D; across `up`, each
  // term's horizontal block with the weight along `up` replaced, and c's height left free.
  auto fit_centre = [&](bool across_up, double pull_per_normal) {
    if (normals_root.size() < 3) return rim_centre;
    const Eigen::Matrix3d p = across_up ? Eigen::Matrix3d(Eigen::Matrix3d::Identity() - u * u.transpose()) : Eigen::Matrix3d::Identity();
    const double pull = pull_per_normal * static_cast<double>(normals_root.size());
    Eigen::Matrix3d a = pull * p;
    Eigen::Vector3d b = pull * p * rim_centre;
    if (across_up) {
      a += u * u.transpose();
      b += u * u.dot(rim_centre);
    }
    double flat_top_weight = 0.0;
    for (const Contact& c : normals_root) {
      Eigen::Matrix3d lines = Eigen::Matrix3d::Identity() - c.normal * c.normal.transpose();
      if (across_up) {
        const Eigen::Vector3d m = p * c.normal;
        const double upright = std::pow(std::abs(c.normal.dot(u)), 8);
        flat_top_weight += flatness * kFlatTopWeight * upright;
        lines = (m.squaredNorm() + (1.0 - flatness) * kTopFaceWeight * upright) * p - m * m.transpose();
      }
      a += lines;
      b += lines * c.position;
    }
    if (flat_top_weight > 0.0) {
      a += flat_top_weight * p;
      b += flat_top_weight * p * top->middle;
    }
    const Eigen::Vector3d fitted = a.ldlt().solve(b);
    return fitted.allFinite() && (fitted - mean).dot(p * view) > 0.0 ? fitted : rim_centre;
  };
  CompletedView out;
  const Eigen::Vector3d centre = fit_centre(false, 0.05);
  // The points and their reflections have the mean `centre` and this covariance.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& q : points) cov += (q - centre) * (q - centre).transpose();
  cov /= static_cast<double>(points.size());
  cov += Eigen::Matrix3d::Identity() * 1e-6;
  out.ellipsoid = Ellipsoid::from_covariance(centre, cov);
  out.symmetry.centre = centre;
  if (u.norm() > 0.0) {
    out.symmetry.axis = u;
    out.symmetry.centre = fit_centre(true, 0.005);
    out.symmetry.centre += u * u.dot(mean - out.symmetry.centre);  // the height does not matter: the view's
  }
  if (top && top->flatness >= 0.5) out.outline = prism_outline(points, normals_root, u, top->middle.dot(u));
  if (depth_cell > 0.0) out.depth = ViewDepth(points, viewpoint_root, view, depth_cell);
  if (u.norm() > 0.0 && depth_cell > 0.0) {
    const Eigen::Vector3d along = horizontal_direction(view, u);
    out.symmetry.centre = free_space_centre(points, out.symmetry.centre, u, along, u.cross(along), out.depth, kFreeSpaceTolerance * depth_cell);
  }
  return out;
}

/// The ellipsoid of the completed view (complete_view; it does not depend on `up`).
template <class Cloud>
Ellipsoid cloud_ellipsoid(const Cloud& cloud, const Eigen::Isometry3d& to_root, const Eigen::Vector3d& viewpoint_root,
                          std::span<const Contact> normals_root = {}) {
  return complete_view(cloud, to_root, viewpoint_root, normals_root).ellipsoid;
}

/// Each contact's mirror on the hidden back, and whether the view allows it.
struct HiddenSide {
  std::vector<Contact> mirrors;  ///< of each contact, in order; empty when none are made
  std::vector<char> possible;    ///< of each mirror: the view leaves room for it (ViewDepth)
  std::size_t possible_count = 0;
  /// Enough mirrors are possible (CompletionOptions::min_possible_mirrors) for the symmetry to
  /// be trusted; true when none are made.
  bool trusted = true;
};

/// The mirrors of `contacts` (made from their fitted planes: `plane_offset` of each contact,
/// on_fitted_plane): across `completed`'s top outline for the walls it places, by its symmetry
/// for the rest; each checked against the depth image when `options.check_mirrors` (within
/// `voxel_leaf` metres).
inline HiddenSide mirror_contacts(const ContactSet& contacts, std::span<const double> plane_offset, const CompletedView& completed,
                                  const CompletionOptions& options, double voxel_leaf) {
  HiddenSide out;
  out.mirrors.reserve(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Contact seen = on_fitted_plane(contacts[k], plane_offset[k]);
    if (const auto across = completed.outline.opposite(seen))
      out.mirrors.push_back({across->position + kOutlineOutset * across->normal, across->normal});
    else
      out.mirrors.push_back(completed.symmetry.mirror(seen, options.mirror_outset));
    const bool possible = !options.check_mirrors || completed.depth.could_be_hidden(out.mirrors.back().position, voxel_leaf);
    out.possible.push_back(possible);
    out.possible_count += possible;
  }
  out.trusted = static_cast<double>(out.possible_count) >= options.min_possible_mirrors * static_cast<double>(out.mirrors.size());
  return out;
}

}  // namespace trigrasp::detail
