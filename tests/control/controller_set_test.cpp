// The controller set (switching between configured laws at the outer tick) and the joint-impedance
// law's parameters: the set behaves exactly as its active member, a switch deactivates the old law
// and activates the new one from the given input, parameters are the active member's, published
// for the host, and nothing in select() or set_parameter() allocates.
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "armrehab/control/controller_set.hpp"
#include "armrehab/control/joint_impedance.hpp"

namespace armrehab::control {
namespace {

model::RobotModel able() {
  return model::build_robot_model(
      model::ChainKind::kAble, model::make_scene(model::RobotKind::kAble, false, model::anthropometrics(75, 1.75)));
}

ControlInput input(const model::RobotModel& r, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  ControlInput in;
  in.q = in.dq = in.q_r = in.dq_r = VecN::Zero(r.n);
  in.q_passive = VecN::Zero(0);
  for (int i = 0; i < r.n; ++i) {
    in.q[i] = 0.5 * (r.q_min[i] + r.q_max[i]) + u(rng);
    in.dq[i] = u(rng);
    in.q_r[i] = in.q[i] + u(rng);
    in.dq_r[i] = u(rng);
  }
  return in;
}

// Records the lifecycle calls it gets, with the input of the last activate().
class Recorder final : public Controller {
 public:
  explicit Recorder(std::vector<std::string>& log, const char* name) : log_(log), name_(name) {}
  const char* name() const override { return name_; }
  void configure(const model::RobotModel& r) override {
    log_.push_back(std::string(name_) + ".configure");
    zero_ = VecN::Zero(r.n);
  }
  void activate(const ControlInput& in) override {
    log_.push_back(std::string(name_) + ".activate");
    activated_q = in.q;
  }
  ControlStatus update(const ControlInput&, VecN& tau) override {
    tau = zero_;
    return ControlStatus::kOk;
  }
  void outer_update(const ControlInput&) override { log_.push_back(std::string(name_) + ".outer"); }
  void trial_begin() override { log_.push_back(std::string(name_) + ".begin"); }
  void trial_end() override { log_.push_back(std::string(name_) + ".end"); }
  void deactivate() override { log_.push_back(std::string(name_) + ".deactivate"); }
  const VecN& compensation() const override { return zero_; }
  const VecN& kp() const override { return zero_; }
  const VecN& kd() const override { return zero_; }
  VecN activated_q;

