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

// One fault over the bus and on SimHardware: the first trip of each, which must be the same cause
// on the same joint, ending in the same state; the delays from the fault are recorded.
struct BothBackends {
  protocol::SessionResult bus, sim;
  const safety::SafetyEvent* on_bus = nullptr;
  const safety::SafetyEvent* on_sim = nullptr;
};

BothBackends trip_on_both(const std::string& fault, double at, Cause cause, int joint) {
  BothBackends r{protocol::Session(able("canopen", fault, 1.0)).run(), protocol::Session(able("sim", fault, 1.0)).run()};
  r.on_bus = first_trip(r.bus);
  r.on_sim = first_trip(r.sim);
  if (!r.on_bus || !r.on_sim) {
    ADD_FAILURE() << fault << " went undetected " << (r.on_bus ? "on SimHardware" : "over the bus");
    return r;
  }
  EXPECT_EQ(r.on_bus->cause, cause) << safety::to_string(r.on_bus->cause);
  EXPECT_EQ(r.on_sim->cause, cause) << safety::to_string(r.on_sim->cause);
  EXPECT_EQ(r.on_bus->joint, joint);
  EXPECT_EQ(r.bus.final_state, r.sim.final_state);
  ::testing::Test::RecordProperty("delay_bus_s", std::to_string(r.on_bus->t - at));
  ::testing::Test::RecordProperty("delay_sim_s", std::to_string(r.on_sim->t - at));
  return r;
}

TEST(CanopenSensorFaults, AnEncoderJumpOverTheBusStopsAsOnSimHardware) {
  const BothBackends r = trip_on_both("encoder_jump@0.5:2", 0.5, Cause::kEncoderJump, 2);
  ASSERT_TRUE(r.on_bus && r.on_sim);
  // The drives' feedback reaches the controller one SYNC (1 ms) later than SimHardware's.
  EXPECT_GE(r.on_bus->t, r.on_sim->t);
  EXPECT_LE(r.on_bus->t - r.on_sim->t, 2e-3 + 1e-9);
  // The position actual jumped by kJump (0.5 rad) between two samples, to the count.
  double largest = 0;
  for (size_t k = 1; k < r.bus.log.size(); ++k) {
    largest = std::max(largest, std::abs(r.bus.log[k].q[2] - r.bus.log[k - 1].q[2]));
  }
  EXPECT_NEAR(largest, rt::kJump, 0.01);
}

TEST(CanopenSensorFaults, ADeadActuatorOverTheBusFaultsAsOnSimHardware) {
  // The drive reports no torque (its torque actual, 0x6077) while the law commands some: the
  // supervisor's actuator_fault, as on SimHardware (docs/safety.md: 20-21 ms there).
  const BothBackends r = trip_on_both("dead_actuator@0.3:1", 0.3, Cause::kActuatorFault, 1);
  ASSERT_TRUE(r.on_bus && r.on_sim);
  EXPECT_EQ(r.bus.final_state, SafetyState::kFault);
  EXPECT_NEAR(r.on_bus->t, r.on_sim->t, 3e-3);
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
