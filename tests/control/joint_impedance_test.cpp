// The compensation and joint-impedance laws against their doc-comment formulas, computed by hand.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/control/torque_limiter.hpp"

namespace armrehab::control {
namespace {

model::SceneSpec able_scene() {
  return model::make_scene(model::RobotKind::kAble, false, model::anthropometrics(75, 1.75));
}

ControlInput input(int n, double t = 0) {
  ControlInput in;
  in.t = t;
  in.q = in.dq = in.q_r = in.dq_r = VecN::Zero(n);
  in.q_passive = VecN::Zero(0);
  return in;
}

TEST(JointImpedance, OutputIsCompensationPlusSpringDamperComputedByHand) {
  const model::RobotModel robot = model::build_robot_model(model::ChainKind::kAble, able_scene());
  JointImpedanceParams p = transparent_params(4);
  p.kp << 30, 20, 10, 5;
  p.kd << 1.0, 0.8, 0.5, 0.2;
  JointImpedanceController c(p);
  c.configure(robot);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  ControlInput in = input(4);
  c.activate(in);
  model::RobotData data = model::make_data(robot);
  for (int trial = 0; trial < 50; ++trial) {
    for (int i = 0; i < 4; ++i) {
      in.q[i] = 0.5 * (robot.q_min[i] + robot.q_max[i]) + u(rng);
      in.dq[i] = u(rng);
      in.q_r[i] = in.q[i] + 0.2 * u(rng);
      in.dq_r[i] = u(rng);
    }
    VecN tau(4);
    ASSERT_EQ(c.update(in, tau), ControlStatus::kOk);
    model::set_configuration(robot, data, in.q);
    const VecN g = model::gravity(robot, data);
    for (int i = 0; i < 4; ++i) {
      const double friction = 0.8 * (robot.coulomb[i] * std::tanh(in.dq[i] / 0.05) +
                                     robot.viscous[i] * in.dq[i]);
      const double expected = g[i] + friction + p.kp[i] * (in.q_r[i] - in.q[i]) +
                              p.kd[i] * (in.dq_r[i] - in.dq[i]);
      EXPECT_NEAR(tau[i], expected, 1e-12);
    }
  }
}

TEST(Transparent, CancelsTheRobotWeightInMuJoCo) {
  // With the robot alone and its own weight compensated, the robot does not fall.
  const model::SceneSpec spec = able_scene();
  const model::RobotModel robot = model::build_robot_model(model::ChainKind::kAble, spec);
  CompensationParams cp;
  cp.friction = false;
  JointImpedanceController c(transparent_params(4, cp), "transparent");
  c.configure(robot);
  model::MjModelPtr m = model::compile_scene(spec);
  model::MjDataPtr d(mj_makeData(m.get()));
  const double q0[4] = {0.3, 0.4, 0.2, 0.9};
  for (int i = 0; i < 4; ++i) d->qpos[i] = q0[i];
  ControlInput in = input(4);
  VecN tau(4);
  for (int k = 0; k < 5000; ++k) {
    for (int i = 0; i < 4; ++i) {
      in.q[i] = d->qpos[i];
      in.dq[i] = d->qvel[i];
    }
    c.update(in, tau);
    for (int i = 0; i < 4; ++i) d->ctrl[i] = tau[i];
    mj_step(m.get(), d.get());
  }
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(d->qpos[i], q0[i], 1e-3) << "joint " << i;
}

TEST(JointImpedance, NonFiniteInputHoldsLastCompensationAndReportsIt) {
  const model::RobotModel robot = model::build_robot_model(model::ChainKind::kAble, able_scene());
  JointImpedanceController c(transparent_params(4));
  c.configure(robot);
  ControlInput in = input(4);
  in.q << 0.2, 0.3, 0.1, 0.8;
  c.activate(in);
  VecN good(4), bad(4);
  c.update(in, good);
  in.q[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(c.update(in, bad), ControlStatus::kNonFiniteInput);
  EXPECT_TRUE(bad.allFinite());
  // Gravity at the last good q, no friction (velocity taken as zero).
  model::RobotData data = model::make_data(robot);
  in.q[2] = 0.1;
  model::set_configuration(robot, data, in.q);
  const VecN g = model::gravity(robot, data);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(bad[i], g[i], 1e-12);
}

TEST(JointImpedance, LifecycleDeactivateLeavesCompensationOnly) {
  const model::RobotModel robot = model::build_robot_model(model::ChainKind::kAble, able_scene());
  JointImpedanceParams p = transparent_params(4);
  p.kp = VecN::Constant(4, 50);
  p.kd = VecN::Constant(4, 2);
  JointImpedanceController c(p);
  c.configure(robot);
  ControlInput in = input(4);
  in.q << 0.2, 0.3, 0.1, 0.8;
  in.q_r = in.q + VecN::Constant(4, 0.1);
  VecN tau(4);
  EXPECT_EQ(c.update(in, tau), ControlStatus::kNotActive);  // before activate: compensation only
  EXPECT_TRUE(tau.isApprox(c.compensation()));
  c.activate(in);
  c.update(in, tau);
  EXPECT_NEAR((tau - c.compensation())[0], 50 * 0.1, 1e-12);
  c.deactivate();
  EXPECT_EQ(c.update(in, tau), ControlStatus::kNotActive);
  EXPECT_TRUE(tau.isApprox(c.compensation()));
  EXPECT_EQ(c.kp().norm(), 0.0);
}

TEST(JointImpedance, ConfigureRejectsBadGainsNamingThem) {
  const model::RobotModel robot = model::build_robot_model(model::ChainKind::kAble, able_scene());
  JointImpedanceParams p = transparent_params(4);
  p.kp[2] = -1;
  JointImpedanceController c(p);
  try {
    c.configure(robot);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("kp[2]"), std::string::npos) << e.what();
  }
  JointImpedanceParams wrong = transparent_params(3);
  JointImpedanceController c2(wrong);
  EXPECT_THROW(c2.configure(robot), std::invalid_argument);
  CompensationParams cp;
  cp.friction_fraction = 1.5;
  JointImpedanceController c3(transparent_params(4, cp));
  EXPECT_THROW(c3.configure(robot), std::invalid_argument);
}

TEST(JointImpedance, UpdateDoesNotAllocate) {
  const model::SceneSpec spec =
      model::make_scene(model::RobotKind::kEmu, false, model::anthropometrics(75, 1.75));
  const model::RobotModel robot = model::build_robot_model(model::ChainKind::kEmu, spec);
  JointImpedanceParams p = transparent_params(3);
  p.kp = VecN::Constant(3, 10);
  JointImpedanceController c(p);
  c.configure(robot);
  ControlInput in = input(3);
  in.q << 0.1, 0.5, 0.6;
  in.q_passive = VecN::Zero(3);
  c.activate(in);
  VecN tau(3);
  armrehab::testing::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) {
    in.q[0] = 0.1 + 1e-4 * k;
    c.update(in, tau);
  }
  EXPECT_EQ(scope.count(), 0);
}

TEST(TorqueLimiter, ClampsEachJointAndPassesNonFiniteOn) {
  TorqueLimiter l;
  VecN max(3);
  max << 10, 5, 1;
  l.configure(max);
  VecN in(3), out(3);
  in << 20, -7, 0.5;
  EXPECT_EQ(l.limit(in, out), 2);
  EXPECT_EQ(out[0], 10);
  EXPECT_EQ(out[1], -5);
  EXPECT_EQ(out[2], 0.5);
  in[2] = std::numeric_limits<double>::quiet_NaN();
  l.limit(in, out);
  EXPECT_TRUE(std::isnan(out[2]));
}

}  // namespace
}  // namespace armrehab::control
