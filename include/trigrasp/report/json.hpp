// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// A PlanResult as JSON (no dependency). Schema "trigrasp-plan/4", every length in metres and
// every angle in radians, every pose and point in the root frame, named by "frame". A pose is
// {"position": [x,y,z], "quaternion_wxyz": [w,x,y,z], "quaternion_xyzw": [x,y,z,w]} (the two
// orders of one unit quaternion: Eigen's and the ROS/tf2 one). Version 2 added "frame",
// "hand_joint_names", "arm_joint_names", "pad_radius", "quaternion_xyzw", "reached_palm_pose"
// "hand_capsules", "approach_blocked" and "pre_grasp"; version 3 added "support_plane",
// "table_depth" and "above_table" (a grasp and each capsule), "arm_capsules" and "path_table_depth";
// version 4 added "pad_standoff". Every earlier key is unchanged.
// {
//   "schema": "trigrasp-plan/4", "frame": string,
//   "support_plane": [a,b,c,d]|null (a x + b y + c z + d = 0, (a,b,c) the unit upward normal), "found": bool, "reason": string, "failed_stage": string,
//   "cloud": {"points", "thinning_step", "finite_points", "sampled_points", "contacts",
//             "pad_misfits" (sampled points refused: a pad resting there would go into the cloud),
//             "table_misfits" (refused: a pad resting there would go below the support plane),
//             "edge_points" (contacts on an edge, searched last: FrontEndOptions::max_contact_curvature)},
//   "seconds": {"sampling", "normals", "search", "hand_ik", "arm_ik", "total"}, "deadline_hit": bool,
//   "grasps": [ {                       // usable grasps first, best first
//     "usable": bool, "manipulator": string, "hand": string, "arm": string,
//     "contacts": [{"position": [x,y,z], "normal": [x,y,z], "cloud_index": int,
//                   "hidden": bool (on the completed hidden back, mirroring cloud_index),
//                   "on_edge": bool (an edge contact: Grasp::on_edge)}] x3,
//     "desired_shape": int, "near_top": bool (found by FallbackOptions::near_top_search), "shape": int,
//     "costs": {"size": num, "shape": num, "search": num, "hand_ik": num},
//     "force_closure_margin": num, "robust": bool (force closure with the normals up to
//     CandidateSearchOptions::normal_error off), "quality": num|null,
//     "palm_pose": pose (the hand IK's palm), "reached_palm_pose": pose (where "arm_joints" put
//                  it; the same without an arm),
//     "hand_joints": [num...], "hand_joint_names": [string...] (one per hand joint),
//     "hand_kinematic_joints": [num...], "pad_radius": num, "pad_standoff": num (each pad centre is
//                  aimed pad_radius + pad_standoff out from its contact, along the normal),
//     "finger_contacts": [int] x3,      // contact index touched by thumb/index/middle (finger 0..2)
//     "pad_positions": [[x,y,z]] x3, "position_errors": [num] x3, "force_normal_angles": [num] x3,
//     "hand_ik_success": bool, "hand_ik_reason": string,
//     "arm_joints": [num...], "arm_joint_names": [string...], "reachable": bool, "arm_position_error": num,
//     "arm_orientation_error": num, "manipulability": num, "arm_reason": string,
//     "intrusion": num (metres into the object as the planner completed it: its ellipsoid, or
//                  with phalanx clearance its surface; <= 0 clear),
//     "clear": bool (intrusion within RankingOptions::max_intrusion),
//     "table_depth": num|null (metres the lowest capsule, pads included, goes below the support
//                  plane; <= 0 above it; null without one), "above_table": bool (table_depth within
//                  RankingOptions::max_below_table; a grasp below the table is not usable),
//     "hand_capsules": [{"part": string, "a": [x,y,z], "b": [x,y,z], "radius": num,
//                  "depth": num|null (into the completed object, <= 0 clear; null for a distal
//                  capsule, whose pad touches by design), "table_depth": num|null (below the
//                  support plane, pads included; null without one)}...] (the hand's collision model at
//                  "hand_joints" and "reached_palm_pose"),
//     "arm_capsules": [...] (as "hand_capsules": the arm's at "arm_joints", the iCub's forearm;
//                  empty for an arm without a capsule model; counted in "table_depth"),
//     "approach_blocked": bool (a pre-grasp was planned and its approach is not clear),
//     "pre_grasp": {"planned": bool, "palm_pose": pose, "approach_direction": [x,y,z] (unit, the
//                  way the palm moves in), "hand_joints": [num...] (the open pre-shape),
//                  "arm_joints": [num...], "reachable": bool, "arm_position_error": num,
//                  "arm_orientation_error": num, "path_depth": num (deepest along the straight
//                  path, <= 0 clear), "path_table_depth": num|null (deepest below the support
//                  plane along it), "path_clear": bool, "clear": bool, "reason": string,
//                  "hand_capsules": [...] (as above, at the pre-grasp)} } ]
// }
#pragma once

