// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// Which side of a two-armed robot a hand or arm is on.
#pragma once

#include <cstdint>

namespace trigrasp {

enum class Side : std::uint8_t { Right, Left };

inline const char* to_string(Side s) { return s == Side::Right ? "right" : "left"; }

}  // namespace trigrasp
