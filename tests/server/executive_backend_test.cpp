// The executive backend through the real stack in realtime mode: each command's reply is what the
// executive did (checked against the telemetry and the supervisor), the controller set and its
// parameters, the protocol sequencer, and the protective stop at shutdown.
#include <chrono>
#include <functional>
#include <future>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/server/executive_backend.hpp"

namespace armrehab::server {
namespace {

using safety::SafetyState;
using namespace std::chrono_literals;

Reply call(Backend& b, CommandBody body, std::int64_t id = 1) {
  auto p = std::make_shared<std::promise<Reply>>();
  std::future<Reply> f = p->get_future();
  b.execute(Command{{RequestId::Kind::kInteger, id, {}}, std::move(body)}, [p](Reply r) { p->set_value(std::move(r)); });
  if (f.wait_for(10s) != std::future_status::ready) {
    ADD_FAILURE() << "no reply within 10 s";
    return Reply::failure(ErrorCode::kTimeout, "test: no reply");
  }
  return f.get();
}

// Polls the telemetry until pred holds (or 10 s pass).
bool wait_for(Backend& b, const std::function<bool(const TelemetryFrame&)>& pred) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred(b.telemetry())) return true;
    std::this_thread::sleep_for(2ms);
  }
  return false;
}

// SCHED_FIFO where the OS allows it: without it a loaded machine overruns the 1 ms period often
// enough to exhaust the supervisor's overrun budget (10 since start), after which the robot
// cannot be enabled (docs/safety.md). Such a machine skips the test instead of failing it.
ExecutiveBackendConfig able() {
  ExecutiveBackendConfig c;
  c.robot = model::RobotKind::kAble;
  c.fifo = true;
  return c;
}

#define ENABLE_OR_SKIP(backend)                                                                   \
  do {                                                                                            \
    const Reply enabled_ = call(backend, Enable{});                                               \
    if (!enabled_.ok && enabled_.reason.find("overrun_budget") != std::string::npos) {            \
      GTEST_SKIP() << "the loop overran too often on this machine: " << enabled_.reason;          \
    }                                                                                             \
    ASSERT_TRUE(enabled_.ok) << enabled_.reason;                                                  \
  } while (0)

bool has_event(const std::vector<Event>& events, const std::function<bool(const Event&)>& pred) {
  for (const Event& e : events) {
    if (pred(e)) return true;
  }
  return false;
}

TEST(ExecutiveBackend, RepliesAreWhatTheExecutiveDidWithTrialsAndStops) {
  ExecutiveBackend b(able());
  Reply r = call(b, StartTrial{5});
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.code, ErrorCode::kRefused);
  EXPECT_EQ(r.reason, "the robot is disabled; enable it first");
  r = call(b, StopTrial{});
  EXPECT_EQ(r.code, ErrorCode::kRefused);
  EXPECT_EQ(r.reason, "no trial is running");

  ENABLE_OR_SKIP(b);
  EXPECT_EQ(b.telemetry().tm.state, SafetyState::kEnabled);

  r = call(b, StartTrial{5});
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_TRUE(b.telemetry().tm.trial.running);
  EXPECT_EQ(b.telemetry().tm.trial.index, 1);
  r = call(b, StartTrial{5});
  EXPECT_EQ(r.code, ErrorCode::kBusy);
  EXPECT_EQ(r.reason, "trial 1 is running");
  r = call(b, SelectController{"joint_impedance", ""});
  EXPECT_EQ(r.code, ErrorCode::kBusy);
  r = call(b, StopTrial{});
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_FALSE(b.telemetry().tm.trial.running);
  EXPECT_EQ(b.telemetry().tm.trial.aborted, 1);

  r = call(b, Estop{});
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.state, "protective_stop");
  EXPECT_EQ(b.telemetry().tm.state, SafetyState::kProtectiveStop);
  // Latched: enable and disable are refused, with the state and the way out.
  r = call(b, Enable{});
  EXPECT_EQ(r.code, ErrorCode::kRefused);
  EXPECT_NE(r.reason.find("enable refused in protective_stop"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("reset"), std::string::npos) << r.reason;
  r = call(b, Disable{});
  EXPECT_EQ(r.code, ErrorCode::kRefused);
  r = call(b, Reset{});
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(r.state, "disabled");
  // An e-stop while disabled is logged and answered; the drive stays without torque.
  r = call(b, Estop{});
  EXPECT_TRUE(r.ok);
  EXPECT_EQ(r.state, "disabled");

  const std::vector<Event> events = b.drain_events();
  EXPECT_TRUE(has_event(events, [](const Event& e) {
    return e.kind == Event::Kind::kSafety && e.safety.to == SafetyState::kProtectiveStop &&
           e.safety.cause == safety::Cause::kEstopRequest;
  }));
  EXPECT_TRUE(has_event(events, [](const Event& e) { return e.kind == Event::Kind::kTrialStarted && e.trial == 1; }));
  EXPECT_TRUE(has_event(events, [](const Event& e) {
    return e.kind == Event::Kind::kTrialEnded && e.trial == 1 && !e.complete;
  }));
}

