// Every injected fault, through the whole stack (plant, subject, controller, limiter, supervisor,
// executive): detected within a stated number of ticks, a safe state reached, the torque limits
// never exceeded, and exactly one event-log entry with the cause.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "armrehab/protocol/session.hpp"

namespace armrehab::protocol {
namespace {

struct FaultCase {
  const char* fault;         // command-line name
  const char* robot;         // where it is exercised
  int joint;                 // affected joint (scheduled through FaultInjector directly)
  safety::Cause cause;       // expected first trip
  safety::SafetyState state; // state reached
  double max_delay;          // detection bound after the fault time [s]
  safety::Cause alt = safety::Cause::kNone;  // an equally valid first trip
};

void PrintTo(const FaultCase& c, std::ostream* os) { *os << c.fault << "@" << c.robot; }

class FaultDetection : public ::testing::TestWithParam<FaultCase> {};

TEST_P(FaultDetection, IsDetectedSafeWithinLimitsAndLoggedOnce) {
  const FaultCase& fc = GetParam();
  constexpr double kFaultTime = 0.5;
  SessionConfig c;
  c.robot = model::robot_kind_from_string(fc.robot);
  c.controller = "transparent";
  c.duration = kFaultTime + 1.0;
  c.keep_log = true;
  Session s(c);
  rt::Fault f;
  f.type = rt::fault_from_string(fc.fault);
  f.time = kFaultTime;
  f.joint = fc.joint;
  s.faults().schedule(f);
  const SessionResult r = s.run();

  // Enabled before the fault, safe state after it.
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.front().cause, safety::Cause::kEnableRequest);
  EXPECT_EQ(r.final_state, fc.state) << safety::to_string(r.final_state);
  // The first trip after the enable carries the expected cause, within the stated delay.
  const safety::SafetyEvent* trip = nullptr;
  int with_cause = 0;
  for (const auto& e : r.events) {
    if (e.cause == fc.cause || (fc.alt != safety::Cause::kNone && e.cause == fc.alt)) ++with_cause;
    if (!trip && e.from == safety::SafetyState::kEnabled && e.to != safety::SafetyState::kEnabled) {
      trip = &e;
    }
  }
  ASSERT_NE(trip, nullptr) << "no trip";
  EXPECT_TRUE(trip->cause == fc.cause || trip->cause == fc.alt) << safety::to_string(trip->cause);
  EXPECT_GE(trip->t, kFaultTime);
  EXPECT_LE(trip->t - kFaultTime, fc.max_delay);
  EXPECT_EQ(with_cause, 1);
  // Torque never beyond the limits, and always finite.
  for (int i = 0; i < r.peak_torque.size(); ++i) {
    EXPECT_LE(r.peak_torque[i], r.torque_limit[i] + 1e-12) << "joint " << i;
  }
  for (const auto& rec : r.log) {
    for (int i = 0; i < r.peak_torque.size(); ++i) ASSERT_TRUE(std::isfinite(rec.tau[i]));
  }
}

using safety::Cause;
using safety::SafetyState;
// Detection bounds: one tick for what the sensors show at once, the configured persistence for
// the rest (docs/safety.md): stale 50 ms, watchdog 50 ms, heartbeat 0.5 s, saturation 0.1 s,
// actuator 20 ms, potentiometers 20 ms after the frozen joint has drifted 0.05 rad.
INSTANTIATE_TEST_SUITE_P(
    AllFaults, FaultDetection,
    ::testing::Values(
        FaultCase{"nan_encoder", "emu", 1, Cause::kNonFiniteSensor, SafetyState::kFault, 2e-4},
        FaultCase{"nan_encoder", "able", 1, Cause::kNonFiniteSensor, SafetyState::kFault, 2e-3},
        FaultCase{"encoder_jump", "emu", 0, Cause::kEncoderJump, SafetyState::kProtectiveStop, 2e-4},
        FaultCase{"encoder_jump", "able", 2, Cause::kEncoderJump, SafetyState::kProtectiveStop, 2e-3},
        FaultCase{"frozen_encoder", "emu", 1, Cause::kPotDisagreement, SafetyState::kProtectiveStop, 0.9},
        FaultCase{"velocity_spike", "emu", 2, Cause::kVelocityLimit, SafetyState::kProtectiveStop, 2e-4},
        FaultCase{"velocity_spike", "able", 1, Cause::kVelocityLimit, SafetyState::kProtectiveStop, 2e-3},
        FaultCase{"dead_actuator", "emu", 1, Cause::kActuatorFault, SafetyState::kFault, 0.03},
        FaultCase{"dead_actuator", "able", 1, Cause::kActuatorFault, SafetyState::kFault, 0.03},
        FaultCase{"read_timeout", "emu", 0, Cause::kReadTimeout, SafetyState::kFault, 2e-4},
        FaultCase{"read_timeout", "able", 0, Cause::kReadTimeout, SafetyState::kFault, 2e-3},
        FaultCase{"heartbeat_loss", "emu", 0, Cause::kHeartbeatLoss, SafetyState::kProtectiveStop, 0.61},
        FaultCase{"outer_overrun", "able", 0, Cause::kOuterWatchdog, SafetyState::kProtectiveStop, 0.06},
        FaultCase{"outer_overrun", "emu", 0, Cause::kOuterWatchdog, SafetyState::kProtectiveStop, 0.06},
        FaultCase{"nan_command", "emu", 0, Cause::kNonFiniteCommand, SafetyState::kProtectiveStop, 2e-4},
        // A runaway at full torque speeds the robot up: the speed checks may see it first.
        FaultCase{"runaway", "able", 0, Cause::kTorqueLimit, SafetyState::kProtectiveStop, 0.11,
                  Cause::kVelocityLimit},
        FaultCase{"runaway", "emu", 0, Cause::kTorqueLimit, SafetyState::kProtectiveStop, 0.11,
                  Cause::kEeSpeed}));

}  // namespace
}  // namespace armrehab::protocol
