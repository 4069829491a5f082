#pragma once
// Assist-as-needed (AAN) control (Proietti et al., seed 000): gravity compensation plus a PD
// whose gains adapt trial by trial from an error signal.
//
//   w = u + v                                       (eq. 1)
//   v = Kp e + Kd de,   e = q_r(t) - q(t)           (eq. 2)
//   Kp_i(k) = sat[Kp_min, Kp_max]( Kp_i(k-1) + min(beta_i z_i(k-1) - gamma_i, gamma_i) )   (eq. 3)
//   Kd_i = (Kd_max - Kd_min) / (Kp_max - Kp_min) (Kp_i - Kp_min) + Kd_min
//
// u [N m] the robot's gravity compensation from the controller-side model; Kp [N m/rad],
// Kd [N m s/rad] diagonal; beta_i the learning rate, gamma_i the decay, both > 0. The paper writes
// "Kd = alpha Kp" with alpha itself the linear map above; taken literally that gives Kd = 1333 at
// Kp = 200, so Kd is the linear map of Kp (6.67 at Kp = 200 with the paper's limits); docs/aan.md.
//
// z, summed over the samples of a trial at the 1 kHz outer rate (a sum, not an integral):
//   EEB  z_i = z = sum ( |e_x| + xi |de_x| )        end-effector position and velocity errors (eq. 4)
//   JBJ  z_i = sum ( |e_i| + xi |de_i| )            each joint's own errors (eq. 5)
//   SJB  z_i = z = sum ( |e_a| + xi |de_a| )        the elbow angle alpha_HF between the upper-arm
//                                                    and forearm directions (eq. 6)
// Extensions proposed in the paper's discussion (not the paper's own strategies):
//   SJB_PJ  SJB's z with per-joint beta_i and gamma_i;
//   BLEND   z_i = w_eeb z_EEB + (1 - w_eeb) z_JBJ,i.
// With xi = 0.1 s (the weight of a velocity error against a position error).

#include <array>
#include <string>

#include "armrehab/control/compensation.hpp"
#include "armrehab/control/controller.hpp"

namespace armrehab::control {

enum class AanStrategy { kEeb, kJbj, kSjb, kSjbPerJoint, kBlend };
const char* to_string(AanStrategy s);
// "EEB", "JBJ", "SJB", "SJB_PJ", "BLEND"; throws std::invalid_argument otherwise.
AanStrategy aan_strategy_from_string(const std::string& name);

struct AanParams {
  AanStrategy strategy = AanStrategy::kJbj;
  CompensationParams compensation{true, false, 0.8, 0.05};  // the paper: gravity only
  double kp_init = 200.0;        // [N m/rad]
  double kp_min = 0.0, kp_max = 300.0;   // [N m/rad]
  double kd_min = 0.0, kd_max = 10.0;    // [N m s/rad]
  VecN beta;                     // learning rate (n) [N m/rad per unit of z]
  VecN gamma;                    // decay (n) [N m/rad]
  double xi = 0.1;               // velocity weight [s]
  double blend_weight = 0.5;     // BLEND: weight of the EEB signal, in [0, 1]
};

// Throws std::invalid_argument naming the field, the value and the allowed range.
void validate(const AanParams& p, int n);

// Kd on the linear map of Kp.
double kd_of_kp(const AanParams& p, double kp);

// The error terms of one outer-tick sample, from the controller-side model.
struct AanSample {
  double ee = 0;      // |e_x| + xi |de_x| [m]
  double alpha = 0;   // |e_a| + xi |de_a| [rad]
  VecN joint;         // |e_i| + xi |de_i| [rad] (n)
};

class AanController final : public Controller {
 public:
  explicit AanController(const AanParams& params);
  const char* name() const override { return "aan"; }
  void configure(const model::RobotModel& robot) override;
  void activate(const ControlInput& in) override;
  ControlStatus update(const ControlInput& in, VecN& tau) override;
  // Accumulates z from this outer-tick sample (real-time safe).
  void outer_update(const ControlInput& in) override;
  void deactivate() override;
  void trial_begin() override { begin_trial(); }
  void trial_end() override { end_trial(); }
  const VecN& compensation() const override { return u_; }
  const VecN& kp() const override { return kp_; }
  const VecN& kd() const override { return kd_; }

  // Trial boundaries (outer tick, real-time safe): begin clears z; end applies eq. 3 to z.
  void begin_trial();
  void end_trial();
  // The protocol's reset after trial 35: Kp = Kd = 0.
  void zero_gains();
  // Resume from stored gains (Kd follows the map).
  void set_kp(const VecN& kp);
  // z of the trial so far for the strategy (n), and its parts.
  const VecN& z();
  double z_ee() const { return z_ee_; }
  double z_alpha() const { return z_alpha_; }
  const VecN& z_joint() const { return z_joint_; }
  // One sample's error terms at measured (q, dq) against reference (q_r, dq_r). The elbow
  // angle's rate is the difference with the previous sample over the 1 ms outer period.
  AanSample sample(const ControlInput& in);
  const AanParams& params() const { return params_; }

 private:
  // Elbow angle from the segment directions [rad], at the configuration `at` holds.
  double alpha_hf(model::RobotData& at) const;

  AanParams params_;
  Compensation comp_;
  model::RobotData kin_;  // kinematics for the error signals
  VecN kp_, kd_, u_, z_, z_joint_;
  double z_ee_ = 0, z_alpha_ = 0;
  double alpha_prev_ = 0, alpha_r_prev_ = 0;
  bool have_prev_ = false;
  double outer_dt_ = 1e-3;
  bool active_ = false;
};

}  // namespace armrehab::control
