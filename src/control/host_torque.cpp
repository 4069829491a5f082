#include "armrehab/control/host_torque.hpp"

#include <cmath>

namespace armrehab::control {
namespace {

// Static names of the parameters, so that ParameterSpec never owns a string.
constexpr const char* kTauNames[kMaxDof] = {"tau0", "tau1", "tau2", "tau3", "tau4", "tau5"};

}  // namespace

HostTorqueController::HostTorqueController(const CompensationParams& compensation)
    : params_(compensation) {}

void HostTorqueController::configure(const model::RobotModel& robot) {
  validate(params_);
  comp_.configure(robot, params_);
  n_ = robot.n;
  tau_max_ = robot.tau_max;
  u_ = tau_h_ = zero_ = q_last_ = VecN::Zero(n_);
}

void HostTorqueController::activate(const ControlInput& in) {
  tau_h_.setZero();
  q_last_ = in.q;
  active_ = true;
}

void HostTorqueController::deactivate() {
  tau_h_.setZero();
  active_ = false;
}

ParameterSpec HostTorqueController::parameter(int i) const {
  if (i < 0 || i >= n_) return {};
  return {kTauNames[i], -tau_max_[i], tau_max_[i], tau_h_[i], "N m"};
}

bool HostTorqueController::set_parameter(int i, double value) {
  if (i < 0 || i >= n_ || !std::isfinite(value) || std::abs(value) > tau_max_[i]) return false;
  tau_h_[i] = value;
  return true;
}

ControlStatus HostTorqueController::update(const ControlInput& in, VecN& tau) {
  if (!(in.q.allFinite() && in.dq.allFinite() && in.q_passive.allFinite())) {
    // No trustworthy input: the compensation of the last good posture, no host torque.
    tau = comp_.update(q_last_, VecN::Zero(q_last_.size()));
    u_ = tau;
    return ControlStatus::kNonFiniteInput;
  }
  q_last_ = in.q;
  if (in.q_passive.size() > 0) comp_.set_passive(in.q_passive);
  u_ = comp_.update(in.q, in.dq, in.model_at_q);
  tau = u_;
  if (!active_) return ControlStatus::kNotActive;
  // tau = u + tau_h
  tau += tau_h_;
  return ControlStatus::kOk;
}

}  // namespace armrehab::control
