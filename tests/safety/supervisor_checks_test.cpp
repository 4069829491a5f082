// The supervisor's checks one by one, its output (walls, ramps, held gravity, bounds) and its
// event log and real-time behaviour. Set-up shared with supervisor_test.cpp: tests/support.
#include "armrehab/safety/supervisor.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <initializer_list>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "supervisor_fixtures.hpp"
#include "armrehab/model/robot_model.hpp"
#include "armrehab/model/scene.hpp"

namespace armrehab::safety {
namespace {

using namespace test;

// --- each check ------------------------------------------------------------------------------

struct TripCase {
  const char* name;
  bool pots;
  int ticks;  // the check must trip on exactly this tick
  Cause cause;
  SafetyState to;
  int joint;
  double value;
  double limit;
  std::function<void(SafetyInput&, VecN&, int)> apply;  // tick k = 1..ticks
  // The posture the supervisor is enabled at (nominal() if empty): a limit is reached from near
  // it, since a step of more than encoder_jump_max in one tick is an encoder jump, which the
  // sensor's check names first.
  std::function<void(SafetyInput&)> start = nullptr;
};

std::vector<TripCase> trip_cases() {
  const SafetyLimits L = test_limits();
  using S = SafetyState;
  return {
      {"position_high", false, 1, Cause::kPositionLimit, S::kProtectiveStop, 1, 1.52, 1.5,
       [](SafetyInput& in, VecN&, int) { in.q[1] = 1.52; }, [](SafetyInput& in) { in.q[1] = 1.5; }},
      {"position_low", false, 1, Cause::kPositionLimit, S::kProtectiveStop, 3, -0.01, 0.0,
       [](SafetyInput& in, VecN&, int) { in.q[3] = -0.01; }, [](SafetyInput& in) { in.q[3] = 0.0; }},
      {"velocity", false, 1, Cause::kVelocityLimit, S::kProtectiveStop, 2, -3.4, -3.0,
       [](SafetyInput& in, VecN&, int) { in.dq[2] = -3.4; }},
      {"ee_speed", false, 1, Cause::kEeSpeed, S::kProtectiveStop, -1, 1.6, 1.5,
       [](SafetyInput& in, VecN&, int) { in.ee_speed = 1.6; }},
      {"cuff_force", false, 1, Cause::kCuffForce, S::kProtectiveStop, -1, 85.0, 80.0,
       [](SafetyInput& in, VecN&, int) { in.cuff_force = 85.0; }},
      {"torque_saturation", false, L.torque_saturation_ticks, Cause::kTorqueLimit,
       S::kProtectiveStop, 0, 18.0, 18.0, [](SafetyInput&, VecN& tau, int) { tau[0] = 18.0; }},
      {"torque_runaway_negative", false, L.torque_saturation_ticks, Cause::kTorqueLimit,
       S::kProtectiveStop, 2, -39.0, -13.0, [](SafetyInput&, VecN& tau, int) { tau[2] = -39.0; }},
      {"non_finite_command", false, 1, Cause::kNonFiniteCommand, S::kProtectiveStop, 3, kNaN, 0.0,
       [](SafetyInput&, VecN& tau, int) { tau[3] = kNaN; }},
      {"encoder_jump", false, 1, Cause::kEncoderJump, S::kProtectiveStop, 0, 0.05, 0.03,
       [](SafetyInput& in, VecN&, int) { in.q[0] = 0.75; }},
      {"stale_no_fresh_sample", false, L.stale_ticks, Cause::kStaleSensor, S::kProtectiveStop, -1,
       static_cast<double>(L.stale_ticks), static_cast<double>(L.stale_ticks),
       [](SafetyInput& in, VecN&, int) { in.fresh = false; }},
      {"stale_frozen_joint", false, L.stale_ticks, Cause::kStaleSensor, S::kProtectiveStop, 1, 0.5,
       0.2, [](SafetyInput& in, VecN&, int) { in.dq[1] = 0.5; }},
      {"pot_disagreement", true, L.pot_persist_ticks, Cause::kPotDisagreement, S::kProtectiveStop,
       2, 0.06, 0.05, [](SafetyInput& in, VecN&, int) { in.q_pot[2] = 0.31; }},
      {"homing_lost", false, 1, Cause::kNotHomed, S::kProtectiveStop, -1, 0.0, 1.0,
       [](SafetyInput& in, VecN&, int) { in.homed = false; }},
      {"outer_watchdog", false, L.outer_watchdog_ticks + 1, Cause::kOuterWatchdog,
       S::kProtectiveStop, -1, L.outer_watchdog_ticks + 1.0,
       static_cast<double>(L.outer_watchdog_ticks),
       [](SafetyInput& in, VecN&, int k) { in.ticks_since_outer = k; }},
      {"heartbeat_loss", false, 1, Cause::kHeartbeatLoss, S::kProtectiveStop, -1, 0.6, 0.5,
       [](SafetyInput& in, VecN&, int) { in.seconds_since_heartbeat = 0.6; }},
      {"overrun_budget", false, 11, Cause::kOverrunBudget, S::kProtectiveStop, -1, 11.0, 10.0,
       [](SafetyInput& in, VecN&, int k) { in.overruns = k; }},
      {"non_finite_q", false, 1, Cause::kNonFiniteSensor, S::kFault, 0, kNaN, 0.0,
       [](SafetyInput& in, VecN&, int) { in.q[0] = kNaN; }},
      {"non_finite_dq", false, 1, Cause::kNonFiniteSensor, S::kFault, 3, -kInf, 0.0,
       [](SafetyInput& in, VecN&, int) { in.dq[3] = -kInf; }},
      {"non_finite_gravity", false, 1, Cause::kNonFiniteSensor, S::kFault, 1, kNaN, 0.0,
       [](SafetyInput& in, VecN&, int) { in.tau_gravity[1] = kNaN; }},
      {"non_finite_pot", true, 1, Cause::kNonFiniteSensor, S::kFault, 2, kInf, 0.0,
       [](SafetyInput& in, VecN&, int) { in.q_pot[2] = kInf; }},
      {"non_finite_ee_speed", false, 1, Cause::kNonFiniteSensor, S::kFault, -1, kNaN, 0.0,
       [](SafetyInput& in, VecN&, int) { in.ee_speed = kNaN; }},
      {"non_finite_cuff", false, 1, Cause::kNonFiniteSensor, S::kFault, -1, kInf, 0.0,
       [](SafetyInput& in, VecN&, int) { in.cuff_force = kInf; }},
      {"read_timeout", false, 1, Cause::kReadTimeout, S::kFault, -1, 0.0, 0.0,
       [](SafetyInput& in, VecN&, int) { in.read_ok = false; }},
      {"momentum_residual", false, L.residual_ticks, Cause::kMomentumResidual, S::kProtectiveStop, 2,
       -4.5, -4.0, [](SafetyInput& in, VecN&, int) { in.residual[2] = -4.5; }},
  };
}

// The residual must stay beyond its limit on consecutive ticks; an empty residual_max, or an
// input without a residual, leaves the check off.
TEST(SupervisorChecks, MomentumResidualNeedsConsecutiveTicksAndIsOffWithoutALimit) {
  const SafetyLimits L = test_limits();
  Supervisor s;
  enable(s, L);
  for (int k = 1; k <= 3 * L.residual_ticks; ++k) {
    SafetyInput in = nominal();
    in.residual[0] = k % L.residual_ticks == 0 ? 0.0 : 6.5;  // one tick within the limit in 20
    s.update(in, VecN::Zero(L.n));
    ASSERT_EQ(s.state(), SafetyState::kEnabled) << "tick " << k;
  }
  SafetyLimits off = test_limits();
  off.residual_max.resize(0);
  Supervisor s_off;
  enable(s_off, off);
  SafetyInput in = nominal();
  in.residual = vec({100.0, 100.0, 100.0, 100.0});
  for (int k = 0; k < 2 * L.residual_ticks; ++k) s_off.update(in, VecN::Zero(L.n));
  EXPECT_EQ(s_off.state(), SafetyState::kEnabled);
  Supervisor s_empty;
  enable(s_empty, L);
  in.residual.resize(0);
  for (int k = 0; k < 2 * L.residual_ticks; ++k) s_empty.update(in, VecN::Zero(L.n));
  EXPECT_EQ(s_empty.state(), SafetyState::kEnabled);
}

TEST(SupervisorChecks, EachTripsWithItsCauseOnTheStatedTickAndLogsOneEvent) {
  for (const TripCase& c : trip_cases()) {
    SCOPED_TRACE(c.name);
    const SafetyLimits L = test_limits(c.pots);
    SafetyInput start = nominal();
    if (c.start) c.start(start);
    Supervisor s;
    enable(s, L, start);
    for (int k = 1; k <= c.ticks; ++k) {
      SafetyInput in = start;
      in.t = 10.0 + k * L.inner_dt;
      VecN tau = VecN::Zero(L.n);
      c.apply(in, tau, k);
      expect_bounded(s.update(in, tau), L);
      if (k < c.ticks) {
        ASSERT_EQ(s.state(), SafetyState::kEnabled) << "tripped early, tick " << k;
      }
    }
    ASSERT_EQ(s.state(), c.to);
    EXPECT_EQ(s.stop_cause(), c.cause);
    ASSERT_EQ(s.pending_events(), 1u);
    EXPECT_EQ(s.count(c.cause), 1);
    SafetyEvent e;
    ASSERT_TRUE(s.pop_event(e));
    EXPECT_EQ(e.cause, c.cause);
    EXPECT_EQ(e.from, SafetyState::kEnabled);
    EXPECT_EQ(e.to, c.to);
    EXPECT_EQ(e.joint, c.joint);
    EXPECT_NEAR(e.t, 10.0 + c.ticks * L.inner_dt, 1e-12);
    expect_same(e.value, c.value);
    expect_same(e.limit, c.limit);
    // The condition persists: still one event, still stopped.
    for (int k = 0; k < 20; ++k) {
      SafetyInput in = start;
      VecN tau = VecN::Zero(L.n);
      c.apply(in, tau, c.ticks + 1 + k);
      expect_bounded(s.update(in, tau), L);
    }
    EXPECT_EQ(s.pending_events(), 0u);
    EXPECT_EQ(s.state(), c.to);
  }
}

TEST(SupervisorChecks, NothingTripsOnNominalInputOrWithoutAHost) {
  const SafetyLimits L = test_limits(true);
  Supervisor s;
  enable(s, L);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SafetyInput in = nominal();
  for (int k = 0; k < 5000; ++k) {
    // Slow motion with pot noise, the command well inside tau_max, no host heartbeat.
    for (int i = 0; i < L.n; ++i) {
      in.dq[i] = 0.5 * std::sin(1e-3 * k + i);
      in.q[i] += in.dq[i] * L.inner_dt;
      in.q_pot[i] = in.q[i] + 0.01 * u(rng);
    }
    in.seconds_since_heartbeat = (k % 2) ? -1.0 : kNaN;
    in.ticks_since_outer = k % 10;
    in.ee_speed = 1.0;
    in.cuff_force = 40.0;
    const VecN tau = VecN::Constant(L.n, 10.0);
    s.update(in, tau);
  }
  EXPECT_EQ(s.state(), SafetyState::kEnabled);
  EXPECT_EQ(s.pending_events(), 0u);
}

TEST(SupervisorChecks, EncoderJumpAllowanceGrowsWithMissedSamples) {
  const SafetyLimits L = test_limits();
  Supervisor s;
  enable(s, L);
  SafetyInput in = nominal();
  in.fresh = false;
  for (int k = 0; k < 9; ++k) s.update(in, VecN::Zero(4));
  // Ten ticks since the last sample: the allowance is 0.03 + 3 rad/s * 1 ms * 9 = 0.057 rad, so
  // 0.049 rad passes; one tick later the allowance is back to 0.03 rad.
  in.fresh = true;
  in.q[0] += 0.029 + 0.02;
  s.update(in, VecN::Zero(4));
  EXPECT_EQ(s.state(), SafetyState::kEnabled);
  in.q[0] += 0.031;
  s.update(in, VecN::Zero(4));
  EXPECT_EQ(s.state(), SafetyState::kProtectiveStop);
  EXPECT_EQ(s.stop_cause(), Cause::kEncoderJump);
}

// The default budget is a leaky bucket: a steady rate at the budget per window passes, a burst
// above it or a higher steady rate stops the robot.
TEST(SupervisorChecks, OverrunBudgetIsALeakyBucket) {
  SafetyLimits L = test_limits();
  L.overrun_budget = 10;
  L.overrun_window_s = 1.0;
  const int per_second = static_cast<int>(std::lround(1.0 / L.inner_dt));
  auto run = [&](int burst, int every_ticks, double seconds) {
    Supervisor s;
    enable(s, L);
    SafetyInput in = nominal();
    long overruns = 0;
    for (int k = 1; k <= static_cast<int>(seconds * per_second); ++k) {
      if (k % every_ticks == 0) overruns += burst;
      in.overruns = overruns;
      s.update(in, VecN::Zero(4));
      if (s.state() != SafetyState::kEnabled) return s.stop_cause();
    }
    return Cause::kNone;
  };
  EXPECT_EQ(run(5, per_second / 2, 10.0), Cause::kNone);            // 10 per s: the drain keeps up
  EXPECT_EQ(run(9, per_second, 10.0), Cause::kNone);                // 9 at once, every second
  EXPECT_EQ(run(11, per_second, 2.0), Cause::kOverrunBudget);       // one burst above the budget
  EXPECT_EQ(run(8, per_second / 2, 10.0), Cause::kOverrunBudget);   // 16 per s: the bucket fills
  // The defaults of a 10 kHz robot: 20 ms of late ticks (200) per second.
  const model::SceneSpec spec = model::make_scene(model::RobotKind::kEmu, true, model::anthropometrics(75, 1.75));
  const model::RobotModel emu = model::build_robot_model(model::ChainKind::kEmu, spec);
  const SafetyLimits d = default_limits(emu, 1e-4);
  EXPECT_EQ(d.overrun_budget, 200);
  EXPECT_DOUBLE_EQ(d.overrun_window_s, 1.0);
}

TEST(SupervisorChecks, ResetRenewsTheOverrunBudget) {
  Supervisor s;
  enable(s, test_limits());
  SafetyInput in = nominal();
  in.overruns = 11;
  s.update(in, VecN::Zero(4));
  ASSERT_EQ(s.stop_cause(), Cause::kOverrunBudget);
  s.update(in, VecN::Zero(4));
  ASSERT_TRUE(s.request_reset(0.0));
  s.update(in, VecN::Zero(4));
  ASSERT_TRUE(s.request_enable(0.0));
  in.overruns = 21;
  s.update(in, VecN::Zero(4));
  EXPECT_EQ(s.state(), SafetyState::kEnabled);
  in.overruns = 22;
  s.update(in, VecN::Zero(4));
  EXPECT_EQ(s.state(), SafetyState::kProtectiveStop);
}

// --- output ----------------------------------------------------------------------------------

TEST(SupervisorOutput, SoftWallEqualsTheSpringDamperByHand) {
  const SafetyLimits L = test_limits();  // K = 60 N m/rad, B = 3 N m s/rad, margin 0.1 rad
  SafetyInput in = nominal();
  const VecN tau = vec({1.0, -2.0, 0.5, 0.0});
  // Joint 0: 0.02 rad inside its lower wall (lo = -0.1), moving out at 0.1 rad/s:
  //   60 * 0.02 + 3 * 0.1 = 1.5 N m.
  in.q[0] = -0.12;
  in.dq[0] = -0.1;
  // Joint 1: 0.03 rad into its upper wall (hi = 1.4), moving out at 0.2 rad/s:
  //   -(60 * 0.03 + 3 * 0.2) = -2.4 N m.
  in.q[1] = 1.43;
  in.dq[1] = 0.2;
  // Joint 2: 0.01 rad into the upper wall (hi = 1.1) but leaving fast: the damper would pull
  // toward the wall, -60 * 0.01 + 3 * 1.0 > 0, so the wall gives nothing (min(0, .) = 0).
  in.q[2] = 1.11;
  in.dq[2] = -1.0;
  // Joint 3: in the free range.
  in.q[3] = 1.0;
  in.dq[3] = 0.5;
  Supervisor s;
  enable(s, L, in);
  const VecN out = s.update(in, tau);
  EXPECT_NEAR(out[0], 1.0 + 1.5, 1e-12);
  EXPECT_NEAR(out[1], -2.0 - 2.4, 1e-12);
  EXPECT_NEAR(out[2], 0.5, 1e-12);
  EXPECT_NEAR(out[3], 0.0, 1e-12);
}

TEST(SupervisorOutput, WallPlusCommandIsClampedToTauMax) {
  const SafetyLimits L = test_limits();
  SafetyInput in = nominal();
  in.q[2] = 1.19;  // 0.09 rad into the upper wall: -5.4 N m
  Supervisor s;
  enable(s, L, in);
  const VecN out = s.update(in, vec({0.0, 0.0, -12.0, 0.0}));
  EXPECT_DOUBLE_EQ(out[2], -13.0);
}

// Per-tick change bounded by |tau_trip - tau_safe| dt / ramp_time, ending at tau_g - D dq.
void expect_ramp(Supervisor& s, const SafetyLimits& L, const SafetyInput& in, const VecN& tau_trip,
                 const VecN& tau_safe, VecN prev) {
  const int ramp_ticks = static_cast<int>(std::lround(L.ramp_time / L.inner_dt));
  for (int k = 1; k <= ramp_ticks + 20; ++k) {
    const VecN out = s.update(in, vec({30.0, -30.0, 30.0, -30.0}));
    for (int i = 0; i < L.n; ++i) {
      const double step = std::abs(tau_trip[i] - tau_safe[i]) * L.inner_dt / L.ramp_time;
      EXPECT_LE(std::abs(out[i] - prev[i]), step + 1e-9) << "joint " << i << " tick " << k;
      const double r = std::min(1.0, k * L.inner_dt / L.ramp_time);
      EXPECT_NEAR(out[i], (1 - r) * tau_trip[i] + r * tau_safe[i], 1e-9);
    }
    prev = out;
  }
  for (int i = 0; i < L.n; ++i) EXPECT_NEAR(prev[i], tau_safe[i], 1e-12);
}

TEST(SupervisorOutput, EstopRampsWithoutAStepToGravityPlusDamping) {
  const SafetyLimits L = test_limits();
  SafetyInput in = nominal();
  in.dq = vec({0.3, -0.2, 0.1, 0.0});
  Supervisor s;
  enable(s, L, in);
  const VecN tau = vec({6.0, -4.0, 3.0, -2.0});
  const VecN before = s.update(in, tau);
  ASSERT_EQ(before, tau);
  s.request_estop(1.0);
  // tau_safe = tau_gravity - D dq, D = 2 N m s/rad.
  const VecN tau_safe = vec({2.0 - 0.6, 5.0 + 0.4, -1.0 - 0.2, 1.5});
  expect_ramp(s, L, in, tau, tau_safe, before);
}

TEST(SupervisorOutput, ProtectiveTripRampsFromTheLastOutput) {
  const SafetyLimits L = test_limits();
  Supervisor s;
  enable(s, L);
  const VecN tau = vec({-6.0, 4.0, -3.0, 2.0});
  SafetyInput in = nominal();
  const VecN before = s.update(in, tau);
  // The velocity trip on joint 0 at 3.5 rad/s: tau_safe[0] = 2 - 7 = -5 N m.
  in.dq[0] = 3.5;
  const VecN tau_safe = vec({-5.0, 5.0, -1.0, 1.5});
  expect_ramp(s, L, in, before, tau_safe, before);
  EXPECT_EQ(s.stop_cause(), Cause::kVelocityLimit);
}

TEST(SupervisorOutput, FaultHoldsTheLastValidGravityWithoutDamping) {
  const SafetyLimits L = test_limits();
  SafetyInput in = nominal();
  in.dq = vec({0.4, 0.0, 0.0, -0.3});
  Supervisor s;
  enable(s, L, in);
  const VecN tau = vec({3.0, 3.0, 3.0, 3.0});
  const VecN before = s.update(in, tau);
  const VecN held = in.tau_gravity;
  // Sensors go bad; the executive's gravity at a NaN q is garbage too.
  SafetyInput bad = in;
  bad.q[0] = kNaN;
  bad.dq[3] = kNaN;
  bad.tau_gravity = vec({kNaN, 100.0, -kInf, 7.0});
  expect_ramp(s, L, bad, before, held, before);
  EXPECT_EQ(s.state(), SafetyState::kFault);
}

TEST(SupervisorOutput, SensorCauseStopHoldsGravityFromBeforeTheTrip) {
  const SafetyLimits L = test_limits();
  SafetyInput in = nominal();
  in.dq = vec({0.4, 0.0, 0.0, 0.0});
  Supervisor s;
  enable(s, L, in);
  s.update(in, VecN::Zero(4));
  const VecN held = in.tau_gravity;
  // An encoder jump moves q, and with it the executive's gravity torque.
  SafetyInput jumped = in;
  jumped.q[0] += 0.2;
  jumped.tau_gravity = vec({-4.0, 9.0, 0.0, 0.0});
  s.update(jumped, VecN::Zero(4));
  ASSERT_EQ(s.stop_cause(), Cause::kEncoderJump);
  for (int k = 0; k < 100; ++k) s.update(jumped, VecN::Zero(4));
  const VecN out = s.output();
  for (int i = 0; i < L.n; ++i) EXPECT_NEAR(out[i], held[i], 1e-12);
}

// Over a bus the velocity is differenced from the counts, so an encoder jump is also a velocity far
// over dq_max (and possibly a position past its limit) on the same tick. The sensor's own check
// names the stop, and the output holds gravity: not tau_gravity - D dq from the spurious dq.
TEST(SupervisorOutput, AnEncoderJumpWithItsDifferencedVelocityStopsOnTheJumpAndHoldsGravity) {
  const SafetyLimits L = test_limits();
  const SafetyInput in = nominal();
  const VecN held = in.tau_gravity;
  for (const double jump : {0.5, 1.2}) {  // 1.2 rad also puts q[2] past q_max (1.2 + 0.25)
    Supervisor t;
    enable(t, L, in);
    t.update(in, VecN::Zero(4));
    SafetyInput jumped = in;
    jumped.q[2] += jump;
    jumped.dq[2] = jump / L.inner_dt;  // the counts' difference quotient: 500 or 1200 rad/s
    jumped.tau_gravity = vec({-4.0, 9.0, 3.0, 0.0});
    t.update(jumped, VecN::Zero(4));
    ASSERT_EQ(t.state(), SafetyState::kProtectiveStop);
    EXPECT_EQ(t.stop_cause(), Cause::kEncoderJump) << safety::to_string(t.stop_cause()) << ", jump " << jump;
    for (int k = 0; k < 100; ++k) t.update(jumped, VecN::Zero(4));
    // After the ramp: the gravity held from before the jump, where the damped stop would have
    // commanded tau_gravity - D dq = 3 - 2 x 500 N m on joint 2 (bounded only by tau_max).
    for (int i = 0; i < L.n; ++i) EXPECT_NEAR(t.output()[i], held[i], 1e-12) << "joint " << i << ", jump " << jump;
  }
}

TEST(SupervisorOutput, EscalationToFaultRestartsTheRampFromTheCurrentOutput) {
  const SafetyLimits L = test_limits();
  Supervisor s;
  enable(s, L);
  SafetyInput in = nominal();
  const VecN tau = vec({12.0, -12.0, 9.0, -9.0});
  VecN prev = s.update(in, tau);
  s.request_estop(0.0);
  for (int k = 0; k < 10; ++k) prev = s.update(in, tau);
  SafetyInput bad = in;
  bad.read_ok = false;
  const VecN& out = s.update(bad, tau);
  ASSERT_EQ(s.state(), SafetyState::kFault);
  for (int i = 0; i < L.n; ++i) {
    EXPECT_LE(std::abs(out[i] - prev[i]), 25.0 * L.inner_dt / L.ramp_time) << i;
  }
}

// Random garbage in every field, random requests: the output is finite and within tau_max.
TEST(SupervisorOutput, AlwaysFiniteAndWithinTauMaxUnderRandomNonFiniteInput) {
  const SafetyLimits L = test_limits(true);
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double specials[] = {kNaN, kInf, -kInf, 1e300, -1e300, 0.0};
  const auto pick = [&](double normal) {
    return u(rng) < 0.1 ? specials[static_cast<int>(u(rng) * 6) % 6] : normal;
  };
  Supervisor s;
  s.configure(L);
  long checked = 0;
  for (int step = 0; step < 50000; ++step) {
    const double a = u(rng);
    if (a < 0.02) {
      s.request_enable(0.0);
    } else if (a < 0.03) {
      s.request_reset(0.0);
    } else if (a < 0.035) {
      s.request_estop(0.0);
    }
    SafetyInput in = nominal();
    VecN tau(L.n);
    for (int i = 0; i < L.n; ++i) {
      in.q[i] = pick(in.q[i] + 0.001 * (u(rng) - 0.5));
      in.dq[i] = pick(2.0 * (u(rng) - 0.5));
      in.q_pot[i] = pick(in.q[i]);
      in.tau_gravity[i] = pick(in.tau_gravity[i]);
      tau[i] = pick(40.0 * (u(rng) - 0.5));
    }
    in.ee_speed = pick(0.5);
    in.cuff_force = pick(10.0);
    in.seconds_since_heartbeat = pick(0.1);
    in.read_ok = u(rng) > 0.01;
    in.fresh = u(rng) > 0.01;
    const VecN& out = s.update(in, tau);
    ASSERT_TRUE(bounded(out, L)) << "step " << step << " state " << to_string(s.state());
    ++checked;
  }
  EXPECT_EQ(checked, 50000);
}

TEST(SupervisorOutput, WrongSizedInputsAreFaultsNotOutOfBoundsReads) {
  const SafetyLimits L = test_limits();
  Supervisor s;
  enable(s, L);
  SafetyInput in = nominal();
  in.q = VecN::Zero(2);
  expect_bounded(s.update(in, VecN::Zero(4)), L);
  EXPECT_EQ(s.state(), SafetyState::kFault);
  EXPECT_EQ(s.last_event().cause, Cause::kNonFiniteSensor);
  EXPECT_EQ(s.last_event().value, 2.0);
  EXPECT_EQ(s.last_event().limit, 4.0);
  // has_pots without potentiometer readings is the same fault: has_pots must match the input.
  Supervisor p;
  const SafetyLimits Lp = test_limits(true);
  p.configure(Lp);
  SafetyInput no_pots = nominal();
  no_pots.q_pot = VecN::Zero(0);
  p.update(no_pots, VecN::Zero(4));
  EXPECT_FALSE(p.request_enable(0.0));
  EXPECT_EQ(p.last_event().cause, Cause::kNonFiniteSensor);
  EXPECT_EQ(p.last_event().value, 0.0);
  Supervisor t;
  enable(t, L);
  expect_bounded(t.update(nominal(), VecN::Zero(3)), L);
  EXPECT_EQ(t.stop_cause(), Cause::kNonFiniteCommand);
}

// --- event log and real-time behaviour -------------------------------------------------------

TEST(SupervisorEvents, RingKeepsTheNewestAndCountsDrops) {
  Supervisor s;
  s.configure(test_limits());
  s.update(nominal(), VecN::Zero(4));
  const int n = static_cast<int>(Supervisor::kEventCapacity) + 44;
  for (int k = 0; k < n; ++k) s.request_estop(static_cast<double>(k));
  EXPECT_EQ(s.event_count(), n);
  EXPECT_EQ(s.count(Cause::kEstopRequest), n);
  EXPECT_EQ(s.events_dropped(), 44);
  EXPECT_EQ(s.pending_events(), Supervisor::kEventCapacity);
  std::vector<SafetyEvent> out(300);
  const std::size_t got = s.drain(out.data(), out.size());
  ASSERT_EQ(got, Supervisor::kEventCapacity);
  EXPECT_DOUBLE_EQ(out[0].t, 44.0);
  EXPECT_DOUBLE_EQ(out[got - 1].t, n - 1.0);
  EXPECT_DOUBLE_EQ(s.last_event().t, n - 1.0);
  SafetyEvent e;
  EXPECT_FALSE(s.pop_event(e));
}

TEST(SupervisorRealtime, UpdateAndRequestsNeverAllocate) {
  const SafetyLimits L = test_limits(true);
  Supervisor s;
  s.configure(L);
  SafetyInput in = nominal();
  VecN tau = VecN::Zero(L.n);
  SafetyEvent drained[16];
  bool ok = true;
  long trips = 0;
  armrehab::testing::AllocationScope scope;
  s.activate();
  for (int k = 0; k < 20000; ++k) {
    SafetyInput x = in;
    x.t = k * 1e-3;
    const int phase = k % 400;
    if (phase == 0) {
      s.request_reset(x.t);
    } else if (phase == 2) {
      s.request_enable(x.t);
    }
    // One fault kind per cycle.
    const int kind = (k / 400) % 8;
    if (phase > 100 && phase < 130) {
      switch (kind) {
        case 0: x.q[1] = kNaN; break;
        case 1: x.dq[0] = 4.0; break;
        case 2: tau[2] = kNaN; break;
        case 3: x.read_ok = false; break;
        case 4: x.q_pot[0] += 1.0; break;
        case 5: x.cuff_force = 100.0; break;
        case 6: s.request_estop(x.t); break;
        default: x.q[0] += 0.1; break;
      }
    } else {
      tau = VecN::Constant(L.n, 1.0);
    }
    if (phase == 200) {
      for (int r = 0; r < 300; ++r) s.request_enable(x.t);  // overflows the ring
    }
    const VecN& out = s.update(x, tau);
    ok = ok && bounded(out, L);
    if (phase == 150) {
      trips += s.state() != SafetyState::kEnabled;
      s.drain(drained, 16);
    }
  }
  const long allocations = scope.count();
  EXPECT_EQ(allocations, 0);
  EXPECT_TRUE(ok);
  EXPECT_GT(trips, 40);
  EXPECT_GT(s.events_dropped(), 0);
}

}  // namespace
}  // namespace armrehab::safety
