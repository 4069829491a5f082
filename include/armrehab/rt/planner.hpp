#pragma once
// Set-point sources for the outer tick: q_r(t), dq_r(t) in actuated coordinates.

#include "armrehab/model/types.hpp"

namespace armrehab::rt {

class Planner {
 public:
  virtual ~Planner() = default;
  // Not real-time: called when the executive starts, with the measured configuration.
  virtual void reset(const VecN& q0) = 0;
  // Real-time safe: the reference at time t [s] since start.
  virtual void update(double t, VecN& q_r, VecN& dq_r) = 0;
};

// Holds the start configuration, optionally with a sinusoid on one joint:
//   q_r = q0 + A sin(2 pi f t) e_j,  dq_r = 2 pi f A cos(2 pi f t) e_j.
class HoldPlanner final : public Planner {
 public:
  HoldPlanner(int joint = 0, double amplitude = 0.0, double frequency = 0.0)
      : joint_(joint), amplitude_(amplitude), frequency_(frequency) {}
  void reset(const VecN& q0) override { q0_ = q0; }
  void update(double t, VecN& q_r, VecN& dq_r) override;

 private:
  int joint_;
  double amplitude_;  // [rad]
  double frequency_;  // [Hz]
  VecN q0_;
};

}  // namespace armrehab::rt
