// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The iCub planner compiled once. plan() and make_planner(icub_manipulators()) compile the
// whole planner into every file that calls them; with the CMake target trigrasp::icub_planner
// (which defines TRIGRASP_EXTERN_ICUB_PLANNER and adds icub_planner.cpp to the consumer's
// sources) the planner is compiled once, in that file, and every other file only declares it:
// the hands' sampling, the stages after the front end, and the whole plan on a
// std::vector<Eigen::Vector3d> (the planner's own copy of a thinned cloud). The front end on
// another point type is still compiled where it is used.
// Link trigrasp::icub_planner PRIVATE from each program (executable or shared library) only: a
// static library and the program using it would both compile icub_planner.cpp, and the program
// would hold two explicit instantiations. Compile it with the flags of the rest of the program
// (the same -march and Eigen settings), as CMake does. Without CMake: compile icub_planner.cpp into your program and
// define TRIGRASP_EXTERN_ICUB_PLANNER in the other files.
#pragma once

#include "planner.hpp"

#define TRIGRASP_ICUB_PLANNER_INSTANCE(prefix)                                                                                       \
  prefix template ::trigrasp::PlanResult trigrasp::detail::plan_after_front_end<                                                \
      ::trigrasp::PlannerPolicies<>, ::trigrasp::detail::IcubManipulator, ::trigrasp::detail::IcubManipulator>(                    \
      const ::trigrasp::PlanOptions&,                                                                                              \
      const std::tuple<::trigrasp::detail::IcubManipulator, ::trigrasp::detail::IcubManipulator>&,                                 \
      const ::trigrasp::detail::planner_hand_iks_t<::trigrasp::PlannerPolicies<>, ::trigrasp::detail::IcubManipulator,             \
                                                   ::trigrasp::detail::IcubManipulator>&,                                          \
      const ::trigrasp::PlannerPolicies<>&, const ::trigrasp::detail::PlanClock&, ::trigrasp::PlanResult, ::trigrasp::detail::FrontEnd, \
      const ::trigrasp::detail::CompletedView&, bool);                                                                               \
  prefix template ::trigrasp::detail::planner_hand_iks_t<::trigrasp::PlannerPolicies<>, ::trigrasp::detail::IcubManipulator,        \
                                                        ::trigrasp::detail::IcubManipulator>                                       \
  trigrasp::detail::make_hand_iks<::trigrasp::PlannerPolicies<>, ::trigrasp::detail::IcubManipulator,                              \
                                  ::trigrasp::detail::IcubManipulator>(                                                            \
      const std::tuple<::trigrasp::detail::IcubManipulator, ::trigrasp::detail::IcubManipulator>&, const ::trigrasp::PlannerPolicies<>&, \
      const ::trigrasp::HandIkOptions&);                                                                                             \
  prefix template ::trigrasp::PlanResult trigrasp::detail::plan_points<::trigrasp::PlannerPolicies<>, std::vector<Eigen::Vector3d>, \
                                                                      ::trigrasp::detail::IcubManipulator,                         \
                                                                      ::trigrasp::detail::IcubManipulator>(                        \
      const std::vector<Eigen::Vector3d>&, const ::trigrasp::PlanOptions&,                                                         \
      const std::tuple<::trigrasp::detail::IcubManipulator, ::trigrasp::detail::IcubManipulator>&,                                 \
      const ::trigrasp::detail::planner_hand_iks_t<::trigrasp::PlannerPolicies<>, ::trigrasp::detail::IcubManipulator,             \
                                                   ::trigrasp::detail::IcubManipulator>&,                                          \
      const ::trigrasp::PlannerPolicies<>&, std::chrono::steady_clock::time_point);

namespace trigrasp::detail {
/// The manipulator type of icub_manipulators() (both hands have it).
using IcubManipulator = std::tuple_element_t<0, decltype(icub_manipulators())>;
}  // namespace trigrasp::detail

TRIGRASP_ICUB_PLANNER_INSTANCE(extern)
