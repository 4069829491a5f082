#include "armrehab/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

#include "armrehab/model/emu_kinematics.hpp"

namespace armrehab::sim {
namespace {

int id_of(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("scene has no " + name);
  return id;
}

Mat3 site_rotation(const mjData* d, int site) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = d->site_xmat[9 * site + 3 * i + j];
  return r;
}

}  // namespace

Vec3 euler_zyx(const Mat3& r) {
  const double b = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  return Vec3(std::atan2(r(1, 0), r(0, 0)), b, std::atan2(r(2, 1), r(2, 2)));
}

Plant::Plant(const PlantConfig& config) : config_(config), rng_(config.seed) {
  model_ = model::compile_scene(config.scene);
  tally_.set_scene_slot(scene_slot(model::scene_file(config.scene)));
  data_ = model::MjDataPtr(mj_makeData(model_.get()));
  const mjModel* m = model_.get();
  has_arm_ = config.scene.with_arm;
  is_emu_ = config.scene.robot == model::RobotKind::kEmu;
  const SensorParams& s = config.sensors;
  if (!(s.encoder_counts > 0 && s.able_reduction > 0 && s.pot_noise >= 0 && s.pot_resolution > 0 &&
        s.velocity_cutoff > 0)) {
    throw std::invalid_argument("plant: sensor parameters must be positive");
  }

  if (config.scene.robot == model::RobotKind::kAble) {
    n_ = 4;
    for (int i = 0; i < 4; ++i) {
      const std::string name = "able_j" + std::to_string(i + 1);
      robot_qadr_[i] = m->jnt_qposadr[id_of(m, mjOBJ_JOINT, name)];
      robot_act_[i] = id_of(m, mjOBJ_ACTUATOR, name);
    }
    site_ee_ = id_of(m, mjOBJ_SITE, "able_ee");
  } else if (is_emu_) {
    n_ = 3;
    for (int i = 0; i < 2; ++i) {
      robot_qadr_[i] = m->jnt_qposadr[id_of(m, mjOBJ_JOINT, "emu_q" + std::to_string(i))];
    }
    robot_qadr_[2] = robot_qadr_[1];
    emu_q2rel_adr_ = m->jnt_qposadr[id_of(m, mjOBJ_JOINT, "emu_q2rel")];
    for (int i = 0; i < 3; ++i) {
      robot_act_[i] = id_of(m, mjOBJ_ACTUATOR, "emu_q" + std::to_string(i));
      wrist_qadr_[i] = m->jnt_qposadr[id_of(m, mjOBJ_JOINT, "emu_w" + std::to_string(i + 1))];
    }
    site_ee_ = id_of(m, mjOBJ_SITE, "emu_ee");
    body_emu_mount_ = id_of(m, mjOBJ_BODY, "emu_wrist");
  }
  if (has_arm_) {
    const char* names[4] = {"arm_sh_abd", "arm_sh_flex", "arm_sh_rot", "arm_elbow"};
    for (int i = 0; i < 4; ++i) {
      arm_qadr_[i] = m->jnt_qposadr[id_of(m, mjOBJ_JOINT, names[i])];
      arm_act_[i] = id_of(m, mjOBJ_ACTUATOR, names[i]);
    }
    site_wrist_ = id_of(m, mjOBJ_SITE, "arm_wrist");
    site_elbow_ = id_of(m, mjOBJ_SITE, "arm_elbow");
    site_shoulder_ = id_of(m, mjOBJ_SITE, "arm_shoulder");
    if (config.scene.shoulder == model::ShoulderModel::kRhythm) {
      has_girdle_ = true;
      const char* gh[3] = {"arm_gh_x", "arm_gh_y", "arm_gh_z"};
      for (int k = 0; k < 3; ++k) girdle_adr_[k] = m->jnt_qposadr[id_of(m, mjOBJ_JOINT, gh[k])];
      rhythm_ = model::make_shoulder_rhythm(config.scene.rhythm);
    }
  }

  // Cuffs couple robot and arm sites.
  auto add_cuff = [&](const char* robot_site, const char* arm_site, const model::CuffParams& p) {
    Cuff c;
    c.robot_site = id_of(m, mjOBJ_SITE, robot_site);
    c.arm_site = id_of(m, mjOBJ_SITE, arm_site);
    c.robot_body = m->site_bodyid[c.robot_site];
    c.arm_body = m->site_bodyid[c.arm_site];
    c.params = p;
    const std::vector<int> a = chain_dofs(m, c.robot_body), b = chain_dofs(m, c.arm_body);
    std::set_union(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(c.dofs));
    for (const int v : c.dofs) {
      c.on_r.push_back(std::binary_search(a.begin(), a.end(), v) ? 1 : 0);
      c.on_a.push_back(std::binary_search(b.begin(), b.end(), v) ? 1 : 0);
    }
    c.jr.assign(6 * c.dofs.size(), 0.0);
    c.ja.assign(6 * c.dofs.size(), 0.0);
    cuffs_.push_back(std::move(c));
  };
  if (has_arm_ && config.scene.robot == model::RobotKind::kAble) {
    add_cuff("able_cuff_ua", "arm_cuff_ua", config.scene.cuff_ua);
    add_cuff("able_cuff_fa", "arm_cuff_fa", config.scene.cuff_fa);
  } else if (has_arm_ && is_emu_) {
    add_cuff("emu_splint", "arm_wrist", config.scene.splint);
  }

  tau_max_ = VecN::Zero(n_);
  enc_resolution_ = VecN::Zero(n_);
  const double reduction = is_emu_ ? model::emu::kReduction : s.able_reduction;
  for (int i = 0; i < n_; ++i) {
    tau_max_[i] = m->actuator_ctrlrange[2 * robot_act_[i] + 1];
    enc_resolution_[i] = 2.0 * kPi / (s.encoder_counts * reduction);
  }
  const double tc = 1.0 / (2.0 * kPi * s.velocity_cutoff);
  velocity_alpha_ = dt() / (dt() + tc);

  out_.q_enc = out_.dq = out_.q_true = out_.dq_true = out_.tau = VecN::Zero(n_);
  tau_ext_ = VecN::Zero(n_);
  q_enc_prev_ = VecN::Zero(n_);
  out_.n_cuffs = static_cast<int>(cuffs_.size());
  reset(VecN::Zero(n_), Vec3::Zero(), Vec4::Zero());
}

