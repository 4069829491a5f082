#pragma once
// Workspaces and force capability of the robots, and the arm-support map (docs/arm_support.md).
//
// Workspaces live on a voxel grid of cubic cells whose corners sit on multiples of the edge h,
// so that the shoulder centre S (the world origin) is a corner and no cell centre lies on a
// coordinate plane through S. A cell belongs to a workspace when its centre is reachable:
//   EMU:  model::emu::inverse() of the centre from the base finds a configuration within limits;
//   arm and ABLE (the 4-DOF chain of model::chain_ik, task point = wrist): some swivel angle, tried
//         in steps over a full turn, gives a configuration within the joint ranges.
// Coverage is |robot ∩ wrist| / |wrist|, counted in cells.
//
// Force capability at a configuration with translational Jacobian J (3 x n) and joint torque
// limits tau_max (n): along a unit direction d the joints must give tau = J' d f, so the largest
// force is
//   f(d) = min_i tau_max_i / |(J' d)_i|          [N]   (+inf if J' d = 0)
// the robot's own weight left aside. Vertical: f(z). Horizontal: f over the horizontal directions
// d = (cos t, sin t, 0); its minimum (the force available in every horizontal direction) and its
// mean over t (f(-d) = f(d), so t in [0, pi) suffices).

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "armrehab/model/chain_ik.hpp"
#include "armrehab/model/scene.hpp"
#include "armrehab/model/types.hpp"

namespace armrehab::analysis {

using model::Vec4;

// Nominal torque of the EMU's 86BL71 motors (seed 004, section II-A-2) [N m], at the motor: times
// model::emu::kReduction at the joint, 16.2 N m, against the 48.5 N m peak of the MJCF model.
inline constexpr double kEmuNominalMotorTorque = 0.7;

// ---- Voxel grids -------------------------------------------------------------------------

struct VoxelGrid {
  Vec3 lo = Vec3::Zero();  // lower corner of cell (0, 0, 0) [m]
  double h = 0.02;         // cell edge [m]
  int nx = 0, ny = 0, nz = 0;
  std::vector<std::uint8_t> inside;  // 1 for a cell of the set (nx ny nz), in index() order

  std::size_t size() const { return inside.size(); }
  std::size_t index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * ny + j) * nx + i;
  }
  Vec3 centre(int i, int j, int k) const { return lo + h * Vec3(i + 0.5, j + 0.5, k + 0.5); }
  Vec3 centre(std::size_t index) const;
};

// The empty grid of edge h whose cells cover the box [lo, hi], corners on multiples of h.
// Throws std::invalid_argument unless h > 0, lo <= hi, all finite and at most 2e7 cells.
VoxelGrid make_grid(const Vec3& lo, const Vec3& hi, double h);
// Marks every cell whose centre satisfies inside(centre).
void fill(VoxelGrid& grid, const std::function<bool(const Vec3&)>& inside);
// A grid of the same geometry holding the cells in both a and b. Throws if the geometries differ.
VoxelGrid intersection(const VoxelGrid& a, const VoxelGrid& b);
std::size_t count(const VoxelGrid& grid);
double volume(const VoxelGrid& grid);  // count h^3 [m^3]
// |target ∩ cover| / |target|. Throws std::invalid_argument if the geometries differ or target
// is empty.
double coverage(const VoxelGrid& target, const VoxelGrid& cover);

// The outer faces of the cells of a set [m].
struct Box {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  Vec3 size() const { return hi - lo; }
};
std::optional<Box> bounds(const VoxelGrid& grid);
// An axis-aligned box of the given size [m], rounded up to whole cells, lying wholly inside the
// set: the first placement found (3-D prefix sums over the cells). Empty if none fits.
std::optional<Box> fit_box(const VoxelGrid& grid, const Vec3& size);
// The largest s such that a box of size s * size fits (to 1e-3 of s); 0 if none does.
double largest_box_scale(const VoxelGrid& grid, const Vec3& size);

// ---- Reach ---------------------------------------------------------------------------------

// The shoulder-elbow chain (the subject's arm or the ABLE) reaching with its wrist.
struct ChainReach {
  model::ChainGeometry geometry;  // t_f = (0, 0, -l_fa) for the wrist
  Vec4 q_min = Vec4::Zero(), q_max = Vec4::Zero();  // joint ranges [rad]
  int swivel_steps = 72;  // swivel angles tried over a full turn; 1 tries phi = 0 only
};

// The chain with the wrist as task point, l_ua and l_fa [m], and the joint ranges of the MJCF
// model: the human arm's (models/arm.xml) or the ABLE's (models/able.xml).
ChainReach arm_wrist_reach(double l_ua, double l_fa, int swivel_steps = 72);
ChainReach able_wrist_reach(double l_ua, double l_fa, int swivel_steps = 72);

// A configuration within the ranges that puts the task point at p (from S) [rad]. The swivel
// angles phi = 0, +dphi, -dphi, +2 dphi, ... (dphi = 2 pi / swivel_steps) are tried in turn and
// the first within the ranges is returned: the lowest elbow the ranges allow. Each chain_ik()
// solution is tried with both Euler branches of the shoulder, (q1, q2, q3) and
// (q1 + pi, pi - q2, q3 + pi), every angle modulo 2 pi. Empty when none is within the ranges.
std::optional<Vec4> chain_reach(const ChainReach& chain, const Vec3& p);

// The EMU configuration that puts its wrist centre at the world point p, the base at emu_base.
std::optional<Vec3> emu_reach(const Vec3& emu_base, const Vec3& p);

