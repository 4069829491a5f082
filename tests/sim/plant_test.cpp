#include "armrehab/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "armrehab/model/robot_model.hpp"

namespace armrehab::sim {
namespace {

using model::RobotKind;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

PlantConfig config_for(RobotKind robot, bool with_arm) {
  PlantConfig c;
  c.scene = model::make_scene(robot, with_arm, model::anthropometrics(75, 1.75));
  return c;
}

Vec4 deg4(double a, double b, double c, double d) {
  return Vec4(deg2rad(a), deg2rad(b), deg2rad(c), deg2rad(d));
}

// Arm postures inside the ABLE's ranges whose wrist the EMU can reach.
std::vector<Vec4> aligned_postures() {
  return {deg4(20, 30, 10, 60), deg4(35, 20, 25, 40), deg4(10, 30, 0, 90)};
}

Mat3 site_rotation(const mjData* d, int site) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = d->site_xmat[9 * site + 3 * i + j];
  return r;
}

Vec3 site_position(const mjData* d, int site) {
  return Vec3(d->site_xpos[3 * site], d->site_xpos[3 * site + 1], d->site_xpos[3 * site + 2]);
}

// Robot-site / arm-site pairs of the scene's cuffs.
std::vector<std::pair<std::string, std::string>> cuff_sites(RobotKind robot) {
  if (robot == RobotKind::kAble) {
    return {{"able_cuff_ua", "arm_cuff_ua"}, {"able_cuff_fa", "arm_cuff_fa"}};
  }
  return {{"emu_splint", "arm_wrist"}};
}

mjModel* mutable_model(Plant& plant) { return const_cast<mjModel*>(plant.model()); }

class CoupledPlant : public ::testing::TestWithParam<RobotKind> {};

TEST_P(CoupledPlant, ResetAlignedPutsEveryCuffPairAtTheSamePose) {
  Plant plant(config_for(GetParam(), true));
  const mjModel* m = plant.model();
  for (const Vec4& q_arm : aligned_postures()) {
    plant.reset_aligned(q_arm);
    const mjData* d = plant.data();
    for (const auto& [robot_site, arm_site] : cuff_sites(GetParam())) {
      const int r = mj_name2id(m, mjOBJ_SITE, robot_site.c_str());
      const int a = mj_name2id(m, mjOBJ_SITE, arm_site.c_str());
      ASSERT_GE(r, 0);
      ASSERT_GE(a, 0);
      const Vec3 dp = site_position(d, r) - site_position(d, a);
      EXPECT_LT(dp.norm(), 1e-9) << robot_site << " at q_arm " << q_arm.transpose();
      const Mat3 dr = site_rotation(d, r).transpose() * site_rotation(d, a);
      EXPECT_LT((dr - Mat3::Identity()).norm(), 1e-9) << robot_site;
    }
    // The arm is where it was asked to be, at rest.
    for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(plant.output().q_arm[k], q_arm[k]);
    EXPECT_EQ(plant.output().dq_arm, Vec4::Zero());
    EXPECT_EQ(plant.output().t, 0.0);
  }
}

// Without gravity and arm springs, and with zero torques, an aligned rest is an equilibrium: the
// cuffs stay unloaded.
TEST_P(CoupledPlant, CuffForcesStayZeroAtAlignedRestWithoutGravity) {
  PlantConfig config = config_for(GetParam(), true);
  config.scene.arm_passive_stiffness = 0.0;  // the arm's springs pull towards the hanging posture
  Plant plant(config);
  mutable_model(plant)->opt.disableflags |= mjDSBL_GRAVITY;
  const VecN zero_robot = VecN::Zero(plant.n_robot());
  for (const Vec4& q_arm : aligned_postures()) {
    plant.reset_aligned(q_arm);
    double worst_force = 0.0, worst_torque = 0.0;
    for (int i = 0; i < 1000; ++i) {
      ASSERT_EQ(plant.step(zero_robot, Vec4::Zero()), StepStatus::kOk);
      for (int k = 0; k < plant.output().n_cuffs; ++k) {
        worst_force = std::max(worst_force, plant.output().cuff[k].force.norm());
        worst_torque = std::max(worst_torque, plant.output().cuff[k].torque.norm());
      }
    }
    EXPECT_LT(worst_force, 1e-6) << "q_arm " << q_arm.transpose();
    EXPECT_LT(worst_torque, 1e-6) << "q_arm " << q_arm.transpose();
    EXPECT_EQ(plant.output().n_cuffs, GetParam() == RobotKind::kAble ? 2 : 1);
  }
}

TEST_P(CoupledPlant, CuffForceIsTheSpringAcrossTheSiteGap) {
  PlantConfig config = config_for(GetParam(), true);
  Plant plant(config);
  const mjModel* m = plant.model();
  plant.reset_aligned(aligned_postures()[0]);
  // Displace the arm's elbow by a small angle and take one step: the cuff force is the spring
  // k (p_R - p_A) at the displaced sites (velocities are zero).
  VecN q_robot = plant.output().q_true;
  Vec4 q_arm = aligned_postures()[0];
  q_arm[3] += 0.01;
  plant.reset(q_robot, plant.output().q_wrist, q_arm);
  const auto [robot_site, arm_site] = cuff_sites(GetParam()).back();
  const int r = mj_name2id(m, mjOBJ_SITE, robot_site.c_str());
  const int a = mj_name2id(m, mjOBJ_SITE, arm_site.c_str());
  const Vec3 gap = site_position(plant.data(), r) - site_position(plant.data(), a);
  ASSERT_GT(gap.norm(), 1e-3);
  plant.step(VecN::Zero(plant.n_robot()), Vec4::Zero());
  const double k = GetParam() == RobotKind::kAble ? config.scene.cuff_fa.k_lin
                                                  : config.scene.splint.k_lin;
  const Vec3 f = plant.output().cuff[plant.output().n_cuffs - 1].force;
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f[i], k * gap[i], 1e-9 * k);
}