void Plant::write_robot_state(const VecN& q) {
  mjData* d = data_.get();
  for (int i = 0; i < n_; ++i) {
    if (!is_emu_ || i < 2) d->qpos[robot_qadr_[i]] = q[i];
  }
  if (is_emu_) d->qpos[emu_q2rel_adr_] = q[2] - q[1];
}

void Plant::read_robot_state(VecN& q, VecN& dq) const {
  const mjData* d = data_.get();
  for (int i = 0; i < n_; ++i) {
    q[i] = d->qpos[robot_qadr_[i]];
    dq[i] = d->qvel[robot_qadr_[i]];
  }
  if (is_emu_) {
    q[2] += d->qpos[emu_q2rel_adr_];
    dq[2] += d->qvel[emu_q2rel_adr_];
  }
}

void Plant::reset(const VecN& q_robot, const Vec3& q_wrist, const Vec4& q_arm) {
  if (q_robot.size() != n_ || !q_robot.allFinite() || !q_wrist.allFinite() || !q_arm.allFinite()) {
    throw std::invalid_argument("plant reset: non-finite or wrongly sized state");
  }
  mjData* d = data_.get();
  mj_resetData(model_.get(), d);
  write_robot_state(q_robot);
  if (is_emu_) {
    for (int k = 0; k < 3; ++k) d->qpos[wrist_qadr_[k]] = q_wrist[k];
  }
  if (has_arm_) {
    for (int k = 0; k < 4; ++k) d->qpos[arm_qadr_[k]] = q_arm[k];
  }
  if (has_girdle_) {
    const Vec3 gh = model::gh_offset(rhythm_, q_arm);
    for (int k = 0; k < 3; ++k) d->qpos[girdle_adr_[k]] = gh[k];
  }
  mj_forward(model_.get(), d);
  rng_.seed(config_.seed);
  non_finite_inputs_ = 0;
  saturated_steps_ = 0;
  out_.tau.setZero();
  for (auto& c : out_.cuff) c = CuffWrench{};
  strap_cuffs();
  sense(true);
}

