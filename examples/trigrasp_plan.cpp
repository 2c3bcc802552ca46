// trigrasp-plan: plan a three-finger grasp on a point cloud (PCD), or, with no file, on the
// embedded default object, and write the ranked grasps as JSON and a picture as SVG.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <trigrasp/geometry/support_plane.hpp>
#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/report/json.hpp>
#include <trigrasp/io/output_file.hpp>
#include <trigrasp/io/read_cloud.hpp>
#include <trigrasp/report/svg.hpp>
#include <trigrasp/pipeline.hpp>
#include <trigrasp/quality.hpp>
#include <trigrasp/sensor/single_view.hpp>
#if TRIGRASP_PLAN_HAS_URDF
#include <trigrasp/arm/urdf_arm.hpp>
#include <trigrasp/hand/urdf_hand.hpp>

#include <filesystem>
#endif
#include <vector>

#include "plan_cli.hpp"

using namespace trigrasp;

namespace {

void print_help() {
  std::printf(
      "usage: trigrasp-plan [cloud.pcd|.ply|.xyz] [options]\n"
      "The cloud's format is told by its content (PCD, PLY or plain-text x y z), not its name.\n"
      "Plans a three-finger precision grasp (Gori et al., ICRA 2014) on a single-view point cloud.\n"
      "With no cloud file it plans on the embedded default object: a soup can (radius 34 mm, height\n"
      "102 mm) 0.32 m in front of the iCub, seen from its eyes with stereo-like noise.\n"
      "Units: metres, radians, seconds. Frames: the robot's root frame (iCub: x back, y right, z up)\n"
      "unless --cloud-to-root says where the cloud's frame is.\n\n"
      "  --hand H            icub (iKin's hands and v1 arms, both sides; default), icub-v2.5 (the\n"
      "                      iCub 2.5 URDF's hands and arms) or barrett (no arm model)\n"
      "  --hand-urdf FILE PALM TIP,TIP,TIP   any hand from its URDF: the palm link (the IK's palm\n"
      "                      frame) and the three fingertip links (pads at their origins, pushing\n"
      "                      along their z); the URDF's <mimic> couplings are read; a free-floating\n"
      "                      palm unless --arm-urdf; overrides --hand. With it:\n"
      "    --joint-limit JOINT LO HI   limits of a joint (radians or metres; '*' in JOINT matches\n"
      "                      any characters; repeatable, the last match wins)\n"
      "    --coupling JOINT DRIVER RATIO OFFSET   JOINT = OFFSET + RATIO x DRIVER ('-' for DRIVER:\n"
      "                      JOINT held at OFFSET); repeatable, overrides the URDF's <mimic>\n"
      "    --fingertip-radius R   metres (default 0.0065)\n"
      "    --arm-urdf FILE BASE TIP   the arm carrying the hand: its chain from link BASE (the root\n"
      "                      frame) to link TIP\n"
      "    --palm-in-tip x y z qw qx qy qz   the palm link's pose in TIP (default identity)\n"
      "  --mu M              friction coefficient (default 0.6)\n"
      "  --normal-error E    radians the estimated normals may be off (default 0.08): triplets force\n"
      "                      closure only with wider cones than atan(mu) - E rank after the others\n"
      "  --pad-fit-tolerance T  metres (default 0.002): a sampled point is no contact when a fingertip\n"
      "                      pad resting on it along its normal would come closer than its radius\n"
      "                      less T to a cloud point; negative: no such check\n"
      "  --pad-standoff S    metres (default 0.001): each fingertip pad is aimed S short of its contact,\n"
      "                      along the normal, a margin for the sensor's noise\n"
      "  --max-curvature C   surface variation (0 to 1/3; default 0.08; 1: none) above which a contact is an\n"
      "                      edge, searched only when no other grasp is clear, usable and robust\n"
      "  --seed N            search seed (default 1); the same seed gives the same grasp\n"
      "  --budget S          wall-clock budget for the whole plan, seconds (default 1)\n"
      "  --leaf L            voxel leaf, metres (default 0.01)\n"
      "  --radius R          normal neighbourhood radius, metres (default 0.0065: the fingertip)\n"
      "  --triplets K        triplets kept per grasp shape (default 1)\n"
      "  --area-fraction F   the search favours triangles up to F x the hand's largest (default 0.5)\n"
      "  --no-clearance      do not keep the palm and phalanges a capsule radius from the object (the\n"
      "                      view completed) in the hand IK, as they are by default: faster,\n"
      "                      more grasps into the object\n"
      "  --ik-starts N       hand IK passes per triplet while none succeeds (default 3; the first\n"
      "                      from sampled hand configurations, later ones from random joints)\n"
      "  --reserve R         R more triplets per shape, solved only when no grasp is clear of the\n"
      "                      object and reachable (default 2)\n"
      "  --no-fallbacks      only the first search's triplets: no reserve, no search of the hidden back\n"
      "                      or near the top; the edges still last (faster when it fails, fails more often)\n"
      "  --require-clear     return no grasp rather than one that goes more than 3.5 mm into the\n"
      "                      completed object (the reason gives the shallowest)\n"
      "  --no-hidden-contacts  when the seen side gives no clear grasp, do not search the hidden back\n"
      "                      (the view completed; by default a grasp may then touch points\n"
      "                      not in the cloud)\n"
      "  --mirror-outset M   metres (default 0.0025): the hidden back's contacts (its search,\n"
      "                      --clearance) are moved this far out along their normals, since the\n"
      "                      completed back is uncertain by a few millimetres\n"
      "  --no-near-top       when no grasp found so far is clear, do not search once more favouring\n"
      "                      contacts within 0.015 m of the view's top (along --up), where a hand from\n"
      "                      above keeps clear of the unseen side\n"
      "  --up x y z          upward normal of the support the object stands on, root frame, unit\n"
      "                      (default 0 0 1); the view is completed by it: a prism's hidden walls\n"
      "                      under its seen top's outline, other hidden backs by a half turn about\n"
      "                      the vertical through the object; 0 0 0: by point reflection through its centre\n"
      "  --table a b c d     the table the object stands on, a x + b y + c z + d = 0 in the root frame,\n"
      "                      (a, b, c) pointing up: no part of the hand may go more than 2 mm below it,\n"
      "                      at the grasp or on the approach, and it is the vertical of the completion\n"
      "                      (overrides --up);\n"
      "                      the embedded default object stands on z = -0.10 m\n"
      "  --fit-table         find the table in the cloud (the largest plane, RANSAC, before --crop, its\n"
      "                      normal toward the viewpoint) and drop the points on and below it\n"
      "  --threads T         worker threads, 0 = all cores (default 0)\n"
      "  --crop x0 x1 y0 y1 z0 z1   keep only points inside this box, metres, cloud frame\n"
      "  --cloud-to-root x y z qw qx qy qz   pose of the cloud's frame in the root frame (default identity)\n"
      "  --cloud-to-root-xyzw x y z qx qy qz qw   the same with the quaternion w last (ROS, tf2)\n"
      "  --frame NAME        the root frame's name, written in the JSON (default root_link)\n"
      "  --approach D        metres the pre-grasp backs the palm off along the approach (default 0.05)\n"
      "  --no-approach       no pre-grasp and no approach check\n"
      "  --viewpoint x y z   sensor position in the cloud frame, orients the normals\n"
      "                      (default: the PCD's VIEWPOINT, else the cloud frame's origin)\n"
      "  --json FILE         write the result as JSON (schema trigrasp-plan/4); '-': to standard\n"
      "                      output, the text report then going to standard error\n"
      "  --svg FILE          write a picture: three orthographic views and one oblique view\n"
      "  --help              this text\n"
      "Whole numbers (--seed, --triplets, --threads, --reserve, --ik-starts) take digits only;\n"
      "every number is checked against its range. Files are written whole or not at all.\n"
      "Exit status: 0 a grasp, 3 no grasp, 1 an input or output error, 2 a usage error.\n");
}

}  // namespace