TEST_P(CoupledPlant, StepDoesNotAllocate) {
  Plant plant(config_for(GetParam(), true));
  plant.reset_aligned(aligned_postures()[0]);
  VecN tau = VecN::Zero(plant.n_robot());
  tau[0] = 1.0;
  const Vec4 tau_arm(0.1, -0.1, 0.0, 0.2);
  long allocations = 0;
  {
    armrehab::testing::AllocationScope scope;
    for (int i = 0; i < 1000; ++i) plant.step(tau, tau_arm);
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0);
  // Control: the counter does see MuJoCo's allocations in this program.
  armrehab::testing::AllocationScope scope;
  model::MjDataPtr scratch(mj_makeData(plant.model()));
  EXPECT_GT(scope.count(), 0);
}

// Reset starts the same run again: same state and, on the EMU, the same potentiometer noise.
TEST_P(CoupledPlant, ResetReplaysTheSameRun) {
  Plant plant(config_for(GetParam(), true));
  const VecN tau = VecN::Constant(plant.n_robot(), 0.5);
  std::vector<PlantOutput> first;
  plant.reset_aligned(aligned_postures()[1]);
  for (int i = 0; i < 200; ++i) {
    plant.step(tau, Vec4::Zero());
    first.push_back(plant.output());
  }
  plant.reset_aligned(aligned_postures()[1]);
  for (int i = 0; i < 200; ++i) {
    plant.step(tau, Vec4::Zero());
    ASSERT_EQ(plant.output().q_true, first[i].q_true) << "step " << i;
    ASSERT_EQ(plant.output().q_pot, first[i].q_pot) << "step " << i;
    ASSERT_EQ(plant.output().q_arm, first[i].q_arm) << "step " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Robots, CoupledPlant, ::testing::Values(RobotKind::kAble, RobotKind::kEmu),
                         [](const ::testing::TestParamInfo<RobotKind>& info) {
                           return std::string(model::to_string(info.param));
                         });

// With gravity, the ABLE holding itself and the arm holding itself (each with the gravity torque
// of its own controller-side model, compiled from the same MJCF) leaves the cuffs unloaded.
TEST(Plant, AbleAndArmEachHoldingTheirOwnWeightLeaveTheCuffsUnloaded) {
  PlantConfig config = config_for(RobotKind::kAble, true);
  config.scene.arm_passive_stiffness = 0.0;
  Plant plant(config);
  const model::RobotModel able = model::build_robot_model(model::ChainKind::kAble, config.scene);
  const model::RobotModel arm = model::build_robot_model(model::ChainKind::kArm, config.scene);
  model::RobotData able_d = model::make_data(able), arm_d = model::make_data(arm);
  const Vec4 q_arm = aligned_postures()[0];
  plant.reset_aligned(q_arm);
  model::set_configuration(able, able_d, VecN(q_arm));
  model::set_configuration(arm, arm_d, VecN(q_arm));
  const VecN g_able = model::gravity(able, able_d);
  const Vec4 g_arm = model::gravity(arm, arm_d);
  ASSERT_GT(g_able.norm(), 1.0);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    plant.step(g_able, g_arm);
    for (int k = 0; k < 2; ++k) worst = std::max(worst, plant.output().cuff[k].force.norm());
  }
  EXPECT_LT(worst, 1e-6);
  EXPECT_LT((plant.output().q_arm - q_arm).norm(), 1e-9);
}

