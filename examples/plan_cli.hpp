// trigrasp-plan's command line: every option parsed strictly into a PlanCommand, or a UsageError
// naming the option. Whole numbers are whole (no sign, no fraction, no exponent, in range); real
// numbers are finite and in their option's range; a zero quaternion and an inverted crop box are
// refused; the PlanOptions that come out are validated. Kept apart from main() so that the
// argument fuzzer (tests/fuzz/fuzz_cli.cpp) and the tests can call it.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <trigrasp/pipeline.hpp>
#include <vector>

namespace trigrasp::cli {

/// A command line that cannot be run: the message names the option and what it takes.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// --hand-urdf and the options that go with it: any hand from its URDF (trigrasp::UrdfHand).
struct UrdfHandCommand {
  std::string file, palm_link;
  std::array<std::string, 3> tip_links;
  struct Limit {
    std::string joint;  ///< a name or a '*' pattern
    double lower = 0.0, upper = 0.0;
  };
  std::vector<Limit> limits;  ///< --joint-limit
  struct Coupling {
    std::string joint, driver;  ///< driver empty: the joint is held at `offset`
    double ratio = 1.0, offset = 0.0;
  };
  std::vector<Coupling> couplings;         ///< --coupling
  std::optional<double> fingertip_radius;  ///< --fingertip-radius, metres
};

/// --arm-urdf: the arm that carries a --hand-urdf hand (trigrasp::UrdfArm).
struct UrdfArmCommand {
  std::string file, base_link, tip_link;
  Eigen::Isometry3d palm_in_tip = Eigen::Isometry3d::Identity();  ///< --palm-in-tip
};

struct PlanCommand {
  std::string input;      ///< cloud file; empty: the embedded default object
  std::string json_path;  ///< "-": standard output
  std::string svg_path;
  std::string hand = "icub";  ///< icub, icub-v2.5 or barrett; ignored with hand_urdf
  std::optional<UrdfHandCommand> hand_urdf;
  std::optional<UrdfArmCommand> arm_urdf;
  PlanOptions options;
  std::optional<Eigen::Vector3d> viewpoint;  ///< cloud frame, metres
  std::optional<Eigen::AlignedBox3d> crop;   ///< cloud frame, metres
  bool fit_table = false;  ///< fit options.support_plane to the cloud (before the crop) and drop its points
  bool help = false;
};

namespace detail {

/// A whole number in [lo, hi]: decimal digits only.
inline std::uint64_t parse_whole(std::string_view text, std::string_view option, std::uint64_t lo, std::uint64_t hi) {
  std::uint64_t v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string_view::npos;
  if (!digits || r.ec != std::errc() || r.ptr != text.data() + text.size() || v < lo || v > hi)
    throw UsageError(std::string(option) + " takes a whole number from " + std::to_string(lo) + " to " +
                     std::to_string(hi) + ", not '" + std::string(text) + "'");
  return v;
}

/// A finite real number in [lo, hi] (open at lo when `open_low`).
inline double parse_real(std::string_view text, std::string_view option, double lo, double hi, bool open_low = false) {
  std::string_view digits = text;
  if (digits.size() > 1 && digits.front() == '+' && digits[1] != '-') digits.remove_prefix(1);  // "+-1" is no number
  double v = 0.0;
  const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || r.ec != std::errc() || r.ptr != digits.data() + digits.size() || !std::isfinite(v))
    throw UsageError(std::string(option) + " takes a finite number, not '" + std::string(text) + "'");
  if (v < lo || v > hi || (open_low && v == lo)) {
    auto show = [](double x) {
      std::string s = std::to_string(x);
      s.erase(s.find_last_not_of('0') + 1);
      if (!s.empty() && s.back() == '.') s.pop_back();
      return s;
    };
    throw UsageError(std::string(option) + " takes a number in " + (open_low ? "(" : "[") + show(lo) + ", " + show(hi) +
                     "], not '" + std::string(text) + "'");
  }
  return v;
}

}  // namespace detail