void Plant::strap_cuffs() {
  const mjData* d = data_.get();
  for (Cuff& c : cuffs_) {
    c.offset.setZero();
    c.r_offset.setIdentity();
    if (!config_.scene.strap_at_reset) continue;
    const Eigen::Map<const Vec3> p_r(d->site_xpos + 3 * c.robot_site);
    const Eigen::Map<const Vec3> p_a(d->site_xpos + 3 * c.arm_site);
    const Eigen::Map<const RowMat3> r_r(d->site_xmat + 9 * c.robot_site);
    const Eigen::Map<const RowMat3> r_a(d->site_xmat + 9 * c.arm_site);
    c.offset = r_r.transpose() * (p_a - p_r);
    c.r_offset = r_r.transpose() * r_a;
  }
}

void Plant::reset_aligned(const Vec4& q_arm) {
  if (!has_arm_) throw std::invalid_argument("plant: reset_aligned needs the arm in the scene");
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  VecN q_robot = VecN::Zero(n_);
  Vec3 q_wrist = Vec3::Zero();
  if (config_.scene.robot == model::RobotKind::kAble) {
    q_robot = q_arm;
    for (int i = 0; i < 4; ++i) {
      const int j = m->actuator_trnid[2 * robot_act_[i]];
      if (q_arm[i] < m->jnt_range[2 * j] || q_arm[i] > m->jnt_range[2 * j + 1]) {
        throw std::invalid_argument("plant: arm joint " + std::to_string(i + 1) +
                                    " is outside the ABLE's range");
      }
    }
  } else if (is_emu_) {
    // Wrist position from the arm; the EMU reaches it by inverse kinematics in its base frame.
    reset(VecN::Zero(n_), Vec3::Zero(), q_arm);
    const Vec3 p_w(d->site_xpos[3 * site_wrist_], d->site_xpos[3 * site_wrist_ + 1],
                   d->site_xpos[3 * site_wrist_ + 2]);
    const auto q = model::emu::inverse(p_w - config_.scene.emu_base);
    if (!q) throw std::invalid_argument("plant: the EMU cannot reach this wrist position");
    q_robot = *q;
    reset(q_robot, Vec3::Zero(), q_arm);
    // Passive wrist: the splint frame equals the forearm frame, R_mount Rz Ry Rx = R_forearm.
    Mat3 r_mount;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r_mount(i, j) = d->xmat[9 * body_emu_mount_ + 3 * i + j];
    q_wrist = euler_zyx(r_mount.transpose() * site_rotation(d, site_wrist_));
  }
  reset(q_robot, q_wrist, q_arm);
}

std::vector<int> Plant::chain_dofs(const mjModel* m, int body) {
  std::vector<int> dofs;
  while (body > 0 && m->body_dofnum[body] == 0) body = m->body_parentid[body];
  if (body <= 0) return dofs;
  for (int v = m->body_dofadr[body] + m->body_dofnum[body] - 1; v >= 0; v = m->dof_parentid[v]) dofs.push_back(v);
  std::sort(dofs.begin(), dofs.end());
  return dofs;
}

