// The AAN study's virtual subject against its doc-comment formula: own-arm gravity support scaled
// by effort and the feed-forward scale, intrinsic plus delayed reflex feedback, and signal-dependent
// noise; its adaptation error and contribution against sums by hand, and its trial-to-trial
// adaptation (AanFeedforward) against the closed form of the recursion.
#include <cmath>

#include <gtest/gtest.h>

#include "armrehab/human/aan_subject.hpp"
#include "alloc_counter.hpp"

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
    // The internal model's gravity as the subject computes it (model::gravity_at, checked against
    // MuJoCo's RNE in the model tests).
    model::RobotData d = model::make_data(arm);
    return model::gravity_at(arm, d, VecN::Constant(4, q));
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

// The noiseless command of a ramp of states by hand, in the order of the doc comment, with x the
// feed-forward scale; also the sums of the adaptation error and of the contribution.
struct HandSums {
  sim::Vec4 tau = sim::Vec4::Zero(), fb_g = sim::Vec4::Zero(), g_g = sim::Vec4::Zero();
  double ff2 = 0, g2 = 0;
};

TEST_F(Fixture, WithoutAdaptationTheCommandIsBitForBitTheFormula) {
  // x = 1 (the default, and AanFeedforward's scale for `none`): e g + intrinsic + reflex, each
  // operation in the formula's order, equal to the last bit.
  AanSubjectParams p;
  p.noise = 0;
  p.effort = 0.8;
  p.delay = 0.005;  // 5 samples
  p.reflex_fraction = 0.3;
  ASSERT_EQ(p.feedforward_scale, (std::array<double, 4>{1, 1, 1, 1}));
  AanFeedforward none({});
  EXPECT_EQ(none.scale(), p.feedforward_scale);
  none.update(sim::Vec4::Constant(0.7));
  EXPECT_EQ(none.scale(), p.feedforward_scale);  // `none` does not learn
  AanSubject s(arm, path, p, kDt);
  for (int k = 0; k <= 200; ++k) {
    const double q = 0.25 + 0.002 * k, q_old = 0.25 + 0.002 * std::max(k - 5, 0);
    const sim::Vec4 tau = s.torque(state(k * kDt, q, 0.4));
    VecN qi(4), dqi(4), qo(4), dqo(4);
    path.sample(k * kDt, qi, dqi);
    path.sample(k * kDt - 0.005, qo, dqo);
    const VecN g = gravity_at(q);
    for (int i = 0; i < 4; ++i) {
      const double expected = p.effort * g[i] +
                              (1 - 0.3) * (p.stiffness[i] * (qi[i] - q) + p.damping[i] * (dqi[i] - 0.4)) +
                              0.3 * (p.stiffness[i] * (qo[i] - q_old) + p.damping[i] * (dqo[i] - 0.4));
      EXPECT_EQ(tau[i], expected) << "step " << k << ", joint " << i;
    }
  }
}

