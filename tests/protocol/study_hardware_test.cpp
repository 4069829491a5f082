// Every study's sessions on the hardware the study names (protocol::StudyHardware): the one-line
// refusals, the store's identity and the record, and the same science over simulated CANopen drives
// as on SimHardware within stated tolerances: the ABLE's transparent reaches (transparency study)
// and the EMU's arm-weight support (arm-support study, holds and a reach, its elbow tracker beside
// the drives).
#include "armrehab/protocol/study_hardware.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "armrehab/protocol/arm_support_study.hpp"
#include "armrehab/protocol/session.hpp"
#include "armrehab/protocol/transparency_study.hpp"
#include "memory_sink.hpp"

namespace armrehab::protocol {
namespace {

std::string error_of(const StudyHardware& h) {
  try {
    validate(h);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(StudyHardware, RefusesWhatAStudyCannotRunInOneLine) {
  EXPECT_EQ(error_of({}), "");
  EXPECT_EQ(error_of({"canopen", "sim", ""}), "");
  EXPECT_EQ(error_of({"sim", "sim", "rate,delay"}), "");
  EXPECT_EQ(error_of({"ethercat", "sim", ""}), "study: --hardware 'ethercat' is not sim or canopen");
  EXPECT_EQ(error_of({"sim", "can0", ""}), "study: --bus can0 needs --hardware canopen");
  EXPECT_NE(error_of({"canopen", "can0", ""}).find("--bus can0: a study's subject and plant are simulated"),
            std::string::npos);
  EXPECT_NE(error_of({"canopen", "sim", "rate"}).find("--bus-effects rate act on SimHardware"), std::string::npos);
  EXPECT_NE(error_of({"sim", "sim", "rate,late"}).find("'late' is not rate"), std::string::npos);
}

TEST(StudyHardware, SimKeepsTheRecordItHadAndTheOthersAreNamed) {
  EXPECT_EQ(identity({}), "sim");
  EXPECT_EQ(config_record({}), "");
  EXPECT_EQ(identity({"canopen", "sim", ""}), "canopen, bus sim");
  EXPECT_EQ(config_record({"canopen", "sim", ""}), "\n# hardware: canopen, bus: sim\n");
  EXPECT_EQ(identity({"sim", "sim", "quantise,rate"}), "sim, bus effects rate,quantise");
  EXPECT_EQ(config_record({"sim", "sim", "all"}), "\n# hardware: sim, bus effects: rate,delay,velocity,quantise\n");
  TransparencyStudy s = load_transparency_study("", 1, 1);
  const std::string before = s.config_yaml;
  set_hardware(s, {"canopen", "sim", ""});
  EXPECT_EQ(s.config_yaml, before + "\n# hardware: canopen, bus: sim\n");
  EXPECT_EQ(s.hardware.hardware, "canopen");
  EXPECT_THROW(set_hardware(s, {"canopen", "can0", ""}), std::invalid_argument);
}

TEST(StudyHardware, TheFreeArmStaysOnThePlant) {
  SessionConfig free_arm;
  free_arm.robot = model::RobotKind::kNone;
  apply({"canopen", "sim", ""}, free_arm);
  EXPECT_EQ(free_arm.hardware, "sim");
  SessionConfig emu;
  emu.robot = model::RobotKind::kEmu;
  apply({"sim", "sim", "rate,quantise"}, emu);
  EXPECT_EQ(emu.hardware, "sim");
  EXPECT_TRUE(emu.bus_effects.rate && emu.bus_effects.quantise && !emu.bus_effects.delay);
  EXPECT_DOUBLE_EQ(inner_rate(emu), 1000.0);  // the EMU's drives' SYNC
}

// Tolerances, stated before the comparison from docs/canopen.md's reduced interaction and
// transparency runs (ABLE: every metric within 0.3 %): 1 % of the RMS cuff force and the peak
// speed, 0.5 mm of the end-point accuracy.
TEST(StudyHardware, AbleReachesOverTheBusMatchSimHardware) {
  TransparencyStudy s = load_transparency_study("", 1, 1);
  TransparencyStudy bus = s;
  set_hardware(bus, {"canopen", "sim", ""});
  ReachTrialSpec spec;
  spec.robot = model::RobotKind::kAble;
  bool any_difference = false;
  for (int target = 0; target < 2; ++target) {
    spec.target = target;
    const TrialOutput a = run_reach_trial(s, s.subjects[0], spec, 77 + target);
    const TrialOutput b = run_reach_trial(bus, bus.subjects[0], spec, 77 + target);
    ASSERT_FALSE(a.aborted || b.aborted);
    const double fa = a.metrics.at("rms_cuff_force"), fb = b.metrics.at("rms_cuff_force");
    EXPECT_GT(fa, 0.1);
    EXPECT_NEAR(fb, fa, 0.01 * fa) << "target " << target;
    EXPECT_NEAR(b.metrics.at("peak_speed"), a.metrics.at("peak_speed"), 0.01 * a.metrics.at("peak_speed"));
    EXPECT_NEAR(b.metrics.at("accuracy"), a.metrics.at("accuracy"), 5e-4);
    any_difference = any_difference || !testing::same_bits(fa, fb);
  }
  // The bus ran: its measurement delay and quantisation leave some trace.
  EXPECT_TRUE(any_difference);
}

// The EMU's support over the bus: the same support force within 5 % (the tolerance of
// CanopenSession.EmuArmSupportReadsTheElbowTrackerBesideTheDrives), and the weak subject's reach
// completes.
TEST(StudyHardware, EmuArmSupportOverTheBusMatchesSimHardware) {
  ArmSupportStudy s = load_arm_support_study("", 1);
  s.postures = {s.postures[s.postures.size() / 2 + 2]};
  s.hold_levels = {1.0};
  s.reach_levels = {0.5};
  s.reach_repetitions = 1;
  s.reach.targets.resize(1);
  ArmSupportStudy bus = s;
  set_hardware(bus, {"canopen", "sim", ""});
  RunnerOptions o;
  o.progress = false;
  o.workers = 2;
  testing::MemorySink a, b;
  ASSERT_TRUE(run_jobs(arm_support_jobs(s), arm_support_job(s), a, o).errors.empty());
  ASSERT_TRUE(run_jobs(arm_support_jobs(bus), arm_support_job(bus), b, o).errors.empty());
  ASSERT_EQ(a.trials.size(), 2u);
  ASSERT_EQ(b.trials.size(), 2u);
  for (const auto& [key, ta] : a.trials) {
    const TrialOutput& tb = b.trials.at(key);
    EXPECT_FALSE(ta.aborted || tb.aborted) << key.first;
    // Both parts ran on the bus (the reach through the study's transparency part): the EMU's
    // 1 kHz loop leaves a trace in every trial.
    const char* m = ta.phase == "hold" ? "support_force" : "rms_cuff_force";
    EXPECT_FALSE(testing::same_bits(ta.metrics.at(m), tb.metrics.at(m))) << key.first;
    if (ta.phase != "hold") continue;
    const double f = ta.metrics.at("support_force");
    EXPECT_GT(f, 1.0);
    EXPECT_NEAR(tb.metrics.at("support_force"), f, 0.05 * f);
    // The residual shoulder torque is small at full support: within 5 % of the gravity torque.
    EXPECT_NEAR(tb.metrics.at("shoulder_torque"), ta.metrics.at("shoulder_torque"), 0.05 * ta.metrics.at("tau_sg"));
  }
}

}  // namespace
}  // namespace armrehab::protocol
