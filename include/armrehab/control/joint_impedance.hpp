#pragma once
// Compensation plus a joint impedance about a reference trajectory:
//
//   tau = u(q, dq) + Kp (q_r - q) + Kd (dq_r - dq)
//
// u the feed-forward compensation (compensation.hpp), Kp [N m/rad] and Kd [N m s/rad] diagonal
// gains, q_r, dq_r the set-points handed down by the outer tick. With Kp = Kd = 0 this is the
// transparent controller: the robot carries its own weight and friction and nothing else.
//
// Parameters (parameter_count() = 2n, in this order): kp0 .. kp(n-1) in [0, kp_max] N m/rad and
// kd0 .. kd(n-1) in [0, kd_max] N m s/rad. Setting one changes the configured gain, so it survives
// the executive's re-activation at enable. With kp_max = kd_max = 0 the law has no parameters (a
// transparent controller that must stay transparent).

#include "armrehab/control/compensation.hpp"
#include "armrehab/control/controller.hpp"

namespace armrehab::control {

struct JointImpedanceParams {
  CompensationParams compensation;
  VecN kp;  // [N m/rad] (n), each in [0, 2000]
  VecN kd;  // [N m s/rad] (n), each in [0, 100]
  double kp_max = 2000;  // upper end of the kp parameters' range [N m/rad], in [0, 2000], >= kp
  double kd_max = 100;   // upper end of the kd parameters' range [N m s/rad], in [0, 100], >= kd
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
  int parameter_count() const override;
  ParameterSpec parameter(int i) const override;
  bool set_parameter(int i, double value) override;

 private:
  JointImpedanceParams params_;
  const char* name_;
  Compensation comp_;
  VecN kp_, kd_, u_;
  VecN q_last_, dq_last_;
  int n_ = 0;  // joints, from configure()
  bool active_ = false;
};

// The transparent controller: joint impedance with zero gains (the parameter ranges keep their
// defaults, so that callers may start from it and set gains; set kp_max = kd_max = 0 to fix them).
JointImpedanceParams transparent_params(int n, const CompensationParams& compensation = {});

}  // namespace armrehab::control