TEST_F(Fixture, ScaledFeedforwardErrorAndContributionMatchTheSumsByHand) {
  AanSubjectParams p;
  p.noise = 0;
  p.effort = 0.9;
  p.delay = 0.01;
  p.reflex_fraction = 0.5;
  p.feedforward_scale = {0.5, 0.8, 1.1, 0.3};
  AanSubject s(arm, path, p, kDt);
  EXPECT_EQ(s.contribution(), 0.0);
  EXPECT_EQ(s.feedforward_error(), sim::Vec4::Zero());
  HandSums h;
  const int steps = 400;
  for (int k = 0; k < steps; ++k) {
    const double q = 0.2 + 0.001 * k, q_old = 0.2 + 0.001 * std::max(k - 10, 0);
    const sim::Vec4 tau = s.torque(state(k * kDt, q, 0.3));
    VecN qi(4), dqi(4), qo(4), dqo(4);
    path.sample(k * kDt, qi, dqi);
    path.sample(k * kDt - 0.01, qo, dqo);
    const VecN g = gravity_at(q);
    double ff2 = 0, g2 = 0;
    for (int i = 0; i < 4; ++i) {
      const double ff = p.effort * p.feedforward_scale[i] * g[i];
      const double fb = 0.5 * (p.stiffness[i] * (qi[i] - q) + p.damping[i] * (dqi[i] - 0.3)) +
                        0.5 * (p.stiffness[i] * (qo[i] - q_old) + p.damping[i] * (dqo[i] - 0.3));
      EXPECT_NEAR(tau[i], ff + fb, 1e-9) << "step " << k << ", joint " << i;
      h.fb_g[i] += fb * g[i];
      h.g_g[i] += g[i] * g[i];
      ff2 += ff * ff;
      g2 += g[i] * g[i];
    }
    h.ff2 += ff2;
    h.g2 += g2;
  }
  EXPECT_EQ(s.samples(), steps);
  const sim::Vec4 e = s.feedforward_error();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(e[i], h.fb_g[i] / h.g_g[i], 1e-12 * (1 + std::abs(e[i]))) << i;
  EXPECT_NEAR(s.contribution(), std::sqrt(h.ff2 / h.g2), 1e-12);
  // A uniform scale c gives a contribution of exactly effort times c, whatever the posture.
  p.feedforward_scale = {0.6, 0.6, 0.6, 0.6};
  AanSubject u(arm, path, p, kDt);
  for (int k = 0; k < 100; ++k) u.torque(state(k * kDt, 0.1 + 0.005 * k, 0.0));
  EXPECT_NEAR(u.contribution(), 0.9 * 0.6, 1e-12);
}

TEST_F(Fixture, ErrorIsTheShareOfTheTaskTorqueTheFeedbackSupplies) {
  // Held still with x = 0.5 where the arm must be (no feedback from the intention, which is
  // the posture): e = 0. Held sagging below it so that the feedback supplies the missing half
  // exactly: e = 0.5 (Smith's w - x with w = 1).
  AanSubjectParams p;
  p.noise = 0;
  p.delay = 0;
  p.damping = {0, 0, 0, 0};
  p.feedforward_scale = {0.5, 0.5, 0.5, 0.5};
  const control::JointPath still{{VecN::Constant(4, 0.6), VecN::Constant(4, 0.6)}, 1.0};
  AanSubject on(arm, still, p, kDt);
  for (int k = 0; k < 50; ++k) on.torque(state(2.0 + k * kDt, 0.6, 0.0));
  EXPECT_NEAR(on.feedforward_error().cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // Per joint, K_i (0.6 - q_i) = 0.5 g_i(q): solve for the sagged posture joint by joint by
  // fixed-point iteration, then check e.
  sim::Vec4 q = sim::Vec4::Constant(0.6);
  for (int it = 0; it < 200; ++it) {
    const VecN g = [&] {
      model::RobotData d = model::make_data(arm);
      model::set_configuration(arm, d, VecN(q));
      return VecN(model::gravity(arm, d));
    }();
    for (int i = 0; i < 4; ++i) q[i] = 0.6 - 0.5 * g[i] / p.stiffness[i];
  }
  AanSubject sag(arm, still, p, kDt);
  sim::PlantOutput out;
  out.q_arm = q;
  out.dq_arm = sim::Vec4::Zero();
  for (int k = 0; k < 50; ++k) {
    out.t = 2.0 + k * kDt;
    sag.torque(out);
  }
  const sim::Vec4 e = sag.feedforward_error();
  for (int i = 0; i < 4; ++i) {
    if (std::abs(gravity_at(0.6)[i]) > 1e-3) {
      EXPECT_NEAR(e[i], 0.5, 1e-6) << i;
    }
  }
}

// The default rates (Smith et al. 2006) under the given model.
AdaptationParams with_model(AdaptationModel model) {
  AdaptationParams p;
  p.model = model;
  return p;
}

TEST(AanFeedforward, WithZeroErrorTheScaleDecaysAsThePowersOfTheRetention) {
  // x(0) = 1 in the slow process (two_state) or the single state (one_state); e = 0 gives A^n.
  const AdaptationParams two = with_model(AdaptationModel::kTwoState), one = with_model(AdaptationModel::kOneState);
  AanFeedforward a(two), b(one);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(a.scale()[i], 1.0);
    EXPECT_EQ(b.scale()[i], 1.0);
  }
  EXPECT_EQ(a.adaptation().state().slow, Eigen::VectorXd::Ones(4));
  EXPECT_EQ(a.adaptation().state().fast, Eigen::VectorXd::Zero(4));
  for (int n = 1; n <= 40; ++n) {
    a.update(sim::Vec4::Zero());
    b.update(sim::Vec4::Zero());
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(a.scale()[i], std::pow(two.a_slow, n), 1e-12) << n;
      EXPECT_NEAR(b.scale()[i], std::pow(one.a_single, n), 1e-12) << n;
    }
  }
}

