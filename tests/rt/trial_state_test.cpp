// The executive's trial state machine (outer tick): trials start only when enabled, end complete
// after their duration (the controller's trial_end() runs) or aborted by a stop request or a
// safety stop, restart the planner's clock, and never allocate.
#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/protocol/session.hpp"

namespace armrehab::rt {
namespace {

// A transparent controller that counts the trial hooks.
class CountingController final : public control::Controller {
 public:
  CountingController() : inner_(control::transparent_params(4)) {}
  const char* name() const override { return "counting"; }
  void configure(const model::RobotModel& r) override { inner_.configure(r); }
  void activate(const control::ControlInput& in) override { inner_.activate(in); }
  control::ControlStatus update(const control::ControlInput& in, VecN& tau) override {
    return inner_.update(in, tau);
  }
  void deactivate() override { inner_.deactivate(); }
  const VecN& compensation() const override { return inner_.compensation(); }
  const VecN& kp() const override { return inner_.kp(); }
  const VecN& kd() const override { return inner_.kd(); }
  void trial_begin() override { ++begins; }
  void trial_end() override { ++ends; }
  int begins = 0, ends = 0;

 private:
  control::JointImpedanceController inner_;
};

struct Stack {
  Stack() {
    protocol::SessionConfig c;
    c.robot = model::RobotKind::kAble;
    c.duration = 10;
    protocol::SessionParts parts;
    parts.controller = [this](const model::RobotModel&) {
      auto p = std::make_unique<CountingController>();
      counting = p.get();
      return p;
    };
    session = std::make_unique<protocol::Session>(c, parts);
    ex().start();
  }
  Executive& ex() { return session->executive(); }
  void run(double s) { ex().run_lockstep(s); }
  std::unique_ptr<protocol::Session> session;
  CountingController* counting = nullptr;
};

TEST(TrialStateMachine, StartsOnlyWhenEnabledAndCompletesAfterItsDuration) {
  Stack s;
  s.ex().post({HostCommandType::kStartTrial, 0.2});
  s.run(0.01);
  EXPECT_FALSE(s.ex().trial().running);  // disabled: refused
  EXPECT_EQ(s.ex().trial().index, 0);
  s.ex().post({HostCommandType::kEnable});
  s.run(0.01);
  s.ex().post({HostCommandType::kStartTrial, 0.2});
  s.run(0.1);
  EXPECT_TRUE(s.ex().trial().running);
  EXPECT_EQ(s.ex().trial().index, 1);
  EXPECT_EQ(s.counting->begins, 1);
  EXPECT_NEAR(s.ex().trial().elapsed, 0.099, 0.002);
  s.run(0.15);
  EXPECT_FALSE(s.ex().trial().running);
  EXPECT_EQ(s.ex().trial().completed, 1);
  EXPECT_TRUE(s.ex().trial().last_complete);
  EXPECT_EQ(s.counting->ends, 1);
  // A second start while one runs is ignored.
  s.ex().post({HostCommandType::kStartTrial, 0.5});
  s.ex().post({HostCommandType::kStartTrial, 0.5});
  s.run(0.05);
  EXPECT_EQ(s.ex().trial().index, 2);
  EXPECT_EQ(s.ex().telemetry().trial.index, 2);
}

TEST(TrialStateMachine, StopAndSafetyStopAbortWithoutAdapting) {
  Stack s;
  s.ex().post({HostCommandType::kEnable});
  s.run(0.01);
  s.ex().post({HostCommandType::kStartTrial, 1.0});
  s.run(0.1);
  s.ex().post({HostCommandType::kStopTrial});
  s.run(0.01);
  EXPECT_FALSE(s.ex().trial().running);
  EXPECT_EQ(s.ex().trial().aborted, 1);
  EXPECT_FALSE(s.ex().trial().last_complete);
  s.ex().post({HostCommandType::kStartTrial, 1.0});
  s.run(0.1);
  s.ex().post({HostCommandType::kEstop});
  s.run(0.01);
  EXPECT_FALSE(s.ex().trial().running);
  EXPECT_EQ(s.ex().trial().aborted, 2);
  EXPECT_EQ(s.counting->begins, 2);
  EXPECT_EQ(s.counting->ends, 0);  // aborted trials do not adapt
  // Stopped: a new trial is refused until reset and enable.
  s.ex().post({HostCommandType::kStartTrial, 1.0});
  s.run(0.01);
  EXPECT_EQ(s.ex().trial().index, 2);
}

TEST(TrialStateMachine, TrialBoundariesDoNotAllocate) {
  Stack s;
  s.ex().post({HostCommandType::kEnable});
  s.run(0.05);
  armrehab::testing::AllocationScope scope;
  for (int k = 0; k < 5; ++k) {
    s.ex().post({HostCommandType::kStartTrial, 0.03});
    s.run(0.05);
  }
  s.ex().post({HostCommandType::kStartTrial, 0.5});
  s.run(0.01);
  s.ex().post({HostCommandType::kStopTrial});
  s.run(0.01);
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(s.ex().trial().completed, 5);
  EXPECT_EQ(s.ex().trial().aborted, 1);
}

}  // namespace
}  // namespace armrehab::rt
