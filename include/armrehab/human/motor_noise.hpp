#pragma once
// Pieces shared by the virtual subjects: the delay line of sensed states and the
// signal-dependent motor noise of Harris and Wolpert (1998).
//
// SignalDependentNoise: per joint, the noise n is white Gaussian noise low-passed with time
// constant tau (y += a (x - y), a = dt / (dt + tau)), its input scaled by sqrt((2 - a) / a) so
// that the stationary standard deviation of n is c |u|, u the noiseless command.
// Real-time safe: no allocation after construction.

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "armrehab/model/types.hpp"
#include "armrehab/sim/plant.hpp"

namespace armrehab::human {

class SignalDependentNoise {
 public:
  SignalDependentNoise() = default;
  // c in [0, 1], tau > 0 [s], dt > 0 [s] (validated by the subjects' parameter checks).
  SignalDependentNoise(double c, double tau, double dt, std::uint64_t seed)
      : c_(c), a_(dt / (dt + tau)), gain_(std::sqrt((2.0 - a_) / a_)), rng_(seed) {}

  // Advances joint i's filter with the noiseless command u and returns the noise to add.
  double next(int i, double u) {
    const double u1 = (static_cast<double>(rng_()) + 0.5) / 18446744073709551616.0;
    const double u2 = (static_cast<double>(rng_()) + 0.5) / 18446744073709551616.0;
    const double z = std::sqrt(-2 * std::log(u1)) * std::cos(2 * kPi * u2);
    y_[i] += a_ * (c_ * std::abs(u) * gain_ * z - y_[i]);
    return y_[i];
  }

 private:
  double c_ = 0, a_ = 1, gain_ = 1;
  std::mt19937_64 rng_;
  sim::Vec4 y_ = sim::Vec4::Zero();
};

// The arm state sensed `delay` seconds ago, one entry per plant step (dt). Until the line has
// filled, the oldest state pushed stands in.
class StateDelayLine {
 public:
  StateDelayLine() = default;
  StateDelayLine(double delay, double dt)
      : q_(static_cast<size_t>(std::lround(delay / dt)) + 1, sim::Vec4::Zero()),
        dq_(q_.size(), sim::Vec4::Zero()) {}

  // Pushes the newest state; q() and dq() then give the delayed one.
  void push(const sim::Vec4& q, const sim::Vec4& dq) {
    const size_t len = q_.size();
    q_[head_] = q;
    dq_[head_] = dq;
    if (filled_ < len) ++filled_;
    oldest_ = filled_ < len ? 0 : (head_ + 1) % len;
    head_ = (head_ + 1) % len;
  }
  const sim::Vec4& q() const { return q_[oldest_]; }
  const sim::Vec4& dq() const { return dq_[oldest_]; }

 private:
  std::vector<sim::Vec4> q_, dq_;
  size_t head_ = 0, filled_ = 0, oldest_ = 0;
};

}  // namespace armrehab::human