/// Parses trigrasp-plan's arguments (without the program's name).
inline PlanCommand parse_plan_arguments(const std::vector<std::string>& args) {
  PlanCommand c;
  PlanOptions& o = c.options;
  constexpr double kBig = 1e6;  // metres: any coordinate a robot's cloud can have
  std::size_t i = 0;
  auto value = [&](std::string_view option) -> const std::string& {
    if (i + 1 >= args.size()) throw UsageError(std::string(option) + " needs a value");
    return args[++i];
  };
  auto real = [&](std::string_view option, double lo, double hi, bool open_low = false) {
    return detail::parse_real(value(option), option, lo, hi, open_low);
  };
  auto whole = [&](std::string_view option, std::uint64_t lo, std::uint64_t hi) {
    return detail::parse_whole(value(option), option, lo, hi);
  };
  std::vector<UrdfHandCommand::Limit> joint_limits;
  std::vector<UrdfHandCommand::Coupling> couplings;
  std::optional<double> fingertip_radius;
  std::optional<Eigen::Isometry3d> palm_in_tip;
  for (; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      // Only the help is asked for: the options read so far (which may be ones the planner
      // refuses, not yet validated) are not given back.
      PlanCommand help_only;
      help_only.help = true;
      return help_only;
    } else if (a == "--hand") {
      c.hand = value(a);
      if (c.hand != "icub" && c.hand != "icub-v2.5" && c.hand != "barrett")
        throw UsageError("--hand is icub, icub-v2.5 or barrett, not '" + c.hand + "'");
    } else if (a == "--hand-urdf") {
      UrdfHandCommand h;
      h.file = value(a);
      h.palm_link = value(a);
      const std::string tips = value(a);
      std::size_t from = 0;
      for (std::size_t k = 0; k < 3; ++k) {
        const std::size_t comma = k < 2 ? tips.find(',', from) : tips.size();
        if (comma == std::string::npos || comma == from || (k == 2 && tips.find(',', from) != std::string::npos))
          throw UsageError("--hand-urdf FILE PALM TIP,TIP,TIP: three fingertip links, comma-separated, not '" + tips + "'");
        h.tip_links[k] = tips.substr(from, comma - from);
        from = comma + 1;
      }
      if (h.file.empty() || h.palm_link.empty()) throw UsageError("--hand-urdf FILE PALM TIP,TIP,TIP: an empty file or palm link");
      if (c.hand_urdf) throw UsageError("--hand-urdf given twice");
      c.hand_urdf = std::move(h);
    } else if (a == "--joint-limit") {
      UrdfHandCommand::Limit l;
      l.joint = value(a);
      l.lower = real(a, -kBig, kBig);
      l.upper = real(a, -kBig, kBig);
      if (l.joint.empty() || l.lower > l.upper) throw UsageError("--joint-limit JOINT LOWER UPPER: a joint name and lower <= upper");
      joint_limits.push_back(l);
    } else if (a == "--coupling") {
      UrdfHandCommand::Coupling k;
      k.joint = value(a);
      const std::string driver = value(a);
      k.driver = driver == "-" ? std::string() : driver;
      k.ratio = real(a, -kBig, kBig);
      k.offset = real(a, -kBig, kBig);
      if (k.joint.empty() || driver.empty())
        throw UsageError("--coupling JOINT DRIVER RATIO OFFSET: joint and driver names ('-': the joint held at OFFSET)");
      couplings.push_back(k);
    } else if (a == "--fingertip-radius") {
      fingertip_radius = real(a, 0.0, 0.1, true);
    } else if (a == "--arm-urdf") {
      UrdfArmCommand arm;
      arm.file = value(a);
      arm.base_link = value(a);
      arm.tip_link = value(a);
      if (arm.file.empty() || arm.base_link.empty() || arm.tip_link.empty()) throw UsageError("--arm-urdf FILE BASE TIP: three non-empty values");
      if (c.arm_urdf) throw UsageError("--arm-urdf given twice");
      if (palm_in_tip) arm.palm_in_tip = *palm_in_tip;
      c.arm_urdf = std::move(arm);
    } else if (a == "--palm-in-tip") {
      double v[7];
      for (double& x : v) x = real(a, -kBig, kBig);
      const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
      if (!(q.norm() > 1e-9)) throw UsageError("--palm-in-tip x y z qw qx qy qz: the quaternion is zero");
      Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
      t.translation() << v[0], v[1], v[2];
      t.linear() = q.normalized().toRotationMatrix();
      palm_in_tip = t;
      if (c.arm_urdf) c.arm_urdf->palm_in_tip = t;
    } else if (a == "--mu") {
      o.mu = real(a, 0.0, 10.0, true);
    } else if (a == "--normal-error") {
      o.search.normal_error = real(a, 0.0, 1.5);
    } else if (a == "--pad-standoff") {
      o.hand_ik.pad_standoff = real(a, 0.0, 0.05);
    } else if (a == "--max-curvature") {
      o.front_end.max_contact_curvature = real(a, 0.0, 1.0);
    } else if (a == "--pad-fit-tolerance") {
      if (const double t = real(a, -1.0, 1.0); t >= 0.0) o.front_end.pad_fit_tolerance = t;
      else o.front_end.pad_fit_tolerance.reset();  // negative: no pad check
    } else if (a == "--area-fraction") {
      o.search.area_fraction = real(a, 0.0, 1.0, true);
    } else if (a == "--clearance") {  // the default; kept so that older command lines still run
      o.hand_ik.phalanx_clearance = true;
    } else if (a == "--no-clearance") {
      o.hand_ik.phalanx_clearance = false;
    } else if (a == "--require-clear") {
      o.ranking.require_clear = true;
    } else if (a == "--hidden-contacts") {  // the default; kept so that older command lines still run
      o.fallbacks.hidden_contacts = true;
    } else if (a == "--no-hidden-contacts") {
      o.fallbacks.hidden_contacts = false;
    } else if (a == "--mirror-outset") {
      o.completion.mirror_outset = real(a, 0.0, 0.049);
    } else if (a == "--mirror-from-seen") {
      throw UsageError("--mirror-from-seen is gone: mirroring the seen points rather than their fitted planes changed nothing on the evaluation corpus");
    } else if (a == "--near-top") {  // the default
      o.fallbacks.near_top_search = true;
    } else if (a == "--no-near-top") {
      o.fallbacks.near_top_search = false;
    } else if (a == "--no-fallbacks") {
      o.fallbacks.turn_off();
    } else if (a == "--thorough") {
      throw UsageError("--thorough is gone: its fallbacks (reserve triplets, the hidden back, the near-top search) are the defaults, "
                       "and its other settings passed no more on the evaluation corpus");
    } else if (a == "--ik-starts") {
      o.hand_ik.starts = static_cast<int>(whole(a, 1, 100));
    } else if (a == "--up") {
      Eigen::Vector3d up;
      for (int k = 0; k < 3; ++k) up[k] = real(a, -1.0, 1.0);
      const double n = up.norm();
      if (n > 0.0 && std::abs(n - 1.0) > 1e-3)
        throw UsageError("--up takes a unit vector or 0 0 0 (its length is " + std::to_string(n) + ")");
      if (n > 0.0) o.up = Eigen::Vector3d(up / n);
      else o.up.reset();  // held in the air: the point reflection
    } else if (a == "--table") {
      double v[4];
      for (double& x : v) x = real(a, -kBig, kBig);
      const Eigen::Vector3d n(v[0], v[1], v[2]);
      if (!(n.norm() > 1e-9)) throw UsageError("--table a b c d (a x + b y + c z + d = 0, root frame): the normal (a, b, c) is zero");
      o.support_plane = Eigen::Hyperplane<double, 3>(n / n.norm(), v[3] / n.norm());
    } else if (a == "--fit-table") {
      c.fit_table = true;
    } else if (a == "--reserve") {
      o.fallbacks.reserve_triplets_per_shape = static_cast<std::size_t>(whole(a, 0, 100));
    } else if (a == "--seed") {
      o.seed = whole(a, 0, std::numeric_limits<std::uint64_t>::max());
    } else if (a == "--budget") {
      o.time_budget = real(a, 0.0, 3600.0, true);
    } else if (a == "--leaf") {
      o.front_end.voxel_leaf = real(a, 0.0, 1.0, true);
    } else if (a == "--radius") {
      o.front_end.normal_radius = real(a, 0.0, 1.0, true);
    } else if (a == "--triplets") {
      o.search.triplets_per_shape = static_cast<std::size_t>(whole(a, 1, 100));
    } else if (a == "--threads") {
      o.threads = static_cast<unsigned>(whole(a, 0, trigrasp::detail::kMaxThreads));
    } else if (a == "--crop") {
      double v[6];
      for (double& x : v) x = real(a, -kBig, kBig);
      for (int k = 0; k < 3; ++k) {
        if (v[2 * k] > v[2 * k + 1])
          throw UsageError("--crop x0 x1 y0 y1 z0 z1: the box is inverted along " + std::string(1, "xyz"[k]) + " (" +
                           std::to_string(v[2 * k]) + " > " + std::to_string(v[2 * k + 1]) + ")");
      }
      c.crop = Eigen::AlignedBox3d(Eigen::Vector3d(v[0], v[2], v[4]), Eigen::Vector3d(v[1], v[3], v[5]));
    } else if (a == "--cloud-to-root" || a == "--cloud-to-root-xyzw") {
      // w first (Eigen's order) or, with -xyzw, w last (ROS and tf2's).
      const bool w_last = a == "--cloud-to-root-xyzw";
      double v[7];
      for (double& x : v) x = real(a, -kBig, kBig);
      const Eigen::Quaterniond q = w_last ? Eigen::Quaterniond(v[6], v[3], v[4], v[5]) : Eigen::Quaterniond(v[3], v[4], v[5], v[6]);
      if (!(q.norm() > 1e-9)) throw UsageError(a + (w_last ? " x y z qx qy qz qw" : " x y z qw qx qy qz") + ": the quaternion is zero");
      o.cloud_to_root = Eigen::Isometry3d::Identity();
      o.cloud_to_root.translation() << v[0], v[1], v[2];
      o.cloud_to_root.linear() = q.normalized().toRotationMatrix();
    } else if (a == "--approach") {
      o.approach.distance = real(a, 0.0, 0.5, true);
    } else if (a == "--no-approach") {
      o.approach.enabled = false;
    } else if (a == "--frame") {
      o.root_frame = value(a);
      if (o.root_frame.empty()) throw UsageError("--frame needs the root frame's name");
    } else if (a == "--viewpoint") {
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) p[k] = real(a, -kBig, kBig);
      c.viewpoint = p;
    } else if (a == "--json") {
      c.json_path = value(a);
      if (c.json_path.empty()) throw UsageError("--json needs a file name, or - for standard output");
    } else if (a == "--svg") {
      c.svg_path = value(a);
      if (c.svg_path.empty() || c.svg_path == "-") throw UsageError("--svg needs a file name");
    } else if (!a.empty() && a[0] == '-') {
      throw UsageError("unknown option '" + a + "'");
    } else if (c.input.empty()) {
      if (a.empty()) throw UsageError("an empty cloud file name");
      c.input = a;
    } else {
      throw UsageError("one cloud file at most");
    }
  }
  if (c.hand_urdf) {
    c.hand_urdf->limits = std::move(joint_limits);
    c.hand_urdf->couplings = std::move(couplings);
    c.hand_urdf->fingertip_radius = fingertip_radius;
  } else if (!joint_limits.empty() || !couplings.empty() || fingertip_radius || c.arm_urdf || palm_in_tip) {
    throw UsageError("--joint-limit, --coupling, --fingertip-radius, --arm-urdf and --palm-in-tip go with --hand-urdf");
  }
  if (palm_in_tip && !c.arm_urdf) throw UsageError("--palm-in-tip goes with --arm-urdf");
  if (c.fit_table && o.support_plane) throw UsageError("--table and --fit-table: give the table or have it fitted, not both");
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return c;
}

}  // namespace trigrasp::cli
