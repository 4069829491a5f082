#include "armrehab/control/joint_impedance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace armrehab::control {
namespace {

// A range's end as written in the docs: 2000, not 2000.000000.
std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

}  // namespace

void validate(const JointImpedanceParams& p, int n) {
  validate(p.compensation);
  if (p.kp.size() != n || p.kd.size() != n) {
    throw std::invalid_argument("joint_impedance: kp and kd need " + std::to_string(n) +
                                " entries, got " + std::to_string(p.kp.size()) + " and " +
                                std::to_string(p.kd.size()));
  }
  if (!(p.kp_max >= 0 && p.kp_max <= 2000)) {
    throw std::invalid_argument("joint_impedance.kp_max = " + std::to_string(p.kp_max) +
                                " is outside [0, 2000] N m/rad");
  }
  if (!(p.kd_max >= 0 && p.kd_max <= 100)) {
    throw std::invalid_argument("joint_impedance.kd_max = " + std::to_string(p.kd_max) +
                                " is outside [0, 100] N m s/rad");
  }
  for (int i = 0; i < n; ++i) {
    if (!(p.kp[i] >= 0 && p.kp[i] <= p.kp_max)) {
      throw std::invalid_argument("joint_impedance.kp[" + std::to_string(i) + "] = " +
                                  std::to_string(p.kp[i]) + " is outside [0, " + number(p.kp_max) +
                                  "] N m/rad (kp_max)");
    }
    if (!(p.kd[i] >= 0 && p.kd[i] <= p.kd_max)) {
      throw std::invalid_argument("joint_impedance.kd[" + std::to_string(i) + "] = " +
                                  std::to_string(p.kd[i]) + " is outside [0, " + number(p.kd_max) +
                                  "] N m s/rad (kd_max)");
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
  n_ = robot.n;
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

namespace {

// Static names of the parameters, so that ParameterSpec never owns a string.
constexpr const char* kKpNames[kMaxDof] = {"kp0", "kp1", "kp2", "kp3", "kp4", "kp5"};
constexpr const char* kKdNames[kMaxDof] = {"kd0", "kd1", "kd2", "kd3", "kd4", "kd5"};

}  // namespace

int JointImpedanceController::parameter_count() const {
  return params_.kp_max > 0 || params_.kd_max > 0 ? 2 * n_ : 0;
}

ParameterSpec JointImpedanceController::parameter(int i) const {
  if (i < 0 || i >= parameter_count()) return {};
  if (i < n_) return {kKpNames[i], 0.0, params_.kp_max, params_.kp[i], "N m/rad"};
  const int j = i - n_;
  return {kKdNames[j], 0.0, params_.kd_max, params_.kd[j], "N m s/rad"};
}

bool JointImpedanceController::set_parameter(int i, double value) {
  // Refused: an index out of range, a non-finite value or one outside [0, max].
  if (i < 0 || i >= parameter_count() || !std::isfinite(value)) return false;
  const bool is_kp = i < n_;
  const int j = is_kp ? i : i - n_;
  const double max = is_kp ? params_.kp_max : params_.kd_max;
  if (value < 0 || value > max) return false;
  // The configured gain, and the applied one while the law is active.
  (is_kp ? params_.kp : params_.kd)[j] = value;
  if (active_) (is_kp ? kp_ : kd_)[j] = value;
  return true;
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
  u_ = comp_.update(in.q, in.dq, in.model_at_q);
  tau = u_;
  if (!active_) return ControlStatus::kNotActive;
  // tau = u + Kp (q_r - q) + Kd (dq_r - dq)
  add_joint_pd(kp_, kd_, in, tau);
  return ControlStatus::kOk;
}

}  // namespace armrehab::control
