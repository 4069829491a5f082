#pragma once
// Controller-side model of a robot (or of the subject's own arm, for a virtual subject's internal
// model): kinematics, Jacobians, gravity and mass matrix in actuated coordinates, computed by MuJoCo
// on a robot-only model compiled from the same MJCF as the plant.
//
// Actuated coordinates q (n) map to MuJoCo's dofs by a constant matrix: qpos = T q, dqpos = T dq.
// It is the identity for the ABLE and the arm; on the EMU, q2 is link 3's absolute angle while
// MuJoCo's emu_q2rel is relative to link 2, so emu_q2rel = q2 - q1. Hence
//   J = J_mj T,   g = T' g_mj,   M = T' M_mj T.
// Passive joints (the EMU's spherical wrist) are set from measurements and are not actuated.
// The arm with `shoulder: rhythm` has three more dofs, the GH slides, which follow the arm:
// qpos_gh = gh_offset(rhythm, q), so J = J_mj T + J_mj,gh (d gh_offset / d q). The slides are held
// by the girdle's servo (the scapular muscles), not by the arm's joints, so g and M stay T' g_mj
// and T' M_mj T: the arm's joints neither lift the girdle nor feel its (small) inertial coupling.

#include <array>
#include <string>
#include <vector>

#include "armrehab/model/mjcf.hpp"
#include "armrehab/model/scene.hpp"
#include "armrehab/model/shoulder_rhythm.hpp"
#include "armrehab/model/types.hpp"

