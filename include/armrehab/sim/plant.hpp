#pragma once
// The simulated plant: a MuJoCo scene (robot, subject's arm, or both, coupled by compliant cuffs),
// stepped with saturated actuator torques, and read through sensor models.
//
// Each step():
//   1. positions and velocities of the current state (mj_step1);
//   2. cuff wrenches from the 6-D spring-dampers of model::CuffParams, applied to both bodies;
//      with `shoulder: rhythm`, the girdle servo on the GH slides x_gh (the scapular muscles):
//        f_gh = c_gh + K_g (d(q) - x_gh) + D_g (J_d(q) dq - dx_gh),
//      d = model::gh_offset, J_d its Jacobian, c_gh MuJoCo's bias force on the slides (gravity and
//      velocity terms), K_g, D_g = SceneSpec::girdle_stiffness, girdle_damping;
//   3. robot torques saturated to the actuator limits, arm torques as given;
//   4. acceleration and semi-implicit Euler integration (mj_step2);
//   5. sensors of the new state: encoders quantised to 10000 counts per motor turn times the
//      reduction, EMU potentiometers (noisy, coarse) on all six axes, and a velocity estimate from
//      encoder differences through a first-order low-pass filter.
// No heap allocation in step(); deterministic for a seed.

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "armrehab/model/chain_ik.hpp"
#include "armrehab/model/mjcf.hpp"
#include "armrehab/model/scene.hpp"
#include "armrehab/model/types.hpp"
#include "armrehab/sim/work_tally.hpp"

namespace armrehab::sim {

using model::Vec4;
using Vec6 = Eigen::Matrix<double, 6, 1>;

struct SensorParams {
  double encoder_counts = 10000.0;    // per motor revolution
  double able_reduction = 40.0;       // ABLE screw-cable ratio (assumed, docs/models.md)
  double pot_noise = deg2rad(0.10);   // potentiometer noise, standard deviation [rad]
  double pot_resolution = deg2rad(340.0 / 4096.0);  // 12-bit over 340 degrees [rad]
  double velocity_cutoff = 200.0;     // velocity estimate low-pass cutoff [Hz]
};

struct PlantConfig {
  model::SceneSpec scene;
  SensorParams sensors;
  std::uint64_t seed = 1;
};

// Wrench that a cuff applies to the arm, in the world frame, at the arm's cuff site.
struct CuffWrench {
  Vec3 force = Vec3::Zero();   // [N]
  Vec3 torque = Vec3::Zero();  // [N m]
};

// What the plant reports after each step. Robot fields have n entries (0 without a robot).
struct PlantOutput {
  double t = 0;                // simulated time [s]
  VecN q_enc;                  // encoder joint angles, quantised [rad]
  VecN dq;                     // velocity estimate [rad/s]
  Vec6 q_pot = Vec6::Zero();   // EMU potentiometers: q0, q1, q2, wrist 1..3 [rad]
  Vec3 q_wrist = Vec3::Zero(); // EMU passive wrist angles, true [rad]
  VecN q_true;                 // robot joint angles, true [rad]
  VecN dq_true;                // robot joint velocities, true [rad/s]
  VecN tau;                    // robot torque applied after saturation [N m]
  Vec4 q_arm = Vec4::Zero();   // arm joint angles, true [rad]
  Vec4 dq_arm = Vec4::Zero();  // arm joint velocities, true [rad/s]
  std::array<CuffWrench, 2> cuff{};  // ABLE: upper arm, forearm; EMU: splint in [0]
  int n_cuffs = 0;
  // Positions at the start of the last step (one dt before t; exact after a reset) and the cuff
  // wrenches applied during it.
  Vec3 p_ee = Vec3::Zero();    // robot end effector (ABLE rod tip, EMU wrist centre), world [m]
  Vec3 p_wrist = Vec3::Zero(); // subject's wrist centre, world [m]
  Vec3 p_elbow = Vec3::Zero(); // subject's elbow centre, world [m]
  Vec3 p_shoulder = Vec3::Zero();  // subject's GH centre, world [m]
};

enum class StepStatus { kOk, kNonFiniteInput, kSimulationWarning };

class Plant {
 public:
  explicit Plant(const PlantConfig& config);

  int n_robot() const { return n_; }
  bool has_arm() const { return has_arm_; }
  double dt() const { return model_->opt.timestep; }
  const PlantConfig& config() const { return config_; }
  const VecN& torque_limit() const { return tau_max_; }

