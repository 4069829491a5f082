#include "armrehab/control/joint_impedance.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace armrehab::control {

void validate(const JointImpedanceParams& p, int n) {
  validate(p.compensation);
  if (p.kp.size() != n || p.kd.size() != n) {
    throw std::invalid_argument("joint_impedance: kp and kd need " + std::to_string(n) +
                                " entries, got " + std::to_string(p.kp.size()) + " and " +
                                std::to_string(p.kd.size()));
  }
  for (int i = 0; i < n; ++i) {
    if (!(p.kp[i] >= 0 && p.kp[i] <= 2000)) {
      throw std::invalid_argument("joint_impedance.kp[" + std::to_string(i) + "] = " +
                                  std::to_string(p.kp[i]) + " is outside [0, 2000] N m/rad");
    }
    if (!(p.kd[i] >= 0 && p.kd[i] <= 100)) {
      throw std::invalid_argument("joint_impedance.kd[" + std::to_string(i) + "] = " +
                                  std::to_string(p.kd[i]) + " is outside [0, 100] N m s/rad");
    }
  }
}

JointImpedanceParams transparent_params(int n, const CompensationParams& compensation) {
  JointImpedanceParams p;
  p.compensation = compensation;
  p.kp = VecN::Zero(n);
  p.kd = VecN::Zero(n);
  return p;
}

JointImpedanceController::JointImpedanceController(const JointImpedanceParams& params,
                                                   const char* name)
    : params_(params), name_(name) {}

void JointImpedanceController::configure(const model::RobotModel& robot) {
  validate(params_, robot.n);
  comp_.configure(robot, params_.compensation);
  kp_ = params_.kp;
  kd_ = params_.kd;
  u_ = q_last_ = dq_last_ = VecN::Zero(robot.n);
}

void JointImpedanceController::activate(const ControlInput& in) {
  kp_ = params_.kp;
  kd_ = params_.kd;
  q_last_ = in.q;
  dq_last_ = VecN::Zero(in.q.size());
  active_ = true;
}

void JointImpedanceController::deactivate() {
  kp_.setZero();
  kd_.setZero();
  active_ = false;
}

void JointImpedanceController::set_gains(const VecN& kp, const VecN& kd) {
  for (int i = 0; i < kp_.size(); ++i) {
    kp_[i] = std::max(0.0, kp[i]);
    kd_[i] = std::max(0.0, kd[i]);
  }
}

ControlStatus JointImpedanceController::update(const ControlInput& in, VecN& tau) {
  const bool finite = in.q.allFinite() && in.dq.allFinite() && in.q_r.allFinite() &&
                      in.dq_r.allFinite() && in.q_passive.allFinite();
  if (!finite) {
    // No trustworthy input: hold the compensation of the last good one.
    tau = comp_.update(q_last_, VecN::Zero(q_last_.size()));
    u_ = tau;
    return ControlStatus::kNonFiniteInput;
  }
  q_last_ = in.q;
  dq_last_ = in.dq;
  if (in.q_passive.size() > 0) comp_.set_passive(in.q_passive);
  u_ = comp_.update(in.q, in.dq);
  tau = u_;
  if (!active_) return ControlStatus::kNotActive;
  // tau = u + Kp (q_r - q) + Kd (dq_r - dq)
  add_joint_pd(kp_, kd_, in, tau);
  return ControlStatus::kOk;
}

}  // namespace armrehab::control
