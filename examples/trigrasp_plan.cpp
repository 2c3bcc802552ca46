// trigrasp-plan: plan a three-finger grasp on a point cloud (PCD), or, with no file, on the
// embedded default object, and write the ranked grasps as JSON and a picture as SVG.
#include <trigrasp/hand/barrett_hand.hpp>
#include <trigrasp/io/json.hpp>
#include <trigrasp/io/pcd.hpp>
#include <trigrasp/io/ply.hpp>
#include <trigrasp/io/xyz.hpp>
#include <trigrasp/io/svg.hpp>
#include <trigrasp/pipeline.hpp>
#include <trigrasp/quality.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

using namespace trigrasp;

namespace {

void print_help() {
  std::printf(
      "usage: trigrasp-plan [cloud.pcd|.ply|.xyz] [options]\n"
      "Plans a three-finger precision grasp (Gori et al., ICRA 2014) on a single-view point cloud.\n"
      "With no cloud file it plans on the embedded default object: a soup can (radius 34 mm, height\n"
      "102 mm) 0.32 m in front of the iCub, seen from its eyes with stereo-like noise.\n"
      "Units: metres, radians, seconds. Frames: the robot's root frame (iCub: x back, y right, z up)\n"
      "unless --cloud-to-root says where the cloud's frame is.\n\n"
      "  --hand H            icub (iKin's hands and v1 arms, both sides; default), icub-v2.5 (the\n"
      "                      iCub 2.5 URDF's hands and arms) or barrett (no arm model)\n"
      "  --mu M              friction coefficient (default 0.6)\n"
      "  --normal-error E    radians the estimated normals may be off (default 0.08): triplets force\n"
      "                      closure only with wider cones than atan(mu) - E rank after the others\n"
      "  --pad-fit-tolerance T  metres (default 0.002): a sampled point is no contact when a fingertip\n"
      "                      pad resting on it along its normal would come closer than its radius\n"
      "                      less T to a cloud point; negative: no such check\n"
      "  --pad-standoff S    metres (default 0): each fingertip pad is aimed S short of its contact,\n"
      "                      along the normal, a margin for the sensor's noise\n"
      "  --max-curvature C   surface variation (0 to 1/3; default 1: none) above which a contact is an\n"
      "                      edge, searched only when no other grasp is clear, usable and robust\n"
      "  --seed N            search seed (default 1); the same seed gives the same grasp\n"
      "  --budget S          wall-clock budget for the whole plan, seconds (default 1)\n"
      "  --leaf L            voxel leaf, metres (default 0.01)\n"
      "  --radius R          normal neighbourhood radius, metres (default 0.0065: the fingertip)\n"
      "  --triplets K        triplets kept per grasp shape (default 1)\n"
      "  --area-fraction F   the search favours triangles up to F x the hand's largest (default 0.5)\n"
      "  --clearance         keep the palm and phalanges a capsule radius from the object (the view\n"
      "                      completed by symmetry) in the hand IK; slower, fewer grasps into the object\n"
      "  --ik-starts N       hand IK passes per triplet while none succeeds (default 3; the first\n"
      "                      from sampled hand configurations, later ones from random joints)\n"
      "  --thorough          --clearance --reserve 8 --hidden-contacts --near-top --ik-starts 6\n"
      "                      --max-curvature 0.06 --normal-error 0.16 --pad-standoff 0.0005, and\n"
      "                      --budget 3 unless longer\n"
      "                      (trigrasp::thorough_options): the settings that pass most often on the\n"
      "                      evaluation harness, several times slower; later options override them\n"
      "  --reserve R         keep R more triplets per shape, solved only when no grasp is clear of the\n"
      "                      object and reachable (default 0)\n"
      "                      (slower; grasps that stay clear of the unseen side more often)\n"
      "  --require-clear     return no grasp rather than one that goes more than 0.5 mm into the object\n"
      "                      as the planner completed it (the reason gives the shallowest)\n"
      "  --hidden-contacts   when the seen side gives no clear grasp, search the hidden back too (the\n"
      "                      view completed by symmetry); a grasp may then touch points not in the cloud\n"
      "  --mirror-outset M   metres (default 0.0025): the hidden back's contacts (--hidden-contacts,\n"
      "                      --clearance) are moved this far out along their normals, since the\n"
      "                      completed back is uncertain by a few millimetres\n"
      "  --mirror-from-seen  mirror the seen points themselves rather than their neighbourhoods'\n"
      "                      fitted planes (which average the sensor's depth noise away; the default)\n"
      "  --near-top          when no grasp found so far is clear, search once more favouring contacts\n"
      "                      within 0.015 m of the view's top (along --up), where a hand from above\n"
      "                      keeps clear of the unseen side\n"
      "  --up x y z          upward normal of the support the object stands on, root frame, unit\n"
      "                      (default 0 0 1); the view is completed by a half turn about the vertical\n"
      "                      through the object; 0 0 0: by point reflection through its centre\n"
      "  --threads T         worker threads, 0 = all cores (default 0)\n"
      "  --crop x0 x1 y0 y1 z0 z1   keep only points inside this box, metres, cloud frame\n"
      "  --cloud-to-root x y z qw qx qy qz   pose of the cloud's frame in the root frame (default identity)\n"
      "  --viewpoint x y z   sensor position in the cloud frame, orients the normals\n"
      "                      (default: the PCD's VIEWPOINT, else the cloud frame's origin)\n"
      "  --json FILE         write the result as JSON (schema trigrasp-plan/1), '-' for stdout\n"
      "  --svg FILE          write a picture: three orthographic views and one oblique view\n"
      "  --help              this text\n");
}

[[noreturn]] void usage_error(const std::string& what) {
  std::fprintf(stderr, "trigrasp-plan: %s (see --help)\n", what.c_str());
  std::exit(2);
}

double number(int& i, int argc, char** argv, const char* name) {
  if (i + 1 >= argc) usage_error(std::string(name) + " needs a value");
  char* end = nullptr;
  const char* text = argv[++i];
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0') usage_error(std::string(name) + " expects a number, got '" + text + "'");
  return v;
}

template <class Hand>
std::vector<Capsule> capsules_in_root(const Hand& hand, const Grasp& g) {
  std::vector<Capsule> out = hand.capsules(g.hand_joints);
  for (auto& c : out) {
    c.a = g.palm_in_root * c.a;
    c.b = g.palm_in_root * c.b;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  std::string input, json_path, svg_path, hand = "icub";
  PlanOptions options;
  std::optional<Eigen::Vector3d> viewpoint;
  std::optional<Eigen::AlignedBox3d> crop;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      print_help();
      return 0;
    } else if (a == "--hand") {
      if (i + 1 >= argc) usage_error("--hand needs a value");
      hand = argv[++i];
      if (hand != "icub" && hand != "icub-v2.5" && hand != "barrett") usage_error("--hand is icub, icub-v2.5 or barrett, not '" + hand + "'");
    } else if (a == "--mu") {
      options.mu = number(i, argc, argv, "--mu");
    } else if (a == "--normal-error") {
      options.normal_error = number(i, argc, argv, "--normal-error");
    } else if (a == "--pad-standoff") {
      options.hand_ik.pad_standoff = number(i, argc, argv, "--pad-standoff");
    } else if (a == "--max-curvature") {
      options.max_contact_curvature = number(i, argc, argv, "--max-curvature");
    } else if (a == "--pad-fit-tolerance") {
      options.pad_fit_tolerance = number(i, argc, argv, "--pad-fit-tolerance");
    } else if (a == "--area-fraction") {
      options.area_fraction = number(i, argc, argv, "--area-fraction");
    } else if (a == "--clearance") {
      options.hand_ik.phalanx_clearance = true;
    } else if (a == "--require-clear") {
      options.require_clear = true;
    } else if (a == "--hidden-contacts") {
      options.hidden_contacts = true;
    } else if (a == "--mirror-outset") {
      options.mirror_outset = number(i, argc, argv, "--mirror-outset");
    } else if (a == "--mirror-from-seen") {
      options.mirror_from_plane = false;
    } else if (a == "--near-top") {
      options.near_top_search = true;
    } else if (a == "--thorough") {
      options = trigrasp::thorough_options(options);
    } else if (a == "--ik-starts") {
      const double n = number(i, argc, argv, "--ik-starts");
      if (!(n >= 1.0 && n <= 100.0 && n == std::floor(n))) usage_error("--ik-starts is a whole number from 1 to 100");
      options.hand_ik.starts = static_cast<int>(n);
    } else if (a == "--up") {
      for (int k = 0; k < 3; ++k) options.up[k] = number(i, argc, argv, "--up");
    } else if (a == "--reserve") {
      const double r = number(i, argc, argv, "--reserve");
      if (!(r >= 0.0 && r <= 100.0 && r == std::floor(r))) usage_error("--reserve is a whole number from 0 to 100");
      options.reserve_triplets_per_shape = static_cast<std::size_t>(r);
    } else if (a == "--seed") {
      options.seed = static_cast<std::uint64_t>(number(i, argc, argv, "--seed"));
    } else if (a == "--budget") {
      options.time_budget = number(i, argc, argv, "--budget");
    } else if (a == "--leaf") {
      options.voxel_leaf = number(i, argc, argv, "--leaf");
    } else if (a == "--radius") {
      options.normal_radius = number(i, argc, argv, "--radius");
    } else if (a == "--triplets") {
      options.triplets_per_shape = static_cast<std::size_t>(number(i, argc, argv, "--triplets"));
    } else if (a == "--threads") {
      options.threads = static_cast<unsigned>(number(i, argc, argv, "--threads"));
    } else if (a == "--crop") {
      double v[6];
      for (double& x : v) x = number(i, argc, argv, "--crop");
      crop = Eigen::AlignedBox3d(Eigen::Vector3d(v[0], v[2], v[4]), Eigen::Vector3d(v[1], v[3], v[5]));
    } else if (a == "--cloud-to-root") {
      double v[7];
      for (double& x : v) x = number(i, argc, argv, "--cloud-to-root");
      options.cloud_to_root = Eigen::Isometry3d::Identity();
      options.cloud_to_root.translation() << v[0], v[1], v[2];
      options.cloud_to_root.linear() = Eigen::Quaterniond(v[3], v[4], v[5], v[6]).normalized().toRotationMatrix();
    } else if (a == "--viewpoint") {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = number(i, argc, argv, "--viewpoint");
      viewpoint = p;
    } else if (a == "--json") {
      if (i + 1 >= argc) usage_error("--json needs a file");
      json_path = argv[++i];
    } else if (a == "--svg") {
      if (i + 1 >= argc) usage_error("--svg needs a file");
      svg_path = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      usage_error("unknown option '" + a + "'");
    } else if (input.empty()) {
      input = a;
    } else {
      usage_error("one cloud file at most");
    }
  }