void Plant::site_jacobian_columns(int site, const std::vector<int>& dofs, const std::vector<char>& on,
                                  double* jac) const {
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
  const double* p = d->site_xpos + 3 * site;
  const double* com = d->subtree_com + 3 * m->body_rootid[m->site_bodyid[site]];
  const double r[3] = {p[0] - com[0], p[1] - com[1], p[2] - com[2]};
  const size_t n = dofs.size();
  for (size_t k = 0; k < n; ++k) {
    const int v = dofs[k];
    const double* c = d->cdof + 6 * v;  // [rotation; translation]
    if (!on[k]) continue;  // a column off the site's chain stays as construction zeroed it
    jac[0 * n + k] = c[3] + (c[1] * r[2] - c[2] * r[1]);
    jac[1 * n + k] = c[4] + (c[2] * r[0] - c[0] * r[2]);
    jac[2 * n + k] = c[5] + (c[0] * r[1] - c[1] * r[0]);
    jac[3 * n + k] = c[0];
    jac[4 * n + k] = c[1];
    jac[5 * n + k] = c[2];
  }
}

void Plant::apply_cuffs() {
  const mjData* d = data_.get();
  const double* qvel = d->qvel;
  double* qfrc = data_->qfrc_applied;
  for (size_t k = 0; k < cuffs_.size(); ++k) {
    Cuff& c = cuffs_[k];
    // Site Jacobians give both the site velocities and the map of the wrench to joint forces. They
    // are zero off the dofs of the two sites' chains, so only those columns are formed and summed
    // (in ascending dof order, as the dense sums did).
    site_jacobian_columns(c.robot_site, c.dofs, c.on_r, c.jr.data());
    site_jacobian_columns(c.arm_site, c.dofs, c.on_a, c.ja.data());
    const size_t n = c.dofs.size();
    const Eigen::Map<const Vec3> p_r(d->site_xpos + 3 * c.robot_site);
    const Eigen::Map<const Vec3> p_a(d->site_xpos + 3 * c.arm_site);
    const Eigen::Map<const RowMat3> r_r(d->site_xmat + 9 * c.robot_site);
    const Eigen::Map<const RowMat3> r_a(d->site_xmat + 9 * c.arm_site);
    // Rotation error of the arm frame against its rest frame R_R R_off, world coordinates:
    // r = vee(skew(R_R R_off R_A')), equal to sin(angle) axis.
    const Mat3 e = r_r * c.r_offset * r_a.transpose();
    const Vec3 rot = 0.5 * Vec3(e(2, 1) - e(1, 2), e(0, 2) - e(2, 0), e(1, 0) - e(0, 1));
    // F_A = k (p_R - p_A) + d (v_R - v_A); tau_A = k_r rot + d_r (w_R - w_A).
    // Each row's sum runs over the dofs in ascending order; the six rows advance together.
    double dv_sum[6] = {0, 0, 0, 0, 0, 0};  // [linear; angular]
    for (size_t j = 0; j < n; ++j) {
      const double dq = qvel[c.dofs[j]];
      for (int r = 0; r < 6; ++r) dv_sum[r] += (c.jr[r * n + j] - c.ja[r * n + j]) * dq;
    }
    const Eigen::Map<const Vec6> dv(dv_sum);
    CuffWrench& w = out_.cuff[k];
    w.force = c.params.k_lin * (p_r + r_r * c.offset - p_a) + c.params.d_lin * dv.head<3>();
    w.torque = c.params.k_rot * rot + c.params.d_rot * dv.tail<3>();
    Vec6 wrench;
    wrench << w.force, w.torque;
    // Equal and opposite on the two bodies; the couple of the offset p_R - p_A is neglected.
    for (size_t j = 0; j < n; ++j) {
      double f = qfrc[c.dofs[j]];
      for (int r = 0; r < 6; ++r) f += (c.ja[r * n + j] - c.jr[r * n + j]) * wrench[r];
      qfrc[c.dofs[j]] = f;
    }
  }
}

