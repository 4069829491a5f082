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

// p_GH = R_C (L_c, 0, 0) + R_S r_S in D, returned in W (defined with gh_offset()'s code below).
Vec3 gh_in_w(const ShoulderRhythmParams& p, const Vec3& r_s, const GirdleAngles& a);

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

// gh_offset() and its rate in one pass, by forward-mode differentiation: the code below runs on a
// scalar S that is either a double or a Dual, a value v and its derivative d along a direction dq.
// With S = Dual every value is computed by the same operations, in the same order, as with
// S = double, so a Dual's value is the double result bit for bit and the derivative is exact
// (to rounding), where a central difference loses half the digits.
struct Dual {
  double v = 0, d = 0;
};
inline Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.d + b.d}; }
inline Dual operator-(Dual a, Dual b) { return {a.v - b.v, a.d - b.d}; }
inline Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
inline Dual operator/(Dual a, Dual b) { return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)}; }
inline Dual operator+(Dual a, double c) { return {a.v + c, a.d}; }
inline Dual operator+(double c, Dual a) { return {c + a.v, a.d}; }
inline Dual operator-(Dual a, double c) { return {a.v - c, a.d}; }
inline Dual operator-(double c, Dual a) { return {c - a.v, -a.d}; }
inline Dual operator*(Dual a, double c) { return {a.v * c, a.d * c}; }
inline Dual operator*(double c, Dual a) { return {c * a.v, c * a.d}; }
inline Dual operator/(Dual a, double c) { return {a.v / c, a.d / c}; }

inline double val(double x) { return x; }
inline double val(Dual x) { return x.v; }
inline double der(double) { return 0.0; }
inline double der(Dual x) { return x.d; }
inline double make(double, double v, double) { return v; }
inline Dual make(Dual, double v, double d) { return {v, d}; }

template <class S>
void sin_cos_t(const S& a, S& s, S& c) {
  if (val(a) == 0.0) {
    s = a;  // sin(+-0) = +-0; d sin = cos(0) da
    c = make(a, 1.0, 0.0);
  } else {
    const double sv = std::sin(val(a)), cv = std::cos(val(a));
    s = make(a, sv, cv * der(a));
    c = make(a, cv, -sv * der(a));
  }
}
template <class S>
S atan2_t(const S& y, const S& x) {
  const double r2 = val(x) * val(x) + val(y) * val(y);
  return make(y, std::atan2(val(y), val(x)), r2 > 0 ? (val(x) * der(y) - val(y) * der(x)) / r2 : 0.0);
}
template <class S>
S hypot_t(const S& x, const S& y) {
  const double h = std::hypot(val(x), val(y));
  return make(x, h, h > 0 ? (val(x) * der(x) + val(y) * der(y)) / h : 0.0);
}
// std::clamp's value; a held value has no derivative.
template <class S>
S clamp_t(const S& x, double lo, double hi) {
  if (val(x) < lo) return make(x, lo, 0.0);
  if (hi < val(x)) return make(x, hi, 0.0);
  return x;
}

template <class S>
using V3 = std::array<S, 3>;

template <class S>
S deg2rad_t(const S& d) {
  return d * kPi / 180.0;
}
template <class S>
V3<S> lift(const S& like, const Vec3& v) {
  return {make(like, v[0], 0.0), make(like, v[1], 0.0), make(like, v[2], 0.0)};
}
// R_X(a) v, R_Y(a) v and R_Z(a) v, a in degrees, each rotation applied to the vector (18 products
// for R_Y R_Z R_X v, where building R_Y R_Z R_X first takes 54 more).
template <class S>
V3<S> turn_x(const S& deg, const V3<S>& v) {
  S s, c;
  sin_cos_t(deg2rad_t(deg), s, c);
  return {v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]};
}
template <class S>
V3<S> turn_y(const S& deg, const V3<S>& v) {
  S s, c;
  sin_cos_t(deg2rad_t(deg), s, c);
  return {c * v[0] + s * v[2], v[1], c * v[2] - s * v[0]};
}
template <class S>
V3<S> turn_z(const S& deg, const V3<S>& v) {
  S s, c;
  sin_cos_t(deg2rad_t(deg), s, c);
  return {c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]};
}

// p_GH in W from the girdle angles [deg]: R_C (L_c, 0, 0) + R_S r_S in D, R = R_Y R_Z R_X (the
// clavicle's axial angle is 0), then x_W = -Z_D, y_W = -X_D, z_W = Y_D.
template <class S>
V3<S> gh_in_w_t(const ShoulderRhythmParams& p, const Vec3& r_s, const S& cy, const S& cz, const S& sy, const S& sz,
                const S& sx) {
  const V3<S> a = turn_y(cy, turn_z(cz, lift(cy, Vec3(p.clavicle_length, 0, 0))));
  const V3<S> b = turn_y(sy, turn_z(sz, turn_x(sx, lift(cy, r_s))));
  return {-1.0 * (a[2] + b[2]), -1.0 * (a[0] + b[0]), a[1] + b[1]};
}

template <class S>
S row_t(const RhythmRow& r, double scale, const S& hy, const S& hz, double rest) {
  return r.constant + r.plane * hy + scale * r.elevation * hz + r.rest * rest;
}

