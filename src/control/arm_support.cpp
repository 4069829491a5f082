#include "armrehab/control/arm_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

namespace armrehab::control {
namespace {

const char* posture_notice(PostureStatus s) {
  switch (s) {
    case PostureStatus::kOk: return "posture_ok";
    case PostureStatus::kNonFinite: return "posture_non_finite";
    case PostureStatus::kUpperArmLength: return "posture_upper_arm_length";
    case PostureStatus::kForearmLength: return "posture_forearm_length";
    case PostureStatus::kWristAtShoulder: return "posture_wrist_at_shoulder";
  }
  return "posture_invalid";
}

}  // namespace

void validate(const ArmSupportParams& p) {
  auto fail = [](const std::string& f, double v, const std::string& r) {
    throw std::invalid_argument("arm_support." + f + " = " + std::to_string(v) + " is outside " + r);
  };
  validate(p.compensation);
  validate(p.arm);
  validate(p.lengths);
  if (!p.shoulder.allFinite() || p.shoulder.norm() > 2.0) fail("|shoulder|", p.shoulder.norm(), "[0, 2] m");
  if (!(p.support >= 0 && p.support <= 1)) fail("support", p.support, "[0, 1]");
  if (!(p.level_rate > 0 && p.level_rate <= 10)) fail("level_rate", p.level_rate, "(0, 10] 1/s");
  if (!(p.fault_ramp_time > 0 && p.fault_ramp_time <= 5)) fail("fault_ramp_time", p.fault_ramp_time, "(0, 5] s");
  if (!(p.recover_time >= 0 && p.recover_time <= 10)) fail("recover_time", p.recover_time, "[0, 10] s");
  if (!(p.length_tolerance > 0 && p.length_tolerance <= 0.2)) {
    fail("length_tolerance", p.length_tolerance, "(0, 0.2] m");
  }
  if (!(p.max_age > 0 && p.max_age <= 1)) fail("max_age", p.max_age, "(0, 1] s");
}

ArmSupport::ArmSupport(const ArmSupportParams& params) : p_(params) {
  validate(params);
  if (p_.shoulder_rhythm) rhythm_ = model::make_shoulder_rhythm(p_.rhythm);
  shoulder_ = p_.shoulder;
}

Vec3 shoulder_on_rhythm(const model::ShoulderRhythm& rhythm, const Vec3& S0, const Vec3& E) {
  Vec3 S = S0;
  for (int k = 0; k < 10; ++k) {
    const Vec3 d = E - S;
    const double n = d.norm();
    if (!(n > 1e-6)) break;  // the elbow at the shoulder: the posture check reports it
    // The humerus direction u = (sin q2, -sin q1 cos q2, -cos q1 cos q2) (model/shoulder_rhythm.hpp).
    const Vec3 u = d / n;
    const double q2 = std::asin(std::clamp(u.x(), -1.0, 1.0));
    const double q1 = std::atan2(-u.y(), -u.z());
    S = S0 + model::gh_offset(rhythm, Eigen::Vector4d(q1, q2, 0.0, 0.0));
  }
  return S;
}

void ArmSupport::configure(const model::RobotModel& robot) {
  if (robot.kind != model::ChainKind::kEmu) {
    throw std::invalid_argument("arm_support: needs the EMU (a single contact at the wrist)");
  }
  robot_ = &robot;
  comp_.configure(robot, p_.compensation);
  u_ = zero_ = q_last_ = tau_support_ = VecN::Zero(robot.n);
}

void ArmSupport::activate(const ControlInput& in) {
  // The level starts from zero and ramps to the configured one: enabling never steps the force.
  s_ = 0;
  s_target_ = p_.support;
  gate_ = 1;
  good_for_ = p_.recover_time;
  // posture_ok_ and last_bad_ carry over: a posture still bad after a re-activation is not news.
  last_good_.setZero();
  have_good_ = false;
  force_.setZero();
  requested_.setZero();
  saturated_ = false;
  have_t_ = false;
  q_last_ = in.q;
  active_ = true;
}

void ArmSupport::deactivate() {
  active_ = false;
  s_ = 0;
  force_.setZero();
}

ParameterSpec ArmSupport::parameter(int i) const {
  if (i != 0) return {};
  return {"support_level", 0.0, 1.0, s_target_, "1"};
}

bool ArmSupport::set_parameter(int i, double value) {
  if (i != 0 || !std::isfinite(value) || value < 0 || value > 1) return false;
  s_target_ = value;
  return true;
}

void ArmSupport::notify(double t, const char* what, double value, double limit) {
  if (count_ == notices_.size()) {
    head_ = (head_ + 1) % notices_.size();
    --count_;
    ++dropped_;
  }
  notices_[(head_ + count_) % notices_.size()] = {t, what, value, limit};
  ++count_;
}

bool ArmSupport::pop_notice(ControllerNotice& notice) {
  if (count_ == 0) return false;
  notice = notices_[head_];
  head_ = (head_ + 1) % notices_.size();
  --count_;
  return true;
}

ControlStatus ArmSupport::update(const ControlInput& in, VecN& tau) {
  const model::RobotModel& r = *robot_;
  const bool finite = in.q.allFinite() && in.dq.allFinite() && in.q_passive.allFinite() && std::isfinite(in.t);
  if (!finite) {
    // No trustworthy joint measurement: the compensation of the last good one, no support.
    tau = comp_.update(q_last_, VecN::Zero(q_last_.size()));
    u_ = tau;
    force_.setZero();
    return ControlStatus::kNonFiniteInput;
  }
  q_last_ = in.q;
  comp_.set_passive(in.q_passive);
  u_ = comp_.update(in.q, in.dq, in.model_at_q);
  tau = u_;
  if (!active_) {
    force_.setZero();
    return ControlStatus::kNotActive;
  }
  const double dt = have_t_ ? std::clamp(in.t - t_last_, 0.0, 0.1) : 0.0;
  t_last_ = in.t;
  have_t_ = true;

  // The posture: W from the EMU, E from the external sensor, S from calibration.
  // The model at (q, q_passive), as the compensation has just used it.
  model::RobotData& d = comp_.model_at(in.q, in.model_at_q);
  const Vec3 W = model::frame_position(r, d, r.site_ee);
  if (p_.shoulder_rhythm && in.elbow.valid && in.elbow.p.allFinite() &&
      !(shoulder_solved_ && std::memcmp(shoulder_for_.data(), in.elbow.p.data(), sizeof(Vec3)) == 0)) {
    shoulder_ = shoulder_on_rhythm(rhythm_, p_.shoulder, in.elbow.p);
    shoulder_for_ = in.elbow.p;
    shoulder_solved_ = true;
  }
  const Vec3& S = shoulder_;
  const char* bad = nullptr;
  double value = 0, limit = 0;
  if (!in.elbow.valid) {
    bad = "posture_missing";
  } else if (!(in.t - in.elbow.t_sample <= p_.max_age)) {
    bad = "posture_stale";
    value = in.t - in.elbow.t_sample;
    limit = p_.max_age;
  } else {
    const PostureStatus st = check_posture(p_.lengths, p_.length_tolerance, S, in.elbow.p, W);
    posture_ = st;
    if (st != PostureStatus::kOk) {
      bad = posture_notice(st);
      value = st == PostureStatus::kUpperArmLength ? (in.elbow.p - S).norm()
              : st == PostureStatus::kForearmLength ? (W - in.elbow.p).norm()
                                                    : (W - S).norm();
      limit = st == PostureStatus::kUpperArmLength ? p_.lengths.l_ua
              : st == PostureStatus::kForearmLength ? p_.lengths.l_fa
                                                    : kMinShoulderWrist;
    }
  }
  if (bad && !have_good_ && bad == std::string_view("posture_missing")) {
    // No sample since activation yet (a sensor's first latency): no force has been computed, so
    // there is nothing to ramp down and nothing to report.
  } else if (bad) {
    if (posture_ok_ || bad != last_bad_) notify(in.t, bad, value, limit);
    posture_ok_ = false;
    last_bad_ = bad;
    good_for_ = 0;
    gate_ = std::max(0.0, gate_ - dt / p_.fault_ramp_time);
  } else {
    last_good_ = equivalent_wrist_force(p_.arm, S, in.elbow.p, W);
    have_good_ = true;
    if (!posture_ok_) notify(in.t, "posture_recovered", 0, 0);
    posture_ok_ = true;
    good_for_ += dt;
    if (good_for_ >= p_.recover_time) gate_ = std::min(1.0, gate_ + p_.level_rate * dt);
  }
  // The level moves towards its target at level_rate.
  const double step = p_.level_rate * dt;
  s_ += std::clamp(s_target_ - s_, -step, step);

  requested_ = s_ * gate_ * last_good_;
  // tau = u + k J_Wᵀ F with the largest k in [0, 1] inside the actuator limits.
  const Mat3N& J = model::frame_jacobian(r, d, r.site_ee);
  tau_support_.noalias() = J.transpose() * requested_;
  double k = 1.0;
  for (int i = 0; i < r.n; ++i) {
    const double lim = r.tau_max[i], ts = tau_support_[i];
    if (ts > 0) k = std::min(k, (lim - u_[i]) / ts);
    if (ts < 0) k = std::min(k, (lim + u_[i]) / -ts);
  }
  k = std::clamp(k, 0.0, 1.0);
  const bool sat = k < 1.0 - 1e-12;
  if (sat && !saturated_) notify(in.t, "support_saturated", requested_.norm(), k * requested_.norm());
  saturated_ = sat;
  force_ = k * requested_;
  for (int i = 0; i < r.n; ++i) tau[i] += k * tau_support_[i];
  return ControlStatus::kOk;
}

}  // namespace armrehab::control
