#include "armrehab/model/chain_ik.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace armrehab::model {
namespace {

Mat3 rot(const Vec3& axis, double angle) { return Eigen::AngleAxisd(angle, axis).toRotationMatrix(); }

Mat3 shoulder_rotation(const Vec4& q) {
  return rot(-Vec3::UnitX(), q[0]) * rot(-Vec3::UnitY(), q[1]) * rot(Vec3::UnitZ(), q[2]);
}

// Unit vectors spanning the plane normal to n: e1 the downward vertical made normal to n,
// e2 = e1 x n, lateral for a forward reach.
bool swivel_basis(const Vec3& n, Vec3& e1, Vec3& e2) {
  const Vec3 down(0, 0, -1);
  e1 = down - down.dot(n) * n;
  if (e1.norm() < 1e-9) return false;
  e1.normalize();
  e2 = e1.cross(n);
  return true;
}

}  // namespace

Vec3 chain_elbow(const ChainGeometry& g, const Vec4& q) {
  return shoulder_rotation(q) * Vec3(0, 0, -g.l_ua);
}

Vec3 chain_tip(const ChainGeometry& g, const Vec4& q) {
  return chain_elbow(g, q) + shoulder_rotation(q) * rot(-Vec3::UnitY(), q[3]) * g.t_f;
}

double chain_swivel(const ChainGeometry& g, const Vec4& q) {
  const Vec3 t = chain_tip(g, q);
  const Vec3 n = t.normalized();
  Vec3 e1, e2;
  if (!swivel_basis(n, e1, e2)) return 0.0;
  const Vec3 e = chain_elbow(g, q);
  const Vec3 radial = e - e.dot(n) * n;
  return std::atan2(radial.dot(e2), radial.dot(e1));
}

std::optional<Vec4> chain_ik(const ChainGeometry& g, const Vec3& p, double phi) {
  if (!p.allFinite() || !std::isfinite(phi)) return std::nullopt;
  const double d = p.norm();
  const double lt = g.t_f.norm();
  if (d < 1e-6) return std::nullopt;
  // Elbow from |ST|^2 = |t|^2 + l^2 - 2 l (a sin q4 + c cos q4), t_F = (a, b, c).
  const double a = g.t_f.x(), c = g.t_f.z();
  const double rho = std::hypot(a, c);
  const double cos_arg = (lt * lt + g.l_ua * g.l_ua - d * d) / (2.0 * g.l_ua * rho);
  if (std::abs(cos_arg) > 1.0 + 1e-12) return std::nullopt;
  const double theta0 = std::atan2(a, c);
  const double spread = std::acos(std::clamp(cos_arg, -1.0, 1.0));
  double q4 = std::remainder(theta0 - spread, 2 * kPi);
  if (q4 < -1e-12 || q4 > kPi) q4 = std::remainder(theta0 + spread, 2 * kPi);
  if (q4 < -1e-12 || q4 > kPi) return std::nullopt;
  // Elbow on the circle about S-T: angle beta at S between SE and ST.
  const Vec3 n = p / d;
  const double cos_beta = (g.l_ua * g.l_ua + d * d - lt * lt) / (2.0 * g.l_ua * d);
  const double beta = std::acos(std::clamp(cos_beta, -1.0, 1.0));
  Vec3 e1, e2;
  if (!swivel_basis(n, e1, e2)) return std::nullopt;
  const Vec3 e = g.l_ua * (std::cos(beta) * n +
                           std::sin(beta) * (std::cos(phi) * e1 + std::sin(phi) * e2));
  // Abduction and flexion from the upper-arm direction u = (sin q2, -sin q1 cos q2, -cos q1 cos q2).
  const Vec3 u = e / g.l_ua;
  const double q2 = std::asin(std::clamp(u.x(), -1.0, 1.0));
  if (std::abs(std::cos(q2)) < 1e-9) return std::nullopt;
  const double q1 = std::atan2(-u.y(), -u.z());
  // Internal rotation: R_z(q3) w = v, with v the elbow-to-tip vector in the frame before q3.
  const Mat3 r12 = rot(-Vec3::UnitX(), q1) * rot(-Vec3::UnitY(), q2);
  const Vec3 v = r12.transpose() * (p - e);
  const Vec3 w = rot(-Vec3::UnitY(), q4) * g.t_f;
  if (std::hypot(w.x(), w.y()) < 1e-9) return std::nullopt;
  const double q3 = std::remainder(std::atan2(v.y(), v.x()) - std::atan2(w.y(), w.x()), 2 * kPi);
  return Vec4(q1, q2, q3, q4);
}

}  // namespace armrehab::model