namespace armrehab::model {

enum class ChainKind { kAble, kEmu, kArm };
const char* to_string(ChainKind kind);

// Identification errors of a controller-side model: every moving body's mass is scaled by
// mass_scale and its centre of mass moved by com_offset (in the body frame).
struct ModelErrors {
  double mass_scale = 1.0;
  Vec3 com_offset = Vec3::Zero();  // [m]
};

// Constant after build_robot_model().
struct RobotModel {
  ChainKind kind = ChainKind::kAble;
  int n = 0;                       // actuated coordinates
  int n_passive = 0;               // passive measured joints (EMU wrist: 3)
  MjModelPtr mj;                   // robot-only MuJoCo model
  Eigen::MatrixXd T;               // MuJoCo dofs from actuated rates (nv x n)
  std::vector<int> passive_dof;    // MuJoCo dof of each passive joint (n_passive)
  std::vector<std::string> joint_names;  // actuated coordinate names (n)
  VecN q_min, q_max;               // position limits [rad] (n)
  VecN tau_max;                    // actuator torque limits [N m] (n); +inf for the arm
  VecN coulomb;                    // Coulomb friction torque [N m] (n)
  VecN viscous;                    // viscous friction [N m s/rad] (n)
  VecN armature;                   // reflected rotor inertia on the diagonal [kg m^2] (n)
  int site_ee = -1;                // end-effector site: ABLE rod tip, EMU wrist centre, arm wrist
  int site_shoulder = -1;          // shoulder centre (ABLE, arm)
  int site_elbow = -1;             // elbow centre (ABLE, arm)
  int site_wrist = -1;             // wrist centre
  bool has_girdle = false;         // the arm with `shoulder: rhythm`
  std::array<int, 3> girdle_dof{{-1, -1, -1}};  // MuJoCo dof of the GH slides x, y, z
  ShoulderRhythm rhythm;           // the rhythm the slides follow (has_girdle)
  // For gravity_at(): each body's fixed rotation from its parent (row-major 3 x 3, MuJoCo's
  // body_quat as a matrix), empty when a joint is neither a hinge nor a slide.
  std::vector<double> body_rot;
  std::vector<double> body_irot;  // each body's inertial frame in its frame (body_iquat), 9 x nbody
  std::vector<double> site_rot;   // each site's frame in its body's (site_quat), 9 x nsite
  std::vector<double> geom_rot;   // each geom's frame in its body's (geom_quat), 9 x ngeom
  // The same rotations' structure, so that the kinematics skip the products by 0 and 1 (the
  // results are those of the full products; only the sign of an exact zero may differ):
  std::vector<char> body_rot_identity, body_irot_identity, site_rot_identity;  // (nbody, nbody, nsite)
  std::vector<int> jnt_axis_k;      // k when a joint's axis is +-e_k exactly, else -1 (njnt)
  std::vector<char> jnt_pos_zero;   // whether a joint's anchor is its body's origin (njnt)
};

// Per-model scratch and results; sized once by make_data(), never reallocated.
struct RobotData {
  MjDataPtr mj;
  VecN q;                  // configuration last set [rad] (n)
  VecN qp;                 // passive joint angles last set [rad] (n_passive)
  Vec3 p;                  // frame position from frame_position() [m]
  Mat3N J;                 // translational Jacobian from frame_jacobian() [m/rad] (3 x n)
  VecN g;                  // gravity torque from gravity() [N m] (n)
  MatN M;                  // joint-space inertia from mass_matrix() [kg m^2] (n x n)
  std::vector<double> jac_buf;  // 3 x nv scratch
  std::vector<double> vec_buf;  // nv scratch
  std::vector<double> mass_buf;  // nv x nv scratch
  std::vector<double> body_buf;  // 4 x nbody scratch: each subtree's mass and mass-weighted centre
  std::vector<double> fk_buf;    // gravity_at() scratch: frames, centres, anchors, axes and qpos
  // What the positions and inertias in mj were computed from, so that a caller can reuse them
  // (configured_at()) instead of computing them again at the same configuration.
  const mjModel* of = nullptr;  // the MuJoCo model of the RobotModel make_data() sized this for
  VecN qp_set;             // the passive angles the last set_configuration() applied (n_passive)
  long configurations = 0;  // set_configuration() and set_passive() calls so far
  long gravity_of = -1;     // `configurations` when gravity() last wrote g
  long jacobian_of = -1;    // `configurations` when frame_jacobian() last wrote J, and its site:
  int jacobian_site = -1;   // a second call at the same configuration returns J as it is
  bool com_current = false;  // mj's com-based quantities (cinert, cdof) are those of its positions
  bool geoms_current = false;  // mj's geom frames are those of its positions
};

// Compiles the chain from the scene's templates. The arm chain uses the scene's anthropometrics.
RobotModel build_robot_model(ChainKind kind, const SceneSpec& spec, const ModelErrors& errors = {});
RobotData make_data(const RobotModel& model);

// Sets q (and the passive angles, if the model has any) and computes the positions: the bodies'
// frames, centres and inertial frames, the joints' anchors and axes and the sites' frames in
// data.mj, as MuJoCo's mj_kinematics does to rounding (the same tree recursion, with rotation
// matrices for its quaternions; a chain with a ball or free joint runs mj_kinematics itself). The
// geoms' frames follow on first use (ensure_geoms()), the com-based inertias and dof frames
// (mj_comPos) by mass_matrix() or ensure_com(); gravity() and frame_jacobian() need neither.
void set_configuration(const RobotModel& model, RobotData& data, const VecN& q);
void set_passive(const RobotModel& model, RobotData& data, const VecN& qp);

// True when data belongs to model and its last set_configuration() (or set_passive()) was at
// exactly q and the passive angles qp, bit for bit: its positions, inertias, frames and Jacobians
// are those that setting q and qp on any data of model computes. Code that writes data.mj's
// positions itself must not rely on it. gravity_current() adds that gravity() has run since, so
// that data.g is g(q).
bool configured_at(const RobotModel& model, const RobotData& data, const VecN& q, const VecN& qp);
inline bool gravity_current(const RobotData& data) { return data.gravity_of == data.configurations; }

// Computes mj's com-based quantities (mj_comPos) for its positions unless they are current; code
// that calls MuJoCo's com-based functions (mj_comVel, mj_rne, mj_jac*) on data.mj itself calls it first.
void ensure_com(const RobotModel& model, RobotData& data);
// Computes the geoms' world frames (geom_xpos, geom_xmat) for data.mj's positions unless current.
void ensure_geoms(const RobotModel& model, RobotData& data);

// After set_configuration(): a site's world position, its Jacobian d p / d q, the torque that
// holds the chain against gravity, and the joint-space inertia. Each writes its field and returns it.
// gravity() sums each subtree's mass and centre from the kinematics: for a hinge dof with axis a
// at anchor p, g_mj = -a . ((c - m p) x g0) with m the subtree's mass and c its mass-weighted
// centre, for a slide -a . (m g0); equal to MuJoCo's RNE at rest to rounding, in a tenth of its
// work (models.md). A chain with a ball or free joint takes the RNE. frame_jacobian() asked again
// for the same site at the same configuration returns the J it wrote (same bits, no work).
const Vec3& frame_position(const RobotModel& model, RobotData& data, int site);
const Mat3N& frame_jacobian(const RobotModel& model, RobotData& data, int site);
const VecN& gravity(const RobotModel& model, RobotData& data);
// g(q) without set_configuration(): the bodies' frames by the model's own kinematics, which
// MuJoCo's mj_kinematics computes the same to rounding (quaternions there, rotation matrices
// here) but for the geoms and sites too, then the sums of gravity(). For a caller that needs only
// gravity, as a virtual subject's internal model at every plant step. data.mj and what
// configured_at() reports are untouched; gravity_current() is false after it. Never allocates.
const VecN& gravity_at(const RobotModel& model, RobotData& data, const VecN& q);
const MatN& mass_matrix(const RobotModel& model, RobotData& data);

// Site id by name; throws std::invalid_argument if the model has no such site.
int site_id(const RobotModel& model, const std::string& name);

}  // namespace armrehab::model
