// The arm-weight support law (eq. 1 and 3 of seed 004) against postures worked out by hand, its
// moment property, its minimal norm against a brute-force search, the posture checks and the
// real-time rule.
#include "armrehab/control/arm_weight.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>

#include "alloc_counter.hpp"

namespace armrehab::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void expect_near(const Vec3& a, const Vec3& b, double tol) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tol) << "component " << i;
}

// The paper's arm (l_ua = 0.34 m, l_fa = 0.27 m, m_ua = m_fa = 2.2 kg, g = 9.81 m/s^2 down) with
// the upper arm straight forward and the forearm pointing straight up:
//   S = (0, 0, 0), E = (0.34, 0, 0), W = (0.34, 0, 0.27)
//   U = (0.17, 0, 0), F = (0.34, 0, 0.135)
//   m_ua SU + m_fa SF = 2.2 (0.17, 0, 0) + 2.2 (0.34, 0, 0.135) = (1.122, 0, 0.297) kg m
//   tau_sg = (1.122, 0, 0.297) x (0, 0, +9.81)   (the holding force -g per kg)
//          = (0 * 9.81 - 0.297 * 0,  0.297 * 0 - 1.122 * 9.81,  0) = (0, -11.00682, 0) N m
//   (about -y: the torque that lifts the arm forward and up, the flexion sense, R_{-y}).
//   |SW|^2 = 0.34^2 + 0.27^2 = 0.1885 m^2
//   tau_sg x SW = (-11.00682 * 0.27 - 0,  0 - 0,  0 - (-11.00682) * 0.34)
//               = (-2.9718414, 0, 3.7423188) N m^2
//   F_eq = (-15.765737, 0, 19.853150) N,
//   |F_eq| = |tau_sg| / |SW| = 11.00682 / 0.4341659 = 25.351647 N
// pointing up and back, normal to SW: it turns the arm up about S.
TEST(ArmWeight, EquivalentForceMatchesAPostureWorkedByHand) {
  const ArmWeightParams p = paper_arm_weight_params();
  const Vec3 S(0, 0, 0), E(0.34, 0, 0), W(0.34, 0, 0.27);
  Vec3 tau;
  const Vec3 f = equivalent_wrist_force(p, S, E, W, &tau);
  expect_near(tau, Vec3(0, -11.00682, 0), 1e-12);
  expect_near(f, Vec3(-2.9718414 / 0.1885, 0, 3.7423188 / 0.1885), 1e-9);
  EXPECT_NEAR(f.norm(), 25.351647, 1e-6);
  EXPECT_NEAR(f.dot(W - S), 0.0, 1e-12);
}

// Arm straight out in front: tau_sg = 2.2 * 9.81 * (0.17 + 0.34 + 0.135) = 13.920390 N m about -y,
// F_eq = 13.920390 / 0.61 = 22.820311 N straight up. The same translated and with S off the origin.
TEST(ArmWeight, ArmHeldStraightOutNeedsItsMomentOverItsLengthUpward) {
  const ArmWeightParams p = paper_arm_weight_params();
  const Vec3 o(0.1, -0.2, 0.3);
  const Vec3 f = equivalent_wrist_force(p, o, o + Vec3(0.34, 0, 0), o + Vec3(0.61, 0, 0));
  expect_near(f, Vec3(0, 0, 13.920390 / 0.61), 1e-6);
  expect_near(shoulder_gravity_torque(p, o, o + Vec3(0.34, 0, 0), o + Vec3(0.61, 0, 0)),
              Vec3(0, -13.920390, 0), 1e-6);
}

TEST(ArmWeight, HangingArmNeedsNoSupport) {
  const Vec3 f = equivalent_wrist_force(paper_arm_weight_params(), Vec3::Zero(),
                                        Vec3(0, 0, -0.34), Vec3(0, 0, -0.61));
  EXPECT_LT(f.norm(), 1e-12);
}

// With a point mass c along each segment, the torque is linear in c: moving the forearm's centre
// to its end puts its whole moment at W.
TEST(ArmWeight, CentreOfMassFractionsPlaceThePointMasses) {
  ArmWeightParams p = paper_arm_weight_params();
  p.m_ua = 0.0;
  p.c_fa = 1.0;
  const Vec3 tau = shoulder_gravity_torque(p, Vec3::Zero(), Vec3(0.34, 0, 0), Vec3(0.34, 0.27, 0));
  // SF = W = (0.34, 0.27, 0): tau = 2.2 (0.34, 0.27, 0) x (0, 0, 9.81)
  expect_near(tau, 2.2 * 9.81 * Vec3(0.27, -0.34, 0), 1e-12);
}

