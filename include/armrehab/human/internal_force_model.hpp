#pragma once
// The subject's internal model of the forces the environment adds to their arm: a force field at
// the wrist over the wrist's velocity and acceleration, with a constant,
//
//   f_hat(v, a) = W phi,   phi = [v; a; 1] (7),   W (3 x 7),   tau_hat = J_w(q)^T f_hat
//
// v [m/s] and a [m/s^2] the wrist velocity and acceleration in the world frame, f_hat [N] the
// predicted force on the wrist, J_w [m/rad] (3 x 4) the wrist's translational Jacobian of the
// subject's arm, tau_hat [N m] the predicted joint torque. The weights x = vec(W) (21, column
// major: the x, y, z rows of the column of phi_0, then of phi_1, ...) are the adaptation state
// (adaptation.hpp). A linear field over velocity generalises across movement directions the way
// the velocity-tuned primitives of Thoroughman & Shadmehr 2000 (Nature 407:742) do for a curl
// field: what is learnt reaching in direction u predicts W u' in direction u'. The acceleration
// columns carry a robot's residual inertia, the constant its residual weight (docs/subjects.md).
//
// The learning signal of a trial (InteractionFit): with tau_int,k [N m] the interaction torque the
// robot's cuffs applied to the arm at sample k (sum over cuffs of J_c^T F_c + J_c,rot^T M_c) and
// M_k = phi_k^T (x) J_w,k^T (4 x 21) so that tau_hat,k = M_k x,
//   e = argmin_d  sum_k |tau_int,k - M_k x - M_k d|^2 + lambda |d|^2,
//   lambda = kRidge trace(sum_k M_k^T M_k) / 21,
// the weights of the part of the interaction the model did not predict (e = w_env - x when the
// environment is such a field). The ridge leaves the weights a trial does not excite (the
// velocity columns across a straight reach) with no error.

#include <Eigen/Core>

#include "armrehab/model/robot_model.hpp"
#include "armrehab/sim/plant.hpp"

namespace armrehab::human {

constexpr int kFieldFeatures = 7;               // phi = [v; a; 1]
constexpr int kFieldWeights = 3 * kFieldFeatures;  // x = vec(W)
using FieldWeights = Eigen::Matrix<double, kFieldWeights, 1>;
using FieldFeatures = Eigen::Matrix<double, kFieldFeatures, 1>;
using FieldRegressor = Eigen::Matrix<double, 4, kFieldWeights>;

// phi = [v; a; 1].
FieldFeatures field_features(const Vec3& v, const Vec3& a);
// M = phi^T (x) J_w^T (4 x 21): tau_hat = M x. J_w: (3 x 4) [m/rad].
FieldRegressor field_regressor(const Eigen::Matrix<double, 3, 4>& J_w, const FieldFeatures& phi);
// f_hat = W phi [N].
Vec3 field_force(const FieldWeights& x, const FieldFeatures& phi);

// Accumulates one trial's samples and solves for e. Real-time safe after construction.
class InteractionFit {
 public:
  static constexpr double kRidge = 1e-3;  // relative ridge (dimensionless)

  void reset();
  // One sample: the regressor at the actual state, the interaction torque [N m] and the current
  // weights x.
  void add(const FieldRegressor& M, const Eigen::Matrix<double, 4, 1>& tau_int, const FieldWeights& x);
  // e (21); zero when no sample was added.
  FieldWeights solve() const;
  int samples() const { return n_; }

 private:
  Eigen::Matrix<double, kFieldWeights, kFieldWeights> G_ = Eigen::Matrix<double, kFieldWeights, kFieldWeights>::Zero();
  FieldWeights b_ = FieldWeights::Zero();
  int n_ = 0;
};

// The arm's kinematics for the internal model: the wrist's Jacobian, velocity and the cuff
// sites' Jacobians, from the subject's own arm model. With the girdle (`shoulder: rhythm`) the
// GH slides follow the arm on the rhythm and every Jacobian carries their motion,
// J = J_mj,arm + J_mj,gh (d gh_offset / d q), as model::frame_jacobian's. Allocates at construction
// only.
class ArmKinematics {
 public:
  ArmKinematics() = default;
  explicit ArmKinematics(const model::RobotModel& arm);
  // Sets the posture (and velocity) and computes positions.
  void set(const sim::Vec4& q);
  // J_w (3 x 4) [m/rad] at the last posture.
  Eigen::Matrix<double, 3, 4> wrist_jacobian();
  // The joint torque of the cuff wrenches on the arm [N m]: sum_c J_c^T F_c + J_c,rot^T M_c. The
  // EMU's splint acts at the wrist, the ABLE's cuffs at the upper-arm and forearm cuff sites.
  sim::Vec4 interaction_torque(const sim::PlantOutput& out);

 private:
  Eigen::Matrix<double, 3, 4> jac(int site, bool rotational);

  const mjModel* m_ = nullptr;
  model::MjDataPtr d_;
  int wrist_ = -1, cuff_ua_ = -1, cuff_fa_ = -1;
  std::array<int, 4> dof_{{0, 1, 2, 3}};       // MuJoCo dof of each arm joint
  bool girdle_ = false;                          // the arm with the GH slides
  std::array<int, 3> girdle_dof_{{-1, -1, -1}};  // their dofs
  model::ShoulderRhythm rhythm_;                 // the rhythm they follow
  sim::Vec4 q_ = sim::Vec4::Zero();              // the posture last set
  // d gh_offset / d q at q_, computed on the first Jacobian after set() and kept for the others.
  Eigen::Matrix<double, 3, 4> jg_ = Eigen::Matrix<double, 3, 4>::Zero();
  bool jg_current_ = false;
  Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> jp_, jr_;  // MuJoCo's 3 x nv
};

}  // namespace armrehab::human
