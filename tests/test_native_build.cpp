// Built with -march=native (tests/CMakeLists.txt), as users who tune for their machine build:
// with AVX, fixed-size Eigen members of the hand IK's solutions and the planner's grasps are
// over-aligned, and a std::stable_sort over them crashed (libstdc++ 12's temporary buffer ignores
// over-alignment). On a machine without AVX this build is the ordinary one and passes trivially.
#include <trigrasp/detail/sort.hpp>
#include <trigrasp/pipeline.hpp>
#include <trigrasp/sensor/single_view.hpp>

#include "support/untimed.hpp"

#include <doctest/doctest.h>

#include <random>

using namespace trigrasp;

namespace {
struct Keyed {
  Eigen::Matrix<double, 8, 1> payload;  // over-aligned under AVX
  int key = 0;
  int original = 0;
};
}  // namespace

TEST_CASE("native build: the aligned stable sort gives std::stable_sort's order on an index oracle") {
  std::mt19937 rng(7);
  std::vector<Keyed> items(257);
  for (int i = 0; i < 257; ++i) {
    items[static_cast<std::size_t>(i)].key = static_cast<int>(rng() % 10);  // many ties: stability matters
    items[static_cast<std::size_t>(i)].original = i;
    items[static_cast<std::size_t>(i)].payload.setConstant(i);
  }
  std::vector<int> oracle(items.size());
  for (std::size_t i = 0; i < items.size(); ++i) oracle[i] = static_cast<int>(i);
  std::stable_sort(oracle.begin(), oracle.end(), [&](int a, int b) { return items[static_cast<std::size_t>(a)].key < items[static_cast<std::size_t>(b)].key; });
  detail::stable_sort_aligned(items.begin(), items.end(), [](const Keyed& a, const Keyed& b) { return a.key < b.key; });
  for (std::size_t i = 0; i < items.size(); ++i) {
    CHECK(items[i].original == oracle[i]);
    CHECK(items[i].payload == Eigen::Matrix<double, 8, 1>::Constant(oracle[i]));  // moved whole
  }
}

TEST_CASE("native build: the planner plans on a sphere's single view and ranks its grasps") {
  const Eigen::Vector3d centre(-0.3, 0.0, -0.05);  // root frame, metres
  const sensor::View view = sensor::render({sensor::Sphere{centre, 0.035}}, sensor::icub_eyes_looking_at(centre), sensor::NoiseModel{}, 3);
  PlanOptions o;
  o.viewpoint = sensor::icub_eyes_looking_at(centre).position;
  o.mu = std::tan(0.8);
  o.search.triplets_per_shape = 3;  // several grasps, so the ranking sorts
  test::lift_deadlines(o);
  const PlanResult r = plan(view.points, o);
  REQUIRE(r.found());
  CHECK(r.grasps.size() > 1);
  for (std::size_t i = 1; i < r.grasps.size(); ++i) CHECK((r.grasps[i - 1].usable() || !r.grasps[i].usable()));
  for (const auto& g : r.grasps)
    if (g.usable())
      for (std::size_t f = 0; f < 3; ++f) CHECK(std::abs((g.contacts[f].position - centre).norm() - 0.035) < 2e-3);
}
