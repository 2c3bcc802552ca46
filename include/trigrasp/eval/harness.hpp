// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The evaluation harness: an object mesh placed in front of the iCub, turned to `views` headings
// about the vertical, each seen once from the robot's eyes by the single-view sensor with
// stereo-like noise for each of `seeds` seeds; the planner plans on the view, and the grasp is
// judged on the complete mesh and the table it stands on (mesh_judge.hpp). Results come back per trial and as a Markdown
// table like the paper's Tables I and II.
// Frames: root (x backwards, y right, z up); metres, radians, seconds.
#pragma once

#include "../detail/tuple.hpp"
#include "../planner/planner.hpp"
#include "../search/search.hpp"
#include "../sensor/mesh_view.hpp"
#include "mesh_judge.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace trigrasp::eval {

struct HarnessOptions {
  int views = 8;                  ///< headings, evenly spaced over a turn
  int seeds = 3;                  ///< sensor noise and planner seeds per view
  double mu = 0.6;                ///< friction, for the planner and the judge
  PlanOptions plan{};             ///< viewpoint, mu and seed are set per trial
  JudgeOptions judge{};           ///< mu is set from `mu`
  /// Judge every grasp the planner solved (hand IK success, arm reaching), not only the best:
  /// how many trials had a passing grasp among its candidates says how far a better choice
  /// among them could go (candidate_table).
  bool judge_candidates = false;
  /// Plan on uniformly drawn feasible triplets instead of the swarm's best: RandomSearch, each
  /// feasible triplet ranked by a hash of its area (UniformTripletRank), with a tenth of the
  /// budget for the search. With judge_candidates and reserve triplets, this asks whether any
  /// triplet of the view lets the hand stay clear, whatever the search's costs prefer. Not
  /// repeatable exactly: RandomSearch draws until its deadline, so which triplets rank first
  /// depends on how many it drew.
  bool random_triplets = false;
  sensor::NoiseModel noise = [] {
    sensor::NoiseModel n;
    n.disparity_sigma_px = 0.3;  // as the shared views were made
    n.max_incidence = 78.0 * std::numbers::pi / 180.0;
    return n;
  }();
};

struct Trial {
  std::string object;
  std::string family;              ///< a generated object's family (corpus.hpp); empty for a shared mesh
  std::string split;               ///< a generated object's split, "tuning" or "validation"
  bool expect_no_grasp = false;    ///< drawn too wide for any hand: "no grasp" with a reason passes
  int view = 0;
  std::uint64_t seed = 0;
  std::size_t points = 0;          ///< in the single view
  bool search_found = false;       ///< a force-closure triplet was found
  bool planned = false;            ///< the planner returned a usable grasp
  bool success = false;            ///< planned, and the judge accepts it on the mesh
  std::string failure;             ///< the planner's stage and reason, or the judge's
  std::string failure_kind;        ///< the same without its numbers, for grouping
  int shape = -1;                  ///< of the chosen grasp
  double mean_distance = 0.0;      ///< metres: the hand IK's pad-to-target error, mean of 3
  double mean_angle = 0.0;         ///< radians: force-normal angle, mean of 3 (pi is ideal)
  double seconds = 0.0;            ///< plan() wall clock
  /// metres: how deep the chosen grasp's palm and phalanges go into the planner's own model of
  /// the object (Grasp::intrusion: the ellipsoid, or with phalanx clearance the completed
  /// surface; within RankingOptions::max_intrusion the planner counts the grasp clear).
  double planner_intrusion = 0.0;
  bool planner_clear = true;       ///< the planner counted the chosen grasp clear
  bool planner_robust = true;      ///< the planner counted the chosen grasp robust (Grasp::robust: force closure with its normals off by normal_error)
  double planner_margin = 0.0;     ///< radians: the chosen grasp's force-closure margin on the view's normals (Grasp::force_closure_margin)
  int hidden_contacts = 0;         ///< of the chosen grasp's contacts, how many are mirrors (Grasp::hidden)
  Judgement judgement;
  /// With HarnessOptions::judge_candidates: the planner's grasps whose hand IK succeeded and
  /// whose arm reaches, how many of them it counted clear, and how many pass on the mesh (all,
  /// and the clear ones).
  int candidates = 0, candidates_clear = 0, candidates_passing = 0, clear_candidates_passing = 0;
};

/// A pseudo-random rank for a feasible triplet, the same for the same triangle (a hash of its
/// area, m^2, in [0, 1)): as a GraspObjective's size cost, with NoShapeCost, the searches keep
/// a uniform sample of the feasible triplets (HarnessOptions::random_triplets).
struct UniformTripletRank {
  double operator()(double area) const {
    const double x = area * 1e9 * 0.6180339887498949;
    return x - std::floor(x);
  }
};
struct NoShapeCost {
  double operator()(const Triplet&, double, int) const { return 0.0; }
};


