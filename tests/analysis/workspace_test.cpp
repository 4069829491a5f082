// Workspaces and force capability against closed forms: a diagonal Jacobian, spheres and half
// spaces on the voxel grid, the unlimited chain's spherical shell; the ABLE's MuJoCo wrist
// Jacobian against finite differences of the closed-form chain; and the arm-support map against
// the law evaluated at its own postures.
#include "armrehab/analysis/workspace.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "armrehab/control/arm_weight.hpp"
#include "armrehab/model/chain_ik.hpp"
#include "armrehab/model/emu_kinematics.hpp"
#include "armrehab/model/robot_model.hpp"

namespace armrehab::analysis {
namespace {

Mat3N diagonal(double a, double b, double c) {
  Mat3N J = Mat3N::Zero(3, 3);
  J(0, 0) = a;
  J(1, 1) = b;
  J(2, 2) = c;
  return J;
}

VecN torques(double t1, double t2, double t3) {
  VecN t(3);
  t << t1, t2, t3;
  return t;
}

// J = diag(a, b, c): the joint torques for a force f d are (a d_x, b d_y, c d_z) f, so
// f(d) = min_i t_i / (J_ii |d_i|): vertical t3 / c; along x t1 / a; along (1, 1, 0)/sqrt 2,
// min(t1 / a, t2 / b) sqrt 2. Over horizontal directions f(t) = min(t1 / (a |cos t|),
// t2 / (b |sin t|)) >= min(t1 / a, t2 / b), with equality on an axis, and at most
// |(t1 / a, t2 / b)|, where both terms are equal.
TEST(ForceCapability, DiagonalJacobianMatchesTheClosedForm) {
  const Mat3N J = diagonal(0.5, 0.25, 0.8);
  const VecN t = torques(10, 4, 20);
  EXPECT_NEAR(force_capability(J, t, Vec3::UnitZ()), 20 / 0.8, 1e-12);
  EXPECT_NEAR(force_capability(J, t, -Vec3::UnitZ()), 20 / 0.8, 1e-12);
  EXPECT_NEAR(force_capability(J, t, Vec3(3, 0, 0)), 10 / 0.5, 1e-12);  // d is normalised
  EXPECT_NEAR(force_capability(J, t, Vec3(1, 1, 0)), std::min(20.0, 16.0) * std::sqrt(2.0),
              1e-12);
  const PlanarCapability h = horizontal_capability(J, t, 3600);
  EXPECT_NEAR(h.min, std::min(10 / 0.5, 4 / 0.25), 1e-3);
  EXPECT_GE(h.min, 16.0 - 1e-12);
  // The largest: both joints at their limits, the corner (t1 / a, t2 / b) of the force polygon.
  // Sampled, the corner is approached from below, to about f dt / 2.
  EXPECT_NEAR(h.max, std::hypot(20.0, 16.0), 0.02);
  EXPECT_LE(h.max, std::hypot(20.0, 16.0) + 1e-12);
}

// J = I, equal limits t: f(t) = t / max(|cos t|, |sin t|), whose mean over a quarter turn is
// (4 / pi) t integral_0^{pi/4} sec u du = (4 / pi) ln(1 + sqrt 2) t = 1.1222 t.
TEST(ForceCapability, MeanOverHorizontalDirectionsMatchesTheIntegral) {
  const PlanarCapability h = horizontal_capability(diagonal(1, 1, 1), torques(30, 30, 30), 3600);
  EXPECT_NEAR(h.mean, 4 / kPi * std::log(1 + std::sqrt(2.0)) * 30, 1e-4);
  EXPECT_NEAR(h.min, 30.0, 1e-3);
  EXPECT_NEAR(h.max, 30 * std::sqrt(2.0), 0.03);
  EXPECT_LE(h.max, 30 * std::sqrt(2.0) + 1e-12);
}

// For any J the returned force drives the most loaded joint exactly to its limit, and none past.
TEST(ForceCapability, SaturatesExactlyOneJointForRandomJacobians) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 3 + trial % 2;
    Mat3N J(3, n);
    VecN t(n);
    for (int i = 0; i < n; ++i) {
      J.col(i) = Vec3(u(rng), u(rng), u(rng));
      t[i] = 10 + 10 * u(rng);
    }
    const Vec3 d = Vec3(u(rng), u(rng), u(rng)).normalized();
    const double f = force_capability(J, t, d);
    const VecN tau = J.transpose() * d * f;
    EXPECT_NEAR((tau.cwiseAbs().array() / t.array()).maxCoeff(), 1.0, 1e-12);
  }
  // A redundant chain: a fourth joint that also carries vertical force limits it further.
  Mat3N J = Mat3N::Zero(3, 4);
  J.block<3, 3>(0, 0) = Mat3::Identity();
  J(2, 3) = 1.0;
  VecN t(4);
  t << 10, 10, 10, 4;
  EXPECT_NEAR(force_capability(J, t, Vec3::UnitZ()), 4.0, 1e-12);
}