TEST(AanFeedforward, ConstantErrorFollowsTheClosedFormPerJoint) {
  // e held at c: x_f(n) = B_f c (1 - A_f^n) / (1 - A_f), x_s(n) = A_s^n + B_s c (1 - A_s^n) / (1 - A_s);
  // one state: x(n) = A^n + B c (1 - A^n) / (1 - A). Each joint its own c.
  const AdaptationParams two = with_model(AdaptationModel::kTwoState), one = with_model(AdaptationModel::kOneState);
  AanFeedforward a(two), b(one);
  const sim::Vec4 c(0.3, -0.2, 0.05, 1.0);
  for (int n = 1; n <= 60; ++n) {
    a.update(c);
    b.update(c);
    for (int i = 0; i < 4; ++i) {
      const double xf = two.b_fast * c[i] * (1 - std::pow(two.a_fast, n)) / (1 - two.a_fast);
      const double xs = std::pow(two.a_slow, n) + two.b_slow * c[i] * (1 - std::pow(two.a_slow, n)) / (1 - two.a_slow);
      const double x1 = std::pow(one.a_single, n) + one.b_single * c[i] * (1 - std::pow(one.a_single, n)) / (1 - one.a_single);
      EXPECT_NEAR(a.scale()[i], xf + xs, 1e-12) << n << " " << i;
      EXPECT_NEAR(b.scale()[i], x1, 1e-12) << n << " " << i;
    }
  }
}

TEST(AanFeedforward, BadRatesAndModelsAreOneLineErrorsNamingTheField) {
  auto message = [](auto f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  AdaptationParams p;
  p.model = AdaptationModel::kTwoState;
  p.b_slow = 1.5;
  std::string m = message([&] { AanFeedforward f(p); });
  EXPECT_NE(m.find("adaptation.b_slow"), std::string::npos) << m;
  EXPECT_NE(m.find("[0, 1]"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  p.b_slow = 0.004;
  p.a_fast = -0.1;
  m = message([&] { AanFeedforward f(p); });
  EXPECT_NE(m.find("adaptation.a_fast"), std::string::npos) << m;
  m = message([] { adaptation_model_from_string("three_state"); });
  EXPECT_NE(m.find("adaptation"), std::string::npos) << m;
  EXPECT_NE(m.find("none, two_state or one_state"), std::string::npos) << m;
}

TEST_F(Fixture, NonFiniteFeedforwardScaleIsRejectedByName) {
  AanSubjectParams p;
  p.feedforward_scale[2] = std::nan("");
  try {
    AanSubject s(arm, path, p, kDt);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("subject.feedforward_scale"), std::string::npos) << e.what();
  }
}

TEST_F(Fixture, TorqueWithAdaptationDoesNotAllocate) {
  AanSubjectParams p;
  p.noise = 0.05;
  p.feedforward_scale = {0.9, 0.8, 0.7, 0.6};
  AanSubject s(arm, path, p, kDt);
  s.torque(state(0, 0.3, 0.0));
  armrehab::testing::AllocationScope scope;
  for (int k = 1; k < 5000; ++k) s.torque(state(k * kDt, 0.3 + 1e-4 * k, 0.1));
  EXPECT_EQ(scope.count(), 0);
}

}  // namespace
}  // namespace armrehab::human
