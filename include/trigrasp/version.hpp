// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#define TRIGRASP_VERSION_MAJOR 0
#define TRIGRASP_VERSION_MINOR 1
#define TRIGRASP_VERSION_PATCH 0

namespace trigrasp {
inline constexpr const char* kVersion = "0.1.0";
}  // namespace trigrasp
