#include "armrehab/human/reaching_subject.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>

namespace armrehab::human {
namespace {

double min_jerk(double tau) {
  if (tau <= 0) return 0;
  if (tau >= 1) return 1;
  return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
}

}  // namespace

void validate(const ReachingSubjectParams& p) {
  auto fail = [](const std::string& f, double v, const std::string& r) {
    throw std::invalid_argument("subject." + f + " = " + std::to_string(v) + " is outside " + r);
  };
  for (int i = 0; i < 4; ++i) {
    if (!(p.stiffness[i] >= 0 && p.stiffness[i] <= 200)) fail("stiffness", p.stiffness[i], "[0, 200] N m/rad");
    if (!(p.damping[i] >= 0 && p.damping[i] <= 20)) fail("damping", p.damping[i], "[0, 20] N m s/rad");
  }
  if (!(p.delay >= 0 && p.delay <= 0.2)) fail("delay", p.delay, "[0, 0.2] s");
  if (!(p.reflex_fraction >= 0 && p.reflex_fraction <= 1)) fail("reflex_fraction", p.reflex_fraction, "[0, 1]");
  if (!(p.noise >= 0 && p.noise <= 1)) fail("noise", p.noise, "[0, 1]");
  if (!(p.noise_tau > 0 && p.noise_tau <= 1)) fail("noise_tau", p.noise_tau, "(0, 1] s");
  if (!(p.gravity_fraction >= 0 && p.gravity_fraction <= 1)) fail("gravity_fraction", p.gravity_fraction, "[0, 1]");
  if (!(p.visual_delay >= 0 && p.visual_delay <= 0.3)) fail("visual_delay", p.visual_delay, "[0, 0.3] s");
  if (!(p.visual_gain >= 0 && p.visual_gain <= 1000)) fail("visual_gain", p.visual_gain, "[0, 1000] N/m");
  if (!(p.plan_noise >= 0 && p.plan_noise <= 0.05)) fail("plan_noise", p.plan_noise, "[0, 0.05] m");
}

model::ChainGeometry wrist_geometry(const model::RobotModel& arm) {
  if (arm.kind != model::ChainKind::kArm) throw std::invalid_argument("wrist_geometry: needs the arm model");
  model::RobotData d = model::make_data(arm);
  model::set_configuration(arm, d, VecN::Zero(4));
  const Vec3 s = model::frame_position(arm, d, arm.site_shoulder);
  const Vec3 e = model::frame_position(arm, d, arm.site_elbow);
  const Vec3 w = model::frame_position(arm, d, arm.site_wrist);
  model::ChainGeometry g;
  g.l_ua = (e - s).norm();
  g.t_f = w - e;  // the forearm frame is the world frame at the zero posture
  return g;
}

ReachingSubject::ReachingSubject(const model::RobotModel& arm, const ReachPlan& plan,
                                 const ReachingSubjectParams& params, double dt,
                                 const FieldWeights* internal_model)
    : plan_(plan), p_(params) {
  validate(params);
  if (p_.impairment) impairment_.emplace(*p_.impairment, dt);
  if (impairment_) plan_.duration = impairment_->movement_time(plan.duration);
  if (arm.kind != model::ChainKind::kArm) throw std::invalid_argument("subject: needs the arm model");
  if (!(dt > 0)) throw std::invalid_argument("subject: dt must be > 0");
  if (!(plan.onset >= 0 && plan.onset <= 60)) {
    throw std::invalid_argument("reach: onset " + std::to_string(plan.onset) + " s is outside [0, 60] s");
  }
  if (!(plan.duration >= 0.2 && plan.duration <= 5)) {
    throw std::invalid_argument("reach: duration " + std::to_string(plan.duration) + " s is outside [0.2, 5] s");
  }
  if (!plan.start.allFinite() || !plan.target.allFinite() || !std::isfinite(plan.swivel)) {
    throw std::invalid_argument("reach: start, target and swivel must be finite");
  }
  // The plan's end point: the target plus the trial's planning error (its own random stream).
  planned_target_ = plan.target;
  if (p_.plan_noise > 0) {
    std::mt19937_64 rng(p_.seed ^ 0x5be0cd19137e2179ULL);
    std::normal_distribution<double> z(0.0, 1.0);
    for (int i = 0; i < 3; ++i) planned_target_[i] += p_.plan_noise * z(rng);
  }
  if (internal_model) {
    if (!internal_model->allFinite()) throw std::invalid_argument("subject: the internal model's weights must be finite");
    learn_ = true;
    x_ = *internal_model;
  }
  const model::ChainGeometry g = wrist_geometry(arm);
  // The intended joint trajectory: IK of the planned wrist on the grid, one step past each end so
  // that the central differences are defined everywhere.
  const size_t n = static_cast<size_t>(std::ceil((plan_.onset + plan_.duration) / h_)) + 3;
  std::vector<sim::Vec4> q(n + 2);
  for (size_t k = 0; k < n + 2; ++k) {
    const double t = (static_cast<double>(k) - 1.0) * h_;
    const auto sol = arm.has_girdle ? model::chain_ik(g, arm.rhythm, planned_wrist(t), plan.swivel)
                                    : model::chain_ik(g, planned_wrist(t), plan.swivel);
    if (!sol) {
      throw std::invalid_argument("reach: the wrist path leaves the arm's reach at t = " + std::to_string(t) + " s");
    }
    q[k] = *sol;
  }
  q_grid_.resize(n);
  dq_grid_.resize(n);
  ff_grid_.resize(n);
  model::RobotData data = model::make_data(arm);
  const mjModel* m = arm.mj.get();
  mjData* d = data.mj.get();
  const int n_gh = arm.has_girdle ? 3 : 0;
  if (m->nq != 4 + n_gh || m->nv != 4 + n_gh) {
    throw std::invalid_argument("subject: the arm model must have 4 hinges (and the girdle's 3 slides)");
  }
  int dof[4];  // MuJoCo dof of each arm joint
  for (int i = 0; i < 4; ++i)
    for (int v = 0; v < m->nv; ++v)
      if (arm.T(v, i) != 0.0) dof[i] = v;
  model::RobotData gd = model::make_data(arm);  // the gravity part alone, for gravity_fraction
  std::vector<Vec3> gh(arm.has_girdle ? n + 2 : 0);  // the GH slides on the rhythm at each q
  for (size_t k = 0; k < gh.size(); ++k) gh[k] = model::gh_offset(arm.rhythm, q[k]);
  for (size_t k = 0; k < n; ++k) {
    const sim::Vec4 qk = q[k + 1];
    const sim::Vec4 dqk = (q[k + 2] - q[k]) / (2 * h_);
    const sim::Vec4 ddqk = (q[k + 2] - 2 * q[k + 1] + q[k]) / (h_ * h_);
    q_grid_[k] = qk;
    dq_grid_[k] = dqk;
    for (int i = 0; i < 4; ++i) {
      d->qpos[dof[i]] = qk[i];
      d->qvel[dof[i]] = dqk[i];
      d->qacc[dof[i]] = ddqk[i];
    }
    // The GH slides move with the arm on the rhythm (differences on the same grid).
    if (arm.has_girdle) {
      const Vec3& s0 = gh[k];
      const Vec3& s1 = gh[k + 1];
      const Vec3& s2 = gh[k + 2];
      for (int j = 0; j < 3; ++j) {
        const int v = arm.girdle_dof[j];
        d->qpos[v] = s1[j];
        d->qvel[v] = (s2[j] - s0[j]) / (2 * h_);
        d->qacc[v] = (s2[j] - 2 * s1[j] + s0[j]) / (h_ * h_);
      }
    }
    mj_inverse(m, d);
    for (int i = 0; i < 4; ++i) ff_grid_[k][i] = d->qfrc_inverse[dof[i]];
    if (p_.gravity_fraction < 1) {
      model::set_configuration(arm, gd, VecN(qk));
      ff_grid_[k] -= (1 - p_.gravity_fraction) * sim::Vec4(model::gravity(arm, gd));
    }
  }
  // The wrist's Jacobian along the plan, for the visual loop and the internal model.
  if (p_.visual_gain > 0 || learn_) {
    kin_ = ArmKinematics(arm);
    jw_grid_.resize(n);
    for (size_t k = 0; k < n; ++k) {
      kin_.set(q_grid_[k]);
      jw_grid_[k] = kin_.wrist_jacobian();
    }
  }
  // tau_ff -= J_w(q_d)^T W phi(v_d, a_d): the internal model's prediction along the plan.
  if (learn_) {
    for (size_t k = 0; k < n; ++k) {
      const double t = static_cast<double>(k) * h_;
      const Vec3 v = (planned_wrist(t + h_) - planned_wrist(t - h_)) / (2 * h_);
      const Vec3 a = (planned_wrist(t + h_) - 2 * planned_wrist(t) + planned_wrist(t - h_)) / (h_ * h_);
      ff_grid_[k] -= jw_grid_[k].transpose() * field_force(x_, field_features(v, a));
    }
  }
  if (p_.visual_gain > 0) {
    seen_.assign(static_cast<size_t>(std::lround(p_.visual_delay / dt)) + 1, Vec3::Zero());
  }
  line_ = StateDelayLine(p_.delay, dt);
  noise_ = SignalDependentNoise(impairment_ ? impairment_->noise(p_.noise) : p_.noise, p_.noise_tau, dt, p_.seed);
}

Vec3 ReachingSubject::planned_wrist(double t) const {
  return plan_.start + (planned_target_ - plan_.start) * min_jerk((t - plan_.onset) / plan_.duration);
}

void ReachingSubject::sample_interaction(const sim::PlantOutput& out) {
  // v = J_w(q) dq, a by the difference of successive samples; M x predicts the interaction.
  kin_.set(out.q_arm);
  const Eigen::Matrix<double, 3, 4> J = kin_.wrist_jacobian();
  const Vec3 v = J * out.dq_arm;
  const Vec3 a = have_v_ ? Vec3((v - v_last_) / h_) : Vec3::Zero();
  v_last_ = v;
  have_v_ = true;
  const sim::Vec4 tau_int = kin_.interaction_torque(out);
  fit_.add(field_regressor(J, field_features(v, a)), tau_int, x_);
}

void ReachingSubject::locate(double t, size_t& k, double& f) const {
  const double x = std::max(t, 0.0) / h_;
  const size_t last = q_grid_.size() - 1;
  if (x >= static_cast<double>(last)) {
    k = last;
    f = 0;
    return;
  }
  k = static_cast<size_t>(x);
  f = x - static_cast<double>(k);
}

void ReachingSubject::intended(double t, sim::Vec4& q, sim::Vec4& dq) const {
  size_t k;
  double f;
  locate(t, k, f);
  const size_t k1 = std::min(k + 1, q_grid_.size() - 1);
  q = (1 - f) * q_grid_[k] + f * q_grid_[k1];
  dq = (1 - f) * dq_grid_[k] + f * dq_grid_[k1];
}

sim::Vec4 ReachingSubject::feedforward(double t) const {
  size_t k;
  double f;
  locate(t, k, f);
  const size_t k1 = std::min(k + 1, ff_grid_.size() - 1);
  return (1 - f) * ff_grid_[k] + f * ff_grid_[k1];
}

sim::Vec4 ReachingSubject::torque(const sim::PlantOutput& out) {
  line_.push(out.q_arm, out.dq_arm);
  sim::Vec4 qd, dqd, qd_then, dqd_then;
  intended(out.t, qd, dqd);
  intended(out.t - p_.delay, qd_then, dqd_then);
  const sim::Vec4 ff = feedforward(out.t);
  const double r = p_.reflex_fraction;
  sim::Vec4 tau0;
  for (int i = 0; i < 4; ++i) {
    tau0[i] = ff[i] +
              (1 - r) * (p_.stiffness[i] * (qd[i] - out.q_arm[i]) + p_.damping[i] * (dqd[i] - out.dq_arm[i])) +
              r * (p_.stiffness[i] * (qd_then[i] - line_.q()[i]) + p_.damping[i] * (dqd_then[i] - line_.dq()[i]));
  }
  if (p_.visual_gain > 0) {
    // tau_0 += J_w(q_d)^T K_v (w*(t - d_v) - p_w(t - d_v)), w* the path to the true target
    const size_t len = seen_.size();
    seen_[seen_head_] = out.p_wrist;
    if (seen_filled_ < len) ++seen_filled_;
    const size_t oldest = seen_filled_ < len ? 0 : (seen_head_ + 1) % len;
    seen_head_ = (seen_head_ + 1) % len;
    const double t_seen = out.t - p_.visual_delay;
    const Vec3 w_star = plan_.start + (plan_.target - plan_.start) * min_jerk((t_seen - plan_.onset) / plan_.duration);
    size_t k;
    double f;
    locate(out.t, k, f);
    tau0.noalias() += jw_grid_[k].transpose() * (p_.visual_gain * (w_star - seen_[oldest]));
  }
  if (learn_ && out.t >= next_sample_ - 1e-9) {
    sample_interaction(out);
    next_sample_ += h_;
  }
  // A patient's impairments, on the noiseless voluntary command.
  if (impairment_) tau0 = impairment_->apply(tau0, out.q_arm, out.dq_arm);
  sim::Vec4 tau;
  for (int i = 0; i < 4; ++i) tau[i] = tau0[i] + noise_.next(i, tau0[i]);
  return tau;
}

}  // namespace armrehab::human
