// The internal model of the environment's forces: the regressor against J^T W phi written out,
// the trial's least-squares fit recovering a field it was fed, and the arm's interaction torque
// against J^T F from the model's own Jacobian.
#include <random>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"
#include "armrehab/human/internal_force_model.hpp"
#include "armrehab/model/anthropometrics.hpp"
#include "armrehab/model/scene.hpp"

namespace armrehab::human {
namespace {

Eigen::Matrix<double, 3, 4> random_jacobian(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  Eigen::Matrix<double, 3, 4> J;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) J(r, c) = u(rng);
  return J;
}

TEST(InternalForceModel, RegressorTimesWeightsIsJacobianTransposeOfWPhi) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 20; ++k) {
    const auto J = random_jacobian(rng);
    const Vec3 v(u(rng), u(rng), u(rng)), a(u(rng), u(rng), u(rng));
    FieldWeights x;
    for (int i = 0; i < kFieldWeights; ++i) x[i] = u(rng);
    // W (3 x 7) with column j = x(3j .. 3j+2)
    Eigen::Matrix<double, 3, 7> W;
    for (int j = 0; j < 7; ++j) W.col(j) = x.segment<3>(3 * j);
    Eigen::Matrix<double, 7, 1> phi;
    phi << v, a, 1;
    const Eigen::Vector4d expected = J.transpose() * (W * phi);
    const Eigen::Vector4d got = field_regressor(J, field_features(v, a)) * x;
    EXPECT_NEAR((got - expected).norm(), 0, 1e-12);
    EXPECT_NEAR((field_force(x, field_features(v, a)) - W * phi).norm(), 0, 1e-12);
  }
}

TEST(InteractionFit, RecoversTheUnpredictedPartOfAFieldFromItsSamples) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  FieldWeights w_env, x;
  for (int i = 0; i < kFieldWeights; ++i) {
    w_env[i] = 10 * u(rng);
    x[i] = 5 * u(rng);
  }
  InteractionFit fit;
  for (int k = 0; k < 400; ++k) {
    const auto J = random_jacobian(rng);
    const FieldFeatures phi = field_features(Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng)));
    const FieldRegressor M = field_regressor(J, phi);
    fit.add(M, M * w_env, x);
  }
  // e = w_env - x, up to the small relative ridge.
  const FieldWeights e = fit.solve();
  EXPECT_LT((e - (w_env - x)).norm(), 0.01 * (w_env - x).norm());
  EXPECT_EQ(fit.samples(), 400);
  fit.reset();
  EXPECT_EQ(fit.solve().norm(), 0.0);
}

TEST(InteractionFit, LeavesUnexcitedWeightsWithoutError) {
  // Motion along x only: the v_y, v_z and a columns see nothing.
  std::mt19937_64 rng(2);
  FieldWeights w_env = FieldWeights::Zero();
  w_env.segment<3>(0) = Vec3(0, -13, 0);  // F = -13 v_x e_y
  InteractionFit fit;
  for (int k = 0; k < 200; ++k) {
    const auto J = random_jacobian(rng);
    const double s = std::sin(0.03 * k);
    const FieldRegressor M = field_regressor(J, field_features(Vec3(s, 0, 0), Vec3::Zero()));
    fit.add(M, M * w_env, FieldWeights::Zero());
  }
  const FieldWeights e = fit.solve();
  EXPECT_NEAR(e[1], -13, 0.5);
  EXPECT_NEAR(e.segment<3>(3).norm(), 0, 1e-9);  // v_y column
  EXPECT_NEAR(e.segment<3>(6).norm(), 0, 1e-9);  // v_z column
}

TEST(ArmKinematics, InteractionTorqueIsJacobianTransposeOfTheSplintForce) {
  const model::SceneSpec spec = model::make_scene(model::RobotKind::kNone, true, model::anthropometrics(75, 1.75));
  const model::RobotModel arm = model::build_robot_model(model::ChainKind::kArm, spec);
  ArmKinematics kin(arm);
  const sim::Vec4 q(0.2, 0.4, 0.1, 1.0);
  kin.set(q);
  sim::PlantOutput out;
  out.n_cuffs = 1;
  out.cuff[0].force = Vec3(1.0, -2.0, 0.5);
  model::RobotData d = model::make_data(arm);
  model::set_configuration(arm, d, VecN(q));
  const Mat3N J = model::frame_jacobian(arm, d, arm.site_wrist);
  const VecN expected = J.transpose() * out.cuff[0].force;
  const sim::Vec4 got = kin.interaction_torque(out);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(got[i], expected[i], 1e-9);
  const auto Jw = kin.wrist_jacobian();
  EXPECT_NEAR((Eigen::MatrixXd(Jw) - Eigen::MatrixXd(J)).norm(), 0, 1e-9);
}

TEST(InteractionFit, AddAllocatesNothing) {
  InteractionFit fit;
  std::mt19937_64 rng(1);
  const auto J = random_jacobian(rng);
  const FieldRegressor M = field_regressor(J, field_features(Vec3(0.1, 0.2, 0), Vec3::Zero()));
  const Eigen::Vector4d tau(1, 2, 3, 4);
  armrehab::testing::AllocationScope scope;
  for (int k = 0; k < 100; ++k) fit.add(M, tau, FieldWeights::Zero());
  EXPECT_EQ(scope.count(), 0);
}

// With the girdle, the slides' part of each Jacobian (d gh_offset / d q) is kept from the first
// Jacobian after set() for the others at that posture: a kinematics moved through postures gives
// every Jacobian exactly as a fresh one set to the same posture, and the robot model's to rounding.
TEST(ArmKinematics, GirdleJacobiansAreThoseOfAFreshModelAtEachPosture) {
  model::SceneSpec spec = model::make_scene(model::RobotKind::kNone, true, model::anthropometrics(75, 1.75));
  spec.shoulder = model::ShoulderModel::kRhythm;
  const model::RobotModel arm = model::build_robot_model(model::ChainKind::kArm, spec);
  ASSERT_TRUE(arm.has_girdle);
  ArmKinematics kin(arm);
  model::RobotData d = model::make_data(arm);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.1, 1.2);
  sim::PlantOutput out;
  out.n_cuffs = 1;
  out.cuff[0].force = Vec3(1.0, -2.0, 0.5);
  for (int k = 0; k < 20; ++k) {
    const sim::Vec4 q(u(rng), u(rng), u(rng), u(rng));
    kin.set(q);
    const auto jw = kin.wrist_jacobian();
    const sim::Vec4 tau = kin.interaction_torque(out);
    ArmKinematics fresh(arm);
    fresh.set(q);
    const sim::Vec4 tau_fresh = fresh.interaction_torque(out);
    EXPECT_EQ(jw, fresh.wrist_jacobian()) << k;
    EXPECT_EQ(tau, tau_fresh) << k;
    model::set_configuration(arm, d, VecN(q));
    const Mat3N J = model::frame_jacobian(arm, d, arm.site_wrist);
    EXPECT_NEAR((jw - J).norm(), 0.0, 1e-12) << k;
  }
}

}  // namespace
}  // namespace armrehab::human