int main(int argc, char** argv) {
  // A closed pipe or a file-size limit is an error reported with its path (exit 1), not a
  // signal that ends the program with a temporary file left behind.
  std::signal(SIGPIPE, SIG_IGN);
  std::signal(SIGXFSZ, SIG_IGN);
  cli::PlanCommand command;
  try {
    command = cli::parse_plan_arguments(std::vector<std::string>(argv + 1, argv + argc));
  } catch (const cli::UsageError& e) {
    std::fprintf(stderr, "trigrasp-plan: %s (see --help)\n", e.what());
    return 2;
  }
  if (command.help) {
    print_help();
    return 0;
  }
  const std::string& input = command.input;
  const std::string& json_path = command.json_path;
  const std::string& svg_path = command.svg_path;
  const std::string& hand = command.hand;
  PlanOptions& options = command.options;
  const auto& viewpoint = command.viewpoint;
  const auto& crop = command.crop;
  // With the JSON on standard output, the report for people goes to standard error.
  FILE* report = json_path == "-" ? stderr : stdout;

  std::vector<Eigen::Vector3f> cloud;
  std::string title;
  try {
    if (input.empty()) {
      const auto view = sensor::default_object_view(1);
      for (const auto& p : view.points) cloud.push_back(p.cast<float>());
      options.viewpoint = sensor::default_object_camera().position;
      if (!options.support_plane && !command.fit_table)
        options.support_plane = Eigen::Hyperplane<double, 3>(Eigen::Vector3d::UnitZ(), -sensor::default_object().base.z());  // the table under the can
      title = "embedded default object: soup can 0.32 m in front of the iCub";
      std::fprintf(report,
                   "No cloud file given: planning on the embedded default object (a soup can, radius 34 mm,\n"
                   "0.32 m in front of the iCub, seen from its eyes; %zu points).\n",
                   cloud.size());
    } else {
      io::CloudFile file = io::read_cloud(input);
      cloud = std::move(file.points);
      if (file.viewpoint) options.viewpoint = file.viewpoint->position;
      title = input;
      std::fprintf(report, "Read %s: %zu points (%zu non-finite dropped).\n", input.c_str(), cloud.size(),
                   file.dropped_non_finite);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trigrasp-plan: %s\n", e.what());
    return 1;
  }
  if (viewpoint) options.viewpoint = *viewpoint;
  if (command.fit_table) {
    // In the root frame, where the table is given; the points on it (and below) are dropped
    // before the crop, so that the object's bottom rim is no contact either.
    std::vector<Eigen::Vector3d> in_root;
    for (const auto& p : cloud) in_root.push_back(options.cloud_to_root * p.cast<double>());
    const SupportPlaneFitOptions fit_options;
    const auto fit = fit_support_plane(in_root, options.cloud_to_root * options.viewpoint, fit_options);
    if (!fit) {
      std::fprintf(stderr, "trigrasp-plan: --fit-table: no plane holds %.0f%% of the cloud's points within %.1f mm\n",
                   fit_options.min_fraction * 100.0, fit_options.band * 1e3);
      return 1;
    }
    options.support_plane = fit->plane;
    std::vector<Eigen::Vector3f> kept;
    for (std::size_t i = 0; i < cloud.size(); ++i)
      if (fit->plane.signedDistance(in_root[i]) > 1.5 * fit_options.band) kept.push_back(cloud[i]);
    const Eigen::Vector3d n = fit->plane.normal();
    std::fprintf(report, "Table fitted: %.4f x + %.4f y + %.4f z + %.4f = 0 (root frame), %zu points on it; kept %zu of %zu points above it.\n",
                 n.x(), n.y(), n.z(), fit->plane.offset(), fit->inliers, kept.size(), cloud.size());
    cloud = std::move(kept);
  }
  if (crop) {
    std::vector<Eigen::Vector3f> kept;
    for (const auto& p : cloud)
      if (crop->contains(p.cast<double>())) kept.push_back(p);
    std::fprintf(report, "Crop box kept %zu of %zu points.\n", kept.size(), cloud.size());
    cloud = std::move(kept);
  }

  // Each grasp's Ferrari-Canny epsilon (8-edge cones, unit forces), in the JSON as "quality".
  options.ranking.quality = [](const Triplet& t, double mu) { return grasp_wrench_space(t, mu).epsilon; };
  PlanResult result;
  try {
    if (command.hand_urdf) {
#if TRIGRASP_PLAN_HAS_URDF
      const cli::UrdfHandCommand& h = *command.hand_urdf;
      UrdfHandOptions ho;
      ho.name = std::filesystem::path(h.file).stem().string();
      ho.palm_link = h.palm_link;
      ho.tip_links = h.tip_links;
      for (const auto& l : h.limits) ho.limits.push_back({l.joint, l.lower, l.upper});
      for (const auto& k : h.couplings) ho.couplings.push_back({k.joint, k.driver, k.ratio, k.offset});
      if (h.fingertip_radius) ho.fingertip_radius = *h.fingertip_radius;
      const UrdfHand urdf_hand = UrdfHand::from_file(h.file, ho);
      if (command.arm_urdf) {
        const cli::UrdfArmCommand& a = *command.arm_urdf;
        const UrdfArm urdf_arm = UrdfArm::from_file(a.file, a.base_link, a.tip_link);
        result = plan_with(cloud, options, std::make_tuple(Manipulator<UrdfHand, UrdfArm>{ho.name, urdf_hand, urdf_arm, a.palm_in_tip}));
      } else {
        result = plan_with(cloud, options, std::make_tuple(Manipulator<UrdfHand, NoArm>{ho.name, urdf_hand, {}, Eigen::Isometry3d::Identity()}));
      }
#else
      std::fprintf(stderr, "trigrasp-plan: --hand-urdf: this trigrasp-plan was built without urdfdom (Debian: liburdfdom-dev)\n");
      return 2;
#endif
    } else if (hand == "icub") {
      result = plan(cloud, options);
    } else if (hand == "icub-v2.5") {
      result = plan_with(cloud, options, icub_manipulators<IcubArmVersion::V2_5>());
    } else {
      result = plan_with(cloud, options,
                         std::make_tuple(Manipulator<BarrettHand, NoArm>{"barrett", BarrettHand{}, NoArm{},
                                                                         Eigen::Isometry3d::Identity()}));
    }
  } catch (const std::invalid_argument& e) {
    // An option value the planner refuses for this cloud (a voxel leaf too fine for its extent).
    std::fprintf(stderr, "trigrasp-plan: %s (see --help)\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trigrasp-plan: %s\n", e.what());
    return 1;
  }

  std::fprintf(report, "Sampled %zu points, %zu contacts with a valid normal; searched shapes", result.sampled_points,
               result.contacts);
  for (const auto& s : result.searches) std::fprintf(report, " %d (%s)", s.desired_shape, s.found() ? "found" : "none");
  std::fprintf(report,
               ".\nTimes (ms): sampling %.2f, normals %.2f, search %.2f, hand IK %.2f, arm IK %.2f, total %.2f.\n",
               result.seconds.sampling * 1e3, result.seconds.normals * 1e3, result.seconds.search * 1e3,
               result.seconds.hand_ik * 1e3, result.seconds.arm_ik * 1e3, result.seconds.total * 1e3);
  if (result.found()) {
    const Grasp& g = result.best();
    std::fprintf(report,
                 "Best grasp: %s hand (%s), shape %d, hand IK cost %.3f, manipulability %.4f, force-closure margin "
                 "%.3f rad, epsilon %.4f.\n",
                 g.manipulator_label.c_str(), g.hand_name.c_str(), g.shape, g.hand_ik_cost, g.manipulability,
                 g.force_closure_margin, g.quality.value_or(0.0));
    for (std::size_t f = 0; f < 3; ++f) {
      const auto& c = g.contacts[static_cast<std::size_t>(g.contact_of_finger[f])];
      std::fprintf(report,
                   "  finger %zu on (%.4f, %.4f, %.4f) m, normal (%.3f, %.3f, %.3f): pad error %.3f mm, force-normal "
                   "angle %.3f rad\n",
                   f, c.position.x(), c.position.y(), c.position.z(), c.normal.x(), c.normal.y(), c.normal.z(),
                   g.position_error[f] * 1e3, g.force_normal_angle[f]);
    }
    std::fprintf(report, "  palm at (%.4f, %.4f, %.4f) m; arm reaches it within %.2f mm and %.4f rad.\n",
                 g.palm_in_root.translation().x(), g.palm_in_root.translation().y(), g.palm_in_root.translation().z(),
                 g.arm_position_error * 1e3, g.arm_orientation_error);
    if (!g.clear)
      std::fprintf(report, "  NOT clear: the hand goes %.2f mm into the completed object (more than %.2f mm).\n", g.intrusion * 1e3,
                   options.ranking.max_intrusion * 1e3);
    else if (g.intrusion > 0.0)
      std::fprintf(report,
                   "  clear of the completed object: its deepest part %.1f mm into it, within the %.1f mm allowed (the completed\n"
                   "  object's guessed side stands out of the true one).\n",
                   g.intrusion * 1e3, options.ranking.max_intrusion * 1e3);
    else if (std::isfinite(g.intrusion)) std::fprintf(report, "  clear of the completed object by %.1f mm.\n", -g.intrusion * 1e3);
    else std::fprintf(report, "  clear of the completed object (no capsule checked).\n");
    if (options.support_plane && g.table_depth > 0.0)
      std::fprintf(report, "  below the table: its lowest capsule %.1f mm under it, within the %.1f mm allowed.\n", g.table_depth * 1e3,
                   options.ranking.max_below_table * 1e3);
    else if (options.support_plane) std::fprintf(report, "  above the table: its lowest part %.1f mm over it.\n", -g.table_depth * 1e3);
    else std::fprintf(report, "  no table given (--table, --fit-table): the hand's height above it is not checked.\n");
    const PreGrasp& pre = g.pre_grasp;
    if (pre.planned)
      std::fprintf(report, "  pre-grasp %.0f mm back along (%.3f, %.3f, %.3f): approach %s%s%s\n", options.approach.distance * 1e3,
                   pre.approach_direction.x(), pre.approach_direction.y(), pre.approach_direction.z(), pre.clear ? "clear" : "blocked",
                   pre.reason.empty() ? "" : ": ", pre.reason.c_str());
    else std::fprintf(report, "  no pre-grasp: %s\n", pre.reason.empty() ? "approach planning is off" : pre.reason.c_str());
  } else {
    std::fprintf(report, "No grasp (stage: %s): %s\n", to_string(result.failed_stage), result.reason.c_str());
  }

  try {
    if (!json_path.empty()) {
      const std::string json = io::to_json(result);
      if (json_path == "-") {
        io::write_standard_output(json);
      } else {
        io::write_file_atomically(json_path, json);
        std::fprintf(report, "Wrote %s\n", json_path.c_str());
      }
    }
    if (!svg_path.empty()) {
      io::SvgScene scene;
      scene.title = title;
      scene.mu = options.mu;
      for (const auto& p : cloud) scene.cloud.push_back(options.cloud_to_root * p.cast<double>());
      const auto sample = voxel_sample(cloud, options.front_end.voxel_leaf);
      for (const auto i : sample.indices) scene.sampled.push_back(options.cloud_to_root * cloud[i].cast<double>());
      scene.max_intrusion = options.ranking.max_intrusion;
      scene.max_below_table = options.ranking.max_below_table;
      scene.table = options.support_plane;
      if (result.found()) scene.grasp = result.best();  // drawn with its hand_capsules
      io::write_file_atomically(svg_path, io::to_svg(scene));
      std::fprintf(report, "Wrote %s\n", svg_path.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trigrasp-plan: %s\n", e.what());
    return 1;
  }
  if (std::fflush(stdout) != 0) {
    std::fprintf(stderr, "trigrasp-plan: cannot write to standard output\n");
    return 1;
  }
  return result.found() ? 0 : 3;
}
