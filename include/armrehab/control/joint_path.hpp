#pragma once
// A closed path through joint-space corners: straight lines in joint space between consecutive
// corners, each covered in segment_time with a minimum-jerk time law, so that the velocity is
// zero at every corner:
//   q(t) = q_a + (q_b - q_a) s(tau),  s = 10 tau^3 - 15 tau^4 + 6 tau^5,  tau = (t - t_a) / T.
// After the last corner the path returns to the first; past the end it holds the first corner.

#include <vector>

#include "armrehab/model/types.hpp"

namespace armrehab::control {

class JointPath {
 public:
  JointPath() = default;
  // corners: at least 2, all of the same size; segment_time > 0 [s]. Throws otherwise.
  JointPath(std::vector<VecN> corners, double segment_time, bool closed = true);
  // Real-time safe: the path at t [s] from its start.
  void sample(double t, VecN& q, VecN& dq) const;
  double duration() const { return segment_time_ * segments(); }
  int segments() const { return static_cast<int>(corners_.size()) - (closed_ ? 0 : 1); }
  const std::vector<VecN>& corners() const { return corners_; }

 private:
  std::vector<VecN> corners_;
  double segment_time_ = 1.0;
  bool closed_ = true;
};

}  // namespace armrehab::control