// Energy of a passive, frictionless, undamped plant. MuJoCo's Euler integrator is semi-implicit
// (velocity first, then position with the new velocity), a symplectic scheme whose energy error
// oscillates with amplitude O(dt) instead of drifting.
double max_energy_error(Plant& plant, long steps, double* max_kinetic) {
  mjModel* m = mutable_model(plant);
  for (int v = 0; v < m->nv; ++v) {
    m->dof_damping[v] = 0.0;
    m->dof_frictionloss[v] = 0.0;
  }
  for (int j = 0; j < m->njnt; ++j) m->jnt_stiffness[j] = 0.0;
  for (int t = 0; t < m->ntendon; ++t) {
    m->tendon_damping[t] = 0.0;
    m->tendon_frictionloss[t] = 0.0;
    m->tendon_stiffness[t] = 0.0;
  }
  m->opt.enableflags |= mjENBL_ENERGY;
  // The swing must not reach a stop: a limit constraint would take energy out.
  m->opt.disableflags |= mjDSBL_LIMIT;
  const VecN zero_robot = VecN::Zero(plant.n_robot());
  const mjData* d = plant.data();
  double e0 = 0.0, worst = 0.0, t_max = 0.0;
  for (long i = 0; i < steps; ++i) {
    plant.step(zero_robot, Vec4::Zero());
    // mj_step1 computes the energy of the state at the start of the step.
    const double e = d->energy[0] + d->energy[1];
    if (i == 0) e0 = e;
    worst = std::max(worst, std::abs(e - e0));
    t_max = std::max(t_max, d->energy[1]);
  }
  *max_kinetic = t_max;
  return worst;
}

struct EnergyCase {
  const char* label;
  RobotKind robot;
  bool with_arm;
};

class PassivePlant : public ::testing::TestWithParam<EnergyCase> {};

// Bound: 0.5 % of the largest kinetic energy of the swing over 1 s (10000 steps of 1e-4 s).
// Measured: arm 0.21 %, ABLE 0.044 %, EMU 0.073 %; each halves with the time step (first order).
// The EMU's wrist starts near its rest: with large initial wrist angles its 1e-5 kg m^2 gimbals
// whip late in the swing and the error grows to about 0.6 %.
TEST_P(PassivePlant, ConservesEnergyWithoutDampingOrFriction) {
  Plant plant(config_for(GetParam().robot, GetParam().with_arm));
  // Released from rest away from the hanging posture.
  switch (GetParam().robot) {
    case RobotKind::kEmu:
      plant.reset(VecN(Vec3(deg2rad(20), deg2rad(30), deg2rad(50))), Vec3(0.1, 0.1, 0.1),
                  Vec4::Zero());
      break;
    case RobotKind::kAble:
      plant.reset(VecN(deg4(30, 40, 10, 50)), Vec3::Zero(), Vec4::Zero());
      break;
    case RobotKind::kNone:
      plant.reset(VecN::Zero(0), Vec3::Zero(), deg4(30, 40, 10, 50));
      break;
  }
  double t_max = 0.0;
  const double err = max_energy_error(plant, 10000, &t_max);
  std::printf("[ energy   ] %s: max |E(t) - E(0)| = %.3e J, max kinetic %.3e J, ratio %.3e\n",
              GetParam().label, err, t_max, err / t_max);
  RecordProperty("max_energy_error_J", std::to_string(err));
  RecordProperty("max_kinetic_J", std::to_string(t_max));
  ASSERT_GT(t_max, 0.05);  // it did swing
  EXPECT_LT(err, 5e-3 * t_max);
}

INSTANTIATE_TEST_SUITE_P(Scenes, PassivePlant,
                         ::testing::Values(EnergyCase{"arm", RobotKind::kNone, true},
                                           EnergyCase{"able", RobotKind::kAble, false},
                                           EnergyCase{"emu", RobotKind::kEmu, false}),
                         [](const ::testing::TestParamInfo<EnergyCase>& info) {
                           return std::string(info.param.label);
                         });

