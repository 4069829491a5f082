#pragma once
// Feed-forward compensation of the robot's own weight and joint friction, from the
// controller-side model (model::RobotModel), in actuated coordinates:
//
//   u = g(q) + c_f [ F_c tanh(dq / v_c) + F_v dq ]
//
// g(q) [N m] the gravity torque of the robot model, F_c [N m] the Coulomb friction and
// F_v [N m s/rad] the viscous friction of the MJCF joints, v_c [rad/s] the velocity over which
// the Coulomb term is smoothed (so that noise around zero velocity does not chatter), c_f the
// fraction of friction compensated (below 1 to stay passive under model error).

#include "armrehab/model/robot_model.hpp"

namespace armrehab::control {

struct CompensationParams {
  bool gravity = true;
  bool friction = true;
  double friction_fraction = 0.8;   // c_f, in [0, 1]
  double coulomb_velocity = 0.05;   // v_c [rad/s], > 0
};

// Throws std::invalid_argument naming the field, the value and the allowed range.
void validate(const CompensationParams& params);

class Compensation {
 public:
  // May allocate: keeps a reference to robot and sizes its scratch.
  void configure(const model::RobotModel& robot, const CompensationParams& params);
  // Real-time safe. Writes and returns u (n). For the EMU, set the passive wrist angles first.
  // at_q (ControlInput::model_at_q): g(q) is taken from it when it is this robot's model at
  // exactly q and the passive angles with gravity computed, the same numbers bit for bit.
  const VecN& update(const VecN& q, const VecN& dq, model::RobotData* at_q = nullptr);
  void set_passive(const VecN& q_passive);
  // Gravity part of the last update (n) [N m].
  const VecN& gravity_torque() const { return g_; }
  const model::RobotModel& robot() const { return *robot_; }
  model::RobotData& data() { return data_; }
  // The robot's model data at q and the passive angles (real-time safe): at_q when it holds
  // them (as for update()), else this compensation's own data, configured here unless update()
  // (with gravity on) or an earlier call already did. For a law's frames and Jacobians.
  model::RobotData& model_at(const VecN& q, model::RobotData* at_q = nullptr);

 private:
  const model::RobotModel* robot_ = nullptr;
  model::RobotData data_;
  CompensationParams params_;
  VecN u_, g_;
};

}  // namespace armrehab::control
