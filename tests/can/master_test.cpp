// The master against simulated drives on the in-process bus: boot, configuration in the order
// drives require, enable, a 1 kHz torque loop on the ABLE's 4 drives, and every fault path.
#include "armrehab/can/master.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "armrehab/can/sdo.hpp"
#include "armrehab/can/sim_network.hpp"

namespace armrehab::can {
namespace {

using cia402::PowerState;

// Records the SDO requests to one node.
struct SdoLog final : FrameTap {
  int node = 1;
  std::vector<SdoMessage> writes;
  void on_frame(double, const Frame& f) override {
    if (f.id != 0x600u + node) return;
    if (auto m = decode_sdo(f); m && m->command == SdoCommand::kDownloadInitiate) writes.push_back(*m);
  }
};

struct Loop {
  explicit Loop(int n = 4, std::uint32_t rated = 1000) : net(drives(n, rated)), master(params(n, rated)) {}
  static std::vector<SimDriveParams> drives(int n, std::uint32_t rated) {
    std::vector<SimDriveParams> d;
    for (int i = 0; i < n; ++i) {
      SimDriveParams p;
      p.node = i + 1;
      p.rated_torque = rated;
      d.push_back(p);
    }
    return d;
  }
  static MasterParams params(int n, std::uint32_t rated) {
    MasterParams p;
    for (int i = 0; i < n; ++i) {
      DriveSetup d;
      d.node = i + 1;
      d.rated_torque = rated;
      p.drives.push_back(d);
    }
    return p;
  }
  // One 1 ms cycle: the master reads, steps, syncs; then the drives answer.
  void tick() {
    Frame f;
    while (net.master_port().receive(f)) master.on_frame(t, f);
    out.clear();
    master.step(t, out);
    if (master.status() == MasterStatus::kOperational) master.sync(t, out);
    for (int k = 0; k < out.count; ++k) net.master_port().send(out.frames[k]);
    net.step(t);
    ++cycle;
    t = cycle * 1e-3;
  }
  bool run_until(auto done, int max_cycles) {
    for (int k = 0; k < max_cycles; ++k) {
      if (done()) return true;
      tick();
    }
    return done();
  }
  bool boot() {
    master.start(t);
    return run_until([&] { return master.status() == MasterStatus::kOperational ||
                                  master.status() == MasterStatus::kFailed; }, 3000) &&
           master.status() == MasterStatus::kOperational;
  }
  bool enable() {
    master.set_target(PowerState::kOperationEnabled);
    return run_until([&] { return master.all_in(PowerState::kOperationEnabled); }, 50);
  }
  SimNetwork net;
  Master master;
  FrameBatch out;
  double t = 0;
  long cycle = 0;
};

TEST(CanopenMaster, BootsAndConfiguresEveryDrive) {
  Loop l;
  ASSERT_TRUE(l.boot()) << l.master.describe();
  EXPECT_LT(l.t, 0.5);  // start-up time on the simulated bus
  for (int i = 0; i < 4; ++i) {
    const SimDrive& d = l.net.drive(i);
    EXPECT_EQ(d.nmt(), NmtState::kOperational);
    EXPECT_EQ(d.mode(), cia402::kModeCyclicSynchronousTorque);
    EXPECT_EQ(d.heartbeat_ms(), 10);
    EXPECT_EQ(d.consumer(), (127u << 16) | 50u);
    EXPECT_EQ(d.quick_stop_option(), 6);
    EXPECT_EQ(d.fault_reaction_option(), 0);
    EXPECT_EQ(l.master.feedback(i).rated_torque, 1000u);
  }
}

TEST(CanopenMaster, WritesEachPdoInTheRequiredOrder) {
  Loop l;
  SdoLog log;
  log.node = 2;
  l.net.bus().set_tap(&log);
  ASSERT_TRUE(l.boot()) << l.master.describe();
  std::vector<std::string> tpdo;
  for (const auto& m : log.writes) {
    if (m.index != 0x1800 && m.index != 0x1A00) continue;
    std::uint32_t v = 0;
    for (int i = 0; i < m.count; ++i) v |= static_cast<std::uint32_t>(m.data[i]) << (8 * i);
    char buf[40];
    std::snprintf(buf, sizeof buf, "%04X:%d=%X", m.index, m.sub, v);
    tpdo.push_back(buf);
  }
  const std::vector<std::string> want = {"1800:1=80000182", "1800:2=1",        "1A00:0=0",
                                         "1A00:1=60410010", "1A00:2=60640020", "1A00:3=60770010",
                                         "1A00:0=3",        "1800:1=182"};
  EXPECT_EQ(tpdo, want);
}

TEST(SimDriveRemap, RefusesAMappingWrittenInTheWrongOrder) {
  SimDrive d(SimDriveParams{});
  d.power_on(0);
  auto w32 = [&](std::uint16_t i, std::uint8_t s, std::uint32_t v) {
    std::uint8_t b[4];
    put_u32(b, v);
    return d.sdo_write(i, s, b, 4);
  };
  auto w8 = [&](std::uint16_t i, std::uint8_t s, std::uint8_t v) { return d.sdo_write(i, s, &v, 1); };
  // Valid PDO with one entry.
  ASSERT_EQ(w32(0x1A00, 1, 0x60410010), 0u);
  ASSERT_EQ(w8(0x1A00, 0, 1), 0u);
  ASSERT_EQ(w32(0x1800, 1, 0x181), 0u);
  // Entry while valid, sub0 while valid: unsupported access (Copley, CANopenNode).
  EXPECT_EQ(w32(0x1A00, 1, 0x60640020), sdo_abort::kUnsupportedAccess);
  EXPECT_EQ(w8(0x1A00, 0, 0), sdo_abort::kUnsupportedAccess);
  // Invalid, but sub0 still 1: the entry is refused too.
  ASSERT_EQ(w32(0x1800, 1, 0x80000181), 0u);
  EXPECT_EQ(w32(0x1A00, 1, 0x60640020), sdo_abort::kUnsupportedAccess);
  // In order it is accepted; an unmappable object and too many bits are refused.
  ASSERT_EQ(w8(0x1A00, 0, 0), 0u);
  EXPECT_EQ(w32(0x1A00, 1, 0x60760020), sdo_abort::kNotMappable);
  EXPECT_EQ(w32(0x1A00, 1, 0x60710010), sdo_abort::kNotMappable);  // an RPDO object in a TPDO
  for (std::uint8_t s = 1; s <= 3; ++s) ASSERT_EQ(w32(0x1A00, s, 0x60640020), 0u);
  EXPECT_EQ(w8(0x1A00, 0, 3), sdo_abort::kPdoLength);
  EXPECT_EQ(w8(0x1A00, 0, 2), 0u);
  // A valid PDO's identifier cannot change while valid.
  ASSERT_EQ(w32(0x1800, 1, 0x181), 0u);
  EXPECT_EQ(w32(0x1800, 1, 0x191), sdo_abort::kValue);
}

TEST(CanopenMaster, EnablesThroughTheCiA402Sequence) {
  Loop l;
  ASSERT_TRUE(l.boot());
  for (int k = 0; k < 3; ++k) l.tick();  // the first TPDOs
  for (int i = 0; i < 4; ++i) EXPECT_EQ(l.master.feedback(i).state, PowerState::kSwitchOnDisabled);
  ASSERT_TRUE(l.enable()) << l.master.describe();
  EXPECT_LT(l.master.syncs(), 12u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(l.net.drive(i).controlword(), cia402::kEnableOperation);
}

TEST(CanopenMaster, OneKilohertzTorqueLoopOnFourDrivesAllocatesNothing) {
  Loop l;
  ASSERT_TRUE(l.boot());
  ASSERT_TRUE(l.enable());
  armrehab::testing::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) {
    for (int i = 0; i < 4; ++i) {
      l.master.set_torque(i, static_cast<std::int16_t>((k % 200) - 100 + 10 * i));
      l.net.drive(i).set_feedback(1000 * k + i, 0);
    }
    l.tick();
    if (k >= 2) {
      for (int i = 0; i < 4; ++i) {
        // The torque set before cycle k acts at that cycle's SYNC.
        ASSERT_EQ(l.net.drive(i).applied_torque(), (k % 200) - 100 + 10 * i) << k;
        // The TPDO read at cycle k was sampled at the SYNC of cycle k - 1.
        ASSERT_EQ(l.master.feedback(i).position, 1000 * (k - 1) + i) << k;
        ASSERT_EQ(l.master.feedback(i).torque, ((k - 1) % 200) - 100 + 10 * i) << k;
      }
    }
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(l.master.fault().cause, FaultCause::kNone) << l.master.describe();
}

TEST(CanopenFaults, DriveFaultIsReportedAsEmcyAndStopsTheTorque) {
  Loop l;
  ASSERT_TRUE(l.boot());
  ASSERT_TRUE(l.enable());
  l.master.set_torque(1, 300);
  for (int k = 0; k < 5; ++k) l.tick();
  EXPECT_EQ(l.net.drive(1).applied_torque(), 300);
  l.net.fault(1, l.t, 0x2310);  // continuous over-current
  l.tick();
  l.tick();
  EXPECT_EQ(l.net.drive(1).applied_torque(), 0);
  EXPECT_EQ(l.master.fault().cause, FaultCause::kEmcy);
  EXPECT_EQ(l.master.fault().node, 2);
  EXPECT_EQ(l.master.fault().code, 0x2310u);
  EXPECT_NE(l.master.describe().find("EMCY on drive node 2: error code 0x2310 (current)"), std::string::npos)
      << l.master.describe();
  // Reset: fault reset with its edge, then the whole enable sequence again.
  l.master.clear_fault();
  ASSERT_TRUE(l.enable()) << l.master.describe();
  EXPECT_EQ(l.net.drive(1).last_emcy(), 0x0000);  // the drive's error reset
}

TEST(CanopenFaults, ADeadMotorAppliesNoTorqueAndReportsNoneWithoutAFault) {
  Loop l;
  ASSERT_TRUE(l.boot());
  ASSERT_TRUE(l.enable());
  l.master.set_torque(2, -250);
  for (int k = 0; k < 5; ++k) l.tick();
  EXPECT_EQ(l.net.drive(2).applied_torque(), -250);
  EXPECT_EQ(l.master.feedback(2).torque, -250);
  l.net.drive(2).set_dead_motor(true);
  l.tick();  // the SYNC of this cycle: no current
  EXPECT_EQ(l.net.drive(2).applied_torque(), 0);
  l.tick();  // its TPDO: 0x6077 reads 0
  EXPECT_EQ(l.master.feedback(2).torque, 0);
  // The dictionary says the same, over SDO's own path.
  std::uint8_t buf[4] = {};
  std::size_t size = 0;
  ASSERT_EQ(l.net.drive(2).sdo_read(0x6077, 0, buf, sizeof buf, size), 0u);
  EXPECT_EQ(size, 2u);
  EXPECT_EQ(static_cast<std::int16_t>(buf[0] | (buf[1] << 8)), 0);
  // The drive does not know: still operation enabled, no EMCY, no master fault; the others run.
  EXPECT_EQ(l.net.drive(2).power_state(), PowerState::kOperationEnabled);
  EXPECT_EQ(l.master.feedback(2).state, PowerState::kOperationEnabled);
  EXPECT_EQ(l.net.drive(2).last_emcy(), 0x0000);
  EXPECT_EQ(l.master.fault().cause, FaultCause::kNone) << l.master.describe();
  l.master.set_torque(1, 120);
  l.tick();
  EXPECT_EQ(l.net.drive(1).applied_torque(), 120);
  // Repaired, the target torque acts again at the next SYNC.
  l.net.drive(2).set_dead_motor(false);
  l.tick();
  EXPECT_EQ(l.net.drive(2).applied_torque(), -250);
}

TEST(CanopenFaults, LostHeartbeatIsNamedWithTheNode) {
  Loop l;
  ASSERT_TRUE(l.boot());
  l.net.drive(2).stop_heartbeat();
  for (int k = 0; k < 80; ++k) l.tick();
  EXPECT_EQ(l.master.fault().cause, FaultCause::kHeartbeatLost);
  EXPECT_EQ(l.master.fault().node, 3);
  EXPECT_NE(l.master.describe().find("lost heartbeat on drive node 3"), std::string::npos);
}

TEST(CanopenFaults, MissingTpdoAtSyncAfterTwoPeriods) {
  Loop l;
  ASSERT_TRUE(l.boot());
  l.net.drive(0).drop_tpdos(true);
  l.tick();
  l.tick();
  EXPECT_EQ(l.master.fault().cause, FaultCause::kNone);  // one late TPDO is tolerated
  l.tick();
  EXPECT_EQ(l.master.fault().cause, FaultCause::kTpdoMissing);
  EXPECT_EQ(l.master.fault().node, 1);
}

TEST(CanopenFaults, SdoAbortDuringConfigurationFailsStartUpWithTheReason) {
  Loop l;
  l.net.drive(3).abort_write(0x1A00, 1, sdo_abort::kNotMappable);
  l.master.start(0);
  l.run_until([&] { return l.master.status() == MasterStatus::kFailed; }, 3000);
  ASSERT_EQ(l.master.status(), MasterStatus::kFailed);
  EXPECT_EQ(l.master.fault().cause, FaultCause::kSdo);
  EXPECT_EQ(l.master.describe(),
            "canopen start-up failed: drive node 4: SDO write 0x1A00:01 = 0x60410010 (TPDO1 "
            "statusword, position, torque): aborted by the server, abort code 0x06040041 object "
            "cannot be mapped to the PDO after 1 attempt(s)");
}

TEST(CanopenFaults, SilentMasterLeavesTheDrivesWithoutTorque) {
  Loop l;
  ASSERT_TRUE(l.boot());
  ASSERT_TRUE(l.enable());
  for (int i = 0; i < 4; ++i) l.master.set_torque(i, 200);
  for (int k = 0; k < 3; ++k) l.tick();
  l.master.go_silent();
  const double t_silent = l.t;
  double t_safe = -1;
  for (int k = 0; k < 200 && t_safe < 0; ++k) {
    l.tick();
    bool all = true;
    for (int i = 0; i < 4; ++i) {
      all = all && l.net.drive(i).power_state() == PowerState::kFault && l.net.drive(i).applied_torque() == 0;
    }
    if (all) t_safe = l.t;
  }
  ASSERT_GT(t_safe, 0) << "the drives kept going without the master";
  // Within the consumer time (50 ms) after the last heartbeat (10 ms period), plus a cycle.
  EXPECT_LE(t_safe - t_silent, 0.050 + 0.010 + 0.002);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(l.net.drive(i).last_emcy(), 0x8130);
}

TEST(CanopenFaults, MissingDriveFailsBootWithItsNode) {
  SimNetwork net(Loop::drives(2, 1000));
  MasterParams p = Loop::params(3, 1000);
  Master m(p);
  FrameBatch out;
  m.start(0);
  for (int k = 0; k < 3000 && m.status() == MasterStatus::kBooting; ++k) {
    Frame f;
    while (net.master_port().receive(f)) m.on_frame(k * 1e-3, f);
    out.clear();
    m.step(k * 1e-3, out);
    for (int i = 0; i < out.count; ++i) net.master_port().send(out.frames[i]);
    net.step(k * 1e-3);
  }
  EXPECT_EQ(m.status(), MasterStatus::kFailed);
  EXPECT_NE(m.describe().find("no boot-up message from drive node(s) 3"), std::string::npos) << m.describe();
}

TEST(CanopenFaults, RatedTorqueMismatchIsAConfigurationError) {
  SimNetwork net(Loop::drives(1, 800));
  Master m(Loop::params(1, 1000));
  FrameBatch out;
  m.start(0);
  for (int k = 0; k < 3000 && m.status() != MasterStatus::kFailed; ++k) {
    Frame f;
    while (net.master_port().receive(f)) m.on_frame(k * 1e-3, f);
    out.clear();
    m.step(k * 1e-3, out);
    for (int i = 0; i < out.count; ++i) net.master_port().send(out.frames[i]);
    net.step(k * 1e-3);
  }
  EXPECT_NE(m.describe().find("rated torque): 800 mN m, the configuration says 1000 mN m"), std::string::npos)
      << m.describe();
}

TEST(CanopenMaster, RefusesBadParameters) {
  MasterParams p = Loop::params(4, 1000);
  p.drives.push_back(p.drives[0]);
  EXPECT_THROW(Master{p}, std::invalid_argument);
  p = Loop::params(2, 1000);
  p.drives[1].node = 1;
  EXPECT_THROW(Master{p}, std::invalid_argument);
  p = Loop::params(2, 1000);
  p.drive_consumer_ms = 5;
  try {
    Master m(p);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("drive_consumer_ms = 5"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace armrehab::can