// gh_offset() on S: q as values, with the direction dq as derivatives when S is a Dual.
template <class S>
V3<S> gh_offset_t(const ShoulderRhythm& r, const std::array<S, 4>& q) {
  const ShoulderRhythmParams& p = r.params;
  // humerus_angles()
  S s1, c1, s2, c2;
  sin_cos_t(q[0], s1, c1);
  sin_cos_t(q[1], s2, c2);
  const S ux = s2, uy = -1.0 * s1 * c2, uz = -1.0 * c1 * c2;
  const S horizontal = hypot_t(ux, uy);
  const S elevation = atan2_t(horizontal, -1.0 * uz);
  const S plane_rad = val(horizontal) < 1e-12 ? make(q[0], 0.0, 0.0) : atan2_t(ux, -1.0 * uy);
  // gh_offset_of()
  const S hz = clamp_t(elevation * 180.0 / kPi, 0.0, p.max_elevation_deg);
  const S s = clamp_t(hz / p.plane_fade_deg, 0.0, 1.0);
  const S fade = s * s * (3 - 2 * s);
  S plane = plane_rad * 180.0 / kPi;
  if (val(plane) < -135.0) plane = plane + 360.0;
  const S hy = fade * clamp_t(plane, 0.0, 90.0);
  const double e = p.elevation_scale;
  const S cy = row_t(p.clavicle_y, e, hy, hz, p.c0_deg[0]), cz = row_t(p.clavicle_z, e, hy, hz, p.c0_deg[1]);
  const S sy = row_t(p.scapula_y, e, hy, hz, p.s0_deg[0]), sz = row_t(p.scapula_z, e, hy, hz, p.s0_deg[1]),
          sx = row_t(p.scapula_x, e, hy, hz, p.s0_deg[2]);
  const V3<S> w = gh_in_w_t(p, r.r_s, cy, cz, sy, sz, sx);
  return {w[0] - r.gh_rest[0], w[1] - r.gh_rest[1], w[2] - r.gh_rest[2]};
}

Vec3 gh_in_w(const ShoulderRhythmParams& p, const Vec3& r_s, const GirdleAngles& a) {
  const V3<double> w = gh_in_w_t<double>(p, r_s, a.clavicle_deg[0], a.clavicle_deg[1], a.scapula_deg[0],
                                         a.scapula_deg[1], a.scapula_deg[2]);
  return Vec3(w[0], w[1], w[2]);
}

Vec3 gh_offset_of(const ShoulderRhythm& r, const Eigen::Vector4d& q) {
  const V3<double> o = gh_offset_t<double>(r, {q[0], q[1], q[2], q[3]});
  return Vec3(o[0], o[1], o[2]);
}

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

bool memo_holds(const GhMemo& m, const ShoulderRhythm& r, const Eigen::Vector4d& q) {
  return m.valid && std::memcmp(m.q.data(), q.data(), sizeof(double) * 4) == 0 &&
         std::memcmp(&m.rhythm, &r, sizeof(ShoulderRhythm)) == 0;
}

void remember(GhMemo& m, const ShoulderRhythm& r, const Eigen::Vector4d& q, const Vec3& out) {
  m.out = out;
  m.q = q;
  m.rhythm = r;
  m.valid = true;
}

// The offset and its derivative along dq, one Dual pass.
void offset_and_rate(const ShoulderRhythm& r, const Eigen::Vector4d& q, const Eigen::Vector4d& dq, Vec3& offset,
                     Vec3& rate) {
  const std::array<Dual, 4> qd{Dual{q[0], dq[0]}, Dual{q[1], dq[1]}, Dual{q[2], dq[2]}, Dual{q[3], dq[3]}};
  const V3<Dual> o = gh_offset_t<Dual>(r, qd);
  for (int k = 0; k < 3; ++k) {
    offset[k] = o[k].v;
    rate[k] = o[k].d;
  }
}

}  // namespace

Vec3 gh_offset(const ShoulderRhythm& r, const Eigen::Vector4d& q) {
  GhMemo& m = gh_memo;
  if (!memo_holds(m, r, q)) remember(m, r, q, gh_offset_of(r, q));
  return m.out;
}

Eigen::Matrix<double, 3, 4> gh_offset_jacobian(const ShoulderRhythm& r, const Eigen::Vector4d& q) {
  Eigen::Matrix<double, 3, 4> j = Eigen::Matrix<double, 3, 4>::Zero();
  Vec3 offset, col;
  for (int i = 0; i < 2; ++i) {
    offset_and_rate(r, q, Eigen::Vector4d::Unit(i), offset, col);
    j.col(i) = col;
  }
  return j;
}

Vec3 gh_offset_rate(const ShoulderRhythm& r, const Eigen::Vector4d& q, const Eigen::Vector4d& dq) {
  Vec3 offset, rate;
  gh_offset_and_rate(r, q, dq, offset, rate);
  return rate;
}

void gh_offset_and_rate(const ShoulderRhythm& r, const Eigen::Vector4d& q, const Eigen::Vector4d& dq, Vec3& offset,
                        Vec3& rate) {
  offset_and_rate(r, q, dq, offset, rate);
  GhMemo& m = gh_memo;
  if (!memo_holds(m, r, q)) remember(m, r, q, offset);
}

std::optional<Vec4> chain_ik(const ChainGeometry& g, const ShoulderRhythm& r, const Vec3& p, double phi) {
  Vec3 s = Vec3::Zero();
  for (int k = 0; k < 100; ++k) {
    const auto q = chain_ik(g, p - s, phi);
    if (!q) return std::nullopt;
    const Vec3 next = gh_offset_of(r, *q);  // gh_offset() without its memo: each q is new here
    if ((next - s).norm() < 1e-10) return chain_ik(g, p - next, phi);
    s = next;
  }
  return std::nullopt;
}

}  // namespace armrehab::model