void Plant::apply_girdle() {
  mjData* d = data_.get();
  // f_gh = c_gh + K_g (d(q) - x_gh) + D_g (J_d dq - dx_gh), d and J_d dq as sensed when the state
  // is the one sense() read (it is, unless a caller wrote the state since).
  bool same = true;
  for (int k = 0; k < 4; ++k) {
    same = same && std::memcmp(&d->qpos[arm_qadr_[k]], &girdle_q_[k], sizeof(double)) == 0 &&
           std::memcmp(&d->qvel[arm_qadr_[k]], &girdle_dq_[k], sizeof(double)) == 0;
  }
  if (!same) sense_girdle();
  const Vec3& target = girdle_target_;
  const Vec3& rate = girdle_rate_;
  const double kg = config_.scene.girdle_stiffness, dg = config_.scene.girdle_damping;
  for (int k = 0; k < 3; ++k) {
    const int a = girdle_adr_[k];
    d->qfrc_applied[a] += d->qfrc_bias[a] + kg * (target[k] - d->qpos[a]) + dg * (rate[k] - d->qvel[a]);
  }
}

void Plant::sense_girdle() {
  const mjData* d = data_.get();
  for (int k = 0; k < 4; ++k) {
    girdle_q_[k] = d->qpos[arm_qadr_[k]];
    girdle_dq_[k] = d->qvel[arm_qadr_[k]];
  }
  model::gh_offset_and_rate(rhythm_, girdle_q_, girdle_dq_, girdle_target_, girdle_rate_);
}

void Plant::set_external_torque(const VecN& tau_ext) {
  if (tau_ext.size() != n_ || !tau_ext.allFinite()) {
    throw std::invalid_argument("plant: external torque needs " + std::to_string(n_) + " finite entries");
  }
  tau_ext_ = tau_ext;
}

StepStatus Plant::step(const VecN& tau_robot, const Vec4& tau_arm) {
  const mjModel* m = model_.get();
  mjData* d = data_.get();
  StepStatus status = StepStatus::kOk;
  // One step in WorkTally::kSampleEvery is timed: t0..t1 and t2..t3 MuJoCo, the rest the plant's own.
  const bool timed = tally_.count_step();
  const std::int64_t t0 = timed ? WorkTally::now_ns() : 0;
  mj_step1(m, d);
  const std::int64_t t1 = timed ? WorkTally::now_ns() : 0;
  mju_zero(d->qfrc_applied, m->nv);
  apply_cuffs();
  if (has_girdle_) apply_girdle();
  // External torque through each robot actuator's moment arm (the EMU's q2 is a tendon).
  for (int i = 0; i < n_; ++i) {
    if (tau_ext_[i] == 0.0) continue;
    for (int v = 0; v < m->nv; ++v) d->qfrc_applied[v] += d->actuator_moment[robot_act_[i] * m->nv + v] * tau_ext_[i];
  }
  // Robot torques, saturated; a non-finite command is no command.
  bool saturated = false;
  for (int i = 0; i < n_; ++i) {
    double u = i < tau_robot.size() ? tau_robot[i] : 0.0;
    if (!std::isfinite(u)) {
      u = 0.0;
      status = StepStatus::kNonFiniteInput;
    }
    if (u > tau_max_[i] || u < -tau_max_[i]) saturated = true;
    u = std::clamp(u, -tau_max_[i], tau_max_[i]);
    out_.tau[i] = u;
    d->ctrl[robot_act_[i]] = u;
  }
  if (has_arm_) {
    for (int k = 0; k < 4; ++k) {
      double u = tau_arm[k];
      if (!std::isfinite(u)) {
        u = 0.0;
        status = StepStatus::kNonFiniteInput;
      }
      d->ctrl[arm_act_[k]] = u;
    }
  }
  if (status == StepStatus::kNonFiniteInput) ++non_finite_inputs_;
  if (saturated) ++saturated_steps_;
  // Positions at the start of the step, for the end effector and wrist outputs.
  if (site_ee_ >= 0) out_.p_ee = Eigen::Map<const Vec3>(d->site_xpos + 3 * site_ee_);
  if (site_wrist_ >= 0) out_.p_wrist = Eigen::Map<const Vec3>(d->site_xpos + 3 * site_wrist_);
  if (site_elbow_ >= 0) out_.p_elbow = Eigen::Map<const Vec3>(d->site_xpos + 3 * site_elbow_);
  if (site_shoulder_ >= 0) out_.p_shoulder = Eigen::Map<const Vec3>(d->site_xpos + 3 * site_shoulder_);
  const std::int64_t t2 = timed ? WorkTally::now_ns() : 0;
  mj_step2(m, d);
  const std::int64_t t3 = timed ? WorkTally::now_ns() : 0;
  if (d->warning[mjWARN_BADQACC].number > 0 || d->warning[mjWARN_BADQPOS].number > 0 ||
      d->warning[mjWARN_BADQVEL].number > 0) {
    status = StepStatus::kSimulationWarning;
  }
  sense(false);
  if (timed) tally_.add_step_sample((t1 - t0) + (t3 - t2), (t2 - t1) + (WorkTally::now_ns() - t3));
  return status;
}