TEST(ForceCapability, RejectsBadInput) {
  EXPECT_THROW(force_capability(diagonal(1, 1, 1), torques(1, 1, 1), Vec3::Zero()),
               std::invalid_argument);
  EXPECT_THROW(force_capability(diagonal(1, 1, 1), VecN::Ones(4), Vec3::UnitZ()),
               std::invalid_argument);
}

TEST(VoxelGrid, CornersLieOnMultiplesOfTheEdge) {
  const VoxelGrid g = make_grid(Vec3(-0.61, -0.3, -0.05), Vec3(0.5, 0.31, 0.2), 0.1);
  EXPECT_NEAR(g.lo.x(), -0.7, 1e-12);
  EXPECT_NEAR(g.lo.y(), -0.3, 1e-12);
  EXPECT_NEAR(g.lo.z(), -0.1, 1e-12);
  EXPECT_EQ(g.nx, 12);
  EXPECT_EQ(g.ny, 7);
  EXPECT_EQ(g.nz, 3);
  EXPECT_EQ(g.centre(g.index(3, 2, 1)), g.centre(3, 2, 1));
  EXPECT_THROW(make_grid(Vec3::Zero(), Vec3::Ones(), 0.0), std::invalid_argument);
  EXPECT_THROW(make_grid(Vec3::Ones(), Vec3::Zero(), 0.1), std::invalid_argument);
}

// Known answers: a cube half covered by a half space (exactly 1/2 on an aligned grid), and a
// ball covered by a smaller concentric ball, (r / R)^3 within the grid's resolution.
TEST(VoxelGrid, CoverageOfKnownShapes) {
  VoxelGrid cube = make_grid(Vec3::Zero(), Vec3::Ones(), 0.02);
  fill(cube, [](const Vec3&) { return true; });
  VoxelGrid half = cube;
  fill(half, [](const Vec3& p) { return p.x() < 0.5; });
  EXPECT_DOUBLE_EQ(coverage(cube, half), 0.5);
  EXPECT_NEAR(volume(cube), 1.0, 1e-9);

  VoxelGrid big = make_grid(Vec3::Constant(-0.6), Vec3::Constant(0.6), 0.01);
  VoxelGrid small = big;
  fill(big, [](const Vec3& p) { return p.norm() <= 0.5; });
  fill(small, [](const Vec3& p) { return p.norm() <= 0.3; });
  EXPECT_NEAR(coverage(big, small), std::pow(0.3 / 0.5, 3), 5e-3);
  EXPECT_NEAR(volume(big), 4.0 / 3.0 * kPi * 0.125, 2e-3);
  EXPECT_DOUBLE_EQ(coverage(small, big), 1.0);
  const Box b = *bounds(small);
  EXPECT_NEAR(b.lo.x(), -0.3, 0.011);
  EXPECT_NEAR(b.hi.z(), 0.3, 0.011);

  VoxelGrid empty = big;
  fill(empty, [](const Vec3&) { return false; });
  EXPECT_THROW(coverage(empty, big), std::invalid_argument);
  EXPECT_FALSE(bounds(empty).has_value());
  EXPECT_THROW(coverage(cube, big), std::invalid_argument);  // different grids
}

// A 0.4 x 0.2 x 0.2 m box fits in a 0.5 x 0.3 x 0.25 m block but not across it, and the largest
// scaled copy of a cube in a ball of radius R has edge 2 R / sqrt 3.
TEST(VoxelGrid, FitBoxFindsInscribedBoxes) {
  VoxelGrid g = make_grid(Vec3::Zero(), Vec3(1, 1, 1), 0.01);
  fill(g, [](const Vec3& p) { return p.x() < 0.5 && p.y() < 0.3 && p.z() < 0.25; });
  const std::optional<Box> b = fit_box(g, Vec3(0.4, 0.2, 0.2));
  ASSERT_TRUE(b.has_value());
  EXPECT_NEAR(b->size().x(), 0.4, 1e-9);
  EXPECT_FALSE(fit_box(g, Vec3(0.2, 0.4, 0.2)).has_value());
  EXPECT_NEAR(largest_box_scale(g, Vec3(0.5, 0.3, 0.25)), 1.0, 2e-3);

  VoxelGrid ball = make_grid(Vec3::Constant(-0.5), Vec3::Constant(0.5), 0.01);
  fill(ball, [](const Vec3& p) { return p.norm() <= 0.5; });
  EXPECT_NEAR(largest_box_scale(ball, Vec3::Ones()), 1.0 / std::sqrt(3.0), 0.02);
}