/// A shared view's placement (../shared/data/views/<object>_v<k>.json): the mesh it shows (path
/// under the data folder) and the transform from mesh coordinates to the root frame.
struct ViewPlacement {
  std::string mesh;
  Eigen::Isometry3d mesh_to_root = Eigen::Isometry3d::Identity();
};

/// Reads the "mesh" string and the 16 numbers of "mesh_to_root" (row by row) from a view's JSON.
/// Throws std::runtime_error when either is missing.
inline ViewPlacement read_view_placement(const std::string& json_path) {
  std::ifstream in(json_path);
  if (!in) throw std::runtime_error("trigrasp::eval::read_view_placement: cannot open '" + json_path + "'");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  ViewPlacement v;
  const std::size_t key = text.find("\"mesh\"");
  const std::size_t open = key == std::string::npos ? key : text.find('"', text.find(':', key) + 1);
  const std::size_t close = open == std::string::npos ? open : text.find('"', open + 1);
  if (close == std::string::npos) throw std::runtime_error(json_path + ": no \"mesh\"");
  v.mesh = text.substr(open + 1, close - open - 1);
  std::size_t at = text.find("\"mesh_to_root\"");
  if (at == std::string::npos) throw std::runtime_error(json_path + ": no \"mesh_to_root\"");
  const char* p = text.c_str() + text.find('[', at);
  Eigen::Matrix4d m;
  for (int k = 0; k < 16; ++k) {
    while (*p && !(std::isdigit(static_cast<unsigned char>(*p)) || *p == '-' || *p == '.')) ++p;
    char* end = nullptr;
    m(k / 4, k % 4) = std::strtod(p, &end);
    if (end == p) throw std::runtime_error(json_path + ": \"mesh_to_root\" is not 16 numbers");
    p = end;
  }
  v.mesh_to_root.matrix() = m;
  return v;
}

/// Runs the trials for one object: `mesh_to_root` places the mesh for heading 0.
template <class Manipulators>
std::vector<Trial> evaluate_object(const std::string& name, const std::vector<Eigen::Vector3d>& vertices,
                                   const std::vector<Eigen::Vector3i>& triangles, const Eigen::Isometry3d& mesh_to_root,
                                   const Manipulators& manipulators, const HarnessOptions& options) {
  Eigen::AlignedBox3d box;
  for (const auto& v : vertices) box.extend(mesh_to_root * v);
  const Eigen::Vector3d centre = box.center();
  // The table the object rests on: the placed mesh's lowest point (the headings turn it about
  // the vertical, which keeps it). The judge checks every hand and arm capsule against it, and
  // the planner is given it, as a user who fits it to the scene would be.
  const Eigen::Hyperplane<double, 3> table(Eigen::Vector3d::UnitZ(), -box.min().z());
  std::vector<Trial> trials;
  for (int k = 0; k < options.views; ++k) {
    const double heading = 2.0 * std::numbers::pi * k / options.views;
    const Eigen::Isometry3d placed =
        Eigen::Translation3d(centre) * Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) * Eigen::Translation3d(-centre) * mesh_to_root;
    const MeshDistance truth(vertices, triangles, placed);
    const sensor::Camera camera = sensor::icub_eyes_looking_at(centre);
    for (int s = 0; s < options.seeds; ++s) {
      Trial t;
      t.object = name;
      t.view = k;
      t.seed = static_cast<std::uint64_t>(1000 * k + s + 1);
      const sensor::View view = sensor::render_mesh(vertices, triangles, placed, camera, options.noise, t.seed);
      t.points = view.points.size();
      PlanOptions po = options.plan;
      po.viewpoint = camera.position;
      po.mu = options.mu;
      po.seed = t.seed;
      po.support_plane = table;
      if (options.random_triplets) po.search.search_fraction = 0.1;
      const auto t0 = std::chrono::steady_clock::now();
      PlanResult r;
      if (view.points.size() >= 3) {
        r = options.random_triplets ? plan_with<RandomSearch, UniformTripletRank, NoShapeCost>(view.points, po, manipulators)
                                    : plan_with(view.points, po, manipulators);
      }
      t.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      for (const auto& sr : r.searches) t.search_found = t.search_found || sr.found();
      t.planned = r.found();
      if (!t.planned) {
        t.failure = view.points.size() < 3 ? "empty view" : std::string(to_string(r.failed_stage)) + ": " + r.reason;
        // The reason's first clause names the cause; what follows it is detail.
        t.failure_kind = t.failure.substr(0, std::min(t.failure.find(" ("), t.failure.find(':', t.failure.find(':') + 1)));
        trials.push_back(t);
        continue;
      }
      const Grasp& g = r.best();
      t.shape = g.shape;
      t.planner_intrusion = g.intrusion;
      t.planner_clear = g.clear;
      t.planner_robust = g.robust;
      t.planner_margin = g.force_closure_margin;
      for (const bool h : g.hidden) t.hidden_contacts += h ? 1 : 0;
      for (int f = 0; f < 3; ++f) {
        t.mean_distance += g.position_error[static_cast<std::size_t>(f)] / 3.0;
        t.mean_angle += g.force_normal_angle[static_cast<std::size_t>(f)] / 3.0;
      }
      JudgeOptions jo = options.judge;
      jo.mu = options.mu;
      jo.arm = po.arm.ik;
      jo.table = table;
      detail::visit_at(manipulators, g.manipulator, [&](const auto& m) { t.judgement = judge(g, m, truth, jo); });
      t.success = t.judgement.success();
      // The best grasp, r.grasps' first, is judged already.
      for (std::size_t i = 0; options.judge_candidates && i < r.grasps.size(); ++i) {
        const Grasp& c = r.grasps[i];
        if (!c.hand_ik_success || !c.reachable) continue;
        bool passes = t.success;
        if (i > 0) detail::visit_at(manipulators, c.manipulator, [&](const auto& m) { passes = judge(c, m, truth, jo).success(); });
        ++t.candidates;
        t.candidates_clear += c.clear;
        t.candidates_passing += passes;
        t.clear_candidates_passing += c.clear && passes;
      }
      t.failure = t.success ? "" : "judged on the mesh: " + t.judgement.failure();
      t.failure_kind = t.success ? "" : "judged on the mesh: " + t.judgement.failure_kind();
      trials.push_back(t);
    }
  }
  return trials;
}

