#include "armrehab/analysis/workspace.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "armrehab/model/emu_kinematics.hpp"
#include "armrehab/model/robot_model.hpp"

namespace armrehab::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxCells = 20'000'000;

void need(bool ok, const std::string& field, double value, const std::string& range) {
  if (!ok) {
    throw std::invalid_argument(field + " = " + std::to_string(value) + " is outside " + range);
  }
}

bool in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

void same_geometry(const VoxelGrid& a, const VoxelGrid& b) {
  if (a.nx != b.nx || a.ny != b.ny || a.nz != b.nz || a.h != b.h || a.lo != b.lo ||
      a.inside.size() != b.inside.size()) {
    throw std::invalid_argument("voxel grids of different geometry");
  }
}

// q moved by a multiple of 2 pi into [lo, hi], if it fits.
bool wrap_into(double& q, double lo, double hi) {
  const double w = q - 2 * kPi * std::floor((q - lo) / (2 * kPi));
  if (w > hi + 1e-12) return false;
  q = std::min(w, hi);
  return true;
}

bool wrap_all(Vec4& q, const ChainReach& c) {
  for (int i = 0; i < 4; ++i) {
    if (!wrap_into(q[i], c.q_min[i], c.q_max[i])) return false;
  }
  return true;
}

Vec4 ranges_min(const model::RobotModel& m) { return m.q_min.head<4>(); }
Vec4 ranges_max(const model::RobotModel& m) { return m.q_max.head<4>(); }

model::SceneSpec able_spec(double l_ua, double l_fa) {
  model::SceneSpec spec =
      model::make_scene(model::RobotKind::kAble, false, model::anthropometrics(75.0, 1.75));
  spec.able_l_ua = l_ua;
  spec.able_l_fa = l_fa;
  return spec;
}

model::RobotModel emu_model() {
  return model::build_robot_model(
      model::ChainKind::kEmu,
      model::make_scene(model::RobotKind::kEmu, false, model::anthropometrics(75.0, 1.75)));
}

// A box holding the EMU's wrist workspace: forward kinematics on a joint grid that
// includes the limits, padded for the extremes between samples.
Box emu_box(const Vec3& base) {
  constexpr int kSteps = 30;
  Box b{Vec3::Constant(kInf), Vec3::Constant(-kInf)};
  for (int a = 0; a <= kSteps; ++a) {
    for (int c = 0; c <= kSteps; ++c) {
      for (int e = 0; e <= kSteps; ++e) {
        const Vec3 t(a, c, e);
        const Vec3 q = model::emu::kQMin +
                       (model::emu::kQMax - model::emu::kQMin).cwiseProduct(t / kSteps);
        const Vec3 p = base + model::emu::forward(q);
        b.lo = b.lo.cwiseMin(p);
        b.hi = b.hi.cwiseMax(p);
      }
    }
  }
  b.lo.array() -= 0.02;
  b.hi.array() += 0.02;
  return b;
}

}  // namespace

// ---- Voxel grids -------------------------------------------------------------------------

Vec3 VoxelGrid::centre(std::size_t index) const {
  const std::size_t i = index % nx, j = (index / nx) % ny, k = index / (std::size_t(nx) * ny);
  return centre(int(i), int(j), int(k));
}

VoxelGrid make_grid(const Vec3& lo, const Vec3& hi, double h) {
  if (!(std::isfinite(h) && h > 0) || !lo.allFinite() || !hi.allFinite() ||
      !(lo.array() <= hi.array()).all()) {
    throw std::invalid_argument("voxel grid: need a finite edge h > 0 and finite lo <= hi");
  }
  VoxelGrid g;
  g.h = h;
  int n[3];
  for (int a = 0; a < 3; ++a) {
    const double i0 = std::floor(lo[a] / h), i1 = std::ceil(hi[a] / h);
    g.lo[a] = i0 * h;
    n[a] = std::max(1, static_cast<int>(i1 - i0));
  }
  const double cells = double(n[0]) * n[1] * n[2];
  if (cells > double(kMaxCells)) {
    throw std::invalid_argument("voxel grid: " + std::to_string(cells) + " cells exceed " +
                                std::to_string(kMaxCells) + " (use a larger edge)");
  }
  g.nx = n[0];
  g.ny = n[1];
  g.nz = n[2];
  g.inside.assign(static_cast<std::size_t>(cells), 0);
  return g;
}

