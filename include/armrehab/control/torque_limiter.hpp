#pragma once
// The torque limit stage: tau_i = clamp(tau_i, -tau_max_i, tau_max_i). A non-finite entry is
// passed through unchanged, so that the supervisor after it sees and faults on it.

#include "armrehab/model/types.hpp"

namespace armrehab::control {

class TorqueLimiter {
 public:
  void configure(const VecN& tau_max) { tau_max_ = tau_max; }
  // Real-time safe. Returns the number of joints that were clamped.
  int limit(const VecN& tau_in, VecN& tau_out) const {
    int clamped = 0;
    tau_out = tau_in;
    for (int i = 0; i < tau_in.size(); ++i) {
      if (tau_in[i] > tau_max_[i]) {
        tau_out[i] = tau_max_[i];
        ++clamped;
      } else if (tau_in[i] < -tau_max_[i]) {
        tau_out[i] = -tau_max_[i];
        ++clamped;
      }
    }
    return clamped;
  }
  const VecN& tau_max() const { return tau_max_; }

 private:
  VecN tau_max_;
};

}  // namespace armrehab::control