namespace detail {
/// A table's rows: the trials grouped by `key_of` (by default the object), in the order of each
/// group's first trial, then all of them as "**overall**".
template <class KeyOf>
std::vector<std::pair<std::string, std::vector<const Trial*>>> table_rows(const std::vector<Trial>& trials, KeyOf key_of) {
  std::vector<std::pair<std::string, std::vector<const Trial*>>> rows;
  for (const auto& t : trials) {
    const std::string key = key_of(t);
    auto row = std::find_if(rows.begin(), rows.end(), [&](const auto& r) { return r.first == key; });
    if (row == rows.end()) row = rows.insert(rows.end(), {key, {}});
    row->second.push_back(&t);
  }
  std::vector<const Trial*> all;
  for (const auto& t : trials) all.push_back(&t);
  rows.emplace_back("**overall**", std::move(all));
  return rows;
}
inline std::vector<std::pair<std::string, std::vector<const Trial*>>> table_rows(const std::vector<Trial>& trials) {
  return table_rows(trials, [](const Trial& t) { return t.object; });
}

/// The q-quantile of `v` (0.5: the median), interpolated between neighbouring ranks; 0 when empty.
inline double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(at);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}
}  // namespace detail

/// A Markdown table, one row per object and one overall: trials, views with a force-closure
/// triplet, shapes chosen, hand IK distance and angle, planner failures, how many planned grasps
/// pass each judged criterion (pads on the surface, no penetration, force closure on the mesh),
/// success rate, median time.
inline std::string markdown_table(const std::vector<Trial>& trials) {
  std::string out =
      "| object | trials | FC triplet found | shapes chosen (0/1/2/3) | IK distance (mm) | IK angle (rad) | planner failures | "
      "pads on surface | no penetration | FC on mesh | success | median plan (ms) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const auto& [name, row] : detail::table_rows(trials)) {
    int n = 0, fc = 0, planned = 0, ok = 0, pads = 0, clear = 0, closure = 0;
    int shapes[4] = {0, 0, 0, 0};
    double distance = 0.0, angle = 0.0;
    std::vector<double> ms;
    for (const Trial* trial : row) {
      const Trial& t = *trial;
      ++n;
      fc += t.search_found;
      planned += t.planned;
      ok += t.success;
      if (t.planned) {
        if (t.shape >= 0 && t.shape <= 3) ++shapes[t.shape];
        pads += t.judgement.pads_on_surface;
        clear += t.judgement.no_penetration;
        closure += t.judgement.force_closure;
        distance += t.mean_distance;
        angle += t.mean_angle;
      }
      ms.push_back(t.seconds * 1e3);
    }
    const double median = detail::percentile(ms, 0.5);
    std::snprintf(line, sizeof line, "| %s | %d | %d | %d/%d/%d/%d | %.3f | %.2f | %d | %d | %d | %d | %d of %d (%.0f%%) | %.1f |\n",
                  name.c_str(), n, fc, shapes[0], shapes[1], shapes[2], shapes[3], planned ? 1e3 * distance / planned : 0.0,
                  planned ? angle / planned : 0.0, n - planned, pads, clear, closure, ok, n, n ? 100.0 * ok / n : 0.0, median);
    out += line;
  }
  return out;
}

