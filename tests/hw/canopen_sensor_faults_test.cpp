// The sensor and actuator faults on the simulated drives (SimCanopenLink): a frozen encoder, an
// encoder jump, a dead actuator and an external torque over the bus, against the same faults on
// SimHardware, and the refusal of SimHardware's other sensor faults over canopen. A frozen encoder's velocity over the bus is differenced from
// the same frozen counts (0x606C is not in the TPDOs), so stale_sensor rule 2 cannot see it on
// either backend (docs/safety.md, docs/canopen.md): only the momentum residual can.
#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/protocol/session.hpp"
#include "armrehab/rt/fault_injector.hpp"
#include "stiff_law.hpp"

namespace armrehab::hw {
namespace {

using protocol::SessionConfig;
using safety::Cause;
using safety::SafetyState;

SessionConfig able(const std::string& hardware, const std::string& fault, double duration) {
  SessionConfig c;
  c.robot = model::RobotKind::kAble;
  c.duration = duration;
  c.hardware = hardware;
  c.faults = {fault};
  c.keep_log = true;
  return c;
}

using testing::stiff_law;

const safety::SafetyEvent* first_trip(const protocol::SessionResult& r) {
  for (const auto& e : r.events) {
    if (e.cause != Cause::kEnableRequest) return &e;
  }
  return nullptr;
}

TEST(CanopenSensorFaults, AFrozenEncoderUnderTheTransparentLawGoesUnseenOnBothBackends) {
  const protocol::SessionResult bus = protocol::Session(able("canopen", "frozen_encoder@0.5:1", 1.5)).run();
  const protocol::SessionResult sim = protocol::Session(able("sim", "frozen_encoder@0.5:1", 1.5)).run();
  SessionConfig nominal = able("canopen", "frozen_encoder@0.5:1", 1.5);
  nominal.faults.clear();
  const protocol::SessionResult none = protocol::Session(nominal).run();
  // The drive's position actual holds from the fault (one SYNC later at the controller), and the
  // velocity differenced from it is zero: rule 2 (|dq| > 0.2 rad/s on a frozen joint) cannot fire.
  int after = 0;
  double q_frozen = 0;
  for (const rt::TickRecord& rec : bus.log) {
    if (rec.t < 0.51) continue;
    if (after++ == 0) q_frozen = rec.q[1];
    EXPECT_EQ(rec.q[1], q_frozen) << "t " << rec.t;
    EXPECT_EQ(rec.dq[1], 0.0) << "t " << rec.t;
  }
  EXPECT_GT(after, 900);
  EXPECT_EQ(bus.final_state, SafetyState::kEnabled);
  EXPECT_EQ(first_trip(bus), nullptr) << safety::to_string(first_trip(bus)->cause);
  EXPECT_EQ(sim.final_state, SafetyState::kEnabled);
  // The residual's only trace, the step -K_O M dq at the freeze, is the same over the bus
  // (docs/safety.md: 3.6 N m on SimHardware), and well above the nominal run's.
  EXPECT_NEAR(bus.peak_residual[1], sim.peak_residual[1], 0.2 * sim.peak_residual[1]);
  EXPECT_GT(bus.peak_residual[1], 3 * none.peak_residual[1]);
  ::testing::Test::RecordProperty("peak_residual_bus", std::to_string(bus.peak_residual[1]));
  ::testing::Test::RecordProperty("peak_residual_sim", std::to_string(sim.peak_residual[1]));
}

TEST(CanopenSensorFaults, AFrozenEncoderUnderAStiffLawTripsTheResidualOverTheBus) {
  const protocol::SessionResult r = protocol::Session(able("canopen", "frozen_encoder@0.5:1", 2.0), stiff_law()).run();
  const safety::SafetyEvent* trip = first_trip(r);
  ASSERT_NE(trip, nullptr) << "the frozen encoder went undetected over the bus";
  EXPECT_EQ(trip->cause, Cause::kMomentumResidual) << safety::to_string(trip->cause);
  EXPECT_EQ(trip->joint, 1);
  ::testing::Test::RecordProperty("delay_s", std::to_string(trip->t - 0.5));
}

TEST(CanopenSensorFaults, AnExternalTorqueTripsTheResidualOverTheBus) {
  SessionConfig c = able("canopen", "external_torque@0.5:3", 1.0);
  c.with_subject = false;
  const protocol::SessionResult r = protocol::Session(c, stiff_law()).run();
  const safety::SafetyEvent* trip = first_trip(r);
  ASSERT_NE(trip, nullptr) << "the external torque went undetected over the bus";
  EXPECT_EQ(trip->cause, Cause::kMomentumResidual) << safety::to_string(trip->cause);
  EXPECT_EQ(trip->joint, 3);
  EXPECT_GE(trip->t - 0.5, 0.02);  // never before the debounce
  ::testing::Test::RecordProperty("delay_s", std::to_string(trip->t - 0.5));
}

TEST(CanopenSensorFaults, AnEncoderJumpOverTheBusStopsAsOnSimHardware) {
  const protocol::SessionResult bus = protocol::Session(able("canopen", "encoder_jump@0.5:2", 1.0)).run();
  const protocol::SessionResult sim = protocol::Session(able("sim", "encoder_jump@0.5:2", 1.0)).run();
  const safety::SafetyEvent* b = first_trip(bus);
  const safety::SafetyEvent* s = first_trip(sim);
  ASSERT_NE(b, nullptr) << "the encoder jump went undetected over the bus";
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(b->cause, Cause::kEncoderJump) << safety::to_string(b->cause);
  EXPECT_EQ(b->joint, 2);
  EXPECT_EQ(b->cause, s->cause);
  EXPECT_EQ(bus.final_state, sim.final_state);
  // The drives' feedback reaches the controller one SYNC (1 ms) later than SimHardware's.
  EXPECT_GE(b->t, s->t);
  EXPECT_LE(b->t - s->t, 2e-3 + 1e-9);
  // The position actual jumped by kJump (0.5 rad) between two samples, to the count.
  double largest = 0;
  for (size_t k = 1; k < bus.log.size(); ++k) {
    largest = std::max(largest, std::abs(bus.log[k].q[2] - bus.log[k - 1].q[2]));
  }
  EXPECT_NEAR(largest, rt::kJump, 0.01);
  ::testing::Test::RecordProperty("delay_bus_s", std::to_string(b->t - 0.5));
  ::testing::Test::RecordProperty("delay_sim_s", std::to_string(s->t - 0.5));
}

TEST(CanopenSensorFaults, ADeadActuatorOverTheBusFaultsAsOnSimHardware) {
  const protocol::SessionResult bus = protocol::Session(able("canopen", "dead_actuator@0.3:1", 1.0)).run();
  const protocol::SessionResult sim = protocol::Session(able("sim", "dead_actuator@0.3:1", 1.0)).run();
  const safety::SafetyEvent* b = first_trip(bus);
  const safety::SafetyEvent* s = first_trip(sim);
  ASSERT_NE(b, nullptr) << "the dead actuator went undetected over the bus";
  ASSERT_NE(s, nullptr);
  // The drive reports no torque (its torque actual, 0x6077) while the law commands some: the
  // supervisor's actuator_fault, as on SimHardware (docs/safety.md: 20-21 ms there).
  EXPECT_EQ(b->cause, Cause::kActuatorFault) << safety::to_string(b->cause);
  EXPECT_EQ(b->joint, 1);
  EXPECT_EQ(b->cause, s->cause);
  EXPECT_EQ(bus.final_state, sim.final_state);
  EXPECT_NEAR(b->t - 0.3, s->t - 0.3, 3e-3);
  ::testing::Test::RecordProperty("delay_bus_s", std::to_string(b->t - 0.3));
  ::testing::Test::RecordProperty("delay_sim_s", std::to_string(s->t - 0.3));
}

TEST(CanopenSensorFaults, SimHardwareOnlySensorFaultsAreRefusedNotIgnored) {
  // A count cannot be NaN, the drives' velocity is not on the bus (CanopenHardware differences
  // the counts), and the bus's own timeouts are master_silent and tpdo_missing.
  for (const char* f : {"nan_encoder@0.5", "velocity_spike@1", "read_timeout@0.2"}) {
    try {
      protocol::validate(able("canopen", f, 1.0));
      ADD_FAILURE() << f << " was accepted";
    } catch (const std::invalid_argument& e) {
      const std::string type = std::string(f).substr(0, std::string(f).find('@'));
      EXPECT_EQ(std::string(e.what()).rfind("session: fault " + type + " acts on SimHardware only", 0), 0u) << e.what();
    }
    EXPECT_NO_THROW(protocol::validate(able("sim", f, 1.0)));
  }
  for (const char* f : {"encoder_jump@0.5:2", "dead_actuator@0.1", "frozen_encoder@0.5:1"}) {
    EXPECT_NO_THROW(protocol::validate(able("canopen", f, 1.0))) << f;
  }
}

}  // namespace
}  // namespace armrehab::hw