void fill(VoxelGrid& grid, const std::function<bool(const Vec3&)>& inside) {
  for (std::size_t c = 0; c < grid.size(); ++c) grid.inside[c] = inside(grid.centre(c)) ? 1 : 0;
}

VoxelGrid intersection(const VoxelGrid& a, const VoxelGrid& b) {
  same_geometry(a, b);
  VoxelGrid out = a;
  for (std::size_t c = 0; c < a.size(); ++c) out.inside[c] = (a.inside[c] && b.inside[c]) ? 1 : 0;
  return out;
}

std::size_t count(const VoxelGrid& grid) {
  return static_cast<std::size_t>(std::count(grid.inside.begin(), grid.inside.end(), 1));
}

double volume(const VoxelGrid& grid) { return double(count(grid)) * std::pow(grid.h, 3); }

double coverage(const VoxelGrid& target, const VoxelGrid& cover) {
  same_geometry(target, cover);
  const std::size_t n = count(target);
  if (n == 0) throw std::invalid_argument("coverage: the target set is empty");
  return double(count(intersection(target, cover))) / double(n);
}

std::optional<Box> bounds(const VoxelGrid& grid) {
  Box b{Vec3::Constant(kInf), Vec3::Constant(-kInf)};
  bool any = false;
  for (std::size_t c = 0; c < grid.size(); ++c) {
    if (!grid.inside[c]) continue;
    const Vec3 p = grid.centre(c);
    b.lo = b.lo.cwiseMin(p);
    b.hi = b.hi.cwiseMax(p);
    any = true;
  }
  if (!any) return std::nullopt;
  // From cell centres to their outer faces.
  b.lo.array() -= grid.h / 2;
  b.hi.array() += grid.h / 2;
  return b;
}

std::optional<Box> fit_box(const VoxelGrid& grid, const Vec3& size) {
  if (!size.allFinite() || !(size.array() > 0).all()) {
    throw std::invalid_argument("fit_box: the size must be finite and positive");
  }
  int a[3];
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  for (int d = 0; d < 3; ++d) {
    a[d] = std::max(1, static_cast<int>(std::ceil(size[d] / grid.h - 1e-9)));
    if (a[d] > n[d]) return std::nullopt;
  }
  // P(i, j, k) = number of cells inside with indices below (i, j, k).
  const std::size_t sx = n[0] + 1, sy = n[1] + 1;
  std::vector<std::int32_t> P(sx * sy * (n[2] + 1), 0);
  auto at = [&](int i, int j, int k) -> std::int32_t& { return P[(k * sy + j) * sx + i]; };
  for (int k = 1; k <= n[2]; ++k) {
    for (int j = 1; j <= n[1]; ++j) {
      for (int i = 1; i <= n[0]; ++i) {
        at(i, j, k) = grid.inside[grid.index(i - 1, j - 1, k - 1)] + at(i - 1, j, k) +
                      at(i, j - 1, k) + at(i, j, k - 1) - at(i - 1, j - 1, k) -
                      at(i - 1, j, k - 1) - at(i, j - 1, k - 1) + at(i - 1, j - 1, k - 1);
      }
    }
  }
  // A placement is inside when its cells sum to its volume in cells.
  const std::int32_t full = a[0] * a[1] * a[2];
  for (int k = 0; k + a[2] <= n[2]; ++k) {
    for (int j = 0; j + a[1] <= n[1]; ++j) {
      for (int i = 0; i + a[0] <= n[0]; ++i) {
        const int I = i + a[0], J = j + a[1], K = k + a[2];
        const std::int32_t sum = at(I, J, K) - at(i, J, K) - at(I, j, K) - at(I, J, k) +
                                 at(i, j, K) + at(i, J, k) + at(I, j, k) - at(i, j, k);
        if (sum == full) {
          const Vec3 lo = grid.lo + grid.h * Vec3(i, j, k);
          return Box{lo, lo + grid.h * Vec3(a[0], a[1], a[2])};
        }
      }
    }
  }
  return std::nullopt;
}

