// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The planner, under its earlier name: trigrasp/planner/planner.hpp holds it, one header per
// stage in trigrasp/planner/. Link trigrasp::ik (NLopt).
#pragma once

#include "planner/planner.hpp"