TEST(ExecutiveBackend, SelectsControllersAndSetsParametersOnlyWithinTheirRange) {
  ExecutiveBackend b(able());
  Reply r = call(b, GetState{});
  ASSERT_TRUE(r.ok);
  const nlohmann::json d = nlohmann::json::parse(r.result_json);
  EXPECT_EQ(d["robot"], "able");
  EXPECT_EQ(d["n"], 4);
  ASSERT_EQ(d["controllers"].size(), 5u);
  EXPECT_EQ(d["controllers"][0]["name"], "transparent");
  EXPECT_EQ(d["controllers"][0]["parameters"].size(), 0u);
  EXPECT_EQ(d["controllers"][1]["name"], "joint_impedance");
  EXPECT_EQ(d["controllers"][1]["parameters"].size(), 8u);
  EXPECT_EQ(d["controllers"][2]["strategy"], "EEB");
  EXPECT_EQ(d["active_controller"], 0);

  r = call(b, SetParameter{"kp0", 10});
  EXPECT_EQ(r.code, ErrorCode::kNotFound);
  EXPECT_EQ(r.reason, "the active controller (transparent) has no parameter 'kp0'; it has none");
  r = call(b, SelectController{"pid", ""});
  EXPECT_EQ(r.code, ErrorCode::kNotFound);
  EXPECT_NE(r.reason.find("available: transparent, joint_impedance, aan/EEB, aan/JBJ, aan/SJB"), std::string::npos)
      << r.reason;
  r = call(b, SelectController{"aan", ""});
  EXPECT_EQ(r.code, ErrorCode::kMissingField);
  EXPECT_EQ(r.reason, "controller 'aan' needs a strategy: EEB, JBJ, SJB");
  r = call(b, SelectController{"aan", "XYZ"});
  EXPECT_EQ(r.code, ErrorCode::kNotFound);

  r = call(b, SelectController{"joint_impedance", ""});
  ASSERT_TRUE(r.ok) << r.reason;
  TelemetryFrame f = b.telemetry();
  EXPECT_EQ(f.controller_name, "joint_impedance");
  ASSERT_EQ(f.parameters.size(), 8u);
  EXPECT_EQ(f.parameters[0].name, "kp0");
  EXPECT_EQ(f.parameters[0].value, 20.0);
  EXPECT_EQ(f.parameters[4].name, "kd0");
  EXPECT_EQ(f.parameters[4].max, 10.0);

  r = call(b, SetParameter{"kp0", 50});
  ASSERT_TRUE(r.ok) << r.reason;
  r = call(b, SetParameter{"kd3", 2.5});
  ASSERT_TRUE(r.ok) << r.reason;
  f = b.telemetry();
  EXPECT_EQ(f.parameters[0].value, 50.0);
  EXPECT_EQ(f.parameters[7].value, 2.5);
  EXPECT_EQ(f.tm.kp[0], 50.0);
  EXPECT_EQ(f.tm.kd[3], 2.5);
  r = call(b, SetParameter{"kp0", 500});
  EXPECT_EQ(r.code, ErrorCode::kOutOfRange);
  EXPECT_EQ(r.reason, "kp0 = 500 N m/rad is outside [0, 200] N m/rad");
  r = call(b, SetParameter{"kp0", -1});
  EXPECT_EQ(r.code, ErrorCode::kOutOfRange);
  r = call(b, SetParameter{"kd9", 1});
  EXPECT_EQ(r.code, ErrorCode::kNotFound);
  r = call(b, SetSupport{0.5});
  EXPECT_EQ(r.code, ErrorCode::kUnsupported);
  EXPECT_EQ(r.reason, "the active controller (joint_impedance) has no support_level parameter");

  // The gains survive the executive's re-activation at enable.
  ENABLE_OR_SKIP(b);
  ASSERT_TRUE(wait_for(b, [](const TelemetryFrame& t) { return t.tm.state == SafetyState::kEnabled; }));
  EXPECT_EQ(b.telemetry().tm.kp[0], 50.0);
  r = call(b, SelectController{"transparent", ""});
  ASSERT_TRUE(r.ok) << r.reason;
  f = b.telemetry();
  EXPECT_EQ(f.controller, 0);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(f.tm.kp[i], 0.0);
  // The inactive member's values as last set.
  const nlohmann::json d2 = nlohmann::json::parse(call(b, GetState{}).result_json);
  EXPECT_EQ(d2["controllers"][1]["parameters"][0]["value"], 50.0);
  EXPECT_EQ(d2["active_controller"], 0);

  ASSERT_TRUE(call(b, Disable{}).ok);
  r = call(b, SelectController{"aan", "JBJ"});
  ASSERT_TRUE(r.ok) << r.reason;
  f = b.telemetry();
  EXPECT_EQ(f.controller_name, "aan");
  EXPECT_EQ(f.strategy, "JBJ");
  EXPECT_EQ(f.tm.kp[0], 200.0);  // AanParams::kp_init
}

