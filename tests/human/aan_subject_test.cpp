// The AAN study's virtual subject against its doc-comment formula: own-arm gravity support scaled
// by effort, intrinsic plus delayed reflex feedback, and signal-dependent noise.
#include <cmath>

#include <gtest/gtest.h>

#include "armrehab/human/aan_subject.hpp"

namespace armrehab::human {
namespace {

struct Fixture : ::testing::Test {
  model::SceneSpec spec = model::make_scene(model::RobotKind::kNone, true, model::anthropometrics(70, 1.72));
  model::RobotModel arm = model::build_robot_model(model::ChainKind::kArm, spec);
  control::JointPath path{{VecN::Constant(4, 0.3), VecN::Constant(4, 0.6)}, 1.0};
  static constexpr double kDt = 1e-3;

  sim::PlantOutput state(double t, double q, double dq) {
    sim::PlantOutput out;
    out.t = t;
    out.q_arm = sim::Vec4::Constant(q);
    out.dq_arm = sim::Vec4::Constant(dq);
    return out;
  }
  VecN gravity_at(double q) {
    model::RobotData d = model::make_data(arm);
    model::set_configuration(arm, d, VecN::Constant(4, q));
    return model::gravity(arm, d);
  }
};

TEST_F(Fixture, NoiselessCommandIsEffortGravityPlusIntrinsicAndDelayedFeedback) {
  AanSubjectParams p;
  p.noise = 0;
  p.effort = 0.7;
  p.delay = 0.01;  // 10 samples at kDt
  p.reflex_fraction = 0.4;
  AanSubject s(arm, path, p, kDt);
  // Feed a ramp of states; the reflex part sees the state of 10 steps ago.
  sim::Vec4 tau;
  for (int k = 0; k <= 300; ++k) tau = s.torque(state(k * kDt, 0.2 + 0.001 * k, 0.5));
  const double t = 300 * kDt, q = 0.2 + 0.3, q_old = 0.2 + 0.29;
  VecN qi(4), dqi(4), qi_old(4), dqi_old(4);
  path.sample(t, qi, dqi);
  path.sample(t - 0.01, qi_old, dqi_old);
  const VecN g = gravity_at(q);
  for (int i = 0; i < 4; ++i) {
    const double expected = 0.7 * g[i] +
                            0.6 * (p.stiffness[i] * (qi[i] - q) + p.damping[i] * (dqi[i] - 0.5)) +
                            0.4 * (p.stiffness[i] * (qi_old[i] - q_old) + p.damping[i] * (dqi_old[i] - 0.5));
    EXPECT_NEAR(tau[i], expected, 1e-9) << i;
  }
}

TEST_F(Fixture, NoiseIsSignalDependentWithTheStatedStandardDeviation) {
  AanSubjectParams quiet, noisy;
  quiet.noise = 0;
  noisy.noise = 0.1;
  noisy.seed = 42;
  AanSubject a(arm, path, quiet, kDt), b(arm, path, noisy, kDt);
  // Hold a fixed state: the noiseless command is constant, so b - a is the noise.
  double sum2 = 0, tau0 = 0;
  int n = 0;
  for (int k = 0; k < 200000; ++k) {
    const auto out = state(5.0, 0.4, 0.0);  // past the path's end: a fixed intention
    const double x = a.torque(out)[1];
    const double y = b.torque(out)[1];
    if (k > 1000) {
      sum2 += (y - x) * (y - x);
      tau0 = x;
      ++n;
    }
  }
  const double sd = std::sqrt(sum2 / n);
  EXPECT_NEAR(sd, 0.1 * std::abs(tau0), 0.1 * 0.1 * std::abs(tau0));  // within 10 %
}

TEST_F(Fixture, SameSeedSameNoiseOtherSeedOther) {
  AanSubjectParams p;
  p.noise = 0.1;
  p.seed = 3;
  AanSubject a(arm, path, p, kDt), b(arm, path, p, kDt);
  p.seed = 4;
  AanSubject c(arm, path, p, kDt);
  bool differ = false;
  for (int k = 0; k < 100; ++k) {
    const auto out = state(k * kDt, 0.3, 0.1);
    const auto ta = a.torque(out), tb = b.torque(out), tc = c.torque(out);
    EXPECT_EQ(ta, tb);
    differ = differ || ta != tc;
  }
  EXPECT_TRUE(differ);
}

TEST_F(Fixture, BadParametersAreRejected) {
  AanSubjectParams p;
  p.effort = 2;
  EXPECT_THROW(AanSubject(arm, path, p, kDt), std::invalid_argument);
  p = {};
  p.reflex_fraction = 1.5;
  EXPECT_THROW(AanSubject(arm, path, p, kDt), std::invalid_argument);
  p = {};
  p.delay = 0.5;
  EXPECT_THROW(AanSubject(arm, path, p, kDt), std::invalid_argument);
}

}  // namespace
}  // namespace armrehab::human