TEST(Plant, SameSeedGivesBitIdenticalOutputs) {
  PlantConfig config = config_for(RobotKind::kEmu, true);
  config.seed = 42;
  Plant a(config), b(config);
  a.reset_aligned(aligned_postures()[0]);
  b.reset_aligned(aligned_postures()[0]);
  for (int i = 0; i < 500; ++i) {
    const double t = i * a.dt();
    const VecN tau = VecN(Vec3(std::sin(5 * t), std::cos(3 * t), 0.5));
    a.step(tau, Vec4::Zero());
    b.step(tau, Vec4::Zero());
    const PlantOutput &oa = a.output(), &ob = b.output();
    ASSERT_EQ(std::memcmp(oa.q_pot.data(), ob.q_pot.data(), sizeof(double) * 6), 0) << i;
    ASSERT_EQ(std::memcmp(oa.q_enc.data(), ob.q_enc.data(), sizeof(double) * 3), 0) << i;
    ASSERT_EQ(std::memcmp(oa.dq.data(), ob.dq.data(), sizeof(double) * 3), 0) << i;
    ASSERT_EQ(std::memcmp(oa.q_true.data(), ob.q_true.data(), sizeof(double) * 3), 0) << i;
    ASSERT_EQ(std::memcmp(oa.q_arm.data(), ob.q_arm.data(), sizeof(double) * 4), 0) << i;
  }
}

// The noise is in the sensor only: a different seed changes q_pot but not the motion.
TEST(Plant, DifferentSeedsGiveDifferentPotentiometerNoiseOnTheSameMotion) {
  PlantConfig config = config_for(RobotKind::kEmu, true);
  config.seed = 1;
  Plant a(config);
  config.seed = 2;
  Plant b(config);
  a.reset_aligned(aligned_postures()[0]);
  b.reset_aligned(aligned_postures()[0]);
  const VecN tau = VecN(Vec3(0.5, -0.5, 0.5));
  int differ = 0;
  const int steps = 200;
  for (int i = 0; i < steps; ++i) {
    a.step(tau, Vec4::Zero());
    b.step(tau, Vec4::Zero());
    ASSERT_EQ(a.output().q_true, b.output().q_true);
    if (a.output().q_pot != b.output().q_pot) ++differ;
  }
  // 0.1 deg noise against 0.083 deg steps: nearly every sample of six channels differs.
  EXPECT_GT(differ, steps * 9 / 10);
}

TEST(Plant, PotentiometersAreNoisyAroundTheTruth) {
  PlantConfig config = config_for(RobotKind::kEmu, true);
  Plant plant(config);
  plant.reset_aligned(aligned_postures()[0]);
  const double res = config.sensors.pot_resolution;
  double sum = 0.0, sum2 = 0.0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    plant.step(VecN::Zero(3), Vec4::Zero());
    const PlantOutput& o = plant.output();
    for (int k = 0; k < 6; ++k) {
      const double truth = k < 3 ? o.q_true[k] : o.q_wrist[k - 3];
      const double counts = o.q_pot[k] / res;
      EXPECT_NEAR(counts, std::round(counts), 1e-6);
      sum += o.q_pot[k] - truth;
      sum2 += (o.q_pot[k] - truth) * (o.q_pot[k] - truth);
    }
  }
  const double mean = sum / (6 * n), sd = std::sqrt(sum2 / (6 * n) - mean * mean);
  // Noise 0.1 deg and a uniform rounding error of 0.083 deg / sqrt(12): sd about 0.103 deg.
  EXPECT_NEAR(rad2deg(sd), std::hypot(0.10, (340.0 / 4096.0) / std::sqrt(12.0)), 0.01);
  EXPECT_LT(std::abs(rad2deg(mean)), 0.01);
}

struct EncoderCase {
  const char* label;
  RobotKind robot;
  double reduction;
};

class Encoders : public ::testing::TestWithParam<EncoderCase> {};