// A law with the support_level parameter of the arm-support controller to come: compensation
// plus nothing, the level kept as set.
class SupportLaw final : public control::Controller {
 public:
  SupportLaw() : inner_(control::transparent_params(4)) {}
  const char* name() const override { return "arm_support"; }
  void configure(const model::RobotModel& r) override { inner_.configure(r); }
  void activate(const control::ControlInput& in) override { inner_.activate(in); }
  control::ControlStatus update(const control::ControlInput& in, VecN& tau) override { return inner_.update(in, tau); }
  void deactivate() override { inner_.deactivate(); }
  const VecN& compensation() const override { return inner_.compensation(); }
  const VecN& kp() const override { return inner_.kp(); }
  const VecN& kd() const override { return inner_.kd(); }
  int parameter_count() const override { return 1; }
  control::ParameterSpec parameter(int i) const override {
    if (i != 0) return {};
    return {"support_level", 0.0, 1.0, level_, ""};
  }
  bool set_parameter(int i, double v) override {
    if (i != 0 || !(v >= 0 && v <= 1)) return false;
    level_ = v;
    return true;
  }

 private:
  control::JointImpedanceController inner_;
  double level_ = 1.0;
};

TEST(ExecutiveBackend, SetSupportSetsTheActiveControllersSupportLevel) {
  ExecutiveBackend b(able(), [](const model::RobotModel&) {
    std::vector<control::ControllerSetMember> m;
    m.push_back({"arm_support", "", std::make_unique<SupportLaw>()});
    return std::make_unique<control::ControllerSet>(std::move(m));
  });
  EXPECT_EQ(b.telemetry().parameters.at(0).value, 1.0);
  Reply r = call(b, SetSupport{0.3});
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(b.telemetry().parameters.at(0).value, 0.3);
  r = call(b, SetSupport{1.5});
  EXPECT_EQ(r.code, ErrorCode::kOutOfRange);
  EXPECT_EQ(r.reason, "support_level = 1.5 is outside [0, 1]");
  EXPECT_EQ(b.telemetry().parameters.at(0).value, 0.3);
  r = call(b, SetParameter{"support_level", 0.8});
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(b.telemetry().parameters.at(0).value, 0.8);
}

