#include "armrehab/model/emu_kinematics.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "armrehab/model/robot_model.hpp"
#include "armrehab/model/scene.hpp"

namespace armrehab::model {
namespace {

// Joint limits of the EMU [deg], typed in from the manufacturer's data rather than read back.
constexpr double kLoDeg[3] = {-45.0, -15.0, 0.0};
constexpr double kHiDeg[3] = {45.0, 70.0, 95.0};

Vec3 random_q(std::mt19937_64& rng, double margin_deg = 0.0) {
  Vec3 q;
  for (int i = 0; i < 3; ++i) {
    std::uniform_real_distribution<double> u(kLoDeg[i] + margin_deg, kHiDeg[i] - margin_deg);
    q[i] = deg2rad(u(rng));
  }
  return q;
}

class EmuAgainstMujoco : public ::testing::Test {
 protected:
  EmuAgainstMujoco()
      : spec_(make_scene(RobotKind::kEmu, false, anthropometrics(75, 1.75))),
        rm_(build_robot_model(ChainKind::kEmu, spec_)),
        rd_(make_data(rm_)) {}

  SceneSpec spec_;
  RobotModel rm_;
  RobotData rd_;
};

TEST(EmuKinematics, ForwardAtZeroReachesL0PlusL3BackAndL2Up) {
  // q = 0: link 2 vertical (0.5 m up), link 3 horizontal towards the subject (0.475 m), plus the
  // 0.056 m offset of the q1 axis.
  const Vec3 p = emu::forward(Vec3::Zero());
  EXPECT_NEAR(p.x(), -0.531, 1e-15);
  EXPECT_NEAR(p.y(), 0.0, 1e-15);
  EXPECT_NEAR(p.z(), 0.5, 1e-15);
}

TEST_F(EmuAgainstMujoco, ForwardEqualsTheMujocoWristSiteOverRandomConfigurations) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> wrist(-1.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec3 q = random_q(rng);
    // The passive wrist must not move its own centre.
    VecN qp(3);
    qp << wrist(rng), wrist(rng), wrist(rng);
    set_passive(rm_, rd_, qp);
    set_configuration(rm_, rd_, VecN(q));
    const Vec3 p_mj = frame_position(rm_, rd_, rm_.site_ee) - spec_.emu_base;
    const Vec3 p = emu::forward(q);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k], p_mj[k], 1e-9) << "trial " << trial;
  }
}

TEST(EmuKinematics, JacobianEqualsCentralDifferencesOfForward) {
  std::mt19937_64 rng(2);
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 q = random_q(rng);
    const Mat3 j = emu::jacobian(q);
    for (int c = 0; c < 3; ++c) {
      Vec3 dq = Vec3::Zero();
      dq[c] = h;
      const Vec3 fd = (emu::forward(q + dq) - emu::forward(q - dq)) / (2 * h);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(j(r, c), fd[r], 1e-7) << "trial " << trial;
    }
  }
}

// MuJoCo's mj_jacSite on the parallelogram model, mapped by T (q2 absolute), against the
// closed form.
TEST_F(EmuAgainstMujoco, JacobianEqualsMujocoSiteJacobianInActuatedCoordinates) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 q = random_q(rng);
    set_configuration(rm_, rd_, VecN(q));
    const Mat3N& j_mj = frame_jacobian(rm_, rd_, rm_.site_ee);
    const Mat3 j = emu::jacobian(q);
    ASSERT_EQ(j_mj.cols(), 3);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(j(r, c), j_mj(r, c), 1e-9) << "trial " << trial;
  }
}

TEST(EmuKinematics, InverseReturnsAConfigurationWithinLimitsForEveryReachedPoint) {
  std::mt19937_64 rng(4);
  int same_branch = 0;
  const int trials = 2000;
  for (int trial = 0; trial < trials; ++trial) {
    const Vec3 q = random_q(rng);
    const Vec3 p = emu::forward(q);
    const auto q_ik = emu::inverse(p);
    ASSERT_TRUE(q_ik.has_value()) << "trial " << trial << " q [deg] = " << q.transpose() * 180 / kPi
                                  << " p = " << p.transpose();
    EXPECT_TRUE(emu::within_limits(*q_ik, 1e-9)) << "trial " << trial;
    const Vec3 p_ik = emu::forward(*q_ik);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p_ik[k], p[k], 1e-9) << "trial " << trial;
    if ((*q_ik - q).norm() < 1e-8) ++same_branch;
  }
  // Both planar branches lie within the limits only in a thin band near the link-3 limits.
  EXPECT_GT(same_branch, trials * 9 / 10);
}