// With every joint unlimited, the wrist of a two-link arm reaches the spherical shell
// |l_ua - l_fa| <= |p| <= l_ua + l_fa, whatever the swivel.
TEST(ChainReach, UnlimitedChainReachesTheWholeShell) {
  ChainReach c;
  c.geometry = model::ChainGeometry{0.34, Vec3(0, 0, -0.27)};
  c.q_min = Vec4(-kPi, -kPi, -kPi, 0.0);
  c.q_max = Vec4(kPi, kPi, kPi, kPi);
  c.swivel_steps = 1;
  VoxelGrid g = make_grid(Vec3::Constant(-0.62), Vec3::Constant(0.62), 0.02);
  fill(g, [&](const Vec3& p) { return chain_reach(c, p).has_value(); });
  const double shell = 4.0 / 3.0 * kPi * (std::pow(0.61, 3) - std::pow(0.07, 3));
  EXPECT_NEAR(volume(g) / shell, 1.0, 0.02);
}

// Every configuration returned lies within the ranges and puts the wrist at p; points beyond the
// ranges are refused. A wrist overhead needs flexion beyond 90 deg: the second Euler branch.
TEST(ChainReach, ReturnsConfigurationsWithinTheRangesThatReachThePoint) {
  const ChainReach arm = arm_wrist_reach(0.34, 0.27);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-0.61, 0.61);
  int reached = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const std::optional<Vec4> q = chain_reach(arm, p);
    if (!q) continue;
    ++reached;
    EXPECT_TRUE(((q->array() >= arm.q_min.array() - 1e-12) &&
                 (q->array() <= arm.q_max.array() + 1e-12))
                    .all())
        << q->transpose();
    EXPECT_LT((model::chain_tip(arm.geometry, *q) - p).norm(), 1e-9);
  }
  EXPECT_GT(reached, 300);
  const std::optional<Vec4> up = chain_reach(arm, Vec3(0.1, -0.05, 0.55));
  ASSERT_TRUE(up.has_value());
  EXPECT_GT((*up)[1], kPi / 2);
  // The ABLE's flexion ends at 90 deg: it cannot.
  EXPECT_FALSE(chain_reach(able_wrist_reach(0.34, 0.27), Vec3(0.1, -0.05, 0.55)).has_value());
}

// The ABLE force capability uses MuJoCo's wrist-site Jacobian at the configuration the closed-form
// chain found; both must describe the same point: central differences of chain_tip().
TEST(AbleWorkspace, MujocoWristJacobianEqualsDifferencesOfTheClosedFormChain) {
  model::SceneSpec spec =
      model::make_scene(model::RobotKind::kAble, false, model::anthropometrics(75.0, 1.75));
  spec.able_l_ua = 0.34;
  spec.able_l_fa = 0.27;
  const model::RobotModel m = model::build_robot_model(model::ChainKind::kAble, spec);
  model::RobotData d = model::make_data(m);
  const model::ChainGeometry g{0.34, Vec3(0, 0, -0.27)};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    Vec4 q;
    for (int i = 0; i < 4; ++i) q[i] = m.q_min[i] + u(rng) * (m.q_max[i] - m.q_min[i]);
    model::set_configuration(m, d, VecN(q));
    EXPECT_LT((model::frame_position(m, d, m.site_wrist) - model::chain_tip(g, q)).norm(), 1e-12);
    const Mat3N J = model::frame_jacobian(m, d, m.site_wrist);
    const double h = 1e-6;
    for (int i = 0; i < 4; ++i) {
      Vec4 a = q, b = q;
      a[i] += h;
      b[i] -= h;
      const Vec3 fd = (model::chain_tip(g, a) - model::chain_tip(g, b)) / (2 * h);
      EXPECT_LT((J.col(i) - fd).norm(), 1e-8) << "joint " << i;
    }
  }
}

