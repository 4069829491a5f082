// The ArmSupport controller: the law (compensation + J_Wᵀ s F_eq) against its parts computed
// independently, the level ramp, saturation that keeps the direction, a safe ramp-down with a
// notice for every kind of bad posture, recovery, validation, and the real-time rule.
#include "armrehab/control/arm_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "alloc_counter.hpp"
#include "armrehab/model/chain_ik.hpp"
#include "armrehab/model/shoulder_rhythm.hpp"

namespace armrehab::control {
namespace {

constexpr double kDt = 1e-4;

struct Support : ::testing::Test {
  model::Anthropometrics body = model::anthropometrics(75, 1.75);
  model::SceneSpec spec = model::make_scene(model::RobotKind::kEmu, true, body);
  model::RobotModel emu = model::build_robot_model(model::ChainKind::kEmu, spec);
  VecN q = (VecN(3) << 0.0, 0.9, 1.1).finished();

  ArmSupportParams params() {
    ArmSupportParams p;
    p.arm = arm_weight_params(body);
    p.lengths = arm_lengths(body);
    p.support = 1.0;
    p.level_rate = 2.0;
    p.fault_ramp_time = 0.2;
    p.recover_time = 0.1;
    return p;
  }
  // The same law for a subject with the girdle: S on the rhythm.
  ArmSupportParams rhythm_params() {
    ArmSupportParams p = params();
    p.shoulder_rhythm = true;
    return p;
  }
  Vec3 wrist() {
    model::RobotData d = model::make_data(emu);
    model::set_configuration(emu, d, q);
    model::set_passive(emu, d, Vec3::Zero());
    return model::frame_position(emu, d, emu.site_ee);
  }
  // An elbow consistent with the subject's segment lengths for the wrist at W.
  Vec3 elbow(const Vec3& w) {
    model::ChainGeometry g;
    g.l_ua = body.upper_arm.length;
    g.t_f = Vec3(0, 0, -body.forearm.length);
    const auto qa = model::chain_ik(g, w, 0.3);
    EXPECT_TRUE(qa.has_value());
    return model::chain_elbow(g, *qa);
  }
  ControlInput input(double t, const Vec3& e, double t_sample) {
    ControlInput in;
    in.t = t;
    in.q = q;
    in.dq = VecN::Zero(3);
    in.q_r = q;
    in.dq_r = VecN::Zero(3);
    in.q_passive = VecN::Zero(3);
    in.elbow = {true, t_sample, e};
    return in;
  }
  // Runs ticks from t0 to t1 with the given elbow; returns the last input's time.
  double run(ArmSupport& c, double t0, double t1, const Vec3& e, VecN& tau, bool fresh = true) {
    double t = t0;
    for (; t < t1; t += kDt) c.update(input(t, e, fresh ? t - 0.01 : t0), tau);
    return t;
  }
};

TEST_F(Support, AppliesCompensationPlusJacobianTransposeOfTheEquivalentForce) {
  ArmSupport c(params());
  c.configure(emu);
  const Vec3 w = wrist(), e = elbow(w);
  c.activate(input(0, e, 0));
  VecN tau(3);
  run(c, 0, 1.0, e, tau);  // the level reaches 1 in 0.5 s
  EXPECT_NEAR(c.level(), 1.0, 1e-12);
  EXPECT_NEAR(c.gate(), 1.0, 1e-12);
  ASSERT_FALSE(c.saturated());
  const Vec3 f = equivalent_wrist_force(arm_weight_params(body), Vec3::Zero(), e, w);
  EXPECT_NEAR((c.force() - f).norm(), 0.0, 1e-9);
  // Independently: the compensation alone and the Jacobian of the wrist.
  Compensation comp;
  comp.configure(emu, CompensationParams{});
  comp.set_passive(VecN::Zero(3));
  const VecN u = comp.update(q, VecN::Zero(3));
  model::RobotData d = model::make_data(emu);
  model::set_configuration(emu, d, q);
  model::set_passive(emu, d, Vec3::Zero());
  const VecN expect = u + model::frame_jacobian(emu, d, emu.site_ee).transpose() * f;
  EXPECT_NEAR((tau - expect).norm(), 0.0, 1e-9);
  EXPECT_GT(f.z(), 1.0);  // it lifts the arm
}

TEST_F(Support, LevelRampsAtItsRateAndEnablingNeverStepsTheForce) {
  ArmSupportParams p = params();
  p.level_rate = 0.5;
  ArmSupport c(p);
  c.configure(emu);
  const Vec3 e = elbow(wrist());
  c.activate(input(0, e, 0));
  VecN tau(3);
  c.update(input(0, e, 0), tau);
  EXPECT_EQ(c.level(), 0.0);
  run(c, kDt, 1.0, e, tau);
  EXPECT_NEAR(c.level(), 0.5, 1e-3);
  // Down to 0.2 at the same rate.
  ASSERT_TRUE(c.set_parameter(0, 0.2));
  EXPECT_EQ(c.parameter(0).value, 0.2);
  run(c, 1.0, 1.3, e, tau);
  EXPECT_NEAR(c.level(), 0.35, 1e-3);
  run(c, 1.3, 2.0, e, tau);
  EXPECT_NEAR(c.level(), 0.2, 1e-12);
  EXPECT_FALSE(c.set_parameter(0, 1.5));
  EXPECT_FALSE(c.set_parameter(0, std::numeric_limits<double>::quiet_NaN()));
  EXPECT_FALSE(c.set_parameter(1, 0.5));
  EXPECT_STREQ(c.parameter(0).name, "support_level");
}

TEST_F(Support, SaturatesWithinTheLimitsKeepingTheDirectionAndSaysSo) {
  ArmSupportParams p = params();
  const Vec3 w = wrist(), e = elbow(w);
  VecN tau(3);
  {
    // Limits halfway between the compensation and the supported torque of each joint.
    ArmSupport free(p);
    free.configure(emu);
    free.activate(input(0, e, 0));
    run(free, 0, 1.0, e, tau);
    for (int i = 0; i < 3; ++i) {
      const double u = free.compensation()[i];
      emu.tau_max[i] = std::max(std::abs(u), std::abs(u + 0.5 * (tau[i] - u))) + 1e-3;
    }
  }
  ArmSupport c(p);
  c.configure(emu);
  c.activate(input(0, e, 0));
  run(c, 0, 1.0, e, tau);
  ASSERT_TRUE(c.saturated());
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(tau[i]), emu.tau_max[i] + 1e-9);
  EXPECT_LT(c.force().norm(), c.requested_force().norm());
  EXPECT_NEAR(c.force().normalized().dot(c.requested_force().normalized()), 1.0, 1e-12);
  // At least one joint at its limit: the largest force the robot can give in that direction.
  double worst = 0;
  for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(tau[i]) / emu.tau_max[i]);
  EXPECT_NEAR(worst, 1.0, 1e-9);
  ControllerNotice n;
  bool said = false;
  while (c.pop_notice(n)) said = said || std::string(n.what) == "support_saturated";
  EXPECT_TRUE(said);
}

