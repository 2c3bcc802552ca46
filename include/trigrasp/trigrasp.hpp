// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The umbrella header: the core (trigrasp/core.hpp: clouds, front end, grasp geometry), the
// triplet searchers, the compiled-in hands and arms, the hand and arm IK, and the planner.
// Link trigrasp::ik (NLopt). A program that needs only the core includes trigrasp/core.hpp and
// links trigrasp::trigrasp. Parts with other libraries are included on their own:
// trigrasp/quality.hpp (qhull), trigrasp/io/ (liblzf), trigrasp/hand/urdf_hand.hpp and
// trigrasp/arm/urdf_arm.hpp (urdfdom), trigrasp/report/ (the JSON and SVG writers).
#pragma once

#include "core.hpp"
#include "search/dpso.hpp"
#include "search/search.hpp"
#include "search/shapes.hpp"
#include "hand/barrett_hand.hpp"
#include "hand/icub_hand.hpp"
#include "arm/icub_arm.hpp"
#include "ik/arm_ik.hpp"
#include "ik/hand_arm_ik.hpp"
#include "ik/hand_ik.hpp"
#include "planner/planner.hpp"