#include "../detail/utf8.hpp"
#include "../planner/result.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

namespace trigrasp::io {

namespace detail {
/// A JSON string: quotes, backslashes and control characters escaped; bytes that are not
/// well-formed UTF-8 (a label or reason from anywhere) replaced by U+FFFD, so that the output
/// is always valid JSON.
inline std::string json_string(const std::string& s) {
  std::ostringstream o;
  o << '"';
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80) {
      const std::size_t n = trigrasp::detail::utf8_length(s, i);
      if (n == 0) {
        o << "\\ufffd";
      } else {
        o << s.substr(i, n);
        i += n - 1;
      }
      continue;
    }
    switch (c) {
      case '"': o << "\\\""; break;
      case '\\': o << "\\\\"; break;
      case '\n': o << "\\n"; break;
      case '\t': o << "\\t"; break;
      default:
        if (u < 0x20 || u == 0x7f) o << "\\u" << std::hex << std::setw(4) << std::setfill('0') << int(u) << std::dec;
        else o << c;
    }
  }
  o << '"';
  return o.str();
}
inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream o;
  o << std::setprecision(10) << v;
  return o.str();
}
/// A JSON array of the numbers of `v`: an Eigen vector or a std::array.
template <class V>
std::string json_vector(const V& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < static_cast<std::size_t>(v.size()); ++i) {
    if (i) s += ',';  // appended in place: GCC 12 warns (falsely, -Wrestrict) on "," + string
    s += json_number(static_cast<double>(v[static_cast<decltype(v.size())>(i)]));
  }
  return s + "]";
}
inline std::string json_strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) s += ',';
    s += json_string(v[i]);
  }
  return s + "]";
}
/// {"position", "quaternion_wxyz", "quaternion_xyzw"} of a rigid pose. (Streams rather than
/// "literal" + std::string: GCC 12 warns falsely, -Wrestrict, on the latter.)
inline std::string json_pose(const Eigen::Isometry3d& pose) {
  const Eigen::Quaterniond q(pose.linear());
  const std::string w = json_number(q.w()), x = json_number(q.x()), y = json_number(q.y()), z = json_number(q.z());
  std::ostringstream o;
  o << "{\"position\": " << json_vector(pose.translation()) << ", \"quaternion_wxyz\": [" << w << ',' << x << ',' << y << ',' << z
    << "], \"quaternion_xyzw\": [" << x << ',' << y << ',' << z << ',' << w << "]}";
  return o.str();
}
inline std::string json_capsules(const std::vector<PlacedCapsule>& capsules) {
  std::ostringstream o;
  o << '[';
  for (std::size_t i = 0; i < capsules.size(); ++i) {
    o << (i ? ", " : "") << "{\"part\": " << json_string(capsules[i].part) << ", \"a\": " << json_vector(capsules[i].a)
      << ", \"b\": " << json_vector(capsules[i].b) << ", \"radius\": " << json_number(capsules[i].radius)
      << ", \"depth\": " << json_number(capsules[i].depth) << ", \"table_depth\": " << json_number(capsules[i].table_depth) << '}';
  }
  o << ']';
  return o.str();
}
inline std::string json_pre_grasp(const PreGrasp& p) {
  const auto flag = [](bool b) { return b ? "true" : "false"; };
  std::ostringstream o;
  o << "{\"planned\": " << flag(p.planned) << ", \"palm_pose\": " << json_pose(p.palm_in_root)
    << ", \"approach_direction\": " << json_vector(p.approach_direction) << ",\n       \"hand_joints\": " << json_vector(p.hand_joints)
    << ", \"arm_joints\": " << json_vector(p.arm_joints) << ", \"reachable\": " << flag(p.reachable)
    << ", \"arm_position_error\": " << json_number(p.arm_position_error) << ", \"arm_orientation_error\": " << json_number(p.arm_orientation_error)
    << ",\n       \"path_depth\": " << json_number(p.path_depth) << ", \"path_table_depth\": " << json_number(p.path_table_depth)
    << ", \"path_clear\": " << flag(p.path_clear) << ", \"clear\": " << flag(p.clear)
    << ", \"reason\": " << json_string(p.reason) << ",\n       \"hand_capsules\": " << json_capsules(p.hand_capsules) << '}';
  return o.str();
}
}  // namespace detail