TEST_P(Encoders, QuantiseToOneCountOfTenThousandPerMotorTurn) {
  Plant plant(config_for(GetParam().robot, true));
  const double count = 2.0 * kPi / (10000.0 * GetParam().reduction);
  plant.reset_aligned(aligned_postures()[0]);
  VecN tau = VecN::Zero(plant.n_robot());
  for (int i = 0; i < 2000; ++i) {
    for (int k = 0; k < plant.n_robot(); ++k) tau[k] = 2.0 * std::sin(7.0 * i * plant.dt() + k);
    plant.step(tau, Vec4::Zero());
    const PlantOutput& o = plant.output();
    for (int k = 0; k < plant.n_robot(); ++k) {
      const double counts = o.q_enc[k] / count;
      ASSERT_NEAR(counts, std::round(counts), 1e-6) << "joint " << k << " step " << i;
      ASSERT_LE(std::abs(o.q_enc[k] - o.q_true[k]), 0.5 * count * (1 + 1e-9))
          << "joint " << k << " step " << i;
    }
  }
  // It moved through many counts.
  EXPECT_GT(std::abs(plant.output().q_true[0] - aligned_postures()[0][0]), 100 * count);
}

INSTANTIATE_TEST_SUITE_P(Robots, Encoders,
                         ::testing::Values(EncoderCase{"able", RobotKind::kAble, 40.0},
                                           EncoderCase{"emu", RobotKind::kEmu, 300.0 / 13.0}),
                         [](const ::testing::TestParamInfo<EncoderCase>& info) {
                           return std::string(info.param.label);
                         });

// Constant torque without gravity: a steady acceleration, which the 200 Hz filter follows with a
// lag of about a / (2 pi 200).
TEST(Plant, VelocityEstimateFollowsTheTrueVelocity) {
  Plant plant(config_for(RobotKind::kAble, true));
  mutable_model(plant)->opt.disableflags |= mjDSBL_GRAVITY;
  plant.reset_aligned(aligned_postures()[0]);
  const VecN tau = VecN(Vec4(3.0, 0, 0, 0));
  for (int i = 0; i < 3000; ++i) plant.step(tau, Vec4::Zero());
  const PlantOutput& o = plant.output();
  ASSERT_GT(std::abs(o.dq_true[0]), 0.2);
  EXPECT_NEAR(o.dq[0], o.dq_true[0], 0.05 * std::abs(o.dq_true[0]));
}

TEST(Plant, TorqueAboveTheLimitIsSaturatedAndCounted) {
  Plant plant(config_for(RobotKind::kAble, true));
  const Vec4 limit(18, 18, 13, 13);
  for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(plant.torque_limit()[k], limit[k]);
  plant.reset_aligned(aligned_postures()[0]);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(plant.step(VecN::Constant(4, 100.0), Vec4::Zero()), StepStatus::kOk);
    for (int k = 0; k < 4; ++k) {
      EXPECT_DOUBLE_EQ(plant.output().tau[k], limit[k]);
      // What MuJoCo applied.
      const int a = mj_name2id(plant.model(), mjOBJ_ACTUATOR, ("able_j" + std::to_string(k + 1)).c_str());
      EXPECT_DOUBLE_EQ(plant.data()->actuator_force[a], limit[k]);
    }
  }
  EXPECT_EQ(plant.saturated_steps(), 5);
  plant.step(VecN(Vec4(-100.0, 0, 0, 0)), Vec4::Zero());
  EXPECT_DOUBLE_EQ(plant.output().tau[0], -18.0);
  EXPECT_EQ(plant.saturated_steps(), 6);
  // Inside the limits: passed through, not counted.
  plant.step(VecN(Vec4(17.0, -17.0, 12.0, -12.0)), Vec4::Zero());
  EXPECT_DOUBLE_EQ(plant.output().tau[1], -17.0);
  EXPECT_EQ(plant.saturated_steps(), 6);
  EXPECT_EQ(plant.non_finite_inputs(), 0);
  plant.reset_aligned(aligned_postures()[0]);
  EXPECT_EQ(plant.saturated_steps(), 0);
}

TEST(Plant, EmuTorqueSaturatesAtPeakTorque) {
  Plant plant(config_for(RobotKind::kEmu, true));
  plant.reset_aligned(aligned_postures()[0]);
  plant.step(VecN(Vec3(100.0, -100.0, 100.0)), Vec4::Zero());
  EXPECT_DOUBLE_EQ(plant.output().tau[0], 48.5);
  EXPECT_DOUBLE_EQ(plant.output().tau[1], -48.5);
  EXPECT_DOUBLE_EQ(plant.output().tau[2], 48.5);
  EXPECT_EQ(plant.saturated_steps(), 1);
}

