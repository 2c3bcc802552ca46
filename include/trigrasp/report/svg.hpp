// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A picture of a plan (SVG, no dependency): three orthographic views (top: x-y; front: y-z;
// side: x-z, root frame) and one oblique view, each showing the cloud (grey), the sampled
// points (blue), the chosen contacts (red) with their normals and friction cones, and the hand's
// palm and phalanges in the planned pose (capsules, drawn as round-capped strokes of their width).
#pragma once

#include "../detail/utf8.hpp"
#include "../planner/result.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace trigrasp::io {

struct SvgScene {
  std::vector<Eigen::Vector3d> cloud;    ///< root frame
  std::vector<Eigen::Vector3d> sampled;  ///< root frame
  std::optional<Grasp> grasp;
  /// The hand drawn, root frame; empty: the grasp's own Grasp::hand_capsules.
  std::vector<PlacedCapsule> hand;
  /// Metres: a capsule deeper than this into the object (PlacedCapsule::depth) is drawn red, as
  /// the ranking counts it (RankingOptions::max_intrusion's default).
  double max_intrusion = 0.0035;
  /// The support plane (root frame, normal up; PlanOptions::support_plane): drawn as a square
  /// patch under the scene; a capsule deeper than max_below_table below it is drawn red.
  std::optional<Eigen::Hyperplane<double, 3>> table;
  double max_below_table = 0.002;  ///< metres (RankingOptions::max_below_table's default)
  double mu = 0.6;
  std::string title;
};

// The colours of the picture, one per kind of mark (the legend names them).
inline constexpr const char* kSvgCloud = "#bbb";
inline constexpr const char* kSvgSampled = "#3672c9";
inline constexpr const char* kSvgContact = "#1a7f37";
inline constexpr const char* kSvgCone = "#6fbf7f";
inline constexpr const char* kSvgPalm = "#7a5230";
inline constexpr const char* kSvgPhalanx = "#d08a3c";
inline constexpr const char* kSvgIntruding = "#d00";
inline constexpr const char* kSvgTable = "#7d93aa";

namespace detail {
/// Text for XML character data: markup characters as entities, control characters and bytes
/// that are not well-formed UTF-8 as '?'.
inline std::string xml_text(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto u = static_cast<unsigned char>(s[i]);
    if (u >= 0x80) {
      const std::size_t n = trigrasp::detail::utf8_length(s, i);
      if (n == 0) {
        out += '?';
      } else {
        out += s.substr(i, n);
        i += n - 1;
      }
    } else if (s[i] == '<') out += "&lt;";
    else if (s[i] == '>') out += "&gt;";
    else if (s[i] == '&') out += "&amp;";
    else if (s[i] == '\'') out += "&apos;";
    else if (s[i] == '"') out += "&quot;";
    else if (u < 0x20 || u == 0x7f) out += u == '\t' ? '\t' : '?';
    else out += s[i];
  }
  return out;
}
}  // namespace detail

/// The longest of 1, 2, 5 x 10^k metres (1 mm to 1 m) that is at most `pixels` long at `scale`
/// pixels per metre: a scale bar's length.
inline double scale_bar_length(double scale, double pixels) {
  double best = 0.001;
  for (double decade = 0.001; decade <= 1.0; decade *= 10.0) {
    for (const double m : {1.0, 2.0, 5.0}) {
      if (m * decade * scale <= pixels) best = m * decade;
    }
  }
  return best;
}

