#include "armrehab/control/joint_path.hpp"

#include <cmath>
#include <stdexcept>

namespace armrehab::control {

JointPath::JointPath(std::vector<VecN> corners, double segment_time, bool closed)
    : corners_(std::move(corners)), segment_time_(segment_time), closed_(closed) {
  if (corners_.size() < 2) throw std::invalid_argument("joint path: at least 2 corners");
  for (const VecN& c : corners_) {
    if (c.size() != corners_[0].size() || !c.allFinite()) {
      throw std::invalid_argument("joint path: corners must be finite and of one size");
    }
  }
  if (!(segment_time > 0 && std::isfinite(segment_time))) {
    throw std::invalid_argument("joint path: segment_time must be > 0 s");
  }
}

void JointPath::sample(double t, VecN& q, VecN& dq) const {
  const int n = static_cast<int>(corners_.size());
  if (!(t > 0)) {
    q = corners_[0];
    dq = VecN::Zero(q.size());
    return;
  }
  if (t >= duration()) {
    q = closed_ ? corners_[0] : corners_[n - 1];
    dq = VecN::Zero(q.size());
    return;
  }
  const int k = static_cast<int>(t / segment_time_);
  const double tau = (t - k * segment_time_) / segment_time_;
  const VecN& a = corners_[k];
  const VecN& b = corners_[(k + 1) % n];
  // Minimum-jerk time law and its derivative.
  const double s = tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
  const double ds = 30 * tau * tau * (1 - 2 * tau + tau * tau) / segment_time_;
  q = a + (b - a) * s;
  dq = (b - a) * ds;
}

}  // namespace armrehab::control
