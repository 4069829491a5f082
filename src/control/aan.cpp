#include "armrehab/control/aan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace armrehab::control {
namespace {

void need(bool ok, const std::string& field, double value, const std::string& range) {
  if (!ok) {
    throw std::invalid_argument("aan." + field + " = " + std::to_string(value) + " is outside " +
                                range);
  }
}

}  // namespace

const char* to_string(AanStrategy s) {
  switch (s) {
    case AanStrategy::kEeb: return "EEB";
    case AanStrategy::kJbj: return "JBJ";
    case AanStrategy::kSjb: return "SJB";
    case AanStrategy::kSjbPerJoint: return "SJB_PJ";
    case AanStrategy::kBlend: return "BLEND";
  }
  return "JBJ";
}

AanStrategy aan_strategy_from_string(const std::string& name) {
  for (AanStrategy s : {AanStrategy::kEeb, AanStrategy::kJbj, AanStrategy::kSjb,
                        AanStrategy::kSjbPerJoint, AanStrategy::kBlend}) {
    if (name == to_string(s)) return s;
  }
  throw std::invalid_argument("unknown AAN strategy '" + name +
                              "' (expected EEB, JBJ, SJB, SJB_PJ or BLEND)");
}

void validate(const AanParams& p, int n) {
  validate(p.compensation);
  need(std::isfinite(p.kp_min) && p.kp_min >= 0, "kp_min", p.kp_min, "[0, kp_max)");
  need(std::isfinite(p.kp_max) && p.kp_max > p.kp_min && p.kp_max <= 2000, "kp_max", p.kp_max,
       "(kp_min, 2000] N m/rad");
  need(std::isfinite(p.kd_min) && p.kd_min >= 0, "kd_min", p.kd_min, "[0, kd_max]");
  need(std::isfinite(p.kd_max) && p.kd_max >= p.kd_min && p.kd_max <= 100, "kd_max", p.kd_max,
       "[kd_min, 100] N m s/rad");
  need(p.kp_init >= p.kp_min && p.kp_init <= p.kp_max, "kp_init", p.kp_init, "[kp_min, kp_max]");
  need(std::isfinite(p.xi) && p.xi >= 0 && p.xi <= 10, "xi", p.xi, "[0, 10] s");
  need(p.blend_weight >= 0 && p.blend_weight <= 1, "blend_weight", p.blend_weight, "[0, 1]");
  if (p.beta.size() != n || p.gamma.size() != n) {
    throw std::invalid_argument("aan: beta and gamma need " + std::to_string(n) + " entries");
  }
  for (int i = 0; i < n; ++i) {
    need(std::isfinite(p.beta[i]) && p.beta[i] > 0, "beta[" + std::to_string(i) + "]", p.beta[i],
         "(0, inf)");
    need(std::isfinite(p.gamma[i]) && p.gamma[i] > 0, "gamma[" + std::to_string(i) + "]",
         p.gamma[i], "(0, inf)");
  }
  // The global strategies adapt every joint by the same rule: one beta and gamma for all.
  if (p.strategy == AanStrategy::kEeb || p.strategy == AanStrategy::kSjb) {
    for (int i = 1; i < n; ++i) {
      if (p.beta[i] != p.beta[0] || p.gamma[i] != p.gamma[0]) {
        throw std::invalid_argument(std::string("aan: ") + to_string(p.strategy) +
                                    " uses one beta and gamma for every joint (use SJB_PJ for "
                                    "per-joint values)");
      }
    }
  }
}

double kd_of_kp(const AanParams& p, double kp) {
  return (p.kd_max - p.kd_min) / (p.kp_max - p.kp_min) * (kp - p.kp_min) + p.kd_min;
}

AanController::AanController(const AanParams& params) : params_(params) {}

void AanController::configure(const model::RobotModel& robot) {
  validate(params_, robot.n);
  if (robot.site_shoulder < 0 || robot.site_elbow < 0 || robot.site_wrist < 0) {
    throw std::invalid_argument("aan: the robot model needs shoulder, elbow and wrist frames");
  }
  comp_.configure(robot, params_.compensation);
  kin_ = model::make_data(robot);
  const int n = robot.n;
  kp_ = VecN::Constant(n, params_.kp_init);
  kd_ = VecN::Constant(n, kd_of_kp(params_, params_.kp_init));
  u_ = z_ = z_joint_ = VecN::Zero(n);
}

void AanController::activate(const ControlInput& in) {
  (void)in;
  active_ = true;
  begin_trial();
}

void AanController::deactivate() { active_ = false; }

void AanController::set_kp(const VecN& kp) {
  for (int i = 0; i < kp_.size(); ++i) {
    kp_[i] = std::clamp(kp[i], params_.kp_min, params_.kp_max);
    kd_[i] = kd_of_kp(params_, kp_[i]);
  }
}

void AanController::zero_gains() {
  kp_.setZero();
  kd_.setZero();
}

