#pragma once
// A simulated position tracker (a magnetic tracker such as the trakSTAR of seed 004, or an IMU
// chain): a sensor on a body point sampled at a fixed rate, with white Gaussian noise on each
// axis and a transport latency.
//
// observe(t, p) is called with the true position at every step of the caller's clock. A sample
// is taken at each t_k = k / rate (the first step at or after t_k), gets noise, and becomes the
// reading at t_k + latency. latest() is the newest reading delivered so far, with the time it was
// taken. Real-time safe: a fixed ring of pending samples, no allocation after construction.

#include <cstdint>
#include <random>
#include <vector>

#include "armrehab/model/types.hpp"

namespace armrehab::sim {

struct TrackerParams {
  double rate = 80.0;      // [Hz], in [1, 10000] (trakSTAR default: 80 Hz)
  double noise = 0.0005;   // standard deviation per axis [m], in [0, 0.05]
  double latency = 0.0;    // [s], in [0, 0.5]
  std::uint64_t seed = 1;
};

// Throws std::invalid_argument naming the field and its range.
void validate(const TrackerParams& p);

struct TrackerReading {
  bool valid = false;          // false until the first sample is delivered
  double t_sample = 0;         // when it was taken [s]
  Vec3 p = Vec3::Zero();       // [m]
  std::uint64_t index = 0;     // samples delivered so far
};

class Tracker {
 public:
  Tracker() = default;
  explicit Tracker(const TrackerParams& params);
  // Real-time safe. Returns true when a new reading was delivered at this call.
  bool observe(double t, const Vec3& p_true);
  const TrackerReading& latest() const { return latest_; }
  const TrackerParams& params() const { return p_; }
  // Starts again from no sample (keeps the noise stream).
  void reset();

 private:
  TrackerParams p_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  struct Pending {
    double t = 0;
    Vec3 p = Vec3::Zero();
  };
  std::vector<Pending> ring_;
  size_t head_ = 0, count_ = 0;
  std::uint64_t next_k_ = 0;
  bool started_ = false;
  TrackerReading latest_;
};

}  // namespace armrehab::sim