// Both planar branches fall within the limits only with link 3 hanging almost straight down
// and the wrist within about 0.06 m of the q0 axis. With the wrist at least 0.1 m in front of the
// axis (the whole workspace a subject uses) the configuration is unique and comes back exactly.
TEST(EmuKinematics, InverseRecoversTheConfigurationAwayFromTheYawAxis) {
  std::mt19937_64 rng(5);
  int checked = 0;
  while (checked < 300) {
    const Vec3 q = random_q(rng);
    const Vec3 p = emu::forward(q);
    if (p.x() > -0.1) continue;
    ++checked;
    const auto q_ik = emu::inverse(p);
    ASSERT_TRUE(q_ik.has_value()) << "q [deg] = " << q.transpose() * 180 / kPi;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR((*q_ik)[k], q[k], 1e-8) << "q = " << q.transpose();
  }
}

// With q1 < 0 and link 3 pointing down, F = L2 sin q1 + L3 cos q2 + L0 < 0: the wrist lies
// behind the q0 axis, still within every joint limit.
TEST(EmuKinematics, InverseReachesPointsBehindTheYawAxis) {
  const Vec3 q(deg2rad(10.0), deg2rad(-12.0), deg2rad(92.0));
  const double f = 0.5 * std::sin(q[1]) + 0.475 * std::cos(q[2]) + 0.056;
  ASSERT_LT(f, 0.0);
  const Vec3 p = emu::forward(q);
  EXPECT_GT(p.x(), 0.0);
  const auto q_ik = emu::inverse(p);
  ASSERT_TRUE(q_ik.has_value());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR((*q_ik)[k], q[k], 1e-9);
}

TEST(EmuKinematics, InverseRejectsPointsOutOfReachOrOutsideTheLimits) {
  // Farther than L2 + L3 from the q1 axis.
  EXPECT_FALSE(emu::inverse(Vec3(-1.2, 0.0, 0.5)).has_value());
  EXPECT_FALSE(emu::inverse(Vec3(-0.056, 0.0, 1.1)).has_value());
  // Closer than |L2 - L3| = 0.025 m to the q1 axis.
  EXPECT_FALSE(emu::inverse(Vec3(-0.066, 0.0, 0.0)).has_value());
  // Reachable by the links but behind the q0 range (q0 = 90 deg).
  EXPECT_FALSE(emu::inverse(Vec3(0.0, -0.6, 0.3)).has_value());
  // Straight up needs q2 = -90 deg.
  EXPECT_FALSE(emu::inverse(Vec3(-0.056, 0.0, 0.97)).has_value());
  // Non-finite input.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(emu::inverse(Vec3(nan, 0.0, 0.5)).has_value());
  EXPECT_FALSE(emu::inverse(Vec3(-0.5, std::numeric_limits<double>::infinity(), 0.5)).has_value());
}

TEST(EmuKinematics, WithinLimitsUsesTheDocumentedRanges) {
  EXPECT_TRUE(emu::within_limits(Vec3(deg2rad(-45), deg2rad(-15), deg2rad(0))));
  EXPECT_TRUE(emu::within_limits(Vec3(deg2rad(45), deg2rad(70), deg2rad(95))));
  EXPECT_FALSE(emu::within_limits(Vec3(deg2rad(45.01), 0, 0)));
  EXPECT_FALSE(emu::within_limits(Vec3(0, deg2rad(-15.01), 0)));
  EXPECT_FALSE(emu::within_limits(Vec3(0, 0, deg2rad(95.01))));
  EXPECT_FALSE(emu::within_limits(Vec3(0, 0, deg2rad(-0.01))));
}

}  // namespace
}  // namespace armrehab::model
