// The assist-as-needed law and its error signals against hand-computed values (seed 000).
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "armrehab/control/aan.hpp"
#include "armrehab/model/chain_ik.hpp"

namespace armrehab::control {
namespace {

model::SceneSpec able() {
  return model::make_scene(model::RobotKind::kAble, false, model::anthropometrics(75, 1.75));
}

AanParams paper(AanStrategy s) {
  AanParams p;
  p.strategy = s;
  p.beta = VecN::Constant(4, 0.01);
  p.gamma = VecN::Constant(4, 8.0);
  if (s == AanStrategy::kJbj) p.beta << 0.1, 0.1, 0.05, 0.05;
  return p;
}

ControlInput input() {
  ControlInput in;
  in.q = in.dq = in.q_r = in.dq_r = VecN::Zero(4);
  in.q_passive = VecN::Zero(0);
  in.q << 0.3, 0.4, 0.1, 1.0;
  in.q_r = in.q;
  return in;
}

struct Fixture : ::testing::Test {
  model::RobotModel robot = model::build_robot_model(model::ChainKind::kAble, able());
};

TEST_F(Fixture, KdFollowsTheLinearMapOfKp) {
  const AanParams p = paper(AanStrategy::kJbj);
  EXPECT_NEAR(kd_of_kp(p, 200.0), 20.0 / 3.0, 1e-12);  // 6.67, the paper's 6.6
  EXPECT_DOUBLE_EQ(kd_of_kp(p, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(kd_of_kp(p, 300.0), 10.0);
  AanController c(p);
  c.configure(robot);
  EXPECT_NEAR(c.kd()[0], 6.6667, 1e-4);
  // The literal reading Kd = alpha(Kp) Kp would give 1333 at Kp = 200.
  EXPECT_NEAR(kd_of_kp(p, 200.0) * 200.0, 1333.33, 0.01);
}

TEST_F(Fixture, DecaysByGammaWhenErrorIsZero) {
  AanController c(paper(AanStrategy::kJbj));
  c.configure(robot);
  ControlInput in = input();
  c.activate(in);
  for (int k = 1; k <= 5; ++k) {
    c.begin_trial();
    for (int t = 0; t < 100; ++t) c.outer_update(in);  // q == q_r: z = 0
    c.end_trial();
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(c.kp()[i], 200.0 - 8.0 * k, 1e-12);
  }
}

TEST_F(Fixture, IncreaseIsSaturatedAtGammaAndKpIsClamped) {
  AanController c(paper(AanStrategy::kJbj));
  c.configure(robot);
  ControlInput in = input();
  in.q_r[0] += 0.5;  // a large error on joint 0 only
  c.activate(in);
  double expected = 200;
  for (int k = 0; k < 30; ++k) {
    c.begin_trial();
    for (int t = 0; t < 1000; ++t) c.outer_update(in);
    c.end_trial();
    // beta z - gamma = 0.1 * 500 - 8 = 42 > gamma: the increase is gamma.
    expected = std::min(300.0, expected + 8.0);
    EXPECT_NEAR(c.kp()[0], expected, 1e-9);
    EXPECT_NEAR(c.kp()[1], std::max(0.0, 200.0 - 8.0 * (k + 1)), 1e-9);
  }
  EXPECT_EQ(c.kp()[0], 300.0);
  EXPECT_EQ(c.kp()[1], 0.0);
  EXPECT_EQ(c.kd()[0], 10.0);
  EXPECT_EQ(c.kd()[1], 0.0);
}

TEST_F(Fixture, IntermediateErrorGivesBetaZMinusGamma) {
  AanController c(paper(AanStrategy::kJbj));
  c.configure(robot);
  ControlInput in = input();
  in.q_r[2] += 0.02;  // z_2 = 100 samples * 0.02 = 2 -> dKp = 0.05 * 2 - 8 = -7.9
  c.activate(in);
  c.begin_trial();
  for (int t = 0; t < 100; ++t) c.outer_update(in);
  EXPECT_NEAR(c.z()[2], 2.0, 1e-12);
  c.end_trial();
  EXPECT_NEAR(c.kp()[2], 200 - 7.9, 1e-12);
}

TEST_F(Fixture, JointSignalSumsPositionAndXiTimesVelocityError) {
  AanController c(paper(AanStrategy::kJbj));
  c.configure(robot);
  ControlInput in = input();
  in.q_r << 0.35, 0.38, 0.1, 1.1;
  in.dq_r << 0.2, 0, -0.5, 0;
  in.dq << 0, 0.1, 0, 0;
  c.activate(in);
  const AanSample s = c.sample(in);
  EXPECT_NEAR(s.joint[0], 0.05 + 0.1 * 0.2, 1e-12);
  EXPECT_NEAR(s.joint[1], 0.02 + 0.1 * 0.1, 1e-12);
  EXPECT_NEAR(s.joint[2], 0.0 + 0.1 * 0.5, 1e-12);
  EXPECT_NEAR(s.joint[3], 0.1, 1e-12);
}

TEST_F(Fixture, EndEffectorSignalMatchesTheClosedFormChain) {
  AanController c(paper(AanStrategy::kEeb));
  c.configure(robot);
  ControlInput in = input();
  in.q_r << 0.4, 0.5, 0.2, 1.2;
  c.activate(in);
  const AanSample s = c.sample(in);
  // Independent: the closed-form chain with the ABLE's rod tip.
  model::ChainGeometry g;
  g.l_ua = able().able_l_ua;
  g.t_f = Vec3(0, 0, -able().able_l_fa) + able().rod_tip;
  const model::Vec4 q(in.q[0], in.q[1], in.q[2], in.q[3]);
  const model::Vec4 q_r(in.q_r[0], in.q_r[1], in.q_r[2], in.q_r[3]);
  EXPECT_NEAR(s.ee, (model::chain_tip(g, q_r) - model::chain_tip(g, q)).norm(), 1e-12);
  // With velocities: xi |J dq - J_r dq_r|; a velocity only at the reference, on the elbow.
  ControlInput still = input();
  still.dq_r[3] = 1.0;
  const AanSample sv = c.sample(still);
  const double h = 1e-6;
  model::Vec4 qh = q;
  qh[3] += h;
  const double tip_speed = (model::chain_tip(g, qh) - model::chain_tip(g, q)).norm() / h;
  EXPECT_NEAR(sv.ee, 0.1 * tip_speed, 1e-6);
}

TEST_F(Fixture, ElbowAngleFromSegmentsIsTheElbowJoint) {
  AanController c(paper(AanStrategy::kSjb));
  c.configure(robot);
  ControlInput in = input();
  in.q_r = in.q;
  in.q_r[3] += 0.2;
  in.q_r[0] += 0.3;  // shoulder changes leave the elbow angle alone
  c.activate(in);
  c.sample(in);  // first sample: no rate yet
  const AanSample s = c.sample(in);
  EXPECT_NEAR(s.alpha, 0.2, 1e-9);
}

TEST_F(Fixture, GlobalStrategiesGiveOneGainForAllJoints) {
  for (AanStrategy st : {AanStrategy::kEeb, AanStrategy::kSjb}) {
    AanController c(paper(st));
    c.configure(robot);
    ControlInput in = input();
    in.q_r << 0.5, 0.3, 0.4, 0.9;
    c.activate(in);
    c.begin_trial();
    for (int t = 0; t < 500; ++t) c.outer_update(in);
    c.end_trial();
    for (int i = 1; i < 4; ++i) EXPECT_EQ(c.kp()[i], c.kp()[0]) << to_string(st);
  }
}

TEST_F(Fixture, BlendWeighsEndEffectorAndJointSignals) {
  AanParams p = paper(AanStrategy::kBlend);
  p.blend_weight = 0.25;
  AanController c(p);
  c.configure(robot);
  ControlInput in = input();
  in.q_r << 0.5, 0.3, 0.4, 0.9;
  c.activate(in);
  c.begin_trial();
  for (int t = 0; t < 10; ++t) c.outer_update(in);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(c.z()[i], 0.25 * c.z_ee() + 0.75 * c.z_joint()[i], 1e-12);
  }
}

TEST_F(Fixture, ZeroGainsIsTheProtocolReset) {
  AanController c(paper(AanStrategy::kJbj));
  c.configure(robot);
  c.zero_gains();
  EXPECT_EQ(c.kp().norm(), 0.0);
  EXPECT_EQ(c.kd().norm(), 0.0);
  ControlInput in = input();
  in.q_r[0] += 0.3;
  c.activate(in);
  VecN tau(4);
  c.update(in, tau);
  EXPECT_TRUE(tau.isApprox(c.compensation()));  // transparent: gravity only
}

TEST_F(Fixture, OutputIsGravityPlusPdByHand) {
  AanController c(paper(AanStrategy::kJbj));
  c.configure(robot);
  ControlInput in = input();
  in.q_r << 0.35, 0.38, 0.12, 1.1;
  in.dq << 0.1, -0.2, 0, 0.3;
  c.activate(in);
  VecN tau(4);
  c.update(in, tau);
  model::RobotData d = model::make_data(robot);
  model::set_configuration(robot, d, in.q);
  const VecN g = model::gravity(robot, d);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(tau[i], g[i] + 200 * (in.q_r[i] - in.q[i]) + (20.0 / 3) * (0 - in.dq[i]), 1e-9);
  }
}

TEST_F(Fixture, ConfigureRejectsBadParameters) {
  AanParams p = paper(AanStrategy::kEeb);
  p.beta[2] = 0.02;  // EEB adapts all joints alike
  AanController a(p);
  EXPECT_THROW(a.configure(robot), std::invalid_argument);
  AanParams q = paper(AanStrategy::kJbj);
  q.gamma[1] = -1;
  AanController b(q);
  EXPECT_THROW(b.configure(robot), std::invalid_argument);
  EXPECT_THROW(aan_strategy_from_string("XYZ"), std::invalid_argument);
}

TEST_F(Fixture, UpdateAndOuterUpdateDoNotAllocate) {
  AanController c(paper(AanStrategy::kSjb));
  c.configure(robot);
  ControlInput in = input();
  in.q_r[1] += 0.1;
  c.activate(in);
  VecN tau(4);
  // Also with the executive's model at q, as the executive hands it over.
  model::RobotData exec = model::make_data(robot);
  model::set_configuration(robot, exec, in.q);
  model::gravity(robot, exec);
  ControlInput shared = in;
  shared.model_at_q = &exec;
  armrehab::testing::AllocationScope scope;
  for (int t = 0; t < 1000; ++t) {
    c.update(in, tau);
    c.outer_update(in);
    c.update(shared, tau);
    c.outer_update(shared);
  }
  c.end_trial();
  c.begin_trial();
  EXPECT_EQ(scope.count(), 0);
}

// The executive hands the law its model at this tick's q (ControlInput::model_at_q): the torque
// and the error signals are the same bits with it as without, and a model left at another q, or
// without gravity computed, is not taken for this q.
TEST_F(Fixture, LawIsBitIdenticalWithTheExecutivesModelAtQ) {
  AanController plain(paper(AanStrategy::kEeb)), shared(paper(AanStrategy::kEeb));
  plain.configure(robot);
  shared.configure(robot);
  model::RobotData exec = model::make_data(robot);
  ControlInput in = input();
  plain.activate(in);
  shared.activate(in);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  VecN tau_a(4), tau_b(4);
  for (int t = 0; t < 300; ++t) {
    for (int i = 0; i < 4; ++i) {
      in.q[i] = 0.5 + u(rng);
      in.dq[i] = u(rng);
      in.q_r[i] = 0.5 + u(rng);
      in.dq_r[i] = u(rng);
    }
    ControlInput with = in;
    with.model_at_q = &exec;
    const int mode = t % 3;  // 0: at q with gravity; 1: at another q; 2: at q, no gravity yet
    VecN at = in.q;
    if (mode == 1) at[0] += 0.01;
    model::set_configuration(robot, exec, at);
    if (mode != 2) model::gravity(robot, exec);
    plain.update(in, tau_a);
    shared.update(with, tau_b);
    const AanSample sa = plain.sample(in), sb = shared.sample(with);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(tau_a[i]), std::bit_cast<std::uint64_t>(tau_b[i])) << t;
      EXPECT_EQ(std::bit_cast<std::uint64_t>(sa.joint[i]), std::bit_cast<std::uint64_t>(sb.joint[i])) << t;
    }
    EXPECT_EQ(std::bit_cast<std::uint64_t>(sa.ee), std::bit_cast<std::uint64_t>(sb.ee)) << t;
    EXPECT_EQ(std::bit_cast<std::uint64_t>(sa.alpha), std::bit_cast<std::uint64_t>(sb.alpha)) << t;
  }
}

}  // namespace
}  // namespace armrehab::control
