#pragma once
// The shoulder girdle: clavicle and scapula angles as a linear regression on the humerus angles
// (de Groot & Brand 2001, Clin Biomech 16:735-743), and the glenohumeral (GH) centre they place.
//
// Regression (all angles in degrees, thorax-relative Euler angles of the Dutch shoulder model):
//   C_k = a_k + b_k Hy + c_k Hz + d_k C0_k     (clavicle, k = y, z)
//   S_k = a_k + b_k Hy + c_k Hz + d_k S0_k     (scapula, k = y, z, x)
// Hy the plane of elevation (0 abduction in the frontal plane, 90 forward flexion), Hz the
// thoracohumeral elevation, C0 and S0 the rest angles. The rotation of a segment in the thorax
// frame D of the Dutch shoulder model (X lateral, Y up, Z back) is R = R_Y(y) R_Z(z) R_X(x);
// x_D runs along the clavicle from the sternoclavicular (SC) to the acromioclavicular (AC) joint
// and along the scapular spine; S_z is the scapula's upward (lateral) rotation.
//
// GH centre from SC, frame D:   p_GH = R_C (L_c, 0, 0) + R_S r_S,
// with L_c the clavicle length and r_S the AC-to-GH vector in the scapula frame, fixed so that at
// rest (Hz = Hy = 0) it equals gh_from_ac. Converted to the world frame W of docs/notation.md by
// x_W = -Z_D, y_W = -X_D, z_W = Y_D. The displacement d = p_GH(Hy, Hz) - p_GH(0, 0) does not
// depend on where SC is.
//
// For an arm posture q (docs/notation.md), u = (sin q2, -sin q1 cos q2, -cos q1 cos q2) is the
// humerus direction, Hz = acos(-u_z) and Hy = atan2(u_x, -u_y). The plane is undefined with the arm
// hanging, so in gh_offset() its terms are faded in with a smoothstep over 0 <= Hz <= plane_fade
// and Hy is held in [0, 90] degrees, the planes the regression was measured in, at the nearer end
// on the circle (continuous across the arm pointing across the body; docs/models.md).
// The clavicle's axial rotation does not move AC or GH and is not solved (reported as 0).
// Sources, values and ranges: docs/models.md.

#include <array>
#include <optional>
#include <string>

#include "armrehab/model/chain_ik.hpp"
#include "armrehab/model/types.hpp"

