// Compiled by clang (ctest clang.planner_compiles) when clang is installed: the planner and the
// lines users write, which GCC accepts and clang may not (clang checks default arguments and
// explicit constructors where GCC does not).
#include <trigrasp/trigrasp.hpp>

#include <tuple>
#include <type_traits>
#include <vector>

// A manipulator with a default arm, as users write it (IcubArm's default constructor is implicit).
const trigrasp::Manipulator<trigrasp::IcubRightHand, trigrasp::IcubRightArm> right{"r", trigrasp::IcubRightHand{}, {},
                                                                                   Eigen::Isometry3d::Identity()};

// A hand with no default constructor makes HandIk not default-constructible, not an error.
static_assert(!std::is_default_constructible_v<trigrasp::HandIk<trigrasp::BasicIcubHand<>>>);
static_assert(std::is_default_constructible_v<trigrasp::HandIk<trigrasp::IcubRightHand>>);

trigrasp::PlanResult plan_on(const std::vector<Eigen::Vector3f>& cloud) {
  const auto planner = trigrasp::make_planner(trigrasp::icub_manipulators());
  return std::get<0>(std::make_tuple(trigrasp::plan(cloud), planner.plan(cloud)));
}