TEST(ExecutiveBackend, RunsAProtocolTrialAfterTrialAndStopsIt) {
  ExecutiveBackend b(able());
  Reply r = call(b, StartProtocol{3, 0.2, 0.1});
  EXPECT_EQ(r.code, ErrorCode::kRefused);  // disabled
  ENABLE_OR_SKIP(b);
  r = call(b, StartProtocol{3, 0.2, 0.1});
  ASSERT_TRUE(r.ok) << r.reason;
  EXPECT_EQ(call(b, StartTrial{1}).code, ErrorCode::kBusy);
  EXPECT_EQ(call(b, StartProtocol{2, 1, 0}).code, ErrorCode::kBusy);
  ASSERT_TRUE(wait_for(b, [](const TelemetryFrame& t) { return t.protocol.state == ProtocolState::kComplete; }))
      << to_string(b.telemetry().protocol.state) << " " << b.telemetry().protocol.reason;
  TelemetryFrame f = b.telemetry();
  EXPECT_EQ(f.protocol.completed, 3);
  EXPECT_EQ(f.protocol.current, 3);
  EXPECT_EQ(f.tm.trial.completed, 3);
  EXPECT_EQ(f.tm.trial.aborted, 0);
  const std::vector<Event> events = b.drain_events();
  int complete_trials = 0;
  for (const Event& e : events) complete_trials += e.kind == Event::Kind::kTrialEnded && e.complete;
  EXPECT_EQ(complete_trials, 3);
  EXPECT_TRUE(has_event(events, [](const Event& e) {
    return e.kind == Event::Kind::kProtocol && e.protocol.state == ProtocolState::kResting;
  }));

  // stop_protocol ends the running trial and the protocol.
  ASSERT_TRUE(call(b, StartProtocol{5, 2, 0}).ok);
  r = call(b, StopProtocol{});
  ASSERT_TRUE(r.ok) << r.reason;
  f = b.telemetry();
  EXPECT_EQ(f.protocol.state, ProtocolState::kAborted);
  EXPECT_EQ(f.protocol.reason, "stopped by stop_protocol");
  EXPECT_FALSE(f.tm.trial.running);
  EXPECT_EQ(call(b, StopProtocol{}).code, ErrorCode::kRefused);

  // A safety stop aborts the trial and so the protocol.
  ASSERT_TRUE(call(b, StartProtocol{5, 2, 0}).ok);
  ASSERT_TRUE(call(b, Estop{}).ok);
  ASSERT_TRUE(wait_for(b, [](const TelemetryFrame& t) { return t.protocol.state == ProtocolState::kAborted; }));
  EXPECT_NE(b.telemetry().protocol.reason.find("was aborted"), std::string::npos) << b.telemetry().protocol.reason;
}

TEST(ExecutiveBackend, CommandsBeyondTheQueueAreBusyButEstopsAreNever) {
  ExecutiveBackendConfig c = able();
  c.max_queued_commands = 1;
  ExecutiveBackend b(c);
  std::vector<std::future<Reply>> replies;
  for (int k = 0; k < 50; ++k) {
    auto p = std::make_shared<std::promise<Reply>>();
    replies.push_back(p->get_future());
    b.execute(Command{{RequestId::Kind::kInteger, k, {}}, Disable{}}, [p](Reply r) { p->set_value(std::move(r)); });
  }
  const Reply estop = call(b, Estop{});
  EXPECT_TRUE(estop.ok) << estop.reason;
  int busy = 0;
  for (std::future<Reply>& f : replies) {
    ASSERT_EQ(f.wait_for(10s), std::future_status::ready);
    busy += f.get().code == ErrorCode::kBusy;
  }
  EXPECT_GE(busy, 1);
}

class ExecutiveBackendShutdown : public ::testing::TestWithParam<model::RobotKind> {};

TEST_P(ExecutiveBackendShutdown, EstopsHoldsTheProtectiveStopThenStops) {
  ExecutiveBackendConfig c;
  c.robot = GetParam();
  c.fifo = true;
  ExecutiveBackend b(c);
  ENABLE_OR_SKIP(b);
  const ExecutiveBackend::ShutdownResult s = b.shutdown();
  EXPECT_TRUE(s.confirmed);
  EXPECT_EQ(s.state, SafetyState::kProtectiveStop);
  EXPECT_FALSE(b.session().executive().running());
  EXPECT_EQ(b.session().supervisor().state(), SafetyState::kProtectiveStop);
  EXPECT_EQ(b.session().supervisor().last_event().cause, safety::Cause::kEstopRequest);
  const Reply r = call(b, Enable{});
  EXPECT_EQ(r.code, ErrorCode::kUnavailable);
  EXPECT_EQ(b.shutdown().state, SafetyState::kProtectiveStop);  // idempotent
}

INSTANTIATE_TEST_SUITE_P(BothRobots, ExecutiveBackendShutdown,
                         ::testing::Values(model::RobotKind::kAble, model::RobotKind::kEmu),
                         [](const auto& info) { return std::string(model::to_string(info.param)); });

TEST(ExecutiveBackend, RefusesTheFreeArm) {
  ExecutiveBackendConfig c;
  c.robot = model::RobotKind::kNone;
  EXPECT_THROW(ExecutiveBackend b(c), std::invalid_argument);
}

}  // namespace
}  // namespace armrehab::server
