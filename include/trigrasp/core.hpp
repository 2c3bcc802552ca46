// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The core (needs Eigen and nanoflann only): clouds, the front end and the grasp geometry.
// trigrasp/trigrasp.hpp adds the searchers, the hands, the IK and the planner. Optional parts that need
// other libraries are included on their own: trigrasp/quality.hpp (qhull, target
// trigrasp::quality). The readers in trigrasp/io/ need nothing beyond the standard library.
#pragma once

#include "version.hpp"
#include "random.hpp"
#include "cloud/point_traits.hpp"
#include "cloud/cloud_traits.hpp"
#include "cloud/point_cloud2.hpp"
#include "cloud/kdtree.hpp"
#include "normals.hpp"
#include "sampling.hpp"
#include "contact.hpp"
#include "force_closure.hpp"
#include "costs.hpp"
#include "wrench_space.hpp"
#include "geometry/support_plane.hpp"
