#include "armrehab/sim/tracker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace armrehab::sim {

void validate(const TrackerParams& p) {
  auto fail = [](const std::string& f, double v, const std::string& r) {
    throw std::invalid_argument("tracker." + f + " = " + std::to_string(v) + " is outside " + r);
  };
  if (!(p.rate >= 1 && p.rate <= 10000)) fail("rate", p.rate, "[1, 10000] Hz");
  if (!(p.noise >= 0 && p.noise <= 0.05)) fail("noise", p.noise, "[0, 0.05] m");
  if (!(p.latency >= 0 && p.latency <= 0.5)) fail("latency", p.latency, "[0, 0.5] s");
}

Tracker::Tracker(const TrackerParams& params) : p_(params), rng_(params.seed) {
  validate(params);
  // Samples in flight: those taken within one latency, plus the one being delivered.
  ring_.resize(static_cast<size_t>(std::ceil(p_.latency * p_.rate)) + 2);
}

void Tracker::reset() {
  head_ = count_ = 0;
  next_k_ = 0;
  started_ = false;
  latest_ = TrackerReading{};
}

bool Tracker::observe(double t, const Vec3& p_true) {
  // Take every sample whose time has come (one per call at most: the caller's clock is faster
  // than the tracker's; a slower caller takes the current position for the missed instants).
  const double tol = 1e-9;
  if (!started_) {  // the first sample instant at or after the first call
    next_k_ = static_cast<std::uint64_t>(std::max(0.0, std::ceil(t * p_.rate - tol)));
    started_ = true;
  }
  while (static_cast<double>(next_k_) / p_.rate <= t + tol) {
    Pending s;
    s.t = static_cast<double>(next_k_) / p_.rate;
    for (int i = 0; i < 3; ++i) s.p[i] = p_true[i] + p_.noise * normal_(rng_);
    if (count_ == ring_.size()) {  // cannot happen with the sizing above; drop the oldest
      head_ = (head_ + 1) % ring_.size();
      --count_;
    }
    ring_[(head_ + count_) % ring_.size()] = s;
    ++count_;
    ++next_k_;
  }
  // Deliver what has waited its latency.
  bool delivered = false;
  while (count_ > 0 && ring_[head_].t + p_.latency <= t + tol) {
    latest_.valid = true;
    latest_.t_sample = ring_[head_].t;
    latest_.p = ring_[head_].p;
    ++latest_.index;
    head_ = (head_ + 1) % ring_.size();
    --count_;
    delivered = true;
  }
  return delivered;
}

}  // namespace armrehab::sim