double Plant::gaussian() {
  // Box-Muller on the 64-bit engine, so that the noise is the same with every standard library.
  constexpr double kScale = 1.0 / 18446744073709551616.0;  // 2^-64
  const double u1 = (static_cast<double>(rng_()) + 0.5) * kScale;
  const double u2 = (static_cast<double>(rng_()) + 0.5) * kScale;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

void Plant::sense(bool reset_filters) {
  const mjData* d = data_.get();
  out_.t = d->time;
  read_robot_state(out_.q_true, out_.dq_true);
  for (int i = 0; i < n_; ++i) {
    out_.q_enc[i] = std::round(out_.q_true[i] / enc_resolution_[i]) * enc_resolution_[i];
  }
  // dq = low-pass of the encoder difference quotient.
  if (reset_filters) {
    out_.dq.setZero();
  } else {
    for (int i = 0; i < n_; ++i) {
      const double raw = (out_.q_enc[i] - q_enc_prev_[i]) / dt();
      out_.dq[i] += velocity_alpha_ * (raw - out_.dq[i]);
    }
  }
  q_enc_prev_ = out_.q_enc;
  if (is_emu_) {
    for (int k = 0; k < 3; ++k) out_.q_wrist[k] = d->qpos[wrist_qadr_[k]];
    const double res = config_.sensors.pot_resolution;
    for (int k = 0; k < 6; ++k) {
      const double truth = k < 3 ? out_.q_true[k] : out_.q_wrist[k - 3];
      out_.q_pot[k] = std::round((truth + config_.sensors.pot_noise * gaussian()) / res) * res;
    }
  }
  if (has_arm_) {
    for (int k = 0; k < 4; ++k) {
      out_.q_arm[k] = d->qpos[arm_qadr_[k]];
      out_.dq_arm[k] = d->qvel[arm_qadr_[k]];
    }
  }
  if (has_girdle_) sense_girdle();
  if (reset_filters) {
    if (site_ee_ >= 0) out_.p_ee = Eigen::Map<const Vec3>(d->site_xpos + 3 * site_ee_);
    if (site_wrist_ >= 0) out_.p_wrist = Eigen::Map<const Vec3>(d->site_xpos + 3 * site_wrist_);
    if (site_elbow_ >= 0) out_.p_elbow = Eigen::Map<const Vec3>(d->site_xpos + 3 * site_elbow_);
    if (site_shoulder_ >= 0) out_.p_shoulder = Eigen::Map<const Vec3>(d->site_xpos + 3 * site_shoulder_);
  }
}

}  // namespace armrehab::sim
