#pragma once
// Closed-form kinematics of the 4-DOF shoulder-elbow chain shared by the human arm and the ABLE
// (three concurrent shoulder axes, then the elbow), in a frame at the shoulder centre S with
// x forward, y left, z up. With R_a(t) a rotation by t about axis a:
//   R_sh = R_{-x}(q1) R_{-y}(q2) R_{z}(q3),  E = S + R_sh (0, 0, -l_ua),
//   T = E + R_sh R_{-y}(q4) t_F,
// q1 abduction, q2 flexion, q3 internal rotation, q4 elbow flexion (docs/notation.md); t_F is the
// task point (wrist or rod tip) from the elbow in the forearm frame.
//
// The task point leaves one degree of redundancy: the swivel angle phi of the elbow about the
// axis S-T, zero with the elbow at its lowest, positive with the elbow moving laterally (to -y).

#include <optional>

#include "armrehab/model/types.hpp"

namespace armrehab::model {

using Vec4 = Eigen::Vector4d;

struct ChainGeometry {
  double l_ua = 0.3;               // shoulder centre to elbow [m]
  Vec3 t_f = Vec3(0, 0, -0.25);    // task point from the elbow, forearm frame [m]
};

// Elbow and task-point positions relative to S.
Vec3 chain_elbow(const ChainGeometry& g, const Vec4& q);
Vec3 chain_tip(const ChainGeometry& g, const Vec4& q);
// Swivel angle of configuration q [rad].
double chain_swivel(const ChainGeometry& g, const Vec4& q);
// Joint angles that put the task point at p (relative to S) with swivel angle phi, the elbow
// angle taken in [0, pi]. Empty when p is out of reach or the shoulder is singular.
std::optional<Vec4> chain_ik(const ChainGeometry& g, const Vec3& p, double phi);

}  // namespace armrehab::model
