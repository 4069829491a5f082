// The executive's two controller commands: kSetParameter (validated and clamped again in the
// outer tick) and kSelectController (a control::ControllerSet switched at the outer tick, never
// inside a trial, the planner re-armed about the measured posture), without allocation.
#include <cmath>
#include <limits>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "armrehab/control/controller_set.hpp"
#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/protocol/session.hpp"

namespace armrehab::rt {
namespace {

using safety::SafetyState;

// A session whose controller is transparent + joint impedance (kp 20, kd 1, kp in [0, 200]).
struct Stack {
  explicit Stack(model::RobotKind robot, bool as_set = true) {
    protocol::SessionConfig c;
    c.robot = robot;
    c.duration = 10;
    protocol::SessionParts parts;
    parts.controller = [this, as_set](const model::RobotModel& r) -> std::unique_ptr<control::Controller> {
      control::JointImpedanceParams jp = control::transparent_params(r.n);
      jp.kp = VecN::Constant(r.n, 20);
      jp.kd = VecN::Constant(r.n, 1);
      jp.kp_max = 200;
      jp.kd_max = 10;
      if (!as_set) return std::make_unique<control::JointImpedanceController>(jp);
      control::JointImpedanceParams t = control::transparent_params(r.n);
      t.kp_max = t.kd_max = 0;
      std::vector<control::ControllerSetMember> m;
      m.push_back({"transparent", "", std::make_unique<control::JointImpedanceController>(t, "transparent")});
      m.push_back({"joint_impedance", "", std::make_unique<control::JointImpedanceController>(jp)});
      auto s = std::make_unique<control::ControllerSet>(std::move(m));
      set = s.get();
      return s;
    };
    session = std::make_unique<protocol::Session>(c, parts);
    every = robot == model::RobotKind::kEmu ? 10 : 1;
    ex().start();
  }
  Executive& ex() { return session->executive(); }
  // Ticks until one outer tick has run (host commands are handled there).
  void outer() {
    for (;;) {
      const bool carries = ex().ticks() % static_cast<std::uint64_t>(every) == 0;
      ex().tick();
      if (carries) return;
    }
  }
  std::unique_ptr<protocol::Session> session;
  control::ControllerSet* set = nullptr;
  int every = 1;
};

HostCommand command(HostCommandType type, int index, double value = 0) {
  HostCommand c;
  c.type = type;
  c.index = index;
  c.value = value;
  return c;
}

TEST(ExecutiveSelectController, SwitchesAtTheOuterTickWithTheReferenceAtTheMeasuredPosture) {
  Stack s(model::RobotKind::kEmu);
  s.ex().post({HostCommandType::kEnable});
  for (int k = 0; k < 2000; ++k) s.ex().tick();  // the subject moves the arm meanwhile
  ASSERT_EQ(s.session->supervisor().state(), SafetyState::kEnabled);
  EXPECT_EQ(s.set->active(), 0);
  EXPECT_EQ(s.ex().telemetry().kp[0], 0.0);
  s.ex().post(command(HostCommandType::kSelectController, 1));
  s.outer();
  EXPECT_EQ(s.set->active(), 1);
  const Telemetry tm = s.ex().telemetry();
  for (int i = 0; i < tm.n; ++i) {
    EXPECT_EQ(tm.kp[i], 20.0);
    EXPECT_EQ(tm.q_r[i], tm.q[i]) << "the EMU's hold planner restarts at the measured q";
  }
  // The law then holds that posture without a jolt: the supervisor stays enabled.
  for (int k = 0; k < 5000; ++k) s.ex().tick();
  EXPECT_EQ(s.session->supervisor().state(), SafetyState::kEnabled);
  // Out of range and back.
  s.ex().post(command(HostCommandType::kSelectController, 2));
  s.ex().post(command(HostCommandType::kSelectController, -1));
  s.outer();
  EXPECT_EQ(s.set->active(), 1);
  s.ex().post(command(HostCommandType::kSelectController, 0));
  s.outer();
  EXPECT_EQ(s.set->active(), 0);
  EXPECT_EQ(s.ex().telemetry().kp[0], 0.0);
}

TEST(ExecutiveSelectController, IsRefusedWhileATrialRunsAndWithoutASet) {
  Stack s(model::RobotKind::kAble);
  s.ex().post({HostCommandType::kEnable});
  s.outer();
  s.ex().post({HostCommandType::kStartTrial, 1.0});
  s.outer();
  ASSERT_TRUE(s.ex().trial().running);
  s.ex().post(command(HostCommandType::kSelectController, 1));
  s.outer();
  EXPECT_EQ(s.set->active(), 0);
  s.ex().post({HostCommandType::kStopTrial});
  s.ex().post(command(HostCommandType::kSelectController, 1));
  s.outer();
  EXPECT_EQ(s.set->active(), 1);

  Stack plain(model::RobotKind::kAble, false);
  plain.ex().post(command(HostCommandType::kSelectController, 0));
  plain.outer();  // ignored: the controller is not a set
  EXPECT_EQ(plain.ex().telemetry().kp[0], 20.0);
}

TEST(ExecutiveSetParameter, SetsTheActiveLawsParameterClampedToItsRange) {
  Stack s(model::RobotKind::kAble);
  s.ex().post(command(HostCommandType::kSelectController, 1));
  s.outer();
  s.ex().post(command(HostCommandType::kSetParameter, 0, 55.0));
  s.ex().post(command(HostCommandType::kSetParameter, 7, 2.5));
  s.outer();
  EXPECT_EQ(s.ex().telemetry().kp[0], 55.0);
  EXPECT_EQ(s.ex().telemetry().kd[3], 2.5);
  EXPECT_EQ(s.set->published().values[0], 55.0);
  // Clamped to [0, 200]; refused if not finite or out of the index range.
  s.ex().post(command(HostCommandType::kSetParameter, 1, 1e9));
  s.ex().post(command(HostCommandType::kSetParameter, 2, -5));
  s.ex().post(command(HostCommandType::kSetParameter, 3, std::numeric_limits<double>::quiet_NaN()));
  s.ex().post(command(HostCommandType::kSetParameter, 8, 1.0));
  s.ex().post(command(HostCommandType::kSetParameter, -1, 1.0));
  s.outer();
  const Telemetry tm = s.ex().telemetry();
  EXPECT_EQ(tm.kp[1], 200.0);
  EXPECT_EQ(tm.kp[2], 0.0);
  EXPECT_EQ(tm.kp[3], 20.0);
  // The transparent member has no parameters: nothing to set.
  s.ex().post(command(HostCommandType::kSelectController, 0));
  s.ex().post(command(HostCommandType::kSetParameter, 0, 5.0));
  s.outer();
  EXPECT_EQ(s.ex().telemetry().kp[0], 0.0);
  // The gain set while the other law was active is still there when it comes back.
  s.ex().post(command(HostCommandType::kSelectController, 1));
  s.outer();
  EXPECT_EQ(s.ex().telemetry().kp[0], 55.0);
}

class ExecutiveControllerCommandsAllocation : public ::testing::TestWithParam<model::RobotKind> {};

TEST_P(ExecutiveControllerCommandsAllocation, SelectAndSetParameterTicksDoNotAllocate) {
  Stack s(GetParam());
  s.ex().post({HostCommandType::kEnable});
  for (int k = 0; k < 50; ++k) s.ex().tick();
  ASSERT_EQ(s.session->supervisor().state(), SafetyState::kEnabled);
  long allocations = 0;
  int switches = 0;
  {
    testing::AllocationScope scope;
    for (int k = 0; k < 400; ++k) {
      s.ex().post(command(HostCommandType::kSelectController, k % 2));
      s.ex().post(command(HostCommandType::kSetParameter, k % 8, 1.0 + 0.1 * (k % 50)));
      s.outer();
      switches += s.set->active() == k % 2;
    }
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(switches, 400);
  EXPECT_EQ(s.session->supervisor().state(), SafetyState::kEnabled)
      << safety::to_string(s.session->supervisor().stop_cause());
}

INSTANTIATE_TEST_SUITE_P(BothRobots, ExecutiveControllerCommandsAllocation,
                         ::testing::Values(model::RobotKind::kAble, model::RobotKind::kEmu),
                         [](const auto& info) { return std::string(model::to_string(info.param)); });

TEST(ExecutiveRealtime, RequestStopEndsTheLoopBeforeItsDuration) {
  Stack s(model::RobotKind::kAble);
  s.ex().start_realtime(3600.0);
  while (s.ex().telemetry().tick < 20) std::this_thread::yield();
  s.ex().request_stop();
  s.ex().join_realtime();
  EXPECT_FALSE(s.ex().running());
  EXPECT_LT(s.ex().ticks(), 3600000u);
  // A new run clears the request.
  const std::uint64_t before = s.ex().ticks();
  s.ex().start_realtime(0.05);
  s.ex().join_realtime();
  EXPECT_GT(s.ex().ticks(), before);
}

}  // namespace
}  // namespace armrehab::rt
