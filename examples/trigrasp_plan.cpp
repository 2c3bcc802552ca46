// trigrasp-plan: the main example. With no input it works on the embedded default object (a
// soup can seen by the iCub's eyes) and reports what each implemented stage of the pipeline
// produces. Grasp search, hand and arm inverse kinematics are added stage by stage.
#include <trigrasp/trigrasp.hpp>
#include <trigrasp/search/dpso.hpp>
#include <trigrasp/search/shapes.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <span>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

void print_help() {
  std::printf(
      "usage: trigrasp-plan [options]\n"
      "Plans on the embedded default object: a soup can (r 34 mm, h 102 mm) 0.32 m in front of the\n"
      "iCub, seen from its eyes with stereo-like noise; all values in the iCub root frame (x back,\n"
      "y right, z up), metres.\n\n"
      "  --radius R    normal neighbourhood radius, metres (default 0.0065, the fingertip radius)\n"
      "  --leaf S      voxel leaf, metres (default 0.01)\n"
      "  --seed N      seed of the synthetic sensor's noise (default 1)\n"
      "  --threads T   worker threads, 0 = all (default 0)\n"
      "  --help        this text\n");
}

double parse_double(const char* name, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0') {
    std::fprintf(stderr, "trigrasp-plan: %s expects a number, got '%s'\n", name, text);
    std::exit(2);
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  double radius = trigrasp::kIcubFingertipRadius;
  double leaf = 0.01;
  double seed = 1;
  double threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> const char* {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "trigrasp-plan: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--help" || a == "-h") {
      print_help();
      return 0;
    } else if (a == "--radius") {
      radius = parse_double("--radius", value());
    } else if (a == "--leaf") {
      leaf = parse_double("--leaf", value());
    } else if (a == "--seed") {
      seed = parse_double("--seed", value());
    } else if (a == "--threads") {
      threads = parse_double("--threads", value());
    } else {
      std::fprintf(stderr, "trigrasp-plan: unknown option '%s' (see --help)\n", a.c_str());
      return 2;
    }
  }

  using clock = std::chrono::steady_clock;
  const auto view = trigrasp::sensor::default_object_view(static_cast<std::uint64_t>(seed));
  const Eigen::Vector3d eye = trigrasp::sensor::icub_eyes_looking_at(Eigen::Vector3d::Zero()).position;
  std::printf("trigrasp %s: embedded default object (soup can, single view), %zu points\n", trigrasp::kVersion,
              view.points.size());
  try {
    const auto t0 = clock::now();
    const trigrasp::KdTree tree(view.points);
    const auto sample = trigrasp::voxel_sample(view.points, leaf);
    trigrasp::NormalOptions o;
    o.radius = radius;
    o.viewpoint = eye;
    o.threads = static_cast<unsigned>(threads);
    const auto normals = trigrasp::estimate_normals(tree, std::span<const trigrasp::PointIndex>(sample.indices), o);
    const auto t1 = clock::now();

    double err = 0;
    for (std::size_t k = 0; k < sample.size(); ++k) {
      if (normals.valid(k)) err += std::acos(std::clamp(normals.normal[k].dot(view.normals[sample.indices[k]]), -1.0, 1.0));
    }
    std::printf("voxel sampling (leaf %.4f m): %zu representatives\n", leaf, sample.size());
    std::printf("normals at the representatives (radius %.4f m, viewpoint = eyes): %zu valid, %zu too few "
                "neighbours, %zu degenerate\n",
                radius, normals.valid_count, normals.too_few_neighbours_count, normals.degenerate_count);
    std::printf("mean angle to the true surface normal: %.2f deg\n",
                normals.valid_count ? err / static_cast<double>(normals.valid_count) * 180.0 / std::numbers::pi : 0.0);
    std::printf("time (tree + sampling + normals): %.2f ms\n",
                std::chrono::duration<double, std::milli>(t1 - t0).count());

    // Triplet search: one swarm per grasp shape, in parallel (paper sec. III-C).
    const auto contacts = trigrasp::ContactSet::from_sample(view.points, sample, normals);
    trigrasp::GraspObjective<> objective;
    objective.mu = std::tan(0.8);  // friction cone half-angle 0.8 rad, as the authors' implementation
    trigrasp::SearchOptions search;
    search.seed = static_cast<std::uint64_t>(seed);
    search.time_budget = 0.5;
    const auto t2 = clock::now();
    const auto results = trigrasp::search_shapes(trigrasp::Dpso{}, contacts, objective, {0, 1, 2, 3}, search);
    const auto t3 = clock::now();
    std::printf("triplet search (DPSO, mu %.2f, %zu contacts, 4 shapes in parallel): %.2f ms\n", objective.mu,
                contacts.size(), std::chrono::duration<double, std::milli>(t3 - t2).count());
    for (const auto& r : results) {
      if (!r.found()) {
        std::printf("  shape %d: none: %s\n", r.desired_shape, r.reason().c_str());
        continue;
      }
      const auto& b = r.best[0];
      const auto t = contacts.triplet(b.indices);
      std::printf("  shape %d: cost %.4f (d %.4f, s %.4f rad), area %.5f m^2, shape %d, margin %.3f rad, %zu evaluations\n",
                  r.desired_shape, b.evaluation.cost, b.evaluation.size_cost, b.evaluation.shape_cost, b.evaluation.area,
                  b.evaluation.shape, trigrasp::force_closure_margin(t, objective.mu), r.evaluations);
      for (const auto& c : t) {
        std::printf("    contact (%.4f, %.4f, %.4f) m, normal (%.3f, %.3f, %.3f)\n", c.position.x(), c.position.y(),
                    c.position.z(), c.normal.x(), c.normal.y(), c.normal.z());
      }
    }
    std::printf("hand and arm inverse kinematics: not implemented yet in this version\n");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "trigrasp-plan: %s\n", e.what());
    return 2;
  }
  return 0;
}