// Every bad posture: the gate falls to zero within fault_ramp_time, the force keeps the last
// good direction meanwhile, and one notice names the cause.
TEST_F(Support, EveryBadPostureRampsTheSupportDownWithANotice) {
  const Vec3 w = wrist(), e = elbow(w);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  struct Case {
    const char* what;
    Vec3 elbow;
    bool valid;
    double age;  // of the sample [s]
    Vec3 shoulder;
  };
  const Case cases[] = {
      {"posture_missing", e, false, 0.01, Vec3::Zero()},
      {"posture_stale", e, true, 0.5, Vec3::Zero()},
      {"posture_non_finite", Vec3(nan, 0, 0), true, 0.01, Vec3::Zero()},
      {"posture_upper_arm_length", e + 0.1 * e.normalized(), true, 0.01, Vec3::Zero()},
      // On the sphere |SE| = l_ua, moved away from the wrist: only |EW| is wrong.
      {"posture_forearm_length", e.norm() * (e + 0.3 * (e - w).normalized()).normalized(), true, 0.01,
       Vec3::Zero()},
      // Equal segments folded: lengths right, the wrist on the (mis)calibrated shoulder.
      {"posture_wrist_at_shoulder", w + Vec3(0, 0, 0.3), true, 0.01, w},
  };
  for (const Case& k : cases) {
    if (std::string(k.what) == "posture_forearm_length") {
      ASSERT_EQ(check_posture(arm_lengths(body), 0.04, Vec3::Zero(), k.elbow, w), PostureStatus::kForearmLength);
    }
    ArmSupportParams p = params();
    ArmSupport c(p);
    c.configure(emu);
    c.activate(input(0, e, 0));
    VecN tau(3);
    run(c, 0, 1.0, e, tau);
    ControllerNotice n;
    while (c.pop_notice(n)) {
    }
    const Vec3 good = c.force();
    ASSERT_GT(good.norm(), 1.0) << k.what;
    // The bad posture from t = 1 s. (The shoulder case changes the calibration itself.)
    ArmSupport* ctl = &c;
    ArmSupportParams pb = p;
    pb.shoulder = k.shoulder;
    if (k.shoulder != Vec3::Zero()) pb.lengths = {0.3, 0.3};
    ArmSupport shifted(pb);
    if (k.shoulder != Vec3::Zero()) {
      shifted.configure(emu);
      shifted.activate(input(0, e, 0));
      ctl = &shifted;
    }
    double t = 1.0;
    bool parallel = true;
    for (; t < 1.0 + p.fault_ramp_time + 0.01; t += kDt) {
      ControlInput in = input(t, k.elbow, t - k.age);
      in.elbow.valid = k.valid;
      ctl->update(in, tau);
      if (ctl->force().norm() > 1e-9 && ctl == &c) {
        parallel = parallel && ctl->force().normalized().dot(good.normalized()) > 1 - 1e-12;
      }
      EXPECT_TRUE(tau.allFinite()) << k.what;
    }
    EXPECT_EQ(ctl->gate(), 0.0) << k.what;
    EXPECT_NEAR(ctl->force().norm(), 0.0, 1e-12) << k.what;
    EXPECT_TRUE(parallel) << k.what;
    int said = 0;
    while (ctl->pop_notice(n)) said += std::string(n.what) == k.what;
    EXPECT_EQ(said, 1) << k.what;
  }
}

