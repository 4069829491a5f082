#pragma once
// Compensation plus a joint impedance about a reference trajectory:
//
//   tau = u(q, dq) + Kp (q_r - q) + Kd (dq_r - dq)
//
// u the feed-forward compensation (compensation.hpp), Kp [N m/rad] and Kd [N m s/rad] diagonal
// gains, q_r, dq_r the set-points handed down by the outer tick. With Kp = Kd = 0 this is the
// transparent controller: the robot carries its own weight and friction and nothing else.

#include "armrehab/control/compensation.hpp"
#include "armrehab/control/controller.hpp"

namespace armrehab::control {

struct JointImpedanceParams {
  CompensationParams compensation;
  VecN kp;  // [N m/rad] (n), each in [0, 2000]
  VecN kd;  // [N m s/rad] (n), each in [0, 100]
};

void validate(const JointImpedanceParams& params, int n);

class JointImpedanceController final : public Controller {
 public:
  explicit JointImpedanceController(const JointImpedanceParams& params, const char* name = "joint_impedance");
  const char* name() const override { return name_; }
  void configure(const model::RobotModel& robot) override;
  void activate(const ControlInput& in) override;
  ControlStatus update(const ControlInput& in, VecN& tau) override;
  void deactivate() override;
  const VecN& compensation() const override { return u_; }
  const VecN& kp() const override { return kp_; }
  const VecN& kd() const override { return kd_; }
  // Gains handed down by the outer tick (for adaptive laws); real-time safe, clamped to >= 0.
  void set_gains(const VecN& kp, const VecN& kd);

 private:
  JointImpedanceParams params_;
  const char* name_;
  Compensation comp_;
  VecN kp_, kd_, u_;
  VecN q_last_, dq_last_;
  bool active_ = false;
};

// The transparent controller: joint impedance with zero gains.
JointImpedanceParams transparent_params(int n, const CompensationParams& compensation = {});

}  // namespace armrehab::control