TEST(Plant, NonFiniteTorqueIsReplacedByZeroAndCounted) {
  Plant plant(config_for(RobotKind::kAble, true));
  plant.reset_aligned(aligned_postures()[0]);
  EXPECT_EQ(plant.step(VecN(Vec4(1.0, kNan, 2.0, 0.0)), Vec4::Zero()),
            StepStatus::kNonFiniteInput);
  EXPECT_DOUBLE_EQ(plant.output().tau[0], 1.0);
  EXPECT_DOUBLE_EQ(plant.output().tau[1], 0.0);
  EXPECT_DOUBLE_EQ(plant.output().tau[2], 2.0);
  EXPECT_EQ(plant.non_finite_inputs(), 1);
  EXPECT_EQ(plant.step(VecN(Vec4(std::numeric_limits<double>::infinity(), 0, 0, 0)), Vec4::Zero()),
            StepStatus::kNonFiniteInput);
  EXPECT_DOUBLE_EQ(plant.output().tau[0], 0.0);
  EXPECT_EQ(plant.saturated_steps(), 0);  // infinity is no command, not a saturated one
  EXPECT_EQ(plant.step(VecN::Zero(4), Vec4(0, 0, kNan, 0)), StepStatus::kNonFiniteInput);
  EXPECT_EQ(plant.non_finite_inputs(), 3);
  EXPECT_TRUE(plant.output().q_arm.allFinite());
  EXPECT_TRUE(plant.output().q_true.allFinite());
  EXPECT_EQ(plant.step(VecN::Zero(4), Vec4::Zero()), StepStatus::kOk);
  EXPECT_EQ(plant.non_finite_inputs(), 3);
}

TEST(Plant, ResetRejectsBadStateAndUnreachablePostures) {
  Plant able(config_for(RobotKind::kAble, true));
  EXPECT_THROW(able.reset(VecN::Zero(3), Vec3::Zero(), Vec4::Zero()), std::invalid_argument);
  EXPECT_THROW(able.reset(VecN(Vec4(0, kNan, 0, 0)), Vec3::Zero(), Vec4::Zero()),
               std::invalid_argument);
  // Abduction 120 deg is outside the ABLE's [-10, 100].
  EXPECT_THROW(able.reset_aligned(deg4(120, 0, 0, 30)), std::invalid_argument);
  Plant alone(config_for(RobotKind::kAble, false));
  EXPECT_THROW(alone.reset_aligned(deg4(20, 30, 10, 60)), std::invalid_argument);
}

TEST(EulerZyx, DecomposesRzRyRx) {
  const Vec3 abc(0.3, -0.7, 1.1);
  const Mat3 r = (Eigen::AngleAxisd(abc[0], Vec3::UnitZ()) * Eigen::AngleAxisd(abc[1], Vec3::UnitY()) *
                  Eigen::AngleAxisd(abc[2], Vec3::UnitX()))
                     .toRotationMatrix();
  const Vec3 got = euler_zyx(r);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], abc[k], 1e-12);
}

// Runs a coupled scene for 1 s at time step dt: each side holds its own weight through its
// controller-side model's gravity torque, and the robot adds a smooth cosine torque
// tau_i = 2 N m cos(2 pi (1 + i / 2) Hz t), which moves it by up to 45 degrees without reaching
// a stop.
struct Final {
  VecN q;
  Vec4 q_arm;
};
Final run_smooth(RobotKind robot, double dt) {
  PlantConfig config = config_for(robot, true);
  config.scene.timestep = dt;
  Plant plant(config);
  const model::ChainKind chain = robot == RobotKind::kAble ? model::ChainKind::kAble
                                                           : model::ChainKind::kEmu;
  const model::RobotModel rm = model::build_robot_model(chain, config.scene);
  const model::RobotModel arm = model::build_robot_model(model::ChainKind::kArm, config.scene);
  model::RobotData rd = model::make_data(rm), ad = model::make_data(arm);
  plant.reset_aligned(aligned_postures()[0]);
  const int n = plant.n_robot();
  const long steps = std::lround(1.0 / dt);
  VecN tau(n);
  double margin = kPi;  // closest approach to a stop [rad]
  for (long i = 0; i < steps; ++i) {
    const double t = i * dt;
    const PlantOutput& o = plant.output();
    if (rm.n_passive > 0) model::set_passive(rm, rd, VecN(o.q_wrist));
    model::set_configuration(rm, rd, o.q_true);
    model::set_configuration(arm, ad, VecN(o.q_arm));
    const VecN& g = model::gravity(rm, rd);
    for (int k = 0; k < n; ++k) tau[k] = g[k] + 2.0 * std::cos(2.0 * kPi * (1.0 + 0.5 * k) * t);
    const Vec4 g_arm = model::gravity(arm, ad);
    EXPECT_EQ(plant.step(tau, g_arm), StepStatus::kOk);
    for (int k = 0; k < n; ++k) {
      margin = std::min({margin, plant.output().q_true[k] - rm.q_min[k],
                         rm.q_max[k] - plant.output().q_true[k]});
    }
  }
  // Clear of the stops, where a limit constraint would make the motion non-smooth.
  EXPECT_GT(margin, deg2rad(2));
  EXPECT_NEAR(plant.output().t, 1.0, 1e-9);
  return {plant.output().q_true, plant.output().q_arm};
}