// A coarse run: every robot cell carries a Jacobian that the capability maps use, the usable set
// lies in both, EMU cells are reached by EMU configurations, and the ABLE (whose ranges lie
// inside the arm's) never reaches a wrist position the arm cannot.
TEST(Workspace, CoarseRunsAreConsistent) {
  for (const model::RobotKind robot : {model::RobotKind::kEmu, model::RobotKind::kAble}) {
    WorkspaceSpec spec;
    spec.robot = robot;
    spec.voxel = 0.06;
    spec.swivel_steps = 36;
    const Workspace w = analyse_workspace(spec);
    EXPECT_EQ(w.robot_cells.size(), count(w.robot));
    EXPECT_EQ(w.jacobian.size(), w.robot_cells.size());
    EXPECT_EQ(coverage(w.usable, w.robot), 1.0);
    EXPECT_EQ(coverage(w.usable, w.wrist), 1.0);
    EXPECT_GT(coverage(w.wrist, w.robot), 0.1);
    const CapabilityMaps c = capability_maps(w, w.tau_max);
    ASSERT_EQ(c.vertical.size(), w.robot_cells.size());
    for (std::size_t r = 0; r < c.vertical.size(); ++r) {
      EXPECT_LE(c.horizontal_min[r], c.horizontal_mean[r] + 1e-9);
      EXPECT_LE(c.horizontal_mean[r], c.horizontal_max[r] + 1e-9);
      EXPECT_GT(c.vertical[r], 0.0);
    }
    if (robot == model::RobotKind::kEmu) {
      EXPECT_NEAR(w.tau_max[0], model::emu::kPeakTorque, 1e-12);
      for (std::size_t r = 0; r < w.robot_cells.size(); r += 97) {
        const Vec3 p = w.robot.centre(w.robot_cells[r]);
        const Vec3 q = *emu_reach(spec.emu_base, p);
        EXPECT_LT((spec.emu_base + model::emu::forward(q) - p).norm(), 1e-9);
      }
    } else {
      EXPECT_EQ(coverage(w.robot, w.wrist), 1.0);
      EXPECT_LT(w.robot_origin.norm(), 1e-12);
    }
  }
  WorkspaceSpec bad;
  bad.l_ua = 0.1;
  EXPECT_THROW(analyse_workspace(bad), std::invalid_argument);
}

TEST(Stats, MeanExtremesMedianAndExcludedValues) {
  const Stats s = stats({3.0, 1.0, INFINITY, 4.0, 2.0, NAN});
  EXPECT_EQ(s.n, 4u);
  EXPECT_EQ(s.excluded, 2u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(stats({5.0, 1.0, 3.0}).median, 3.0);
}

// Each plotted cell holds eq. 3 at its own posture (elbow in the plane, below S-W, segments of
// the right lengths), and the margins are the capability less the requirement.
TEST(SupportMap, CellsHoldTheLawAtTheirPostureAndTheMargins) {
  SupportMapSpec spec;
  spec.step = 0.02;
  const control::ArmWeightParams weight = control::paper_arm_weight_params();
  const SupportForce law = [&](const Vec3& S, const Vec3& E, const Vec3& W) {
    return control::equivalent_wrist_force(weight, S, E, W);
  };
  const SupportMap m = arm_support_map(spec, law);
  const std::size_t nx = m.x.size();
  int plotted = 0, reached = 0;
  for (std::size_t c = 0; c < m.f_eq.size(); ++c) {
    if (!std::isfinite(m.f_eq[c])) continue;
    ++plotted;
    const Vec3 W(m.x[c % nx], 0, m.z[c / nx]);
    const Vec3 E(m.elbow_x[c], 0, m.elbow_z[c]);
    EXPECT_NEAR(E.norm(), 0.34, 1e-9);
    EXPECT_NEAR((W - E).norm(), 0.27, 1e-9);
    // Below the line S-W: E on the side of the downward vertical made normal to SW.
    const Vec3 n = W.normalized();
    EXPECT_GE(E.dot(Vec3(0, 0, -1) + n.z() * n), -1e-9) << W.transpose();
    const Vec3 F = control::equivalent_wrist_force(weight, Vec3::Zero(), E, W);
    EXPECT_NEAR(m.f_eq[c], F.norm(), 1e-12);
    EXPECT_NEAR(m.f_eq_z[c], F.z(), 1e-12);
    if (!std::isfinite(m.emu_vertical[c])) continue;
    ++reached;
    EXPECT_NEAR(m.margin_vertical[c], m.emu_vertical[c] - std::abs(F.z()), 1e-12);
    EXPECT_NEAR(m.margin_along[c], m.emu_along[c] - F.norm(), 1e-12);
  }
  EXPECT_GT(plotted, 1000);
  EXPECT_GT(reached, 500);
  // Twice the torque, twice the force.
  SupportMapSpec twice = spec;
  twice.tau_max = 2 * m.tau_max;
  const SupportMap m2 = arm_support_map(twice, law);
  EXPECT_THROW(arm_support_map(spec, SupportForce{}), std::invalid_argument);
  for (std::size_t c = 0; c < m.f_eq.size(); ++c) {
    if (std::isfinite(m.emu_vertical[c])) {
      EXPECT_NEAR(m2.emu_vertical[c], 2 * m.emu_vertical[c], 1e-9);
    }
  }
}

}  // namespace
}  // namespace armrehab::analysis
