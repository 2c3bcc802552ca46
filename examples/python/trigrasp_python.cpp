// trigrasp's Python module (pybind11): plan on an (N, 3) numpy array in place, read a cloud file.
//
//   import trigrasp
//   points, viewpoint = trigrasp.read_cloud("mug.pcd")
//   result = trigrasp.plan(points, viewpoint=viewpoint, seed=1, front_end={"voxel_leaf": 0.01})
//   if result["found"]: print(result["grasps"][0]["palm_pose"])
//
// plan() returns the JSON report (schema trigrasp-plan/4, include/trigrasp/report/json.hpp) as a
// dict: the same keys, the same values. Options go by PlanOptions' names: the scene and run ones
// (mu, seed, time_budget, threads, root_frame, up, cloud_to_root as a 4 x 4 matrix) as keywords,
// each stage's as a dict under its group's name (front_end, completion, search, hand_ik, arm,
// approach, ranking, fallbacks). A bad value is a ValueError with the library's message.
#include <trigrasp/io/read_cloud.hpp>
#include <trigrasp/report/json.hpp>
#include <trigrasp/trigrasp.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>

namespace py = pybind11;

namespace {

// ---- options by name --------------------------------------------------------------------------
void assign(double& field, py::handle v) { field = v.cast<double>(); }
void assign(int& field, py::handle v) { field = v.cast<int>(); }
void assign(bool& field, py::handle v) {
  if (!py::isinstance<py::bool_>(v)) throw py::value_error("expected True or False");
  field = v.cast<bool>();
}
void assign(std::size_t& field, py::handle v) {
  const long long n = v.cast<long long>();
  if (n < 0) throw py::value_error("expected a count >= 0");
  field = static_cast<std::size_t>(n);
}
void assign(std::optional<double>& field, py::handle v) {
  if (v.is_none()) field.reset();
  else field = v.cast<double>();
}
void assign(std::vector<int>& field, py::handle v) { field = v.cast<std::vector<int>>(); }

template <class Group>
using Setters = std::map<std::string, std::function<void(Group&, py::handle)>>;
#define TRIGRASP_OPTION(name) {#name, [](auto& g, py::handle v) { assign(g.name, v); }}

template <class Group>
void set_group(Group& group, const Setters<Group>& setters, const char* group_name, py::handle value) {
  if (!py::isinstance<py::dict>(value)) throw py::type_error(std::string(group_name) + " takes a dict of its options");
  for (const auto& [key, v] : value.cast<py::dict>()) {
    const std::string name = py::cast<std::string>(key);
    const auto it = setters.find(name);
    if (it == setters.end()) {
      std::string known;
      for (const auto& [k, unused] : setters) known += (known.empty() ? "" : ", ") + k;
      throw py::value_error("unknown option " + std::string(group_name) + "." + name + " (known: " + known + ")");
    }
    try {
      it->second(group, v);
    } catch (const py::cast_error&) {
      throw py::value_error(std::string(group_name) + "." + name + ": wrong type");
    }
  }
}

Eigen::Vector3d vector3(py::handle v, const char* what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
  if (!a || a.size() != 3) throw py::value_error(std::string(what) + " must be 3 numbers");
  return {a.at(0), a.at(1), a.at(2)};
}

trigrasp::PlanOptions options_from(const py::kwargs& kwargs) {
  using namespace trigrasp;
  static const Setters<FrontEndOptions> front_end{TRIGRASP_OPTION(voxel_leaf),         TRIGRASP_OPTION(normal_radius),
                                                  TRIGRASP_OPTION(normal_min_neighbours), TRIGRASP_OPTION(pad_fit_tolerance),
                                                  TRIGRASP_OPTION(max_contact_curvature), TRIGRASP_OPTION(points_per_second),
                                                  TRIGRASP_OPTION(min_points),          TRIGRASP_OPTION(max_extent)};
  static const Setters<CompletionOptions> completion{TRIGRASP_OPTION(clearance_surface), TRIGRASP_OPTION(check_mirrors),
                                                     TRIGRASP_OPTION(min_possible_mirrors), TRIGRASP_OPTION(mirror_outset)};
  static const Setters<CandidateSearchOptions> search{TRIGRASP_OPTION(normal_error),       TRIGRASP_OPTION(shape_weight),
                                                      TRIGRASP_OPTION(area_fraction),      TRIGRASP_OPTION(shapes),
                                                      TRIGRASP_OPTION(triplets_per_shape), TRIGRASP_OPTION(keep_separation),
                                                      TRIGRASP_OPTION(search_fraction)};
  static const Setters<HandIkOptions> hand_ik{
      TRIGRASP_OPTION(position_tolerance), TRIGRASP_OPTION(starts),          TRIGRASP_OPTION(all_assignments),
      TRIGRASP_OPTION(time_budget),        TRIGRASP_OPTION(max_evaluations), TRIGRASP_OPTION(palm_reach),
      TRIGRASP_OPTION(start_samples),      TRIGRASP_OPTION(min_passes),      TRIGRASP_OPTION(pad_standoff),
      TRIGRASP_OPTION(phalanx_clearance)};
  static const Setters<ArmStageOptions> arm{TRIGRASP_OPTION(joint_hand_arm)};
  static const Setters<ApproachOptions> approach{TRIGRASP_OPTION(enabled), TRIGRASP_OPTION(grasps), TRIGRASP_OPTION(distance),
                                                 TRIGRASP_OPTION(opening), TRIGRASP_OPTION(path_step)};
  static const Setters<RankingOptions> ranking{TRIGRASP_OPTION(cost_tie), TRIGRASP_OPTION(max_intrusion), TRIGRASP_OPTION(max_below_table), TRIGRASP_OPTION(require_clear)};
  static const Setters<FallbackOptions> fallbacks{TRIGRASP_OPTION(reserve_triplets_per_shape), TRIGRASP_OPTION(hidden_contacts),
                                                  TRIGRASP_OPTION(near_top_search), TRIGRASP_OPTION(near_top_band),
                                                  TRIGRASP_OPTION(near_top_weight)};
  PlanOptions o;
  for (const auto& [key, v] : kwargs) {
    const std::string name = key.cast<std::string>();
    try {
      if (name == "mu") o.mu = v.cast<double>();
      else if (name == "seed") o.seed = v.cast<std::uint64_t>();
      else if (name == "time_budget") o.time_budget = v.cast<double>();
      else if (name == "threads") o.threads = v.cast<unsigned>();
      else if (name == "root_frame") o.root_frame = v.cast<std::string>();
      else if (name == "up") {
        if (v.is_none()) o.up.reset();
        else o.up = vector3(v, "up");
      } else if (name == "cloud_to_root") {
        const auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(v);
        if (!m || m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4) throw py::value_error("cloud_to_root must be a 4 x 4 matrix");
        for (int r = 0; r < 4; ++r)
          for (int c = 0; c < 4; ++c) o.cloud_to_root.matrix()(r, c) = m.at(r, c);
      } else if (name == "front_end") set_group(o.front_end, front_end, "front_end", v);
      else if (name == "completion") set_group(o.completion, completion, "completion", v);
      else if (name == "search") set_group(o.search, search, "search", v);
      else if (name == "hand_ik") set_group(o.hand_ik, hand_ik, "hand_ik", v);
      else if (name == "arm") set_group(o.arm, arm, "arm", v);
      else if (name == "approach") set_group(o.approach, approach, "approach", v);
      else if (name == "ranking") set_group(o.ranking, ranking, "ranking", v);
      else if (name == "fallbacks") set_group(o.fallbacks, fallbacks, "fallbacks", v);
      else throw py::value_error("unknown option '" + name + "'");
    } catch (const py::cast_error&) {
      throw py::value_error("option '" + name + "': wrong type");
    }
  }
  return o;
}

// ---- the cloud, in place ----------------------------------------------------------------------
template <class Scalar>
trigrasp::StridedCloudView<Scalar> view_of(const py::array& points) {
  const auto stride = points.strides(0), column = points.strides(1);
  if (stride < 0 || column < 0) throw py::value_error("trigrasp.plan: points with negative strides (a reversed view): pass a copy");
  return trigrasp::StridedCloudView<Scalar>::fields(points.data(), static_cast<std::size_t>(points.shape(0)), static_cast<std::size_t>(stride), 0,
                                                    static_cast<std::size_t>(column), 2 * static_cast<std::size_t>(column));
}

py::object plan(const py::array& points, const py::object& viewpoint, const py::object& support_plane, const py::kwargs& kwargs) {
  const std::string dtype = py::str(points.dtype()).cast<std::string>();
  const bool is_float = points.dtype().is(py::dtype::of<float>()), is_double = points.dtype().is(py::dtype::of<double>());
  if (points.ndim() != 2 || points.shape(1) != 3 || !(is_float || is_double)) {
    std::ostringstream shape;
    for (py::ssize_t k = 0; k < points.ndim(); ++k) shape << (k ? ", " : "") << points.shape(k);
    throw py::value_error("trigrasp.plan: points must be an (N, 3) float32 or float64 array, not shape (" + shape.str() + ") of " + dtype);
  }
  trigrasp::PlanOptions o = options_from(kwargs);
  if (!viewpoint.is_none()) o.viewpoint = vector3(viewpoint, "viewpoint");
  if (!support_plane.is_none()) {
    // (a, b, c, d) with a x + b y + c z + d = 0, root frame, (a, b, c) pointing up: PlanOptions::support_plane.
    const auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(support_plane);
    if (!p || p.size() != 4) throw py::value_error("support_plane must be 4 numbers (a, b, c, d)");
    const Eigen::Vector3d n(p.at(0), p.at(1), p.at(2));
    if (!(n.norm() > 1e-9) || !n.allFinite()) throw py::value_error("support_plane's normal (a, b, c) must be finite and non-zero");
    o.support_plane = Eigen::Hyperplane<double, 3>(n / n.norm(), p.at(3) / n.norm());
  }
  trigrasp::PlanResult result;
  {
    py::gil_scoped_release unlocked;  // the planner reads the array in place; other Python threads run
    result = is_float ? trigrasp::plan(view_of<float>(points), o) : trigrasp::plan(view_of<double>(points), o);
  }
  return py::module_::import("json").attr("loads")(trigrasp::io::to_json(result));
}

py::tuple read_cloud(const std::string& path) {
  trigrasp::io::CloudFile file = trigrasp::io::read_cloud(path);
  py::array_t<float> points({static_cast<py::ssize_t>(file.points.size()), py::ssize_t{3}});
  auto out = points.mutable_unchecked<2>();
  for (std::size_t i = 0; i < file.points.size(); ++i)
    for (int a = 0; a < 3; ++a) out(static_cast<py::ssize_t>(i), a) = file.points[i][a];
  py::object viewpoint = py::none();
  if (file.viewpoint) viewpoint = py::make_tuple(file.viewpoint->position.x(), file.viewpoint->position.y(), file.viewpoint->position.z());
  return py::make_tuple(points, viewpoint);
}

}  // namespace

PYBIND11_MODULE(trigrasp, m) {
  m.doc() = "Three-finger precision grasps on single-view point clouds.";
  m.attr("__version__") = trigrasp::kVersion;
  m.def("plan", &plan, py::arg("points"), py::kw_only(), py::arg("viewpoint") = py::none(), py::arg("support_plane") = py::none(),
        "Plans grasps on an (N, 3) float32 or float64 array (metres, the cloud frame), read in place. viewpoint: the sensor "
        "position (cloud frame). support_plane: (a, b, c, d), root frame, its normal up: the table no part of the hand may go more than ranking.max_below_table (2 mm) below. Options by PlanOptions' names. Returns "
        "the JSON report (schema trigrasp-plan/4) as a dict.");
  m.def("read_cloud", &read_cloud, py::arg("path"),
        "Reads a PCD, PLY or XYZ file: (points as an (N, 3) float32 array of its finite points, viewpoint or None).");
}
