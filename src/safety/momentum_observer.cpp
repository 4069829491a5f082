#include "armrehab/safety/momentum_observer.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>

namespace armrehab::safety {

void validate(const MomentumObserverParams& p) {
  if (!(p.gain > 0 && std::isfinite(p.gain))) {
    throw std::invalid_argument("momentum observer: gain " + std::to_string(p.gain) +
                                " 1/s is outside (0, inf)");
  }
  if (!(p.coulomb_velocity > 0 && std::isfinite(p.coulomb_velocity))) {
    throw std::invalid_argument("momentum observer: coulomb_velocity " +
                                std::to_string(p.coulomb_velocity) + " rad/s is outside (0, inf)");
  }
}

void MomentumObserver::configure(const model::RobotModel& robot, const MomentumObserverParams& params) {
  validate(params);
  if (robot.has_girdle) {
    throw std::invalid_argument("momentum observer: the chain has a shoulder girdle (an arm, not a robot)");
  }
  robot_ = &robot;
  params_ = params;
  data_ = model::make_data(robot);
  const int n = robot.n;
  M_ = M_now_ = MatN::Zero(n, n);
  dq_ = b_ = b_now_ = f_ = f_now_ = p_ = e_ = r_ = VecN::Zero(n);
  valid_ = false;
}

void MomentumObserver::evaluate(const VecN& q, const VecN& dq, const VecN& q_passive) {
  const model::RobotModel& R = *robot_;
  const mjModel* m = R.mj.get();
  mjData* d = data_.mj.get();
  const int n = R.n;
  const int nv = m->nv;
  // Positions and the joint-space inertia M = T' M_mj T.
  if (R.n_passive > 0 && q_passive.size() == R.n_passive) data_.qp = q_passive;
  model::set_configuration(R, data_, q);
  M_now_ = model::mass_matrix(R, data_);
  // Velocities qvel = T dq (the passive wrist at rest), then b = T' (C dq + g)_mj by the RNE at
  // zero acceleration.
  for (int v = 0; v < nv; ++v) {
    double x = 0.0;
    for (int i = 0; i < n; ++i) x += R.T(v, i) * dq[i];
    d->qvel[v] = x;
  }
  model::ensure_com(R, data_);
  mj_comVel(m, d);
  mj_rne(m, d, 0, data_.vec_buf.data());
  for (int i = 0; i < n; ++i) {
    double s = 0.0;
    for (int v = 0; v < nv; ++v) s += R.T(v, i) * data_.vec_buf[v];
    b_now_[i] = s;
  }
  // tau_f = F_c tanh(dq / v_c) + F_v dq.
  for (int i = 0; i < n; ++i) {
    f_now_[i] = params_.friction ? R.coulomb[i] * std::tanh(dq[i] / params_.coulomb_velocity) +
                                       R.viscous[i] * dq[i]
                                 : 0.0;
  }
}

void MomentumObserver::reset(const VecN& q, const VecN& dq, const VecN& q_passive) {
  r_.setZero();
  valid_ = false;
  if (!robot_ || q.size() != robot_->n || dq.size() != robot_->n || !q.allFinite() || !dq.allFinite()) {
    return;
  }
  evaluate(q, dq, q_passive);
  M_ = M_now_;
  b_ = b_now_;
  f_ = f_now_;
  dq_ = dq;
  p_.noalias() = M_ * dq;
  e_ = p_;
  valid_ = true;
}

const VecN& MomentumObserver::update(const VecN& q, const VecN& dq, const VecN& q_passive,
                                     const VecN& tau, double dt) {
  if (!robot_) return r_;
  const int n = robot_->n;
  const bool finite = q.size() == n && dq.size() == n && tau.size() == n && q.allFinite() &&
                      dq.allFinite() && tau.allFinite() && std::isfinite(dt) && dt > 0;
  if (!finite) {
    // Restart from the next finite sample.
    valid_ = false;
    r_.setZero();
    return r_;
  }
  if (!valid_) {
    reset(q, dq, q_passive);
    return r_;
  }
  evaluate(q, dq, q_passive);
  p_.noalias() = M_now_ * dq;
  // e += dt (tau - mean b - mean tau_f + r) + (M_k - M_{k-1}) mean dq.
  for (int i = 0; i < n; ++i) {
    double dm = 0.0;
    for (int j = 0; j < n; ++j) dm += (M_now_(i, j) - M_(i, j)) * 0.5 * (dq[j] + dq_[j]);
    e_[i] += dt * (tau[i] - 0.5 * (b_now_[i] + b_[i]) - 0.5 * (f_now_[i] + f_[i]) + r_[i]) + dm;
  }
  r_ = params_.gain * (p_ - e_);
  M_ = M_now_;
  b_ = b_now_;
  f_ = f_now_;
  dq_ = dq;
  return r_;
}

}  // namespace armrehab::safety