namespace armrehab::model {

enum class ShoulderModel { kFixed, kRhythm };
const char* to_string(ShoulderModel m);
// "fixed" or "rhythm"; throws std::invalid_argument naming the field otherwise.
ShoulderModel shoulder_model_from_string(const std::string& name, const std::string& field = "shoulder");

// One row of the regression: angle = constant + plane Hy + elevation Hz + rest rest_angle [deg].
struct RhythmRow {
  double constant = 0;   // [deg]
  double plane = 0;      // per degree of Hy
  double elevation = 0;  // per degree of Hz
  double rest = 0;       // per degree of the rest angle
};

struct ShoulderRhythmParams {
  // de Groot & Brand 2001 as implemented in DAS3's estimate_shoulder_angles.m (read in code).
  RhythmRow clavicle_y{-4.983, 0.120, -0.242, 0.851};
  RhythmRow clavicle_z{3.917, -0.046, 0.123, 0.493};
  RhythmRow scapula_y{-1.203, 0.140, -0.049, 0.901};
  RhythmRow scapula_z{3.095, -0.079, 0.396, 0.414};
  RhythmRow scapula_x{0.659, -0.028, 0.184, 0.886};
  // Rest angles of the Dutch shoulder model (C0: y, z, x; S0: y, z, x) [deg] (DAS3, read in code).
  Vec3 c0_deg = Vec3(-28.573324, 11.679804, 7.482095);
  Vec3 s0_deg = Vec3(32.047376, 10.669100, -10.320259);
  // Multiplies every elevation coefficient: 1 is the regression (sensitivity: 0.84 .. 1.12).
  double elevation_scale = 1.0;
  double clavicle_length = 0.15;  // L_c, SC to AC [m], 0.13 .. 0.17
  // AC to GH at rest in the world frame [m] (MoBL-ARMS, Holzbaur et al. 2005, read in code).
  Vec3 gh_from_ac = Vec3(-0.00955, -0.009, -0.034);
  double plane_fade_deg = 30.0;    // elevation over which the plane terms fade in [deg]
  double max_elevation_deg = 150;  // the regression's range of elevation [deg]
};

// Throws std::invalid_argument naming the field, its value and the allowed range.
void validate(const ShoulderRhythmParams& p);

struct GirdleAngles {
  Vec3 clavicle_deg = Vec3::Zero();  // y (protraction-retraction), z (elevation), x (axial, 0) [deg]
  Vec3 scapula_deg = Vec3::Zero();   // y (protraction), z (upward rotation), x (tilt) [deg]
};

// The regression at elevation Hz and plane Hy [deg], without fading. Throws std::invalid_argument
// when Hz is outside [0, max_elevation_deg] or Hy outside [-90, 180].
GirdleAngles girdle_angles(const ShoulderRhythmParams& p, double elevation_deg, double plane_deg);
// GH centre from SC in the world frame W for the given girdle angles [m].
Vec3 gh_from_sc(const ShoulderRhythmParams& p, const GirdleAngles& a);
// GH displacement from rest for elevation and plane [deg], in W [m]; throws like girdle_angles().
Vec3 gh_displacement(const ShoulderRhythmParams& p, double elevation_deg, double plane_deg);

// The parameters with the constants derived from them, for the per-step functions below.
struct ShoulderRhythm {
  ShoulderRhythmParams params;
  Vec3 r_s = Vec3::Zero();      // AC to GH in the scapula frame, frame D [m]
  Vec3 gh_rest = Vec3::Zero();  // GH from SC at rest, W [m]
};
// Validates and derives; throws like validate().
ShoulderRhythm make_shoulder_rhythm(const ShoulderRhythmParams& p);

// Thoracohumeral elevation and plane of elevation of arm posture q [rad] (docs/notation.md).
struct HumerusAngles {
  double elevation = 0;  // [rad], in [0, pi]
  double plane = 0;      // [rad], in (-pi, pi]; 0 when the arm hangs
};
HumerusAngles humerus_angles(const Eigen::Vector4d& q);

// GH displacement from rest for the arm posture q [m], W: the regression with the plane faded in
// and held in [0, 90] deg, the elevation held in [0, max_elevation_deg]. Never throws, never
// allocates (it runs in the plant step).
Vec3 gh_offset(const ShoulderRhythm& r, const Eigen::Vector4d& q);
// d gh_offset / d q [m/rad] (3 x 4; columns 3 and 4 are zero). The derivatives are exact (forward-
// mode differentiation of gh_offset's arithmetic), one-sided where a clamp holds, zero where it binds.
Eigen::Matrix<double, 3, 4> gh_offset_jacobian(const ShoulderRhythm& r, const Eigen::Vector4d& q);
// Rate of the GH offset along a joint velocity dq, (d gh_offset / d q) dq [m/s].
Vec3 gh_offset_rate(const ShoulderRhythm& r, const Eigen::Vector4d& q, const Eigen::Vector4d& dq);
// gh_offset(q) and gh_offset_rate(q, dq) in one pass, the offset equal to gh_offset()'s bit for bit.
// Never throws, never allocates.
void gh_offset_and_rate(const ShoulderRhythm& r, const Eigen::Vector4d& q, const Eigen::Vector4d& dq, Vec3& offset,
                        Vec3& rate);

// chain_ik() with the GH centre on the rhythm: joint angles q with gh_offset(q) + chain_tip(q) = p
// (p from the GH centre at rest, W) and swivel phi about the moved centre. Fixed-point iteration
// S_{k+1} = gh_offset(chain_ik(p - S_k)), which contracts because the GH centre moves by a few
// centimetres per radian; empty when an iterate is out of reach or it has not converged to 1e-10 m
// in 100 iterations.
std::optional<Vec4> chain_ik(const ChainGeometry& g, const ShoulderRhythm& r, const Vec3& p, double phi);

}  // namespace armrehab::model