ControlStatus AanController::update(const ControlInput& in, VecN& tau) {
  if (!(in.q.allFinite() && in.dq.allFinite() && in.q_r.allFinite() && in.dq_r.allFinite())) {
    tau = u_;  // hold the last compensation
    return ControlStatus::kNonFiniteInput;
  }
  u_ = comp_.update(in.q, in.dq, in.model_at_q);
  tau = u_;
  if (!active_) return ControlStatus::kNotActive;
  // tau = u + Kp (q_r - q) + Kd (dq_r - dq)
  add_joint_pd(kp_, kd_, in, tau);
  return ControlStatus::kOk;
}

double AanController::alpha_hf(model::RobotData& at) const {
  const model::RobotModel& r = comp_.robot();
  const Vec3 s = model::frame_position(r, at, r.site_shoulder);
  const Vec3 e = model::frame_position(r, at, r.site_elbow);
  const Vec3 w = model::frame_position(r, at, r.site_wrist);
  const Vec3 u = (e - s).normalized();
  const Vec3 f = (w - e).normalized();
  return std::acos(std::clamp(u.dot(f), -1.0, 1.0));
}

AanSample AanController::sample(const ControlInput& in) {
  const model::RobotModel& r = comp_.robot();
  AanSample out;
  const int n = r.n;
  // Joint errors.
  out.joint = VecN::Zero(n);
  for (int i = 0; i < n; ++i) {
    out.joint[i] = std::abs(in.q_r[i] - in.q[i]) + params_.xi * std::abs(in.dq_r[i] - in.dq[i]);
  }
  // End effector: p = FK(q), v = J dq, against FK(q_r), J(q_r) dq_r; the elbow angle at both.
  // At q the model the compensation used this tick (the executive's, or its own) holds the
  // configuration already: its frames are those a new set_configuration would give, bit for bit.
  model::RobotData* at_q = &comp_.model_at(in.q, in.model_at_q);
  if (!model::configured_at(r, *at_q, in.q, kin_.qp)) {
    model::set_configuration(r, kin_, in.q);
    at_q = &kin_;
  }
  const Vec3 p = model::frame_position(r, *at_q, r.site_ee);
  const Vec3 v = model::frame_jacobian(r, *at_q, r.site_ee) * in.dq;
  const double a = alpha_hf(*at_q);
  model::set_configuration(r, kin_, in.q_r);
  const Vec3 p_r = model::frame_position(r, kin_, r.site_ee);
  const Vec3 v_r = model::frame_jacobian(r, kin_, r.site_ee) * in.dq_r;
  const double a_r = alpha_hf(kin_);
  out.ee = (p_r - p).norm() + params_.xi * (v - v_r).norm();
  // Elbow angle and its rate by a difference over the outer period.
  double da = 0, da_r = 0;
  if (have_prev_) {
    da = (a - alpha_prev_) / outer_dt_;
    da_r = (a_r - alpha_r_prev_) / outer_dt_;
  }
  alpha_prev_ = a;
  alpha_r_prev_ = a_r;
  have_prev_ = true;
  out.alpha = std::abs(a_r - a) + params_.xi * std::abs(da_r - da);
  return out;
}

void AanController::outer_update(const ControlInput& in) {
  if (!active_) return;
  if (!(in.q.allFinite() && in.dq.allFinite() && in.q_r.allFinite() && in.dq_r.allFinite())) return;
  const AanSample s = sample(in);
  z_ee_ += s.ee;
  z_alpha_ += s.alpha;
  z_joint_ += s.joint;
}

const VecN& AanController::z() {
  // z per joint for the strategy, from the trial's sums.
  for (int i = 0; i < z_.size(); ++i) {
    switch (params_.strategy) {
      case AanStrategy::kEeb: z_[i] = z_ee_; break;
      case AanStrategy::kJbj: z_[i] = z_joint_[i]; break;
      case AanStrategy::kSjb:
      case AanStrategy::kSjbPerJoint: z_[i] = z_alpha_; break;
      case AanStrategy::kBlend:
        z_[i] = params_.blend_weight * z_ee_ + (1.0 - params_.blend_weight) * z_joint_[i];
        break;
    }
  }
  return z_;
}

void AanController::begin_trial() {
  z_.setZero();
  z_joint_.setZero();
  z_ee_ = z_alpha_ = 0;
  have_prev_ = false;
}

void AanController::end_trial() {
  z();
  // Kp += min(beta z - gamma, gamma), saturated; Kd on the map.
  for (int i = 0; i < kp_.size(); ++i) {
    const double dkp = std::min(params_.beta[i] * z_[i] - params_.gamma[i], params_.gamma[i]);
    kp_[i] = std::clamp(kp_[i] + dkp, params_.kp_min, params_.kp_max);
    kd_[i] = kd_of_kp(params_, kp_[i]);
  }
}

}  // namespace armrehab::control