TEST_F(Support, RecoversAfterTheHoldTimeOfAGoodPosture) {
  ArmSupport c(params());
  c.configure(emu);
  const Vec3 e = elbow(wrist());
  c.activate(input(0, e, 0));
  VecN tau(3);
  run(c, 0, 1.0, e, tau);
  double t = 1.0;
  for (; t < 1.5; t += kDt) {
    ControlInput in = input(t, e, t);
    in.elbow.valid = false;
    c.update(in, tau);
  }
  EXPECT_EQ(c.gate(), 0.0);
  // recover_time 0.1 s, then up at level_rate 2 / s: full again 0.6 s later.
  t = run(c, t, t + 0.09, e, tau);
  EXPECT_EQ(c.gate(), 0.0);
  run(c, t, t + 0.6, e, tau);
  EXPECT_EQ(c.gate(), 1.0);
  ControllerNotice n;
  std::string seen;
  while (c.pop_notice(n)) seen += std::string(n.what) + " ";
  EXPECT_NE(seen.find("posture_missing posture_recovered"), std::string::npos) << seen;
}

TEST_F(Support, RejectsBadParametersAndOtherRobots) {
  ArmSupportParams p = params();
  p.support = 1.2;
  EXPECT_THROW(ArmSupport{p}, std::invalid_argument);
  p = params();
  p.max_age = 0;
  EXPECT_THROW(ArmSupport{p}, std::invalid_argument);
  p = params();
  p.shoulder.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(ArmSupport{p}, std::invalid_argument);
  ArmSupport c(params());
  const model::SceneSpec able_spec = model::make_scene(model::RobotKind::kAble, true, body);
  const model::RobotModel able = model::build_robot_model(model::ChainKind::kAble, able_spec);
  EXPECT_THROW(c.configure(able), std::invalid_argument);
}

TEST_F(Support, UpdateDoesNotAllocate) {
  ArmSupport c(params());
  c.configure(emu);
  const Vec3 e = elbow(wrist());
  c.activate(input(0, e, 0));
  VecN tau(3);
  c.update(input(0, e, 0), tau);
  armrehab::testing::AllocationScope scope;
  double t = 0;
  for (int k = 0; k < 5000; ++k) {
    t += kDt;
    ControlInput in = input(t, e, t - 0.01);
    in.elbow.valid = (k / 500) % 2 == 0;  // through faults, notices and recoveries
    c.update(in, tau);
  }
  ControllerNotice n;
  while (c.pop_notice(n)) {
  }
  EXPECT_EQ(scope.count(), 0);
}

