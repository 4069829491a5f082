#pragma once
// The controller interface (ros2_control style lifecycle):
//   configure  may allocate and fails with a clear error (std::invalid_argument);
//   activate   resets the state from the current measurement, no allocation;
//   update     every inner tick, real-time safe: tau = compensation + law;
//   outer_update  every outer tick (1 kHz): the law's slower part (e.g. error accumulation);
//   trial_begin, trial_end  at the boundaries of a trial (e.g. trial-by-trial adaptation);
//   deactivate leaves a safe hold: the output becomes compensation only;
//   parameter_count, parameter, set_parameter  the law's tunable parameters (outer tick).
// The executive applies the torque limiter and the safety supervisor after update():
//   tau_out = safety(limit(compensation + law)).

#include "armrehab/model/robot_model.hpp"

namespace armrehab::control {

// A body point measured outside the robot (a tracker or IMU on the subject's elbow, say).
struct ExternalPoint {
  bool valid = false;      // false: no sample yet, or the sensor is lost
  double t_sample = 0;     // when it was sampled, on the controller's clock [s]
  Vec3 p = Vec3::Zero();   // world frame [m]
};

// Something a law reports to the host from the tick (a posture it rejected, a force it could not
// give). Written in the tick, collected by the executive at the outer tick, drained by the host.
struct ControllerNotice {
  double t = 0;             // [s]
  const char* what = "";    // a static snake_case string, e.g. "posture_stale"
  double value = 0;         // what was measured, e.g. the sample's age [s] or the force [N]
  double limit = 0;         // the bound it broke
};

// Measurement and set-points of one inner tick.
struct ControlInput {
  double t = 0;   // [s]
  VecN q;         // measured joint angles [rad] (n)
  VecN dq;        // measured joint velocities [rad/s] (n)
  VecN q_r;       // reference from the outer tick [rad] (n)
  VecN dq_r;      // reference velocity [rad/s] (n)
  VecN q_passive; // EMU passive wrist angles [rad] (3), else empty
  ExternalPoint elbow;  // the subject's elbow from an external sensor, when there is one
  // The executive's controller-side model evaluated at this tick's q (set_configuration(), then
  // gravity()), or null. A law may take g and frames from it instead of computing them again,
  // when model::configured_at() confirms that it is the law's model at exactly q and the law's
  // passive angles; it may use its scratch (frame_position, frame_jacobian) but never set
  // another configuration on it.
  model::RobotData* model_at_q = nullptr;
};

enum class ControlStatus { kOk, kNotActive, kNonFiniteInput };

// One tunable parameter of a law, as the host sees it: name and unit are static strings, value the
// current one, and set_parameter() accepts only values in [min, max].
struct ParameterSpec {
  const char* name = "";
  double min = 0, max = 0, value = 0;
  const char* unit = "";
};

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
  // Tunable parameters, indexed 0 .. parameter_count() - 1. set_parameter() is real-time safe
  // (the executive calls it at the outer tick) and refuses, returning false and changing nothing,
  // an index out of range or a value that is not finite or outside [min, max]. A law without
  // parameters keeps these defaults.
  virtual int parameter_count() const { return 0; }
  virtual ParameterSpec parameter(int i) const {
    (void)i;
    return {};
  }
  virtual bool set_parameter(int i, double value) {
    (void)i;
    (void)value;
    return false;
  }
  // The oldest notice not yet collected, if any (real-time safe; same thread as update()).
  virtual bool pop_notice(ControllerNotice& notice) {
    (void)notice;
    return false;
  }
};

}  // namespace armrehab::control