inline std::string to_json(const PlanResult& r) {
  using detail::json_number;
  using detail::json_string;
  using detail::json_vector;
  std::ostringstream o;
  o << "{\n  \"schema\": \"trigrasp-plan/4\",\n  \"frame\": " << json_string(r.frame)
    << ",\n  \"support_plane\": " << (r.support_plane ? json_vector(*r.support_plane) : std::string("null")) << ",\n  \"found\": " << (r.found() ? "true" : "false")
    << ",\n  \"reason\": " << json_string(r.reason)
    << ",\n  \"failed_stage\": " << json_string(to_string(r.failed_stage))
    << ",\n  \"cloud\": {\"points\": " << r.cloud_points << ", \"thinning_step\": " << r.thinning_step
    << ", \"finite_points\": " << r.finite_points << ", \"sampled_points\": " << r.sampled_points
    << ", \"contacts\": " << r.contacts << ", \"pad_misfits\": " << r.pad_misfits << ", \"table_misfits\": " << r.table_misfits
    << ", \"edge_points\": " << r.edge_points << "},\n  \"seconds\": {\"sampling\": " << json_number(r.seconds.sampling)
    << ", \"normals\": " << json_number(r.seconds.normals) << ", \"search\": " << json_number(r.seconds.search)
    << ", \"hand_ik\": " << json_number(r.seconds.hand_ik) << ", \"arm_ik\": " << json_number(r.seconds.arm_ik)
    << ", \"total\": " << json_number(r.seconds.total)
    << "},\n  \"deadline_hit\": " << (r.deadline_hit ? "true" : "false") << ",\n  \"grasps\": [";
  for (std::size_t k = 0; k < r.grasps.size(); ++k) {
    const Grasp& g = r.grasps[k];
    o << (k ? "," : "") << "\n    {\"usable\": " << (g.usable() ? "true" : "false") << ", \"manipulator\": " << json_string(g.manipulator_label)
      << ", \"hand\": " << json_string(g.hand_name) << ", \"arm\": " << json_string(g.arm_name) << ",\n     \"contacts\": [";
    for (std::size_t f = 0; f < 3; ++f) {
      o << (f ? ", " : "") << "{\"position\": " << json_vector(g.contacts[f].position)
        << ", \"normal\": " << json_vector(g.contacts[f].normal) << ", \"cloud_index\": " << g.cloud_indices[f]
        << ", \"hidden\": " << (g.hidden[f] ? "true" : "false")
        << ", \"on_edge\": " << (g.on_edge[f] ? "true" : "false") << "}";
    }
    o << "],\n     \"desired_shape\": " << g.desired_shape << ", \"near_top\": " << (g.near_top ? "true" : "false") << ", \"shape\": " << g.shape << ",\n     \"costs\": {\"size\": " << json_number(g.size_cost)
      << ", \"shape\": " << json_number(g.shape_cost) << ", \"search\": " << json_number(g.search_cost) << ", \"hand_ik\": " << json_number(g.hand_ik_cost)
      << "},\n     \"force_closure_margin\": " << json_number(g.force_closure_margin) << ", \"robust\": " << (g.robust ? "true" : "false")
      << ", \"quality\": " << (g.quality ? json_number(*g.quality) : std::string("null")) << ",\n     \"palm_pose\": "
      << detail::json_pose(g.palm_in_root) << ",\n     \"reached_palm_pose\": " << detail::json_pose(g.reached_palm_in_root)
      << ",\n     \"hand_joints\": " << json_vector(g.hand_joints) << ", \"hand_joint_names\": " << detail::json_strings(g.hand_joint_names)
      << ",\n     \"hand_kinematic_joints\": " << json_vector(g.hand_kinematic_joints) << ", \"pad_radius\": " << json_number(g.pad_radius) << ", \"pad_standoff\": " << json_number(g.pad_standoff)
      << ",\n     \"finger_contacts\": " << json_vector(g.contact_of_finger)
      << ", \"pad_positions\": [" << json_vector(g.pad_positions[0]) << "," << json_vector(g.pad_positions[1]) << "," << json_vector(g.pad_positions[2])
      << "],\n     \"position_errors\": " << json_vector(g.position_error) << ", \"force_normal_angles\": " << json_vector(g.force_normal_angle)
      << ",\n     \"hand_ik_success\": " << (g.hand_ik_success ? "true" : "false") << ", \"hand_ik_reason\": " << json_string(g.hand_ik_reason)
      << ",\n     \"arm_joints\": " << json_vector(g.arm_joints) << ", \"arm_joint_names\": " << detail::json_strings(g.arm_joint_names)
      << ", \"reachable\": " << (g.reachable ? "true" : "false")
      << ", \"arm_position_error\": " << json_number(g.arm_position_error) << ", \"arm_orientation_error\": " << json_number(g.arm_orientation_error)
      << ", \"manipulability\": " << json_number(g.manipulability) << ", \"arm_reason\": " << json_string(g.arm_reason)
      << ", \"intrusion\": " << json_number(g.intrusion) << ", \"clear\": " << (g.clear ? "true" : "false")
      << ", \"table_depth\": " << json_number(g.table_depth) << ", \"above_table\": " << (g.above_table ? "true" : "false")
      << ",\n     \"hand_capsules\": " << detail::json_capsules(g.hand_capsules) << ",\n     \"arm_capsules\": "
      << detail::json_capsules(g.arm_capsules) << ",\n     \"approach_blocked\": "
      << (g.approach_blocked() ? "true" : "false") << ", \"pre_grasp\": " << detail::json_pre_grasp(g.pre_grasp) << "}";
  }
  o << "\n  ]\n}\n";
  return o.str();
}

}  // namespace trigrasp::io
