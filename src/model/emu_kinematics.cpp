#include "armrehab/model/emu_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace armrehab::model::emu {

Vec3 forward(const Vec3& q) {
  const double f = kL2 * std::sin(q[1]) + kL3 * std::cos(q[2]) + kL0;
  return Vec3(-f * std::cos(q[0]), -f * std::sin(q[0]),
              kL2 * std::cos(q[1]) - kL3 * std::sin(q[2]));
}

Mat3 jacobian(const Vec3& q) {
  const double c0 = std::cos(q[0]), s0 = std::sin(q[0]);
  const double f = kL2 * std::sin(q[1]) + kL3 * std::cos(q[2]) + kL0;
  const double df1 = kL2 * std::cos(q[1]);   // dF/dq1
  const double df2 = -kL3 * std::sin(q[2]);  // dF/dq2
  Mat3 j;
  j << f * s0, -df1 * c0, -df2 * c0,
      -f * c0, -df1 * s0, -df2 * s0,
      0.0, -kL2 * std::sin(q[1]), -kL3 * std::cos(q[2]);
  return j;
}

bool within_limits(const Vec3& q, double tolerance) {
  return ((q - kQMin).array() >= -tolerance).all() && ((kQMax - q).array() >= -tolerance).all();
}

std::optional<Vec3> inverse(const Vec3& p) {
  if (!p.allFinite()) return std::nullopt;
  // F = +|p_xy| with the wrist in front of the q0 axis, F = -|p_xy| with it behind (q1 < 0 and
  // link 3 pointing down); q0 differs by pi between the two, so at most one is within limits.
  for (const double f_sign : {1.0, -1.0}) {
    const double f = f_sign * std::hypot(p.x(), p.y());
    const double q0 = std::atan2(-f_sign * p.y(), -f_sign * p.x());
    // Planar problem in (r, z): link 2 at angle a2 = pi/2 - q1, link 3 at a3 = -q2 from the r axis.
    const double r = f - kL0;
    const double z = p.z();
    const double d = std::hypot(r, z);
    if (d < 1e-9 || d > kL2 + kL3 || d < std::abs(kL2 - kL3)) continue;
    const double base = std::atan2(z, r);
    const double c = (d * d + kL2 * kL2 - kL3 * kL3) / (2.0 * kL2 * d);
    const double spread = std::acos(std::clamp(c, -1.0, 1.0));
    for (const double sign : {1.0, -1.0}) {
      const double a2 = base + sign * spread;
      const double a3 = std::atan2(z - kL2 * std::sin(a2), r - kL2 * std::cos(a2));
      Vec3 q(q0, kPi / 2 - a2, -a3);
      // Wrap q1 and q2 into (-pi, pi].
      for (int k = 1; k < 3; ++k) q[k] = std::remainder(q[k], 2 * kPi);
      if (within_limits(q, 1e-9)) return q;
    }
  }
  return std::nullopt;
}

}  // namespace armrehab::model::emu
