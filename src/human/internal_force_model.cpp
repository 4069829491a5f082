#include "armrehab/human/internal_force_model.hpp"

#include <stdexcept>

#include <Eigen/Cholesky>
#include <mujoco/mujoco.h>

namespace armrehab::human {

FieldFeatures field_features(const Vec3& v, const Vec3& a) {
  FieldFeatures phi;
  phi << v, a, 1.0;
  return phi;
}

FieldRegressor field_regressor(const Eigen::Matrix<double, 3, 4>& J_w, const FieldFeatures& phi) {
  // Column block j of M is phi_j J_w^T, so that M x = J_w^T sum_j phi_j W_j = J_w^T W phi.
  FieldRegressor M;
  for (int j = 0; j < kFieldFeatures; ++j) M.block<4, 3>(0, 3 * j) = phi[j] * J_w.transpose();
  return M;
}

Vec3 field_force(const FieldWeights& x, const FieldFeatures& phi) {
  Vec3 f = Vec3::Zero();
  for (int j = 0; j < kFieldFeatures; ++j) f += phi[j] * x.segment<3>(3 * j);
  return f;
}

void InteractionFit::reset() {
  G_.setZero();
  b_.setZero();
  n_ = 0;
}

void InteractionFit::add(const FieldRegressor& M, const Eigen::Matrix<double, 4, 1>& tau_int,
                         const FieldWeights& x) {
  // G += M^T M, b += M^T (tau_int - M x)
  G_.noalias() += M.transpose() * M;
  b_.noalias() += M.transpose() * (tau_int - M * x);
  ++n_;
}

FieldWeights InteractionFit::solve() const {
  if (n_ == 0) return FieldWeights::Zero();
  // e = (G + lambda I)^-1 b, lambda = kRidge trace(G) / 21
  const double lambda = kRidge * G_.trace() / kFieldWeights + 1e-12;
  Eigen::Matrix<double, kFieldWeights, kFieldWeights> A = G_;
  A.diagonal().array() += lambda;
  return A.ldlt().solve(b_);
}

ArmKinematics::ArmKinematics(const model::RobotModel& arm) : m_(arm.mj.get()) {
  if (arm.kind != model::ChainKind::kArm || m_->nv != (arm.has_girdle ? 7 : 4)) {
    throw std::invalid_argument("internal model: needs the 4-hinge arm model (and the girdle's 3 slides)");
  }
  d_.reset(mj_makeData(m_));
  // The MuJoCo dof of each arm joint, and the girdle's slides.
  for (int i = 0; i < 4; ++i)
    for (int v = 0; v < m_->nv; ++v)
      if (arm.T(v, i) != 0.0) dof_[i] = v;
  girdle_ = arm.has_girdle;
  girdle_dof_ = arm.girdle_dof;
  rhythm_ = arm.rhythm;
  jp_.resize(3, m_->nv);
  jr_.resize(3, m_->nv);
  wrist_ = arm.site_wrist;
  cuff_ua_ = mj_name2id(m_, mjOBJ_SITE, "arm_cuff_ua");
  cuff_fa_ = mj_name2id(m_, mjOBJ_SITE, "arm_cuff_fa");
  if (wrist_ < 0 || cuff_ua_ < 0 || cuff_fa_ < 0) {
    throw std::invalid_argument("internal model: the arm model needs the wrist and cuff sites");
  }
}

void ArmKinematics::set(const sim::Vec4& q) {
  q_ = q;
  for (int i = 0; i < 4; ++i) d_->qpos[dof_[i]] = q[i];
  // The GH slides on the rhythm (model/robot_model.hpp).
  if (girdle_) {
    const Vec3 gh = model::gh_offset(rhythm_, Eigen::Vector4d(q));
    for (int k = 0; k < 3; ++k) d_->qpos[girdle_dof_[k]] = gh[k];
  }
  mj_kinematics(m_, d_.get());
  mj_comPos(m_, d_.get());
  jg_current_ = false;
}

Eigen::Matrix<double, 3, 4> ArmKinematics::jac(int site, bool rotational) {
  auto& jm = rotational ? jr_ : jp_;
  if (rotational) {
    mj_jacSite(m_, d_.get(), nullptr, jm.data(), site);
  } else {
    mj_jacSite(m_, d_.get(), jm.data(), nullptr, site);
  }
  // J = J_mj,arm + J_mj,gh (d gh_offset / d q): the slides move with the arm.
  Eigen::Matrix<double, 3, 4> j;
  for (int i = 0; i < 4; ++i) j.col(i) = jm.col(dof_[i]);
  if (girdle_) {
    if (!jg_current_) {
      jg_ = model::gh_offset_jacobian(rhythm_, Eigen::Vector4d(q_));
      jg_current_ = true;
    }
    for (int k = 0; k < 3; ++k) j.noalias() += jm.col(girdle_dof_[k]) * jg_.row(k);
  }
  return j;
}

Eigen::Matrix<double, 3, 4> ArmKinematics::wrist_jacobian() { return jac(wrist_, false); }

sim::Vec4 ArmKinematics::interaction_torque(const sim::PlantOutput& out) {
  sim::Vec4 tau = sim::Vec4::Zero();
  const int sites_emu[1] = {wrist_};
  const int sites_able[2] = {cuff_ua_, cuff_fa_};
  const int* sites = out.n_cuffs == 1 ? sites_emu : sites_able;
  // tau = sum_c J_c^T F_c + J_c,rot^T M_c
  for (int c = 0; c < out.n_cuffs && c < 2; ++c) {
    tau.noalias() += jac(sites[c], false).transpose() * out.cuff[c].force;
    tau.noalias() += jac(sites[c], true).transpose() * out.cuff[c].torque;
  }
  return tau;
}

}  // namespace armrehab::human