/// With HarnessOptions::judge_candidates, one row per object and one overall: the planner's
/// usable grasps (hand IK success, arm reaching) over all trials, how many it counted clear and
/// how many pass on the mesh; then the trials where the best passed, where some candidate passed
/// (the most a better choice among the candidates could reach), and where a clear one did.
inline std::string candidate_table(const std::vector<Trial>& trials) {
  std::string out =
      "| object | trials | usable candidates | counted clear | pass on the mesh | clear and pass | best passes | some candidate passes | "
      "some clear candidate passes |\n|---|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const auto& [name, row] : detail::table_rows(trials)) {
    int n = 0, c = 0, clear = 0, pass = 0, clear_pass = 0, best = 0, some = 0, some_clear = 0;
    for (const Trial* trial : row) {
      const Trial& t = *trial;
      ++n;
      c += t.candidates;
      clear += t.candidates_clear;
      pass += t.candidates_passing;
      clear_pass += t.clear_candidates_passing;
      best += t.success;
      some += t.candidates_passing > 0;
      some_clear += t.clear_candidates_passing > 0;
    }
    std::snprintf(line, sizeof line, "| %s | %d | %d | %d | %d | %d | %d | %d | %d |\n", name.c_str(), n, c, clear, pass, clear_pass, best, some,
                  some_clear);
    out += line;
  }
  return out;
}

/// Every trial on its own line, as a Markdown table: object, heading, noise seed, verdict (the
/// failure with its numbers), the chosen grasp's shape and hidden contacts, the planner's
/// intrusion (mm), whether it counted the grasp robust and its force-closure margin on the
/// view's normals (rad), and the plan's wall clock (ms). For reading the failures one by one.
inline std::string trial_table(const std::vector<Trial>& trials) {
  std::string out = "| object | heading | seed | verdict | shape | hidden contacts | planner intrusion (mm) | robust | FC margin (rad) | plan (ms) |\n"
                    "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& t : trials) {
    char line[512];
    std::snprintf(line, sizeof line, "| %s | %d | %llu | %s | %d | %d | %.1f | %s | %.3f | %.0f |\n", t.object.c_str(), t.view,
                  static_cast<unsigned long long>(t.seed), t.success ? "success" : t.failure.c_str(), t.shape, t.hidden_contacts,
                  1e3 * t.planner_intrusion, t.planner_robust ? "yes" : "no", t.planner_margin, 1e3 * t.seconds);
    out += line;
  }
  return out;
}

/// The failures, grouped by kind over all objects: how many trials failed so, and on which
/// objects; for penetrations, the median depth.
inline std::string failure_summary(const std::vector<Trial>& trials) {
  struct Group {
    int count = 0;
    std::map<std::string, int> objects;
    std::vector<double> depths;
    int planner_clear = 0;  // penetrations the planner had counted clear
    int planner_robust = 0;  // grasps not force closure on the mesh that the planner had counted robust
  };
  std::map<std::string, Group> groups;
  for (const auto& t : trials) {
    if (t.success) continue;
    Group& g = groups[t.failure_kind];
    ++g.count;
    ++g.objects[t.object];
    if (t.failure_kind.find("penetration") != std::string::npos) {
      g.depths.push_back(t.judgement.worst_penetration);
      g.planner_clear += t.planner_clear ? 1 : 0;
    }
    if (t.failure_kind.find("not force closure") != std::string::npos) g.planner_robust += t.planner_robust ? 1 : 0;
  }
  std::string out;
  for (auto& [kind, g] : groups) {
    out += "- " + std::to_string(g.count) + " x " + kind;
    if (!g.depths.empty()) {
      std::sort(g.depths.begin(), g.depths.end());
      out += ", median depth " + std::to_string(static_cast<int>(std::lround(1e3 * g.depths[g.depths.size() / 2]))) + " mm, " +
             std::to_string(g.planner_clear) + " of them counted clear by the planner";
    }
    if (kind.find("not force closure") != std::string::npos) out += ", " + std::to_string(g.planner_robust) + " of them counted robust by the planner";
    out += " (";
    bool first = true;
    for (const auto& [object, n] : g.objects) {
      out += (first ? "" : ", ") + object + " " + std::to_string(n);
      first = false;
    }
    out += ")\n";
  }
  return out;
}

}  // namespace trigrasp::eval
