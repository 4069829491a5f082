// The arm-support validation at a small size: the closed-loop shoulder-torque reduction in the
// sagittal plane against the law's exact cancellation there, and a safe ramp-down with a logged
// notice for each bad-posture fault of the elbow sensor, through the whole stack.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "armrehab/control/arm_support.hpp"
#include "armrehab/protocol/arm_support_study.hpp"
#include "armrehab/protocol/session.hpp"
#include "armrehab/store/study_sink.hpp"

namespace armrehab::protocol {
namespace {

std::string small_config() {
  std::string text;
  for (const auto& f : model::embedded_studies()) {
    if (std::string(f.name) == "arm_support.yaml") text = f.content;
  }
  auto replace = [&](const std::string& a, const std::string& b) {
    const size_t at = text.find(a);
    EXPECT_NE(at, std::string::npos) << a;
    if (at != std::string::npos) text.replace(at, a.size(), b);
  };
  replace("abduction_deg: [0, 30]", "abduction_deg: [0]");
  replace("flexion_deg: [0, 15, 30, 45, 60]", "flexion_deg: [15, 45]");
  replace("elbow_deg: [60, 100]", "elbow_deg: [90]");
  replace("levels: [0.0, 0.5, 1.0]", "levels: [0.0, 1.0]");
  replace("repetitions: 2", "repetitions: 1");
  const std::string path = ::testing::TempDir() + "/arm_support_small.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(ArmSupportStudy, BuiltInConfigurationHoldsTwentyPosturesAtThreeLevels) {
  const ArmSupportStudy s = load_arm_support_study("");
  EXPECT_EQ(s.postures.size(), 20u);
  EXPECT_EQ(s.hold_levels.size(), 3u);
  const auto jobs = arm_support_jobs(s);
  ASSERT_EQ(jobs.size(), s.subjects.size() * 5);
  EXPECT_EQ(jobs[0].condition, "hold_0");
  EXPECT_EQ(jobs[0].trials, 20);
  EXPECT_EQ(jobs[3].condition, "reach_0");
  EXPECT_EQ(jobs[3].trials, 12);
}

TEST(ArmSupportStudy, SagittalHoldsLoseNinetyPercentOfTheShoulderTorque) {
  const ArmSupportStudy s = load_arm_support_study(small_config(), 1);
  const std::string db = ::testing::TempDir() + "/arm_support_small.db";
  for (const char* ext : {"", "-wal", "-shm"}) std::filesystem::remove(db + ext);
  store::StudyStore st(db);
  store::StudySink sink(st, {s.name, s.config_yaml, "test", s.subjects});
  RunnerOptions o;
  o.progress = false;
  o.workers = 2;
  const RunReport r = run_jobs(arm_support_jobs(s), arm_support_job(s), sink, o);
  ASSERT_TRUE(r.errors.empty()) << r.errors[0];
  SupportMetrics m;
  for (const auto& session : st.sessions()) {
    for (const auto& t : st.trials(session.id)) m[session.condition]["S1"].push_back(t.metrics);
  }
  ASSERT_EQ(m["hold_0"]["S1"].size(), 2u);
  for (size_t k = 0; k < 2; ++k) {
    const auto& none = m["hold_0"]["S1"][k];
    const auto& full = m["hold_100"]["S1"][k];
    // In the sagittal plane tau_sg is normal to SW: the wrist force can cancel all of it.
    EXPECT_LT(full.at("axial_fraction"), 1e-3);
    EXPECT_EQ(full.at("saturated"), 0.0);
    EXPECT_GT(none.at("shoulder_torque"), 1.0);
    EXPECT_LT(full.at("shoulder_torque"), 0.1 * none.at("shoulder_torque")) << "posture " << k + 1;
    // The robot gives the model's F_eq (the level reached 1 before the measurement).
    EXPECT_NEAR(full.at("support_force"), full.at("f_eq"), 0.03 * full.at("f_eq"));
    EXPECT_EQ(none.at("support_force"), 0.0);
  }
  const auto claims = arm_support_claims(s, m);
  ASSERT_FALSE(claims.empty());
  EXPECT_EQ(claims[0].id, "arm_support.1");
  EXPECT_TRUE(claims[0].holds) << claims[0].value;
}

// Each elbow-sensor fault in a session: the support force ramps to zero, a notice names the cause,
// the robot stays enabled and no torque leaves the limits.
TEST(ArmSupportSession, EverySensorFaultRampsTheSupportDownWithANotice) {
  const std::pair<const char*, const char*> faults[] = {{"tracker_loss@1.0", "posture_missing"},
                                                        {"tracker_freeze@1.0", "posture_stale"},
                                                        {"tracker_offset@1.0", "posture_upper_arm_length"}};
  for (const auto& [fault, what] : faults) {
    SessionConfig c;
    c.robot = model::RobotKind::kEmu;
    c.controller = "arm_support";
    c.duration = 2.0;
    c.faults = {fault};
    Session session(c);
    const SessionResult r = session.run();
    const auto& support = dynamic_cast<const control::ArmSupport&>(session.controller());
    EXPECT_EQ(support.gate(), 0.0) << fault;
    EXPECT_NEAR(support.force().norm(), 0.0, 1e-12) << fault;
    int said = 0;
    for (const auto& n : r.notices) said += std::string(n.what) == what && n.t >= 1.0 && n.t < 1.2;
    EXPECT_EQ(said, 1) << fault;
    EXPECT_EQ(r.final_state, safety::SafetyState::kEnabled) << fault;
    for (int i = 0; i < r.peak_torque.size(); ++i) EXPECT_LE(r.peak_torque[i], r.torque_limit[i] + 1e-9);
  }
}

TEST(ArmSupportSession, NeedsTheEmuWithTheSubject) {
  SessionConfig c;
  c.robot = model::RobotKind::kAble;
  c.controller = "arm_support";
  EXPECT_THROW(Session{c}, std::invalid_argument);
  c.robot = model::RobotKind::kEmu;
  c.support_level = 1.5;
  EXPECT_THROW(Session{c}, std::invalid_argument);
}

}  // namespace
}  // namespace armrehab::protocol