// Randomized (seeded): for postures in a vertical plane through S, tau_sg is normal to SW and
// SW x F_eq reproduces it; in any posture SW x F_eq is the part of tau_sg normal to SW.
TEST(ArmWeight, MomentOfTheForceReproducesTheShoulderTorque) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ArmWeightParams p = paper_arm_weight_params();
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3 S(u(rng), u(rng), u(rng));
    // A random vertical plane through S: horizontal direction h and the vertical z.
    const double yaw = kPi * u(rng);
    const Vec3 h(std::cos(yaw), std::sin(yaw), 0.0);
    const double a = kPi * u(rng), b = kPi * u(rng);
    const Vec3 E = S + 0.34 * (std::cos(a) * h + std::sin(a) * Vec3::UnitZ());
    const Vec3 W = E + 0.27 * (std::cos(b) * h + std::sin(b) * Vec3::UnitZ());
    if ((W - S).norm() < kMinShoulderWrist) continue;
    Vec3 tau;
    const Vec3 f = equivalent_wrist_force(p, S, E, W, &tau);
    EXPECT_NEAR(tau.dot((W - S).normalized()), 0.0, 1e-12);
    expect_near((W - S).cross(f), tau, 1e-9);

    // Out of the plane: only the normal part is reproduced.
    const Vec3 W3 = E + 0.27 * Vec3(u(rng), u(rng), u(rng)).normalized();
    if ((W3 - S).norm() < kMinShoulderWrist) continue;
    const Vec3 f3 = equivalent_wrist_force(p, S, E, W3, &tau);
    const Vec3 s = (W3 - S).normalized();
    expect_near((W3 - S).cross(f3), tau - tau.dot(s) * s, 1e-9);
  }
}

// Brute force: every force F with SW x F = tau_perp is found by fixing one component c of F on a
// fine sweep and solving the (rank-2) 3 x 2 linear system for the other two. The smallest norm
// over the sweep must be |F_eq| (to the sweep's resolution), at F close to F_eq, and no solution
// found may be shorter than F_eq.
TEST(ArmWeight, EquivalentForceIsTheLeastNormForceWithThatMoment) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ArmWeightParams p = paper_arm_weight_params();
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3 S = Vec3::Zero();
    const Vec3 E = 0.34 * Vec3(u(rng), u(rng), u(rng)).normalized();
    const Vec3 W = E + 0.27 * Vec3(u(rng), u(rng), u(rng)).normalized();
    if (W.norm() < 0.1) continue;
    const Vec3 sw = W - S, s = sw.normalized();
    const Vec3 tau = shoulder_gravity_torque(p, S, E, W);
    const Vec3 tau_perp = tau - tau.dot(s) * s;
    const Vec3 f_eq = equivalent_wrist_force(p, S, E, W);
    // Fix the component of F along the axis where SW is largest, so the rest is well posed.
    int fixed = 0;
    sw.cwiseAbs().maxCoeff(&fixed);
    const int free_a = (fixed + 1) % 3, free_b = (fixed + 2) % 3;
    // [SW]x F = tau_perp, split into the fixed column and the two free ones.
    Mat3 K;
    K << 0, -sw.z(), sw.y(), sw.z(), 0, -sw.x(), -sw.y(), sw.x(), 0;
    Eigen::Matrix<double, 3, 2> A;
    A.col(0) = K.col(free_a);
    A.col(1) = K.col(free_b);
    const Eigen::ColPivHouseholderQR<Eigen::Matrix<double, 3, 2>> qr(A);
    double best = INFINITY;
    Vec3 best_f = Vec3::Zero();
    const double span = 200.0;  // [N], well beyond |F_eq|
    const int steps = 400000;
    for (int k = 0; k <= steps; ++k) {
      const double c = -span + 2 * span * k / steps;
      const Vec3 rhs = tau_perp - c * K.col(fixed);
      const Eigen::Vector2d ab = qr.solve(rhs);
      Vec3 f;
      f[fixed] = c;
      f[free_a] = ab[0];
      f[free_b] = ab[1];
      if ((sw.cross(f) - tau_perp).norm() > 1e-9) continue;  // not a solution
      EXPECT_GE(f.norm(), f_eq.norm() - 1e-9);
      if (f.norm() < best) best = f.norm(), best_f = f;
    }
    ASSERT_TRUE(std::isfinite(best));
    EXPECT_NEAR(best, f_eq.norm(), 1e-5 + 1e-6 * f_eq.norm());
    expect_near(best_f, f_eq, 2e-3);
  }
}

