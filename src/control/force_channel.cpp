#include "armrehab/control/force_channel.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armrehab::control {

void validate(const ForceChannelParams& p) {
  validate(p.compensation);
  if (!p.start.allFinite() || !p.target.allFinite()) {
    throw std::invalid_argument("force_channel.start and target must be finite");
  }
  const double d = (p.target - p.start).head<2>().norm();
  if (!(d >= 0.01)) {
    throw std::invalid_argument("force_channel: the horizontal distance from start to target = " +
                                std::to_string(d) + " m is outside [0.01, inf) m");
  }
  if (!(p.stiffness > 0 && p.stiffness <= 20000)) {
    throw std::invalid_argument("force_channel.stiffness = " + std::to_string(p.stiffness) +
                                " is outside (0, 20000] N/m");
  }
  if (!(p.damping >= 0 && p.damping <= 500)) {
    throw std::invalid_argument("force_channel.damping = " + std::to_string(p.damping) +
                                " is outside [0, 500] N s/m");
  }
}

ForceChannelController::ForceChannelController(const ForceChannelParams& params) : params_(params) {}

void ForceChannelController::configure(const model::RobotModel& robot) {
  validate(params_);
  if (robot.site_ee < 0) throw std::invalid_argument("force_channel: the robot model has no end-effector site");
  robot_ = &robot;
  comp_.configure(robot, params_.compensation);
  u_ = zero_ = q_last_ = VecN::Zero(robot.n);
  // n = z x (p_T - p_0), normalised
  const Vec3 d = params_.target - params_.start;
  n_ = Vec3(-d.y(), d.x(), 0).normalized();
}

void ForceChannelController::activate(const ControlInput& in) {
  q_last_ = in.q;
  lateral_force_ = lateral_error_ = 0;
  active_ = true;
}

void ForceChannelController::deactivate() {
  lateral_force_ = 0;
  active_ = false;
}

ControlStatus ForceChannelController::update(const ControlInput& in, VecN& tau) {
  const bool finite = in.q.allFinite() && in.dq.allFinite() && in.q_passive.allFinite();
  if (!finite) {
    tau = comp_.update(q_last_, zero_);
    u_ = tau;
    lateral_force_ = 0;
    return ControlStatus::kNonFiniteInput;
  }
  q_last_ = in.q;
  if (in.q_passive.size() > 0) comp_.set_passive(in.q_passive);
  u_ = comp_.update(in.q, in.dq, in.model_at_q);
  tau = u_;
  if (!active_) return ControlStatus::kNotActive;
  model::RobotData& d = comp_.model_at(in.q, in.model_at_q);
  const Vec3& p = model::frame_position(*robot_, d, robot_->site_ee);
  const Mat3N& J = model::frame_jacobian(*robot_, d, robot_->site_ee);
  // e = n . (p - p_0), v_n = n . (J dq), F = -(K e + D v_n) n, tau += J^T F
  lateral_error_ = n_.dot(p - params_.start);
  const double v_n = n_.dot(J * in.dq);
  lateral_force_ = -(params_.stiffness * lateral_error_ + params_.damping * v_n);
  tau.noalias() += J.transpose() * (lateral_force_ * n_);
  return ControlStatus::kOk;
}

}  // namespace armrehab::control
