#include "armrehab/control/compensation.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace armrehab::control {

void validate(const CompensationParams& p) {
  if (!(p.friction_fraction >= 0.0 && p.friction_fraction <= 1.0)) {
    throw std::invalid_argument("compensation.friction_fraction = " +
                                std::to_string(p.friction_fraction) + " is outside [0, 1]");
  }
  if (!(p.coulomb_velocity > 0.0 && p.coulomb_velocity <= 10.0)) {
    throw std::invalid_argument("compensation.coulomb_velocity = " +
                                std::to_string(p.coulomb_velocity) + " is outside (0, 10] rad/s");
  }
}

void Compensation::configure(const model::RobotModel& robot, const CompensationParams& params) {
  validate(params);
  robot_ = &robot;
  params_ = params;
  data_ = model::make_data(robot);
  u_ = g_ = VecN::Zero(robot.n);
}

void Compensation::set_passive(const VecN& q_passive) {
  if (robot_->n_passive > 0) data_.qp = q_passive;
}

const VecN& Compensation::update(const VecN& q, const VecN& dq, model::RobotData* at_q) {
  const model::RobotModel& r = *robot_;
  if (params_.gravity) {
    if (at_q && model::configured_at(r, *at_q, q, data_.qp) && model::gravity_current(*at_q)) {
      g_ = at_q->g;
    } else {
      model::set_configuration(r, data_, q);
      g_ = model::gravity(r, data_);
    }
  } else {
    g_.setZero();
  }
  u_ = g_;
  // u += c_f (F_c tanh(dq / v_c) + F_v dq)
  if (params_.friction) {
    for (int i = 0; i < r.n; ++i) {
      u_[i] += params_.friction_fraction *
               (r.coulomb[i] * std::tanh(dq[i] / params_.coulomb_velocity) + r.viscous[i] * dq[i]);
    }
  }
  return u_;
}

model::RobotData& Compensation::model_at(const VecN& q, model::RobotData* at_q) {
  const model::RobotModel& r = *robot_;
  if (at_q && model::configured_at(r, *at_q, q, data_.qp)) return *at_q;
  if (!model::configured_at(r, data_, q, data_.qp)) model::set_configuration(r, data_, q);
  return data_;
}

}  // namespace armrehab::control
