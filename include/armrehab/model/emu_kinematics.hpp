#pragma once
// Closed-form kinematics of the EMU in its base frame (origin on the q0 axis at q1 height):
//   F = L2 sin q1 + L3 cos q2 + L0
//   x = -F cos q0,  y = -F sin q0,  z = L2 cos q1 - L3 sin q2
// q0 vertical rotation, q1 link-2 angle from vertical, q2 link-3 absolute angle from horizontal.

#include <optional>

#include "armrehab/model/types.hpp"

namespace armrehab::model::emu {

inline constexpr double kL0 = 0.056;   // q1 axis offset from the q0 axis [m]
inline constexpr double kL2 = 0.5;     // link 2 [m]
inline constexpr double kL3 = 0.475;   // link 3 [m]
inline constexpr double kReduction = 300.0 / 13.0;  // capstan ratio
inline constexpr double kPeakTorque = 48.5;         // peak joint torque [N m]
inline const Vec3 kQMin(deg2rad(-45.0), deg2rad(-15.0), deg2rad(0.0));
inline const Vec3 kQMax(deg2rad(45.0), deg2rad(70.0), deg2rad(95.0));

Vec3 forward(const Vec3& q);
// d p / d q, columns q0, q1, q2 [m/rad].
Mat3 jacobian(const Vec3& q);
// The configuration within the joint limits that reaches p, if any. Of the two branches of the
// planar two-link problem, the one inside the limits is returned (the first if both are).
std::optional<Vec3> inverse(const Vec3& p);
bool within_limits(const Vec3& q, double tolerance = 1e-12);

}  // namespace armrehab::model::emu
