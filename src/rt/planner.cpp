#include "armrehab/rt/planner.hpp"

#include <cmath>

namespace armrehab::rt {

void HoldPlanner::update(double t, VecN& q_r, VecN& dq_r) {
  q_r = q0_;
  dq_r = VecN::Zero(q0_.size());
  if (amplitude_ != 0.0 && joint_ < q0_.size()) {
    const double w = 2.0 * kPi * frequency_;
    q_r[joint_] += amplitude_ * std::sin(w * t);
    dq_r[joint_] = amplitude_ * w * std::cos(w * t);
  }
}

}  // namespace armrehab::rt