  std::vector<Eigen::Vector3f> cloud;
  std::string title;
  try {
    if (input.empty()) {
      const auto view = sensor::default_object_view(1);
      for (const auto& p : view.points) cloud.push_back(p.cast<float>());
      options.viewpoint = sensor::icub_eyes_looking_at(Eigen::Vector3d(-0.32, 0.0, -0.049)).position;
      title = "embedded default object: soup can 0.32 m in front of the iCub";
      std::printf("No cloud file given: planning on the embedded default object (a soup can, radius 34 mm,\n"
                  "0.32 m in front of the iCub, seen from its eyes; %zu points).\n", cloud.size());
    } else {
      const std::string ext = input.size() >= 4 ? input.substr(input.size() - 4) : "";
      io::CloudFile file = ext == ".ply" ? io::read_ply(input) : ext == ".xyz" || ext == ".txt" ? io::read_xyz(input) : io::read_pcd(input);
      cloud = std::move(file.points);
      if (file.viewpoint) options.viewpoint = file.viewpoint->position;
      title = input;
      std::printf("Read %s: %zu points (%zu non-finite dropped).\n", input.c_str(), cloud.size(), file.dropped_non_finite);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trigrasp-plan: %s\n", e.what());
    return 1;
  }
  if (viewpoint) options.viewpoint = *viewpoint;
  if (crop) {
    std::vector<Eigen::Vector3f> kept;
    for (const auto& p : cloud)
      if (crop->contains(p.cast<double>())) kept.push_back(p);
    std::printf("Crop box kept %zu of %zu points.\n", kept.size(), cloud.size());
    cloud = std::move(kept);
  }

  // Each grasp's Ferrari-Canny epsilon (8-edge cones, unit forces), in the JSON as "quality".
  options.quality = [](const Triplet& t, double mu) { return grasp_wrench_space(t, mu).epsilon; };
  PlanResult result;
  try {
    if (hand == "icub") {
      result = plan(cloud, options);
    } else if (hand == "icub-v2.5") {
      result = plan_with(cloud, options, icub_manipulators<IcubArmVersion::V2_5>());
    } else {
      result = plan_with(cloud, options, std::make_tuple(Manipulator<BarrettHand, NoArm>{"barrett", BarrettHand{}, NoArm{}, Eigen::Isometry3d::Identity()}));
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "trigrasp-plan: %s\n", e.what());
    return 1;
  }

  std::printf("Sampled %zu points, %zu contacts with a valid normal; searched shapes", result.sampled_points, result.contacts);
  for (const auto& s : result.searches) std::printf(" %d (%s)", s.desired_shape, s.found() ? "found" : "none");
  std::printf(".\nTimes (ms): sampling %.2f, normals %.2f, search %.2f, hand IK %.2f, arm IK %.2f, total %.2f.\n", result.seconds.sampling * 1e3,
              result.seconds.normals * 1e3, result.seconds.search * 1e3, result.seconds.hand_ik * 1e3, result.seconds.arm_ik * 1e3,
              result.seconds.total * 1e3);
  if (result.found()) {
    const Grasp& g = result.best();
    std::printf("Best grasp: %s hand (%s), shape %d, hand IK cost %.3f, manipulability %.4f, force-closure margin %.3f rad, epsilon %.4f.\n",
                g.manipulator_label.c_str(), g.hand_name.c_str(), g.shape, g.hand_ik_cost, g.manipulability, g.force_closure_margin,
                g.quality.value_or(0.0));
    for (std::size_t f = 0; f < 3; ++f) {
      const auto& c = g.contacts[static_cast<std::size_t>(g.contact_of_finger[f])];
      std::printf("  finger %zu on (%.4f, %.4f, %.4f) m, normal (%.3f, %.3f, %.3f): pad error %.3f mm, force-normal angle %.3f rad\n", f,
                  c.position.x(), c.position.y(), c.position.z(), c.normal.x(), c.normal.y(), c.normal.z(), g.position_error[f] * 1e3,
                  g.force_normal_angle[f]);
    }
    std::printf("  palm at (%.4f, %.4f, %.4f) m; arm reaches it within %.2f mm and %.4f rad.\n", g.palm_in_root.translation().x(),
                g.palm_in_root.translation().y(), g.palm_in_root.translation().z(), g.arm_position_error * 1e3, g.arm_orientation_error);
  } else {
    std::printf("No grasp (stage: %s): %s\n", to_string(result.failed_stage), result.reason.c_str());
  }

  if (!json_path.empty()) {
    const std::string json = io::to_json(result);
    if (json_path == "-") {
      std::fwrite(json.data(), 1, json.size(), stdout);
    } else {
      std::ofstream(json_path) << json;
      std::printf("Wrote %s\n", json_path.c_str());
    }
  }
  if (!svg_path.empty()) {
    io::SvgScene scene;
    scene.title = title;
    scene.mu = options.mu;
    for (const auto& p : cloud) scene.cloud.push_back(options.cloud_to_root * p.cast<double>());
    const auto sample = voxel_sample(cloud, options.voxel_leaf);
    for (const auto i : sample.indices) scene.sampled.push_back(options.cloud_to_root * cloud[i].cast<double>());
    if (result.found()) {
      const Grasp& g = result.best();
      scene.grasp = g;
      if (hand == "barrett") scene.hand = capsules_in_root(BarrettHand{}, g);
      else if (hand == "icub-v2.5" && g.manipulator == 0) scene.hand = capsules_in_root(IcubHand<Side::Right, IcubHandVersion::V2_5>{}, g);
      else if (hand == "icub-v2.5") scene.hand = capsules_in_root(IcubHand<Side::Left, IcubHandVersion::V2_5>{}, g);
      else if (g.manipulator == 0) scene.hand = capsules_in_root(IcubRightHand{}, g);
      else scene.hand = capsules_in_root(IcubLeftHand{}, g);
    }
    std::ofstream(svg_path) << io::to_svg(scene);
    std::printf("Wrote %s\n", svg_path.c_str());
  }
  return result.found() ? 0 : 3;
}