// The shoulder on the rhythm: for postures across the regression's range, the elbow placed by the
// girdle's forward kinematics (GH centre gh_offset(q), then the chain's elbow from it) gives back
// that GH centre.
TEST(ShoulderOnRhythm, RecoversTheGhCentreFromTheElbowOverTheWorkspace) {
  const model::ShoulderRhythm r = model::make_shoulder_rhythm(model::ShoulderRhythmParams{});
  model::ChainGeometry g;
  g.l_ua = 0.30;
  const Vec3 S0(0.01, -0.02, 0.03);
  double moved = 0;
  for (double q1 : {0.0, 0.3, 0.8, 1.2})
    for (double q2 : {-0.2, 0.0, 0.5, 1.0, 1.5})
      for (double q3 : {0.0, 0.4}) {
        const model::Vec4 q(q1, q2, q3, 0.8);
        const Vec3 S = S0 + model::gh_offset(r, q);
        const Vec3 E = S + model::chain_elbow(g, q);
        EXPECT_LT((shoulder_on_rhythm(r, S0, E) - S).norm(), 1e-9) << q.transpose();
        moved = std::max(moved, (S - S0).norm());
      }
  EXPECT_GT(moved, 0.02);  // the girdle moves the centre by centimetres over these postures
}

// The law with shoulder_rhythm takes S on the rhythm: F_eq about the moved GH centre, and its
// posture check uses |SE| from there (an elbow placed from the moved centre is a good posture).
TEST_F(Support, WithTheRhythmTheForceIsAboutTheMovedShoulder) {
  const ArmSupportParams p = rhythm_params();
  ArmSupport c(p);
  c.configure(emu);
  const model::ShoulderRhythm r = model::make_shoulder_rhythm(p.rhythm);
  model::ChainGeometry g;
  g.l_ua = body.upper_arm.length;
  g.t_f = Vec3(0, 0, -body.forearm.length);
  const Vec3 w = wrist();
  const auto qa = model::chain_ik(g, r, w, 0.3);
  ASSERT_TRUE(qa.has_value());
  const Vec3 S = model::gh_offset(r, *qa), e = S + model::chain_elbow(g, *qa);
  ASSERT_GT(S.norm(), 0.003);  // about 5 mm at this posture
  c.activate(input(0, e, 0));
  VecN tau(3);
  run(c, 0, 1.0, e, tau);
  EXPECT_EQ(c.posture(), PostureStatus::kOk);
  EXPECT_LT((c.shoulder() - S).norm(), 1e-9);
  const Vec3 f = equivalent_wrist_force(arm_weight_params(body), S, e, w);
  EXPECT_NEAR((c.force() - f).norm(), 0.0, 1e-9);
  EXPECT_GT((f - equivalent_wrist_force(arm_weight_params(body), Vec3::Zero(), e, w)).norm(), 1e-3);
  // And the tick stays free of allocation on this path.
  armrehab::testing::AllocationScope scope;
  double t = 1.0;
  for (int k = 0; k < 2000; ++k) {
    t += kDt;
    c.update(input(t, e, t - 0.01), tau);
  }
  EXPECT_EQ(scope.count(), 0);
}

// S is solved once per elbow sample: the law's S is the solution for the sample it holds, to the
// bit, as samples change at the sensor's rate (every 100th tick here) between ticks that repeat it.
TEST_F(Support, WithTheRhythmSIsTheSolutionForEachNewElbowSample) {
  const ArmSupportParams p = rhythm_params();
  ArmSupport c(p);
  c.configure(emu);
  const model::ShoulderRhythm r = model::make_shoulder_rhythm(p.rhythm);
  const Vec3 e0 = elbow(wrist());
  c.activate(input(0, e0, 0));
  VecN tau(3);
  double t = 0;
  for (int k = 0; k < 1000; ++k) {
    t += kDt;
    const int sample = k / 100;
    const Vec3 e = e0 + Vec3(0.002 * sample, -0.001 * sample, 0.0015 * sample);
    c.update(input(t, e, t - 0.001 * (k % 100)), tau);
    const Vec3 expected = shoulder_on_rhythm(r, p.shoulder, e);
    for (int i = 0; i < 3; ++i) ASSERT_EQ(c.shoulder()[i], expected[i]) << "tick " << k;
  }
  EXPECT_GT((c.shoulder() - shoulder_on_rhythm(r, p.shoulder, e0)).norm(), 1e-4);  // S did move
}

}  // namespace
}  // namespace armrehab::control
