// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// The umbrella header of the core (needs Eigen and nanoflann only). Optional parts that need
// other libraries (NLopt, urdfdom, qhull, file readers) are included on their own.
#pragma once

#include "version.hpp"
#include "random.hpp"
#include "cloud/point_traits.hpp"
#include "cloud/cloud_traits.hpp"
#include "cloud/kdtree.hpp"
#include "normals.hpp"
#include "sampling.hpp"