double largest_box_scale(const VoxelGrid& grid, const Vec3& size) {
  // Bisection: a box that fits still fits when shrunk.
  double lo = 0.0, hi = 1.0;
  while (fit_box(grid, hi * size)) {
    lo = hi;
    hi *= 2;
    if (hi > 1e3) return lo;
  }
  while (hi - lo > 1e-3 * hi) {
    const double mid = 0.5 * (lo + hi);
    if (fit_box(grid, mid * size)) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return lo;
}

// ---- Reach ---------------------------------------------------------------------------------

ChainReach arm_wrist_reach(double l_ua, double l_fa, int swivel_steps) {
  const model::SceneSpec spec =
      model::make_scene(model::RobotKind::kNone, true, model::anthropometrics(75.0, 1.75));
  const model::RobotModel arm = model::build_robot_model(model::ChainKind::kArm, spec);
  ChainReach c;
  c.geometry = model::ChainGeometry{l_ua, Vec3(0, 0, -l_fa)};
  c.q_min = ranges_min(arm);
  c.q_max = ranges_max(arm);
  c.swivel_steps = swivel_steps;
  return c;
}

ChainReach able_wrist_reach(double l_ua, double l_fa, int swivel_steps) {
  const model::RobotModel able =
      model::build_robot_model(model::ChainKind::kAble, able_spec(l_ua, l_fa));
  ChainReach c;
  c.geometry = model::ChainGeometry{l_ua, Vec3(0, 0, -l_fa)};
  c.q_min = ranges_min(able);
  c.q_max = ranges_max(able);
  c.swivel_steps = swivel_steps;
  return c;
}

std::optional<Vec4> chain_reach(const ChainReach& chain, const Vec3& p) {
  const int n = std::max(1, chain.swivel_steps);
  const double dphi = 2 * kPi / n;
  for (int s = 0; s < n; ++s) {
    // phi = 0, +dphi, -dphi, +2 dphi, ...
    const int m = ((s + 1) / 2) * (s % 2 == 1 ? 1 : -1);
    const std::optional<Vec4> q = model::chain_ik(chain.geometry, p, m * dphi);
    if (!q) continue;
    // Both Euler branches give the same R_sh: R_{-x}(q1 + pi) R_{-y}(pi - q2) R_z(q3 + pi).
    Vec4 a = *q;
    if (wrap_all(a, chain)) return a;
    Vec4 b((*q)[0] + kPi, kPi - (*q)[1], (*q)[2] + kPi, (*q)[3]);
    if (wrap_all(b, chain)) return b;
  }
  return std::nullopt;
}

std::optional<Vec3> emu_reach(const Vec3& emu_base, const Vec3& p) {
  return model::emu::inverse(p - emu_base);
}

// ---- Force capability ------------------------------------------------------------------------

double force_capability(const Mat3N& J, const VecN& tau_max, const Vec3& d) {
  if (J.cols() != tau_max.size()) {
    throw std::invalid_argument("force capability: J has " + std::to_string(J.cols()) +
                                " columns, tau_max " + std::to_string(tau_max.size()) + " entries");
  }
  const double norm = d.norm();
  if (!(std::isfinite(norm) && norm > 0)) {
    throw std::invalid_argument("force capability: the direction must be finite and non-zero");
  }
  // tau = J' d f on every joint within +-tau_max.
  const VecN per_unit = J.transpose() * (d / norm);
  double f = kInf;
  for (int i = 0; i < per_unit.size(); ++i) {
    const double a = std::abs(per_unit[i]);
    if (a > 0) f = std::min(f, tau_max[i] / a);
  }
  return f;
}

PlanarCapability horizontal_capability(const Mat3N& J, const VecN& tau_max, int directions) {
  if (directions < 1) throw std::invalid_argument("horizontal capability: directions < 1");
  PlanarCapability out{kInf, 0.0, 0.0};
  for (int k = 0; k < directions; ++k) {
    const double t = (k + 0.5) * kPi / directions;
    const double f = force_capability(J, tau_max, Vec3(std::cos(t), std::sin(t), 0.0));
    out.min = std::min(out.min, f);
    out.max = std::max(out.max, f);
    out.mean += f / directions;
  }
  return out;
}

// ---- The workspace study ---------------------------------------------------------------------

void validate(const WorkspaceSpec& s) {
  if (s.robot != model::RobotKind::kEmu && s.robot != model::RobotKind::kAble) {
    throw std::invalid_argument(std::string("workspace.robot = ") + model::to_string(s.robot) +
                                " is not emu or able");
  }
  need(in(s.l_ua, 0.20, 0.45), "workspace.l_ua", s.l_ua, "[0.20, 0.45] m");
  need(in(s.l_fa, 0.15, 0.40), "workspace.l_fa", s.l_fa, "[0.15, 0.40] m");
  need(in(s.voxel, 0.005, 0.1), "workspace.voxel", s.voxel, "[0.005, 0.1] m");
  need(s.emu_base.allFinite() && s.emu_base.norm() <= 3.0, "workspace |emu_base|",
       s.emu_base.norm(), "[0, 3] m");
  need(s.swivel_steps >= 1 && s.swivel_steps <= 3600, "workspace.swivel_steps", s.swivel_steps,
       "[1, 3600]");
}

Workspace analyse_workspace(const WorkspaceSpec& spec) {
  validate(spec);
  Workspace w;
  w.spec = spec;
  const bool emu = spec.robot == model::RobotKind::kEmu;
  const double reach = spec.l_ua + spec.l_fa;
  const ChainReach human = arm_wrist_reach(spec.l_ua, spec.l_fa, spec.swivel_steps);

  // The grid holds the subject's reach sphere and the robot's workspace.
  Box box{Vec3::Constant(-reach), Vec3::Constant(reach)};
  if (emu) {
    const Box b = emu_box(spec.emu_base);
    box.lo = box.lo.cwiseMin(b.lo);
    box.hi = box.hi.cwiseMax(b.hi);
  }
  w.wrist = make_grid(box.lo, box.hi, spec.voxel);
  w.robot = w.wrist;

  // The subject's wrist workspace.
  fill(w.wrist, [&](const Vec3& p) { return p.norm() <= reach && chain_reach(human, p); });

  // The robot's, with the Jacobian of the configuration found at each reached cell.
  if (emu) {
    const model::RobotModel m = emu_model();
    w.tau_max = m.tau_max;
    w.robot_origin = spec.emu_base;
    for (std::size_t c = 0; c < w.robot.size(); ++c) {
      const std::optional<Vec3> q = emu_reach(spec.emu_base, w.robot.centre(c));
      if (!q) continue;
      w.robot.inside[c] = 1;
      w.robot_cells.push_back(c);
      w.jacobian.emplace_back(model::emu::jacobian(*q));
    }
  } else {
    const model::RobotModel m =
        model::build_robot_model(model::ChainKind::kAble, able_spec(spec.l_ua, spec.l_fa));
    model::RobotData d = model::make_data(m);
    w.tau_max = m.tau_max;
    const ChainReach able = able_wrist_reach(spec.l_ua, spec.l_fa, spec.swivel_steps);
    model::set_configuration(m, d, VecN::Zero(4));
    w.robot_origin = model::frame_position(m, d, m.site_shoulder);
    for (std::size_t c = 0; c < w.robot.size(); ++c) {
      const Vec3 p = w.robot.centre(c);
      if (p.norm() > reach) continue;
      const std::optional<Vec4> q = chain_reach(able, p);
      if (!q) continue;
      w.robot.inside[c] = 1;
      w.robot_cells.push_back(c);
      // The MuJoCo model's wrist site at the same configuration.
      model::set_configuration(m, d, VecN(*q));
      w.jacobian.push_back(model::frame_jacobian(m, d, m.site_wrist));
    }
  }
  w.usable = intersection(w.robot, w.wrist);
  return w;
}

CapabilityMaps capability_maps(const Workspace& w, const VecN& tau_max, int directions) {
  CapabilityMaps out;
  const std::size_t n = w.jacobian.size();
  out.horizontal_min.resize(n);
  out.horizontal_mean.resize(n);
  out.horizontal_max.resize(n);
  out.vertical.resize(n);
  for (std::size_t c = 0; c < n; ++c) {
    const PlanarCapability h = horizontal_capability(w.jacobian[c], tau_max, directions);
    out.horizontal_min[c] = h.min;
    out.horizontal_mean[c] = h.mean;
    out.horizontal_max[c] = h.max;
    out.vertical[c] = force_capability(w.jacobian[c], tau_max, Vec3::UnitZ());
  }
  return out;
}

Stats stats(const std::vector<double>& values) {
  std::vector<double> v;
  v.reserve(values.size());
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  Stats s;
  s.n = v.size();
  s.excluded = values.size() - v.size();
  if (v.empty()) {
    s.mean = s.min = s.max = s.median = kNaN;
    return s;
  }
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / double(v.size());
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  s.median = v[mid];
  if (v.size() % 2 == 0) s.median = (s.median + *std::max_element(v.begin(), v.begin() + mid)) / 2;
  return s;
}

Stats stats_in(const Workspace& w, const std::vector<double>& values, const VoxelGrid& region) {
  same_geometry(w.robot, region);
  if (values.size() != w.robot_cells.size()) {
    throw std::invalid_argument("stats_in: one value per robot cell expected");
  }
  std::vector<double> v;
  for (std::size_t c = 0; c < values.size(); ++c) {
    if (region.inside[w.robot_cells[c]]) v.push_back(values[c]);
  }
  return stats(v);
}

// ---- The arm-support map ----------------------------------------------------------------------

void validate(const SupportMapSpec& s) {
  need(in(s.l_ua, 0.05, 1.0), "map.l_ua", s.l_ua, "[0.05, 1] m");
  need(in(s.l_fa, 0.05, 1.0), "map.l_fa", s.l_fa, "[0.05, 1] m");
  need(in(s.step, 0.002, 0.05), "map.step", s.step, "[0.002, 0.05] m");
  need(s.emu_base.allFinite() && s.emu_base.norm() <= 3.0, "map |emu_base|", s.emu_base.norm(),
       "[0, 3] m");
  if (s.tau_max.size() != 0) {
    need(s.tau_max.size() == 3, "map.tau_max size", double(s.tau_max.size()), "{0, 3}");
    for (int i = 0; i < 3; ++i) {
      need(in(s.tau_max[i], 0.0, 1e4), "map.tau_max[" + std::to_string(i) + "]", s.tau_max[i],
           "[0, 1e4] N m");
    }
  }
}

SupportMap arm_support_map(const SupportMapSpec& spec, const SupportForce& support_force) {
  validate(spec);
  if (!support_force) throw std::invalid_argument("arm_support_map: no support force given");
  SupportMap m;
  m.spec = spec;
  // The elbow at swivel 0 only: in the plane, below the line S-W.
  const ChainReach arm = arm_wrist_reach(spec.l_ua, spec.l_fa, 1);
  m.tau_max = spec.tau_max.size() == 0 ? emu_model().tau_max : spec.tau_max;

  const double reach = spec.l_ua + spec.l_fa;
  const VoxelGrid g = make_grid(Vec3(-reach, 0, -reach), Vec3(reach, 0, reach), spec.step);
  for (int i = 0; i < g.nx; ++i) m.x.push_back(g.centre(i, 0, 0).x());
  for (int k = 0; k < g.nz; ++k) m.z.push_back(g.centre(0, 0, k).z());
  const std::size_t cells = m.x.size() * m.z.size();
  for (auto* v : {&m.f_eq, &m.f_eq_x, &m.f_eq_z, &m.elbow_x, &m.elbow_z, &m.emu_vertical,
                  &m.margin_vertical, &m.emu_along, &m.margin_along}) {
    v->assign(cells, kNaN);
  }

  const Vec3 S = Vec3::Zero();
  for (std::size_t k = 0; k < m.z.size(); ++k) {
    for (std::size_t i = 0; i < m.x.size(); ++i) {
      const std::size_t c = k * m.x.size() + i;
      const Vec3 W(m.x[i], 0.0, m.z[k]);
      if (W.norm() > reach) continue;
      const std::optional<Vec4> q = chain_reach(arm, W);
      if (!q) continue;
      const Vec3 E = model::chain_elbow(arm.geometry, *q);
      const Vec3 F = support_force(S, E, W);
      m.f_eq[c] = F.norm();
      m.f_eq_x[c] = F.x();
      m.f_eq_z[c] = F.z();
      m.elbow_x[c] = E.x();
      m.elbow_z[c] = E.z();

      // What the EMU can give there, with its wrist centre at W.
      const std::optional<Vec3> qe = emu_reach(spec.emu_base, W);
      if (!qe) continue;
      const Mat3N J = model::emu::jacobian(*qe);
      m.emu_vertical[c] = force_capability(J, m.tau_max, Vec3::UnitZ());
      m.margin_vertical[c] = m.emu_vertical[c] - std::abs(F.z());
      // Along F_eq itself; with no force required, any direction will do: take the vertical.
      const Vec3 d = F.norm() > 1e-9 ? F : Vec3::UnitZ();
      m.emu_along[c] = force_capability(J, m.tau_max, d);
      m.margin_along[c] = m.emu_along[c] - F.norm();
    }
  }
  return m;
}

}  // namespace armrehab::analysis
