// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The iCub planner's stages after the front end, compiled once (trigrasp/planner/icub_planner.hpp).
#include <trigrasp/planner/icub_planner.hpp>

TRIGRASP_ICUB_PLANNER_INSTANCE()