// ---- Force capability ------------------------------------------------------------------------

// f(d) = min_i tau_max_i / |(J' d)_i| [N]; d is normalised here. Throws std::invalid_argument if
// J and tau_max differ in size or d is zero or not finite.
double force_capability(const Mat3N& J, const VecN& tau_max, const Vec3& d);

struct PlanarCapability {
  double min = 0;   // min over horizontal directions [N]
  double mean = 0;  // mean over horizontal directions [N]
  double max = 0;   // max over horizontal directions [N]
};
// f(d) at d = (cos t, sin t, 0), t = (k + 1/2) pi / directions, k = 0 .. directions - 1.
PlanarCapability horizontal_capability(const Mat3N& J, const VecN& tau_max, int directions = 180);

// ---- The workspace study ---------------------------------------------------------------------

struct WorkspaceSpec {
  model::RobotKind robot = model::RobotKind::kEmu;  // kEmu or kAble
  double l_ua = 0.34;  // subject's upper arm [m], 0.20 .. 0.45 (seed 004, Fig. 3: 0.34)
  double l_fa = 0.27;  // subject's forearm [m], 0.15 .. 0.40 (seed 004, Fig. 3: 0.27)
  double voxel = 0.02;                                // cell edge [m], 0.005 .. 0.1
  Vec3 emu_base = model::SceneSpec{}.emu_base;        // EMU base from S [m]
  int swivel_steps = 72;
};
// Throws std::invalid_argument naming the field, its value and the allowed range.
void validate(const WorkspaceSpec& spec);

struct Workspace {
  WorkspaceSpec spec;
  Vec3 robot_origin = Vec3::Zero();  // EMU base origin, or the ABLE shoulder centre [m]
  VecN tau_max;                      // the model's torque limits [N m] (n)
  VoxelGrid robot;   // cells the robot's wrist point reaches (EMU: wrist centre; ABLE: wrist)
  VoxelGrid wrist;   // cells the subject's wrist reaches within the arm's joint ranges
  VoxelGrid usable;  // robot ∩ wrist
  // At each cell of `robot`, in index order: its cell index and the wrist-point Jacobian of the
  // configuration found by the reach test [m/rad] (3 x n).
  std::vector<std::size_t> robot_cells;
  std::vector<Mat3N> jacobian;
};
Workspace analyse_workspace(const WorkspaceSpec& spec);

// Per robot cell (the order of Workspace::robot_cells), the capability with torque limits tau_max.
struct CapabilityMaps {
  std::vector<double> horizontal_min, horizontal_mean, horizontal_max, vertical;  // [N]
};
CapabilityMaps capability_maps(const Workspace& w, const VecN& tau_max, int directions = 180);

// Mean, extremes and median of the finite values; `excluded` counts the others (singular cells).
struct Stats {
  std::size_t n = 0, excluded = 0;
  double mean = 0, min = 0, max = 0, median = 0;
};
Stats stats(const std::vector<double>& values);
// The same over the values whose cell (robot_cells) is in `region`.
Stats stats_in(const Workspace& w, const std::vector<double>& values, const VoxelGrid& region);

// ---- The arm-support map (the analogue of the EMU paper's Fig. 8) ------------------------------

// The force the arm needs at the wrist W for the posture S, E, W (world frame) [N]: in practice
// control::equivalent_wrist_force() with the subject's ArmWeightParams. Passed in, so that the
// map evaluates the controller's own law and analysis still links the model only.
using SupportForce = std::function<Vec3(const Vec3& S, const Vec3& E, const Vec3& W)>;

struct SupportMapSpec {
  double l_ua = 0.34;                           // upper arm [m], 0.05 .. 1 (the paper's 0.34)
  double l_fa = 0.27;                           // forearm [m], 0.05 .. 1 (the paper's 0.27)
  double step = 0.01;                           // cell edge [m], 0.002 .. 0.05
  Vec3 emu_base = model::SceneSpec{}.emu_base;  // [m]
  VecN tau_max;  // EMU joint torque limits [N m] (3); empty: the model's (peak, 48.5 N m)
};
void validate(const SupportMapSpec& spec);

// The sagittal plane through the shoulder (y = 0), cells of edge `step` with corners on multiples
// of it, over x, z in [-(l_ua + l_fa), l_ua + l_fa]. A cell is plotted when its centre is a wrist
// position the arm reaches with the elbow at swivel 0 (in the plane, below the line S-W) within
// the arm's joint ranges; elsewhere every map holds NaN. Maps are indexed [k nx + i] at
// (x[i], z[k]).
struct SupportMap {
  SupportMapSpec spec;
  std::vector<double> x, z;          // cell centres [m]
  std::vector<double> f_eq;          // |F_eq| [N], F_eq = support_force(S, E, W)
  std::vector<double> f_eq_x, f_eq_z;  // its components [N] (F_eq,y = 0 in the plane)
  std::vector<double> elbow_x, elbow_z;  // the elbow of the posture [m]
  // Where the EMU also reaches W (NaN elsewhere), with its peak torques:
  std::vector<double> emu_vertical;       // largest vertical force f(z) [N]
  std::vector<double> margin_vertical;    // f(z) - |F_eq,z| [N]
  std::vector<double> emu_along;          // largest force along F_eq, f(F_eq / |F_eq|) [N]
  std::vector<double> margin_along;       // f(F_eq / |F_eq|) - |F_eq| [N]
  VecN tau_max;                           // EMU torque limits used [N m] (3)
};
SupportMap arm_support_map(const SupportMapSpec& spec, const SupportForce& support_force);

}  // namespace armrehab::analysis