  // Arm posture q_arm and the robot placed to match it: ABLE joints equal to the arm's, EMU by
  // inverse kinematics of the wrist and its passive wrist aligned with the forearm. Velocities
  // zero, sensors and filters reset, time zero. Throws std::invalid_argument when the robot cannot
  // take that posture.
  void reset_aligned(const Vec4& q_arm);
  // Explicit state: robot joints (n), EMU passive wrist, arm.
  void reset(const VecN& q_robot, const Vec3& q_wrist, const Vec4& q_arm);

  // A torque on the robot's actuated coordinates from outside (a collision, an injected fault),
  // applied through the actuators' transmissions at every step until changed; not part of the
  // measured torque. Zero after construction. tau_ext has n_robot() entries [N m].
  void set_external_torque(const VecN& tau_ext);
  const VecN& external_torque() const { return tau_ext_; }

  // Advances one time step. Non-finite torques are replaced by zero and reported.
  StepStatus step(const VecN& tau_robot, const Vec4& tau_arm);
  const PlantOutput& output() const { return out_; }

  // Counts since reset.
  long non_finite_inputs() const { return non_finite_inputs_; }
  long saturated_steps() const { return saturated_steps_; }

  const mjModel* model() const { return model_.get(); }
  mjData* data() { return data_.get(); }

 private:
  struct Cuff {
    int robot_site = -1, arm_site = -1, robot_body = -1, arm_body = -1;
    model::CuffParams params;
    Vec3 offset = Vec3::Zero();      // rest position of the arm site, robot site frame [m]
    Mat3 r_offset = Mat3::Identity();  // rest orientation of the arm site, robot site frame
    // The dofs either site's Jacobian can be non-zero on (the ancestors of its body), ascending,
    // and the two Jacobians' columns on them: 6 x dofs.size() each, [translation; rotation].
    std::vector<int> dofs;
    std::vector<char> on_r, on_a;  // whether each of dofs is on the robot site's, the arm site's chain
    std::vector<double> jr, ja;
  };
  // The dofs mj_jac writes for a point on body b: the ancestors of its first moving body.
  static std::vector<int> chain_dofs(const mjModel* m, int body);
  // Columns dofs of the site's Jacobian (6 x dofs.size()), as mj_jac computes them from cdof and
  // the subtree centre: J_p = c_lin + c_ang x (p - com_root). Only the columns on the site's chain
  // (on) are written; the others are zero from construction and stay so.
  void site_jacobian_columns(int site, const std::vector<int>& dofs, const std::vector<char>& on,
                             double* jac) const;
  void strap_cuffs();
  void read_robot_state(VecN& q, VecN& dq) const;
  void write_robot_state(const VecN& q);
  void apply_cuffs();
  void sense(bool reset_filters);
  VecN tau_ext_;  // external torque on the robot coordinates [N m] (n)
  double gaussian();

  PlantConfig config_;
  model::MjModelPtr model_;
  model::MjDataPtr data_;
  int n_ = 0;
  bool has_arm_ = false;
  bool is_emu_ = false;
  std::array<int, kMaxDof> robot_qadr_{};   // qpos address of each robot coordinate's joint
  int emu_q2rel_adr_ = -1;                  // EMU: relative joint of link 3
  std::array<int, 3> wrist_qadr_{};         // EMU passive wrist
  std::array<int, 4> arm_qadr_{};
  std::array<int, kMaxDof> robot_act_{};
  std::array<int, 4> arm_act_{};
  int site_ee_ = -1, site_wrist_ = -1, site_elbow_ = -1, site_shoulder_ = -1, body_emu_mount_ = -1;
  bool has_girdle_ = false;
  std::array<int, 3> girdle_adr_{};         // qpos (= dof) address of the GH slides
  // The girdle's target and rate at the state sense() last read (arm q, dq), for apply_girdle():
  // computed once as the state is sensed, so that a subject's internal model evaluating the
  // offset at the sensed posture finds it kept (model::gh_offset()).
  Vec4 girdle_q_ = Vec4::Zero(), girdle_dq_ = Vec4::Zero();
  Vec3 girdle_target_ = Vec3::Zero(), girdle_rate_ = Vec3::Zero();
  model::ShoulderRhythm rhythm_;
  void apply_girdle();
  void sense_girdle();
  std::vector<Cuff> cuffs_;
  using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  VecN tau_max_;
  VecN enc_resolution_;
  VecN q_enc_prev_;
  double velocity_alpha_ = 1.0;
  std::mt19937_64 rng_;
  long non_finite_inputs_ = 0;
  long saturated_steps_ = 0;
  PlantOutput out_;
  WorkTally tally_;  // steps over the plant's life, added to work_totals() when it is destroyed
};

// Rotation matrix R = Rz(a) Ry(b) Rx(c) decomposed into (a, b, c), b in [-pi/2, pi/2].
Vec3 euler_zyx(const Mat3& r);

}  // namespace armrehab::sim