 private:
  std::vector<std::string>& log_;
  const char* name_;
  VecN zero_;
};

JointImpedanceParams impedance(int n, double kp, double kd) {
  JointImpedanceParams p = transparent_params(n);
  p.kp = VecN::Constant(n, kp);
  p.kd = VecN::Constant(n, kd);
  p.kp_max = 200;
  p.kd_max = 10;
  return p;
}

std::unique_ptr<ControllerSet> transparent_and_impedance(int n) {
  JointImpedanceParams t = transparent_params(n);
  t.kp_max = t.kd_max = 0;
  std::vector<ControllerSetMember> m;
  m.push_back({"transparent", "", std::make_unique<JointImpedanceController>(t, "transparent")});
  m.push_back({"joint_impedance", "", std::make_unique<JointImpedanceController>(impedance(n, 20, 1))});
  return std::make_unique<ControllerSet>(std::move(m));
}

TEST(ControllerSet, SwitchDeactivatesTheOldLawAndActivatesTheNewFromTheInput) {
  const model::RobotModel r = able();
  std::vector<std::string> log;
  std::vector<ControllerSetMember> m;
  m.push_back({"a", "", std::make_unique<Recorder>(log, "a")});
  m.push_back({"b", "X", std::make_unique<Recorder>(log, "b")});
  auto* b = static_cast<Recorder*>(m[1].controller.get());
  ControllerSet set(std::move(m));
  set.configure(r);
  EXPECT_EQ(log, (std::vector<std::string>{"a.configure", "b.configure"}));
  log.clear();
  const ControlInput in = input(r, 1);
  set.activate(in);
  set.outer_update(in);
  set.trial_begin();
  EXPECT_STREQ(set.name(), "a");
  ASSERT_TRUE(set.select(1, in));
  EXPECT_STREQ(set.name(), "b");
  EXPECT_EQ(b->activated_q, in.q);
  set.outer_update(in);
  set.trial_end();
  EXPECT_EQ(log, (std::vector<std::string>{"a.activate", "a.outer", "a.begin", "a.deactivate", "b.activate",
                                           "b.outer", "b.end"}));
  EXPECT_FALSE(set.select(2, in));
  EXPECT_FALSE(set.select(-1, in));
  EXPECT_EQ(set.active(), 1);
  EXPECT_EQ(set.find("b", "X"), 1);
  EXPECT_EQ(set.find("b", ""), -1);
  EXPECT_EQ(set.member_strategy(1), "X");
}

TEST(ControllerSet, OutputIsTheActiveLawsOwnOutput) {
  const model::RobotModel r = able();
  auto set = transparent_and_impedance(r.n);
  set->configure(r);
  JointImpedanceController reference(impedance(r.n, 20, 1));
  reference.configure(r);
  JointImpedanceController transparent(transparent_params(r.n));
  transparent.configure(r);
  const ControlInput in0 = input(r, 2);
  set->activate(in0);
  transparent.activate(in0);
  VecN tau(r.n), expected(r.n);
  for (int k = 0; k < 20; ++k) {
    const ControlInput in = input(r, 100 + k);
    set->update(in, tau);
    transparent.update(in, expected);
    EXPECT_EQ(tau, expected) << k;
  }
  const ControlInput in1 = input(r, 3);
  set->select(1, in1);
  reference.activate(in1);
  for (int k = 0; k < 20; ++k) {
    const ControlInput in = input(r, 200 + k);
    set->update(in, tau);
    reference.update(in, expected);
    EXPECT_EQ(tau, expected) << k;
    EXPECT_EQ(set->kp(), reference.kp());
    EXPECT_EQ(set->compensation(), reference.compensation());
  }
}

TEST(ControllerSet, ParametersAreTheActiveMembersAndArePublished) {
  const model::RobotModel r = able();
  auto set = transparent_and_impedance(r.n);
  set->configure(r);
  EXPECT_EQ(set->member_parameters(0).size(), 0u);
  ASSERT_EQ(set->member_parameters(1).size(), 8u);
  EXPECT_EQ(set->member_parameters(1)[0].name, "kp0");
  EXPECT_EQ(set->member_parameters(1)[0].max, 200);
  EXPECT_EQ(set->member_parameters(1)[7].name, "kd3");
  EXPECT_EQ(set->member_parameters(1)[7].unit, "N m s/rad");
  const ControlInput in = input(r, 4);
  set->activate(in);
  EXPECT_EQ(set->parameter_count(), 0);
  EXPECT_FALSE(set->set_parameter(0, 1.0));
  const std::uint64_t g0 = set->published().generation;
  set->select(1, in);
  ControllerSet::Published p = set->published();
  EXPECT_EQ(p.active, 1);
  EXPECT_EQ(p.count, 8);
  EXPECT_EQ(p.values[0], 20.0);
  EXPECT_EQ(p.values[4], 1.0);
  EXPECT_GT(p.generation, g0);
  EXPECT_EQ(set->parameter_count(), 8);
  ASSERT_TRUE(set->set_parameter(2, 75.0));
  EXPECT_EQ(set->kp()[2], 75.0);
  p = set->published();
  EXPECT_EQ(p.values[2], 75.0);
  const std::uint64_t g1 = p.generation;
  // Refused values change nothing, not even the generation.
  EXPECT_FALSE(set->set_parameter(2, 201.0));
  EXPECT_FALSE(set->set_parameter(2, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(set->set_parameter(8, 1.0));
  EXPECT_EQ(set->published().generation, g1);
  EXPECT_EQ(set->kp()[2], 75.0);
}

TEST(ControllerSet, RefusesABadSet) {
  std::vector<std::string> log;
  EXPECT_THROW(ControllerSet(std::vector<ControllerSetMember>{}), std::invalid_argument);
  std::vector<ControllerSetMember> dup;
  dup.push_back({"a", "", std::make_unique<Recorder>(log, "a")});
  dup.push_back({"a", "", std::make_unique<Recorder>(log, "a")});
  EXPECT_THROW(ControllerSet(std::move(dup)), std::invalid_argument);
  std::vector<ControllerSetMember> null;
  null.push_back({"a", "", nullptr});
  EXPECT_THROW(ControllerSet(std::move(null)), std::invalid_argument);
  std::vector<ControllerSetMember> one;
  one.push_back({"a", "", std::make_unique<Recorder>(log, "a")});
  EXPECT_THROW(ControllerSet(std::move(one), 1), std::invalid_argument);
}

TEST(ControllerSet, SelectAndSetParameterDoNotAllocate) {
  const model::RobotModel r = able();
  auto set = transparent_and_impedance(r.n);
  set->configure(r);
  const ControlInput in = input(r, 5);
  set->activate(in);
  VecN tau(r.n);
  long allocations = 0;
  {
    testing::AllocationScope scope;
    for (int k = 0; k < 1000; ++k) {
      set->select(k % 2, in);
      set->set_parameter(k % 8, 0.01 * k);
      set->update(in, tau);
      (void)set->published();
    }
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0);
}

TEST(JointImpedanceParameters, KpThenKdWithinTheirMaxima) {
  const model::RobotModel r = able();
  JointImpedanceController c(impedance(r.n, 20, 1));
  c.configure(r);
  ASSERT_EQ(c.parameter_count(), 8);
  for (int i = 0; i < 4; ++i) {
    const ParameterSpec kp = c.parameter(i);
    EXPECT_EQ(std::string(kp.name), "kp" + std::to_string(i));
    EXPECT_EQ(kp.min, 0.0);
    EXPECT_EQ(kp.max, 200.0);
    EXPECT_EQ(kp.value, 20.0);
    EXPECT_STREQ(kp.unit, "N m/rad");
    const ParameterSpec kd = c.parameter(4 + i);
    EXPECT_EQ(std::string(kd.name), "kd" + std::to_string(i));
    EXPECT_EQ(kd.max, 10.0);
    EXPECT_EQ(kd.value, 1.0);
  }
  EXPECT_STREQ(c.parameter(8).name, "");
  EXPECT_TRUE(c.set_parameter(0, 200.0));
  EXPECT_TRUE(c.set_parameter(7, 0.0));
  EXPECT_FALSE(c.set_parameter(0, 200.0001));
  EXPECT_FALSE(c.set_parameter(4, -0.1));
  EXPECT_FALSE(c.set_parameter(1, std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(c.set_parameter(-1, 1.0));
  EXPECT_FALSE(c.set_parameter(8, 1.0));
  EXPECT_EQ(c.parameter(0).value, 200.0);
  // The configured gain: it survives deactivate and activate.
  const ControlInput in = input(r, 6);
  c.activate(in);
  EXPECT_EQ(c.kp()[0], 200.0);
  EXPECT_EQ(c.kd()[3], 0.0);
  c.deactivate();
  c.activate(in);
  EXPECT_EQ(c.kp()[0], 200.0);
  // The law with the new gain is the formula by hand: tau = u + Kp (q_r - q) + Kd (dq_r - dq).
  VecN tau(r.n);
  c.update(in, tau);
  const VecN& u = c.compensation();
  EXPECT_NEAR(tau[0], u[0] + 200.0 * (in.q_r[0] - in.q[0]) + 1.0 * (in.dq_r[0] - in.dq[0]), 1e-12);
  EXPECT_NEAR(tau[3], u[3] + 20.0 * (in.q_r[3] - in.q[3]), 1e-12);
}

TEST(JointImpedanceParameters, ZeroMaximaMeanNoParametersAndGainsBeyondTheMaximaAreRefused) {
  const model::RobotModel r = able();
  JointImpedanceParams t = transparent_params(r.n);
  t.kp_max = t.kd_max = 0;
  JointImpedanceController c(t);
  c.configure(r);
  EXPECT_EQ(c.parameter_count(), 0);
  EXPECT_FALSE(c.set_parameter(0, 0.0));
  JointImpedanceParams p = impedance(r.n, 20, 1);
  p.kp_max = 10;
  EXPECT_THROW(validate(p, r.n), std::invalid_argument);
  p = impedance(r.n, 20, 1);
  p.kd_max = 101;
  EXPECT_THROW(validate(p, r.n), std::invalid_argument);
  // The defaults keep the old ranges, so existing configurations stay valid.
  JointImpedanceParams d = transparent_params(r.n);
  d.kp = VecN::Constant(r.n, 2000);
  d.kd = VecN::Constant(r.n, 100);
  EXPECT_NO_THROW(validate(d, r.n));
}

}  // namespace
}  // namespace armrehab::control