/// The scene in four panels of `panel` pixels (clamped to 40..4000), each with a scale bar, and a
/// legend below them. Points and segments that are not finite, or far outside their panel, are
/// left out rather than written as "nan".
inline std::string to_svg(const SvgScene& scene, int panel = 420) {
  panel = std::clamp(panel, 40, 4000);
  const std::vector<PlacedCapsule>& hand = !scene.hand.empty() || !scene.grasp ? scene.hand : scene.grasp->hand_capsules;
  struct View {
    const char* name;
    Eigen::Matrix<double, 2, 3> projection;  // rows: screen right, screen up
  };
  std::vector<View> views(4);
  views[0] = {"top (x-y)", (Eigen::Matrix<double, 2, 3>() << 0, 1, 0, -1, 0, 0).finished()};   // looking down, robot at the bottom
  views[1] = {"front (y-z)", (Eigen::Matrix<double, 2, 3>() << 0, 1, 0, 0, 0, 1).finished()};  // from the robot
  views[2] = {"side (x-z)", (Eigen::Matrix<double, 2, 3>() << -1, 0, 0, 0, 0, 1).finished()};
  {
    const Eigen::Matrix3d r = (Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY())).toRotationMatrix();
    views[3] = {"oblique", views[1].projection * r};
  }
  // What to fit: the contacts, sampled points and hand when there is a grasp, else the cloud.
  auto finite_only = [](const std::vector<Eigen::Vector3d>& points) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& p : points) {
      if (p.allFinite() && p.cwiseAbs().maxCoeff() < 1e6) out.push_back(p);
    }
    return out;
  };
  std::vector<Eigen::Vector3d> fit = finite_only(scene.sampled);
  for (const auto& c : hand) {
    for (const auto& p : finite_only({c.a, c.b})) fit.push_back(p);
  }
  if (fit.empty()) fit = finite_only(scene.cloud);
  std::ostringstream svg;
  const int legend = 24;
  const int width = 2 * panel, height = 2 * panel + 30 + legend;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height << "' viewBox='0 0 " << width << ' ' << height
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
  svg << "<text x='8' y='18' font-size='14'>" << detail::xml_text(scene.title) << "</text>\n";
  char buf[256];
  for (std::size_t v = 0; v < views.size(); ++v) {
    const auto& view = views[v];
    const int ox = static_cast<int>(v % 2) * panel, oy = 30 + static_cast<int>(v / 2) * panel;
    Eigen::AlignedBox2d box;
    for (const auto& p : fit) box.extend(view.projection * p);
    if (box.isEmpty()) box.extend(Eigen::Vector2d::Zero());
    const double span = std::max(box.sizes().maxCoeff(), 0.02) * 1.15;
    const Eigen::Vector2d centre = box.center();
    const double scale = (panel - 20) / span;
    auto to_screen = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector2d q = view.projection * p - centre;
      return Eigen::Vector2d(ox + panel / 2.0 + scale * q.x(), oy + panel / 2.0 - scale * q.y());
    };
    auto inside = [&](const Eigen::Vector2d& s) { return s.x() >= ox && s.x() <= ox + panel && s.y() >= oy && s.y() <= oy + panel; };
    // Segments may leave the panel (they are clipped by the viewer), but not by much.
    auto drawable = [&](const Eigen::Vector2d& s) { return s.allFinite() && (s - Eigen::Vector2d(ox, oy)).cwiseAbs().maxCoeff() < 10.0 * panel; };
    svg << "<g><rect x='" << ox + 2 << "' y='" << oy + 2 << "' width='" << panel - 4 << "' height='" << panel - 4
        << "' fill='none' stroke='#ccc'/><text x='" << ox + 8 << "' y='" << oy + 16 << "'>" << view.name << "</text>\n";
    if (scene.table && scene.table->coeffs().allFinite() && scene.table->normal().norm() > 0.0) {
      // A square of the plane around the fitted points' middle, as wide as the panel shows: a
      // line in a view along the plane, a quadrilateral in the others.
      const Eigen::Vector3d n = scene.table->normal().normalized();
      Eigen::Vector3d middle = Eigen::Vector3d::Zero();
      for (const auto& p : fit) middle += p / static_cast<double>(fit.size());
      const Eigen::Vector3d o = scene.table->projection(middle);
      const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
      const double h = 0.5 * span;
      svg << "<clipPath id='panel" << v << "'><rect x='" << ox + 2 << "' y='" << oy + 2 << "' width='" << panel - 4 << "' height='" << panel - 4
          << "'/></clipPath><polygon clip-path='url(#panel" << v << ")' points='";
      for (const auto& [du, dw] : {std::pair{-h, -h}, std::pair{h, -h}, std::pair{h, h}, std::pair{-h, h}}) {
        const auto c = to_screen(o + du * u + dw * w);
        std::snprintf(buf, sizeof buf, "%.1f,%.1f ", c.x(), c.y());
        svg << buf;
      }
      svg << "' fill='" << kSvgTable << "' fill-opacity='0.15' stroke='" << kSvgTable << "' stroke-width='1.5'/>\n";
    }
    const std::size_t stride = std::max<std::size_t>(1, scene.cloud.size() / 1500);
    for (std::size_t i = 0; i < scene.cloud.size(); i += stride) {
      const auto s = to_screen(scene.cloud[i]);
      if (!inside(s)) continue;
      std::snprintf(buf, sizeof buf, "<circle cx='%.0f' cy='%.0f' r='0.9' fill='%s'/>", s.x(), s.y(), kSvgCloud);
      svg << buf;
    }
    svg << '\n';
    for (const auto& p : scene.sampled) {
      const auto s = to_screen(p);
      if (!inside(s)) continue;
      std::snprintf(buf, sizeof buf, "<circle cx='%.1f' cy='%.1f' r='1.8' fill='%s'/>", s.x(), s.y(), kSvgSampled);
      svg << buf;
    }
    svg << '\n';
    for (const auto& c : hand) {
      const auto a = to_screen(c.a), b = to_screen(c.b);
      if (!drawable(a) || !drawable(b) || !std::isfinite(c.radius)) continue;
      // False for NaN: a distal capsule is not checked against the object, nor any without a table.
      const bool into = c.depth > scene.max_intrusion || (scene.table && c.table_depth > scene.max_below_table);
      const char* colour = into ? kSvgIntruding : c.part == "palm" ? kSvgPalm : kSvgPhalanx;
      std::snprintf(buf, sizeof buf,
                    "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='%s' stroke-opacity='%s' stroke-width='%.1f' stroke-linecap='round'/>",
                    a.x(), a.y(), b.x(), b.y(), colour, into ? "0.8" : "0.55", std::clamp(2.0 * c.radius * scale, 1.0, double(panel)));
      svg << buf << '\n';
    }
    if (scene.grasp) {
      const double half = std::atan(scene.mu), length = 0.02;
      for (const auto& c : scene.grasp->contacts) {
        const Eigen::Vector3d n = c.normal;
        const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
        const auto p = to_screen(c.position);
        if (!drawable(p) || !drawable(to_screen(c.position + 1.3 * length * n)) || !std::isfinite(half)) continue;
        for (int k = 0; k < 8; ++k) {  // cone generators around -n: the directions a finger may push
          const double phi = k * std::numbers::pi / 4;
          const Eigen::Vector3d d = std::cos(half) * n + std::sin(half) * (std::cos(phi) * u + std::sin(phi) * w);
          const auto e = to_screen(c.position + length * d);
          if (!drawable(e)) continue;
          std::snprintf(buf, sizeof buf, "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='%s' stroke-width='0.8'/>", p.x(), p.y(), e.x(), e.y(),
                        kSvgCone);
          svg << buf;
        }
        const auto e = to_screen(c.position + 1.3 * length * n);
        std::snprintf(buf, sizeof buf,
                      "<line x1='%.1f' y1='%.1f' x2='%.1f' y2='%.1f' stroke='%s' stroke-width='1.6'/><circle cx='%.1f' cy='%.1f' r='4' fill='%s'/>\n",
                      p.x(), p.y(), e.x(), e.y(), kSvgContact, p.x(), p.y(), kSvgContact);
        svg << buf;
      }
    }
    // The scale bar, bottom left: a round length of at most a quarter of the panel.
    const double bar = scale_bar_length(scale, panel / 4.0);
    std::snprintf(buf, sizeof buf,
                  "<line x1='%d' y1='%d' x2='%.1f' y2='%d' stroke='black' stroke-width='2'/><text x='%d' y='%d'>%g cm</text>\n", ox + 10,
                  oy + panel - 12, ox + 10 + bar * scale, oy + panel - 12, ox + 10, oy + panel - 18, bar * 100.0);
    svg << buf;
    svg << "</g>\n";
  }
  // The legend, one swatch per kind of mark.
  struct Key {
    const char* colour;
    const char* text;
  };
  std::vector<Key> keys{{kSvgCloud, "cloud"}, {kSvgSampled, "sampled points"}, {kSvgContact, "contacts and friction cones"},
                        {kSvgPalm, "palm"}, {kSvgPhalanx, "phalanges"}};
  if (scene.table) {
    keys.push_back({kSvgTable, "table"});
    keys.push_back({kSvgIntruding, "into object or table"});
  } else {
    keys.push_back({kSvgIntruding, "into the object"});
  }
  int x = 8;
  const int y = 2 * panel + 30 + legend / 2;
  svg << "<g font-size='11'>";
  for (const Key& k : keys) {
    std::snprintf(buf, sizeof buf, "<rect x='%d' y='%d' width='12' height='8' fill='%s'/><text x='%d' y='%d'>%s</text>", x, y - 5, k.colour,
                  x + 16, y + 3, k.text);
    svg << buf;
    x += 16 + 7 * static_cast<int>(std::string_view(k.text).size()) + 14;
  }
  svg << "</g>\n</svg>\n";
  return svg.str();
}

}  // namespace trigrasp::io