// Measured differences (largest joint, robot and arm): ABLE + arm 7.8e-5 and 4.5e-5 rad, EMU + arm
// 1.1e-4 and 9.6e-5 rad. Halving again (5e-5 vs 2.5e-5) halves them: the integrator is first
// order, so the error of the 1e-4 s run itself is about twice these.
struct ConvergenceCase {
  const char* label;
  RobotKind robot;
  double bound;  // on the largest final joint angle difference [rad]
};

class TimeStep : public ::testing::TestWithParam<ConvergenceCase> {};

TEST_P(TimeStep, HalvingTheStepChangesTheFinalAnglesByLessThanTheBound) {
  const Final coarse = run_smooth(GetParam().robot, 1e-4);
  const Final fine = run_smooth(GetParam().robot, 5e-5);
  const double robot_diff = (coarse.q - fine.q).cwiseAbs().maxCoeff();
  const double arm_diff = (coarse.q_arm - fine.q_arm).cwiseAbs().maxCoeff();
  std::printf("[ dt       ] %s: after 1 s, dt 1e-4 vs 5e-5: max |q_robot diff| = %.3e rad, "
              "max |q_arm diff| = %.3e rad\n",
              GetParam().label, robot_diff, arm_diff);
  RecordProperty("max_robot_angle_difference_rad", std::to_string(robot_diff));
  RecordProperty("max_arm_angle_difference_rad", std::to_string(arm_diff));
  EXPECT_LT(robot_diff, GetParam().bound);
  EXPECT_LT(arm_diff, GetParam().bound);
}

INSTANTIATE_TEST_SUITE_P(Scenes, TimeStep,
                         ::testing::Values(ConvergenceCase{"able_arm", RobotKind::kAble, 1e-3},
                                           ConvergenceCase{"emu_arm", RobotKind::kEmu, 1e-3}),
                         [](const ::testing::TestParamInfo<ConvergenceCase>& info) {
                           return std::string(info.param.label);
                         });

}  // namespace
}  // namespace armrehab::sim

namespace armrehab::sim {
namespace {

// Strapping at reset: a 2 cm misaligned exoskeleton starts without preload when strapped where
// the arm sits, and with the cuff spring's k |offset| otherwise.
TEST(PlantCuffs, StrapAtResetRemovesThePreloadOfAMisalignment) {
  const model::Anthropometrics a = model::anthropometrics(75, 1.75);
  const Vec4 q0(0.1, 0.4, 0.1, 1.0);
  double force[2];
  for (int strap = 0; strap < 2; ++strap) {
    PlantConfig pc;
    pc.scene = model::make_scene(model::RobotKind::kAble, true, a);
    pc.scene.able_misalignment = Vec3(0, 0, 0.02);
    pc.scene.strap_at_reset = strap == 1;
    Plant plant(pc);
    plant.reset_aligned(q0);
    const VecN zero = VecN::Zero(plant.n_robot());
    plant.step(zero, Vec4::Zero());
    force[strap] = plant.output().cuff[0].force.norm();
  }
  // Unstrapped: the upper-arm cuff spring stretched by the 2 cm offset (k = 2000 N/m: 40 N).
  EXPECT_NEAR(force[0], 2000.0 * 0.02, 2.0);
  EXPECT_LT(force[1], 0.05);
}

}  // namespace
}  // namespace armrehab::sim

