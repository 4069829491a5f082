#include "armrehab/human/aan_subject.hpp"

#include <cmath>
#include <stdexcept>

namespace armrehab::human {

void validate(const AanSubjectParams& p) {
  auto fail = [](const std::string& f, double v, const std::string& r) {
    throw std::invalid_argument("subject." + f + " = " + std::to_string(v) + " is outside " + r);
  };
  if (!(p.effort >= 0 && p.effort <= 1.5)) fail("effort", p.effort, "[0, 1.5]");
  for (int i = 0; i < 4; ++i) {
    if (!(p.stiffness[i] >= 0 && p.stiffness[i] <= 200)) fail("stiffness", p.stiffness[i], "[0, 200] N m/rad");
    if (!(p.damping[i] >= 0 && p.damping[i] <= 20)) fail("damping", p.damping[i], "[0, 20] N m s/rad");
  }
  if (!(p.delay >= 0 && p.delay <= 0.2)) fail("delay", p.delay, "[0, 0.2] s");
  if (!(p.reflex_fraction >= 0 && p.reflex_fraction <= 1)) fail("reflex_fraction", p.reflex_fraction, "[0, 1]");
  if (!(p.noise >= 0 && p.noise <= 1)) fail("noise", p.noise, "[0, 1]");
  if (!(p.noise_tau > 0 && p.noise_tau <= 1)) fail("noise_tau", p.noise_tau, "(0, 1] s");
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(p.feedforward_scale[i])) fail("feedforward_scale", p.feedforward_scale[i], "the finite numbers");
  }
}

AanSubject::AanSubject(const model::RobotModel& arm, const control::JointPath& intended,
                       const AanSubjectParams& params, double dt)
    : arm_(arm), intended_(intended), p_(params) {
  validate(params);
  if (arm.kind != model::ChainKind::kArm) throw std::invalid_argument("subject: needs the arm model");
  if (!(dt > 0)) throw std::invalid_argument("subject: dt must be > 0");
  data_ = model::make_data(arm);
  line_ = StateDelayLine(p_.delay, dt);
  if (p_.impairment) impairment_.emplace(*p_.impairment, dt);
  noise_ = SignalDependentNoise(impairment_ ? impairment_->noise(p_.noise) : p_.noise, p_.noise_tau, dt, p_.seed);
  qi_ = dqi_ = qi_now_ = dqi_now_ = q_ = VecN::Zero(4);
}

sim::Vec4 AanSubject::torque(const sim::PlantOutput& out) {
  // Delay line: the newest state in, the state of d seconds ago out.
  line_.push(out.q_arm, out.dq_arm);
  const sim::Vec4& qd = line_.q();
  const sim::Vec4& dqd = line_.dq();
  // Intention now (intrinsic part) and at the time the delayed state was sensed (reflex part).
  intended_.sample(out.t, qi_now_, dqi_now_);
  intended_.sample(out.t - p_.delay, qi_, dqi_);
  // Own-arm gravity support at the current posture (feed-forward from the internal model).
  q_ = out.q_arm;
  const VecN& g = model::gravity_at(arm_, data_, q_);
  // tau_0 = e x o g + feedback; x = 1 leaves e g as it is (the subject without adaptation).
  sim::Vec4 tau0;
  double ff2 = 0, g2 = 0;
  for (int i = 0; i < 4; ++i) {
    const double r = p_.reflex_fraction;
    const double ff = p_.effort * g[i] * p_.feedforward_scale[i];
    const double intrinsic =
        (1 - r) * (p_.stiffness[i] * (qi_now_[i] - out.q_arm[i]) + p_.damping[i] * (dqi_now_[i] - out.dq_arm[i]));
    const double reflex = r * (p_.stiffness[i] * (qi_[i] - qd[i]) + p_.damping[i] * (dqi_[i] - dqd[i]));
    tau0[i] = ff + intrinsic + reflex;
    const double fb = intrinsic + reflex;
    // The trial's sums for the adaptation error and the contribution.
    fb_g_[i] += fb * g[i];
    g_g_[i] += g[i] * g[i];
    ff2 += ff * ff;
    g2 += g[i] * g[i];
  }
  ff2_ += ff2;
  g2_ += g2;
  ++samples_;
  // A patient's impairments, on the noiseless command.
  if (impairment_) tau0 = impairment_->apply(tau0, out.q_arm, out.dq_arm);
  sim::Vec4 tau;
  for (int i = 0; i < 4; ++i) tau[i] = tau0[i] + noise_.next(i, tau0[i]);
  return tau;
}

sim::Vec4 AanSubject::feedforward_error() const {
  // e_i = sum tau_fb,i g_i / sum g_i^2, 0 for a joint the task does not load.
  const double largest = g_g_.maxCoeff();
  sim::Vec4 e = sim::Vec4::Zero();
  for (int i = 0; i < 4; ++i) {
    if (largest > 0 && g_g_[i] > 1e-9 * largest) e[i] = fb_g_[i] / g_g_[i];
  }
  return e;
}

double AanSubject::contribution() const { return g2_ > 0 ? std::sqrt(ff2_ / g2_) : 0.0; }

AanFeedforward::AanFeedforward(const AdaptationParams& params) : adapt_(params, 4), e_(Eigen::VectorXd::Zero(4)) {
  // x(0) = 1: in the slow process for two_state, in the single state for one_state.
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(4), zero = Eigen::VectorXd::Zero(4);
  if (params.model == AdaptationModel::kTwoState) adapt_.set_state(zero, one);
  if (params.model == AdaptationModel::kOneState) adapt_.set_state(one, zero);
}

std::array<double, 4> AanFeedforward::scale() const {
  std::array<double, 4> x{1, 1, 1, 1};
  if (adapt_.enabled()) {
    for (int i = 0; i < 4; ++i) x[i] = adapt_.net()[i];
  }
  return x;
}

void AanFeedforward::update(const sim::Vec4& e) {
  if (!adapt_.enabled()) return;
  for (int i = 0; i < 4; ++i) e_[i] = e[i];
  adapt_.update(e_);
}

}  // namespace armrehab::human
