#include "armrehab/control/force_field.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armrehab::control {

void validate(const ForceFieldParams& p) {
  validate(p.compensation);
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const double b = p.field(i, j);
      if (!(std::isfinite(b) && std::abs(b) <= 100)) {
        throw std::invalid_argument("force_field.field[" + std::to_string(i) + "][" + std::to_string(j) +
                                    "] = " + std::to_string(b) + " is outside [-100, 100] N s/m");
      }
    }
  }
}

ForceFieldController::ForceFieldController(const ForceFieldParams& params) : params_(params) {}

void ForceFieldController::configure(const model::RobotModel& robot) {
  validate(params_);
  if (robot.site_ee < 0) throw std::invalid_argument("force_field: the robot model has no end-effector site");
  robot_ = &robot;
  comp_.configure(robot, params_.compensation);
  u_ = zero_ = q_last_ = VecN::Zero(robot.n);
}

void ForceFieldController::activate(const ControlInput& in) {
  q_last_ = in.q;
  force_.setZero();
  active_ = true;
}

void ForceFieldController::deactivate() {
  force_.setZero();
  active_ = false;
}

ControlStatus ForceFieldController::update(const ControlInput& in, VecN& tau) {
  const bool finite = in.q.allFinite() && in.dq.allFinite() && in.q_passive.allFinite();
  if (!finite) {
    tau = comp_.update(q_last_, zero_);
    u_ = tau;
    force_.setZero();
    return ControlStatus::kNonFiniteInput;
  }
  q_last_ = in.q;
  if (in.q_passive.size() > 0) comp_.set_passive(in.q_passive);
  u_ = comp_.update(in.q, in.dq, in.model_at_q);
  tau = u_;
  if (!active_) return ControlStatus::kNotActive;
  // v = J_ee dq;  F = [B v_xy; 0];  tau += J_ee^T F
  model::RobotData& d = comp_.model_at(in.q, in.model_at_q);
  const Mat3N& J = model::frame_jacobian(*robot_, d, robot_->site_ee);
  const Vec3 v = J * in.dq;
  force_.head<2>() = params_.field * v.head<2>();
  force_.z() = 0;
  tau.noalias() += J.transpose() * force_;
  return ControlStatus::kOk;
}

}  // namespace armrehab::control
