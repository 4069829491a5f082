#include "armrehab/model/shoulder_rhythm.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <Eigen/Geometry>

namespace armrehab::model {
namespace {

// Rotations about the axes, entry for entry as Eigen::AngleAxisd(a, axis).toRotationMatrix()
// computes them (its diagonal term on the axis, (1 - c) + c, is not always exactly 1, and its
// zeros are +0), so that the shoulder's results do not depend on which one is called; without
// the general axis's arithmetic, and without trigonometry for a zero angle (sin(+-0) = +-0,
// cos(+-0) = 1 exactly).
void sin_cos(double a, double& s, double& c) {
  if (a == 0.0) {
    s = a;
    c = 1.0;
  } else {
    s = std::sin(a);
    c = std::cos(a);
  }
}

Mat3 rot_x(double a) {
  double s, c;
  sin_cos(a, s, c);
  Mat3 r;
  r << (1.0 - c) + c, 0.0, 0.0, 0.0, c, 0.0 - s, 0.0, 0.0 + s, c;
  return r;
}

Mat3 rot_y(double a) {
  double s, c;
  sin_cos(a, s, c);
  Mat3 r;
  r << c, 0.0, 0.0 + s, 0.0, (1.0 - c) + c, 0.0, 0.0 - s, 0.0, c;
  return r;
}

Mat3 rot_z(double a) {
  double s, c;
  sin_cos(a, s, c);
  Mat3 r;
  r << c, 0.0 - s, 0.0, 0.0 + s, c, 0.0, 0.0, 0.0, (1.0 - c) + c;
  return r;
}

// R = R_Y(y) R_Z(z) R_X(x), angles in degrees, frame D.
Mat3 yzx(const Vec3& deg) {
  return rot_y(deg2rad(deg[0])) * rot_z(deg2rad(deg[1])) * rot_x(deg2rad(deg[2]));
}

// World from the Dutch shoulder model's thorax frame: x_W = -Z_D, y_W = -X_D, z_W = Y_D.
Mat3 world_from_d() {
  Mat3 m;
  m << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  return m;
}

double row(const RhythmRow& r, double scale, double hy, double hz, double rest) {
  return r.constant + r.plane * hy + scale * r.elevation * hz + r.rest * rest;
}

// The regression without range checks.
GirdleAngles angles_unchecked(const ShoulderRhythmParams& p, double hz, double hy) {
  GirdleAngles a;
  const double s = p.elevation_scale;
  a.clavicle_deg = Vec3(row(p.clavicle_y, s, hy, hz, p.c0_deg[0]), row(p.clavicle_z, s, hy, hz, p.c0_deg[1]), 0.0);
  a.scapula_deg = Vec3(row(p.scapula_y, s, hy, hz, p.s0_deg[0]), row(p.scapula_z, s, hy, hz, p.s0_deg[1]),
                       row(p.scapula_x, s, hy, hz, p.s0_deg[2]));
  return a;
}

void require(bool ok, const std::string& field, double value, const std::string& range) {
  if (!ok) {
    std::ostringstream s;
    s << field << " = " << value << " is outside " << range;
    throw std::invalid_argument(s.str());
  }
}

}  // namespace

const char* to_string(ShoulderModel m) { return m == ShoulderModel::kRhythm ? "rhythm" : "fixed"; }

ShoulderModel shoulder_model_from_string(const std::string& name, const std::string& field) {
  if (name == "fixed") return ShoulderModel::kFixed;
  if (name == "rhythm") return ShoulderModel::kRhythm;
  throw std::invalid_argument(field + ": unknown shoulder model '" + name + "' (expected fixed or rhythm)");
}

void validate(const ShoulderRhythmParams& p) {
  require(std::isfinite(p.elevation_scale) && p.elevation_scale >= 0.5 && p.elevation_scale <= 1.5,
          "shoulder rhythm elevation_scale", p.elevation_scale, "[0.5, 1.5]");
  require(std::isfinite(p.clavicle_length) && p.clavicle_length >= 0.10 && p.clavicle_length <= 0.20,
          "shoulder rhythm clavicle_length", p.clavicle_length, "[0.10, 0.20] m");
  require(p.gh_from_ac.allFinite() && p.gh_from_ac.norm() <= 0.08, "shoulder rhythm |gh_from_ac|",
          p.gh_from_ac.norm(), "[0, 0.08] m");
  require(std::isfinite(p.plane_fade_deg) && p.plane_fade_deg > 0 && p.plane_fade_deg <= 90,
          "shoulder rhythm plane_fade_deg", p.plane_fade_deg, "(0, 90] deg");
  require(std::isfinite(p.max_elevation_deg) && p.max_elevation_deg > 0 && p.max_elevation_deg <= 180,
          "shoulder rhythm max_elevation_deg", p.max_elevation_deg, "(0, 180] deg");
}

GirdleAngles girdle_angles(const ShoulderRhythmParams& p, double elevation_deg, double plane_deg) {
  require(std::isfinite(elevation_deg) && elevation_deg >= 0 && elevation_deg <= p.max_elevation_deg,
          "elevation", elevation_deg, "[0, " + std::to_string(static_cast<int>(p.max_elevation_deg)) + "] deg");
  require(std::isfinite(plane_deg) && plane_deg >= -90 && plane_deg <= 180, "plane", plane_deg,
          "[-90, 180] deg");
  return angles_unchecked(p, elevation_deg, plane_deg);
}

namespace {

// p_GH = R_C (L_c, 0, 0) + R_S r_S in D, returned in W.
Vec3 gh_in_w(const ShoulderRhythmParams& p, const Vec3& r_s, const GirdleAngles& a) {
  const Vec3 p_d = yzx(a.clavicle_deg) * Vec3(p.clavicle_length, 0, 0) + yzx(a.scapula_deg) * r_s;
  return world_from_d() * p_d;
}

}  // namespace

ShoulderRhythm make_shoulder_rhythm(const ShoulderRhythmParams& p) {
  validate(p);
  ShoulderRhythm r;
  r.params = p;
  // r_S in the scapula frame from its value at rest in W.
  const GirdleAngles rest = angles_unchecked(p, 0.0, 0.0);
  r.r_s = yzx(rest.scapula_deg).transpose() * (world_from_d().transpose() * p.gh_from_ac);
  r.gh_rest = gh_in_w(p, r.r_s, rest);
  return r;
}

Vec3 gh_from_sc(const ShoulderRhythmParams& p, const GirdleAngles& a) {
  const ShoulderRhythm r = make_shoulder_rhythm(p);
  return gh_in_w(p, r.r_s, a);
}

Vec3 gh_displacement(const ShoulderRhythmParams& p, double elevation_deg, double plane_deg) {
  const GirdleAngles a = girdle_angles(p, elevation_deg, plane_deg);
  const ShoulderRhythm r = make_shoulder_rhythm(p);
  return gh_in_w(p, r.r_s, a) - r.gh_rest;
}

HumerusAngles humerus_angles(const Eigen::Vector4d& q) {
  const double c2 = std::cos(q[1]);
  const Vec3 u(std::sin(q[1]), -std::sin(q[0]) * c2, -std::cos(q[0]) * c2);
  HumerusAngles h;
  // atan2 rather than acos(-u_z): acos loses half the digits near the hanging arm, where the
  // girdle's fixed-point IK then cycled at 4e-10 m instead of converging.
  const double horizontal = std::hypot(u.x(), u.y());
  h.elevation = std::atan2(horizontal, -u.z());
  h.plane = horizontal < 1e-12 ? 0.0 : std::atan2(u.x(), -u.y());
  return h;
}

namespace {

Vec3 gh_offset_of(const ShoulderRhythm& r, const Eigen::Vector4d& q);

// gh_offset() is a pure function of the rhythm and q, and in one plant step the plant's girdle
// and the subject's internal model of the same arm evaluate it at the same q on equal rhythms
// (two objects, one content). The thread's last evaluation is kept and returned when q and the
// rhythm are the same bit for bit: the same result, computed once.
struct GhMemo {
  bool valid = false;
  Eigen::Vector4d q = Eigen::Vector4d::Zero();
  ShoulderRhythm rhythm;
  Vec3 out = Vec3::Zero();
};
// The rhythm is plain doubles, so that its bytes are its value.
static_assert(sizeof(ShoulderRhythm) == (4 * 5 + 3 * 3 + 4 + 3 + 3) * sizeof(double));
thread_local GhMemo gh_memo;

}  // namespace

Vec3 gh_offset(const ShoulderRhythm& r, const Eigen::Vector4d& q) {
  GhMemo& m = gh_memo;
  if (m.valid && std::memcmp(m.q.data(), q.data(), sizeof(double) * 4) == 0 &&
      std::memcmp(&m.rhythm, &r, sizeof(ShoulderRhythm)) == 0) {
    return m.out;
  }
  m.out = gh_offset_of(r, q);
  m.q = q;
  m.rhythm = r;
  m.valid = true;
  return m.out;
}

namespace {

Vec3 gh_offset_of(const ShoulderRhythm& r, const Eigen::Vector4d& q) {
  const ShoulderRhythmParams& p = r.params;
  const HumerusAngles h = humerus_angles(q);
  const double hz = std::clamp(rad2deg(h.elevation), 0.0, p.max_elevation_deg);
  // Plane terms faded in with the elevation (C1 smoothstep), the plane held in [0, 90] deg at the
  // nearer end on the circle: continuous across +-180 deg (the arm across the body), which a
  // clamp of atan2's (-180, 180] is not; the one jump left is at -135 deg, behind and across.
  const double s = std::clamp(hz / p.plane_fade_deg, 0.0, 1.0);
  const double fade = s * s * (3 - 2 * s);
  double plane = rad2deg(h.plane);
  if (plane < -135.0) plane += 360.0;
  const double hy = fade * std::clamp(plane, 0.0, 90.0);
  return gh_in_w(p, r.r_s, angles_unchecked(p, hz, hy)) - r.gh_rest;
}

}  // namespace

Eigen::Matrix<double, 3, 4> gh_offset_jacobian(const ShoulderRhythm& r, const Eigen::Vector4d& q) {
  constexpr double h = 1e-6;
  Eigen::Matrix<double, 3, 4> j = Eigen::Matrix<double, 3, 4>::Zero();
  for (int i = 0; i < 2; ++i) {
    Eigen::Vector4d a = q, b = q;
    a[i] += h;
    b[i] -= h;
    j.col(i) = (gh_offset(r, a) - gh_offset(r, b)) / (2 * h);
  }
  return j;
}

Vec3 gh_offset_rate(const ShoulderRhythm& r, const Eigen::Vector4d& q, const Eigen::Vector4d& dq) {
  // Central difference along dq, scaled so that the step is about 1e-6 rad.
  const double n = dq.head<2>().norm();
  if (!(n > 1e-12)) return Vec3::Zero();
  const double h = 1e-6 / n;
  return (gh_offset(r, q + h * dq) - gh_offset(r, q - h * dq)) / (2 * h);
}

std::optional<Vec4> chain_ik(const ChainGeometry& g, const ShoulderRhythm& r, const Vec3& p, double phi) {
  Vec3 s = Vec3::Zero();
  for (int k = 0; k < 100; ++k) {
    const auto q = chain_ik(g, p - s, phi);
    if (!q) return std::nullopt;
    const Vec3 next = gh_offset(r, *q);
    if ((next - s).norm() < 1e-10) return chain_ik(g, p - next, phi);
    s = next;
  }
  return std::nullopt;
}

}  // namespace armrehab::model
