#pragma once
// The controller interface (ros2_control style lifecycle):
//   configure  may allocate and fails with a clear error (std::invalid_argument);
//   activate   resets the state from the current measurement, no allocation;
//   update     every inner tick, real-time safe: tau = compensation + law;
//   outer_update  every outer tick (1 kHz): the law's slower part (e.g. error accumulation);
//   trial_begin, trial_end  at the boundaries of a trial (e.g. trial-by-trial adaptation);
//   deactivate leaves a safe hold: the output becomes compensation only.
// The executive applies the torque limiter and the safety supervisor after update():
//   tau_out = safety(limit(compensation + law)).

#include "armrehab/model/robot_model.hpp"

namespace armrehab::control {

// Measurement and set-points of one inner tick.
struct ControlInput {
  double t = 0;   // [s]
  VecN q;         // measured joint angles [rad] (n)
  VecN dq;        // measured joint velocities [rad/s] (n)
  VecN q_r;       // reference from the outer tick [rad] (n)
  VecN dq_r;      // reference velocity [rad/s] (n)
  VecN q_passive; // EMU passive wrist angles [rad] (3), else empty
};

enum class ControlStatus { kOk, kNotActive, kNonFiniteInput };

// The joint PD of the impedance and AAN laws: tau += Kp (q_r - q) + Kd (dq_r - dq).
inline void add_joint_pd(const VecN& kp, const VecN& kd, const ControlInput& in, VecN& tau) {
  for (int i = 0; i < tau.size(); ++i) {
    tau[i] += kp[i] * (in.q_r[i] - in.q[i]) + kd[i] * (in.dq_r[i] - in.dq[i]);
  }
}

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const = 0;
  virtual void configure(const model::RobotModel& robot) = 0;
  virtual void activate(const ControlInput& in) = 0;
  // Writes tau (n). On a non-finite input it writes the compensation of the last good input.
  virtual ControlStatus update(const ControlInput& in, VecN& tau) = 0;
  virtual void outer_update(const ControlInput& in) { (void)in; }
  // Trial boundaries, from the executive's trial state machine (outer tick, real-time safe).
  // A trial-by-trial law adapts in trial_end().
  virtual void trial_begin() {}
  virtual void trial_end() {}
  virtual void deactivate() = 0;
  // The compensation part of the last update (n) [N m].
  virtual const VecN& compensation() const = 0;
  // Stiffness and damping currently applied (n); zero for a transparent controller.
  virtual const VecN& kp() const = 0;
  virtual const VecN& kd() const = 0;
};

}  // namespace armrehab::control