TEST(ArmWeight, DegenerateInputGivesZeroForce) {
  const ArmWeightParams p = paper_arm_weight_params();
  Vec3 tau(1, 1, 1);
  EXPECT_EQ(equivalent_wrist_force(p, Vec3::Zero(), Vec3(0.3, 0, 0), Vec3::Zero(), &tau),
            Vec3::Zero());
  EXPECT_EQ(tau, Vec3::Zero());
  EXPECT_EQ(equivalent_wrist_force(p, Vec3::Zero(), Vec3(kNaN, 0, 0), Vec3(0.5, 0, 0)),
            Vec3::Zero());
}

TEST(ArmWeight, ParamsFromAnthropometricsCarryTheHandOnTheForearm) {
  const model::Anthropometrics a = model::anthropometrics(75.0, 1.75);
  const ArmWeightParams p = arm_weight_params(a);
  EXPECT_DOUBLE_EQ(p.m_ua, 0.028 * 75);
  EXPECT_DOUBLE_EQ(p.m_fa, (0.016 + 0.006) * 75);
  EXPECT_NEAR(p.c_ua, 0.436, 1e-12);
  // (m_f c_f + m_h (l_f + c_h)) / (m_f + m_h) / l_f, Winter's fractions.
  const double l_f = 0.146 * 1.75, l_h = 0.108 * 1.75;
  const double c = (1.2 * 0.430 * l_f + 0.45 * (l_f + 0.506 * l_h)) / 1.65 / l_f;
  EXPECT_NEAR(p.c_fa, c, 1e-12);
  EXPECT_NO_THROW(validate(p));
  const ArmLengths l = arm_lengths(a);
  EXPECT_DOUBLE_EQ(l.l_ua, 0.186 * 1.75);
  EXPECT_DOUBLE_EQ(l.l_fa, l_f);
}

TEST(ArmWeight, ValidateNamesTheField) {
  ArmWeightParams p;
  p.m_fa = -1;
  try {
    validate(p);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("m_fa"), std::string::npos) << e.what();
  }
  p = ArmWeightParams{};
  p.g = Vec3(0, 0, kNaN);
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_THROW(validate(ArmLengths{0.0, 0.27}), std::invalid_argument);
}

TEST(PostureCheck, ReportsTheFirstFailingCheck) {
  const ArmLengths l;  // 0.34, 0.27
  const Vec3 S = Vec3::Zero(), E(0.34, 0, 0), W(0.34, 0, -0.27);
  EXPECT_EQ(check_posture(l, 0.01, S, E, W), PostureStatus::kOk);
  EXPECT_EQ(check_posture(l, 0.01, S, Vec3(0.36, 0, 0), W), PostureStatus::kUpperArmLength);
  EXPECT_EQ(check_posture(l, 0.01, S, E, Vec3(0.34, 0, -0.29)), PostureStatus::kForearmLength);
  EXPECT_EQ(check_posture(l, 0.01, S, E, Vec3(kNaN, 0, 0)), PostureStatus::kNonFinite);
  EXPECT_EQ(check_posture(l, kNaN, S, E, W), PostureStatus::kUpperArmLength);
  // Equal segments folded back: W at S.
  EXPECT_EQ(check_posture(ArmLengths{0.3, 0.3}, 0.01, S, Vec3(0.3, 0, 0), Vec3(0, 0, 0.02)),
            PostureStatus::kWristAtShoulder);
  EXPECT_STREQ(to_string(PostureStatus::kForearmLength), "forearm length |EW| off");
}

TEST(ArmWeight, ForceAndPostureCheckDoNotAllocate) {
  const ArmWeightParams p = paper_arm_weight_params();
  const ArmLengths l;
  Vec3 sum = Vec3::Zero(), tau;
  int ok = 0;
  armrehab::testing::AllocationScope scope;
  for (int k = 0; k < 1000; ++k) {
    const double a = 0.001 * k;
    const Vec3 E(0.34 * std::cos(a), 0, -0.34 * std::sin(a));
    const Vec3 W = E + Vec3(0.27, 0, 0);
    ok += check_posture(l, 0.01, Vec3::Zero(), E, W) == PostureStatus::kOk;
    sum += equivalent_wrist_force(p, Vec3::Zero(), E, W, &tau);
  }
  EXPECT_EQ(scope.count(), 0);
  EXPECT_EQ(ok, 1000);
  EXPECT_TRUE(sum.allFinite());
}

}  // namespace
}  // namespace armrehab::control
