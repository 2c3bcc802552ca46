// trigrasp: three-finger precision grasps on single-view point clouds.
// SPDX-License-Identifier: BSD-3-Clause
//
// An owned nlopt_opt, for the hand and arm IK. Link trigrasp::ik (NLopt).
#pragma once

#include <nlopt.h>

#include <stdexcept>

namespace trigrasp::detail {

/// Owns an nlopt_opt.
class NloptHandle {
 public:
  NloptHandle(nlopt_algorithm a, unsigned n) : opt_(nlopt_create(a, n)) {
    if (!opt_) throw std::runtime_error("trigrasp: nlopt_create failed");
  }
  ~NloptHandle() { nlopt_destroy(opt_); }
  NloptHandle(const NloptHandle&) = delete;
  NloptHandle& operator=(const NloptHandle&) = delete;
  nlopt_opt get() const { return opt_; }

 private:
  nlopt_opt opt_;
};

}  // namespace trigrasp::detail