namespace armrehab::sim {
namespace {

// The cuffs' wrenches and their joint forces, against MuJoCo's dense site Jacobians (mj_jacSite)
// at a moving, misaligned state: F = k gap + d (J_R - J_A) dq, qfrc = sum (J_A - J_R)' [F; tau].
// Unstrapped, so the rest offset is zero; with the girdle, so the arm's chain has its slides.
class CuffJacobians : public ::testing::TestWithParam<RobotKind> {};

TEST_P(CuffJacobians, WrenchesAndJointForcesAreThoseOfMuJoCosDenseJacobians) {
  PlantConfig config = config_for(GetParam(), true);
  config.scene.shoulder = model::ShoulderModel::kRhythm;
  config.scene.strap_at_reset = false;
  config.sensors.pot_noise = 0.0;
  Plant plant(config);
  const mjModel* m = plant.model();
  const int nv = m->nv;
  plant.reset_aligned(aligned_postures()[1]);
  // Move: a few hundred steps under a torque that shakes the robot against the arm.
  VecN tau = VecN::Zero(plant.n_robot());
  for (int i = 0; i < 300; ++i) {
    for (int j = 0; j < plant.n_robot(); ++j) tau[j] = 2.0 * std::sin(0.05 * i + j);
    plant.step(tau, Vec4(0.3, -0.2, 0.1, 0.4));
  }
  // The state the next step's cuffs see: mj_step1 of a copy.
  model::MjDataPtr copy(mj_makeData(m));
  mj_copyData(copy.get(), m, plant.data());
  mj_step1(m, copy.get());
  plant.step(VecN::Zero(plant.n_robot()), Vec4::Zero());
  const auto pairs = cuff_sites(GetParam());
  std::vector<double> jr(6 * nv), ja(6 * nv);
  Eigen::VectorXd qfrc = Eigen::VectorXd::Zero(nv);
  for (size_t k = 0; k < pairs.size(); ++k) {
    const int r = mj_name2id(m, mjOBJ_SITE, pairs[k].first.c_str());
    const int a = mj_name2id(m, mjOBJ_SITE, pairs[k].second.c_str());
    mj_jacSite(m, copy.get(), jr.data(), jr.data() + 3 * nv, r);
    mj_jacSite(m, copy.get(), ja.data(), ja.data() + 3 * nv, a);
    Eigen::Matrix<double, 6, 1> dv = Eigen::Matrix<double, 6, 1>::Zero();
    for (int row = 0; row < 6; ++row)
      for (int v = 0; v < nv; ++v) dv[row] += (jr[row * nv + v] - ja[row * nv + v]) * copy->qvel[v];
    const model::CuffParams& p = GetParam() == RobotKind::kEmu ? config.scene.splint
                                 : k == 0                      ? config.scene.cuff_ua
                                                               : config.scene.cuff_fa;
    const Vec3 gap = site_position(copy.get(), r) - site_position(copy.get(), a);
    const Mat3 e = site_rotation(copy.get(), r) * site_rotation(copy.get(), a).transpose();
    const Vec3 rot = 0.5 * Vec3(e(2, 1) - e(1, 2), e(0, 2) - e(2, 0), e(1, 0) - e(0, 1));
    const CuffWrench& w = plant.output().cuff[k];
    ASSERT_GT(dv.norm(), 1e-3) << "the cuff must be moving for the damping rows to count";
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(w.force[i], p.k_lin * gap[i] + p.d_lin * dv[i], 1e-9);
      EXPECT_NEAR(w.torque[i], p.k_rot * rot[i] + p.d_rot * dv[3 + i], 1e-9);
    }
    Eigen::Matrix<double, 6, 1> wrench;
    wrench << w.force, w.torque;
    for (int v = 0; v < nv; ++v)
      for (int row = 0; row < 6; ++row) qfrc[v] += (ja[row * nv + v] - jr[row * nv + v]) * wrench[row];
  }
  // The plant's applied forces hold the cuffs' and the girdle's: compare on the dofs the girdle's
  // slides do not take.
  std::vector<bool> slide(nv, false);
  for (const char* name : {"arm_gh_x", "arm_gh_y", "arm_gh_z"}) {
    slide[m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, name)]] = true;
  }
  int compared = 0;
  for (int v = 0; v < nv; ++v) {
    if (slide[v]) continue;
    EXPECT_NEAR(plant.data()->qfrc_applied[v], qfrc[v], 1e-9 * (1.0 + std::abs(qfrc[v]))) << "dof " << v;
    ++compared;
  }
  EXPECT_GE(compared, 8);
}

INSTANTIATE_TEST_SUITE_P(Robots, CuffJacobians, ::testing::Values(RobotKind::kAble, RobotKind::kEmu),
                         [](const auto& info) { return info.param == RobotKind::kAble ? "Able" : "Emu"; });

}  // namespace
}  // namespace armrehab::sim
