// The momentum_residual check through the whole stack (plant, subject, law, limiter, observer,
// supervisor, executive): nominal sessions on both robots and both hardware backends stay below
// the limit; an external torque on the robot and a frozen encoder under a stiff law trip it
// within the delay the observer's first-order lag and the debounce allow (docs/safety.md).
#include <cmath>
#include <memory>
#include <ostream>
#include <string>

#include <gtest/gtest.h>

#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/protocol/session.hpp"
#include "stiff_law.hpp"

namespace armrehab::protocol {
namespace {

using safety::Cause;
using safety::SafetyState;

struct NominalCase {
  model::RobotKind robot;
  const char* controller;
  const char* hardware;
};

void PrintTo(const NominalCase& c, std::ostream* os) {
  *os << model::to_string(c.robot) << "_" << c.controller << "_" << c.hardware;
}

class NominalResidual : public ::testing::TestWithParam<NominalCase> {};

TEST_P(NominalResidual, StaysBelowItsLimitAndNeverTrips) {
  const NominalCase& nc = GetParam();
  SessionConfig c;
  c.robot = nc.robot;
  c.controller = nc.controller;
  c.hardware = nc.hardware;
  c.duration = 2.0;
  const SessionResult r = run_session(c);
  EXPECT_EQ(r.final_state, SafetyState::kEnabled);
  for (const auto& e : r.events) EXPECT_NE(e.cause, Cause::kMomentumResidual) << "t " << e.t;
  // The limit of this session's subject, from the anthropometrics alone.
  const model::Anthropometrics arm = model::anthropometrics(c.body_mass, c.height);
  const model::ChainKind chain =
      nc.robot == model::RobotKind::kEmu ? model::ChainKind::kEmu : model::ChainKind::kAble;
  const model::RobotModel robot =
      model::build_robot_model(chain, model::make_scene(nc.robot, true, arm));
  const VecN limit = safety::residual_limits(robot, &arm);
  ASSERT_EQ(r.peak_residual.size(), limit.size());
  // The observer ran (the subject moves the robot) and stayed within the limit.
  EXPECT_GT(r.peak_residual.maxCoeff(), 0.0);
  for (int i = 0; i < limit.size(); ++i) EXPECT_LT(r.peak_residual[i], limit[i]) << "joint " << i;
}

INSTANTIATE_TEST_SUITE_P(
    BothRobotsBothBackends, NominalResidual,
    ::testing::Values(NominalCase{model::RobotKind::kAble, "transparent", "sim"},
                      NominalCase{model::RobotKind::kAble, "joint_impedance", "sim"},
                      NominalCase{model::RobotKind::kAble, "transparent", "canopen"},
                      NominalCase{model::RobotKind::kAble, "joint_impedance", "canopen"},
                      NominalCase{model::RobotKind::kEmu, "transparent", "sim"},
                      NominalCase{model::RobotKind::kEmu, "arm_support", "sim"},
                      NominalCase{model::RobotKind::kEmu, "force_field", "sim"},
                      NominalCase{model::RobotKind::kEmu, "transparent", "canopen"}));

// The first transition out of Enabled, or null.
const safety::SafetyEvent* first_trip(const SessionResult& r) {
  for (const auto& e : r.events) {
    if (e.from == SafetyState::kEnabled && e.to != SafetyState::kEnabled) return &e;
  }
  return nullptr;
}

// Detection delay of a step tau_ext beyond the limit L: the residual crosses L after
// -ln(1 - L / tau_ext) / K_O, then the debounce; plus one observer step and one tick of sampling.
double step_delay(double limit, double tau_ext, const SessionConfig& c) {
  const double k_o = safety::MomentumObserverParams{}.gain;
  return -std::log(1.0 - limit / tau_ext) / k_o + 0.02 + 1.0 / rt::ExecutiveConfig{}.observer_rate +
         1.0 / inner_rate(c);
}

// The ABLE under a stiff joint PD (200 N m/rad, the AAN study's initial gain; 5 N m s/rad) that
// tracks the subject's swing: with the encoder of joint 1 frozen, the law commands a torque that
// the frozen posture does not explain, and the residual reads it as an external torque.
using testing::stiff_law;

// An external torque on the elbow while a stiff law holds the arm (a pinch): the robot does not
// run away, so only the residual sees it. The robot alone allows no arm weight (limit n_i); the
// strapped subject's arm weight raises the limit and its arm pushes back.
void expect_external_torque_trip(bool with_subject) {
  SessionConfig c;
  c.robot = model::RobotKind::kAble;
  c.with_subject = with_subject;
  c.duration = 1.0;
  c.faults = {"external_torque@0.5:3"};
  Session s(c, stiff_law());
  const SessionResult r = s.run();
  const safety::SafetyEvent* trip = first_trip(r);
  ASSERT_NE(trip, nullptr);
  EXPECT_EQ(trip->cause, Cause::kMomentumResidual) << safety::to_string(trip->cause);
  EXPECT_EQ(trip->joint, 3);
  EXPECT_EQ(r.final_state, SafetyState::kProtectiveStop);
  const model::Anthropometrics arm = model::anthropometrics(c.body_mass, c.height);
  const double limit = safety::residual_limits(s.robot(), with_subject ? &arm : nullptr)[3];
  EXPECT_DOUBLE_EQ(trip->limit, limit);
  EXPECT_GE(trip->t - 0.5, 0.02);  // never before the debounce
  // The robot alone: the lag and the debounce. Strapped in, the subject's arm resists: 0.1 s.
  EXPECT_LE(trip->t - 0.5, with_subject ? 0.1 : step_delay(limit, rt::kExternalTorque, c));
  ::testing::Test::RecordProperty("delay_s", std::to_string(trip->t - 0.5));
}

TEST(MomentumResidualTrips, OnAnExternalTorqueOnTheAbleAloneWithinTheLagAndDebounce) {
  expect_external_torque_trip(false);
}

TEST(MomentumResidualTrips, OnAnExternalTorqueOnTheElbowOfTheStrappedAble) {
  expect_external_torque_trip(true);
}

TEST(MomentumResidualTrips, OnAFrozenAbleEncoderUnderAStiffLawButNotWithoutTheFault) {
  SessionConfig c;
  c.robot = model::RobotKind::kAble;
  c.duration = 2.0;
  Session nominal(c, stiff_law());
  const SessionResult rn = nominal.run();
  EXPECT_EQ(rn.final_state, SafetyState::kEnabled);
  EXPECT_EQ(first_trip(rn), nullptr);

  c.faults = {"frozen_encoder@0.5:1"};
  Session frozen(c, stiff_law());
  const SessionResult r = frozen.run();
  const safety::SafetyEvent* trip = first_trip(r);
  ASSERT_NE(trip, nullptr) << "the frozen encoder went undetected";
  EXPECT_EQ(trip->cause, Cause::kMomentumResidual) << safety::to_string(trip->cause);
  EXPECT_EQ(trip->joint, 1);
  EXPECT_GE(trip->t, 0.5);
  // Predicted from the law and the planner alone: the model sees the robot at rest, so the
  // residual reads kp (q_r(t) - q_r(t_f)) + kd dq_r(t), with the reference swing
  // q_r = q0 + A sin(2 pi f t) of the default session (A = 10 deg, f = 0.25 Hz, t from the enable
  // at 0); the stop follows once it passes the limit, plus the debounce and a 50 ms margin.
  const model::Anthropometrics arm = model::anthropometrics(c.body_mass, c.height);
  const double limit = safety::residual_limits(frozen.robot(), &arm)[1];
  const double a = deg2rad(10), w = 2 * kPi * 0.25;
  double t_cross = -1;
  for (double t = 0.5; t < 2.0 && t_cross < 0; t += 1e-3) {
    const double est = 200.0 * a * (std::sin(w * t) - std::sin(w * 0.5)) + 5.0 * a * w * std::cos(w * t);
    if (std::abs(est) > limit) t_cross = t;
  }
  ASSERT_GT(t_cross, 0);
  EXPECT_LE(trip->t, t_cross + 0.02 + 0.05);  // 50 ms also covers the observer's 4 ms step
  EXPECT_GE(trip->t, t_cross - 0.05);
  ::testing::Test::RecordProperty("delay_s", std::to_string(trip->t - 0.5));
}

}  // namespace
}  // namespace armrehab::protocol
