#include "armrehab/model/chain_ik.hpp"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "armrehab/model/robot_model.hpp"
#include "armrehab/model/scene.hpp"

namespace armrehab::model {
namespace {

// Joint ranges [deg] the round trips draw from: the ABLE's shoulder ranges (where the chain's
// Euler angles are unique: |q2| < 90 deg) and an elbow clear of straight and of its stop.
constexpr double kLoDeg[4] = {-10.0, -20.0, -40.0, 5.0};
constexpr double kHiDeg[4] = {100.0, 85.0, 70.0, 140.0};

Vec4 random_q(std::mt19937_64& rng) {
  Vec4 q;
  for (int i = 0; i < 4; ++i) {
    std::uniform_real_distribution<double> u(kLoDeg[i], kHiDeg[i]);
    q[i] = deg2rad(u(rng));
  }
  return q;
}

ChainGeometry arm_geometry(const Anthropometrics& a) {
  ChainGeometry g;
  g.l_ua = a.upper_arm.length;
  g.t_f = Vec3(0, 0, -a.forearm.length);
  return g;
}

ChainGeometry able_geometry(const SceneSpec& s) {
  ChainGeometry g;
  g.l_ua = s.able_l_ua;
  g.t_f = Vec3(0, 0, -s.able_l_fa) + s.rod_tip;
  return g;
}

// The swivel angle is undefined with the task point straight below or above the shoulder.
bool near_vertical(const Vec3& p) { return std::abs(p.normalized().z()) > 0.995; }

TEST(ChainIk, TipEqualsTheMujocoWristSiteOfTheArm) {
  const SceneSpec spec = make_scene(RobotKind::kNone, true, anthropometrics(75, 1.75));
  const RobotModel rm = build_robot_model(ChainKind::kArm, spec);
  RobotData rd = make_data(rm);
  const ChainGeometry g = arm_geometry(spec.arm);
  std::mt19937_64 rng(21);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec4 q = random_q(rng);
    set_configuration(rm, rd, VecN(q));
    const Vec3 s = frame_position(rm, rd, rm.site_shoulder);
    const Vec3 wrist = frame_position(rm, rd, rm.site_ee) - s;
    const Vec3 elbow = frame_position(rm, rd, rm.site_elbow) - s;
    const Vec3 tip = chain_tip(g, q);
    const Vec3 e = chain_elbow(g, q);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(tip[k], wrist[k], 1e-9) << "trial " << trial;
      EXPECT_NEAR(e[k], elbow[k], 1e-9) << "trial " << trial;
    }
  }
}

TEST(ChainIk, TipEqualsTheMujocoRodTipOfTheAble) {
  SceneSpec spec = make_scene(RobotKind::kAble, false, anthropometrics(75, 1.75));
  spec.able_misalignment = Vec3(0.01, -0.02, 0.015);  // S is the exoskeleton's own centre
  const RobotModel rm = build_robot_model(ChainKind::kAble, spec);
  RobotData rd = make_data(rm);
  const ChainGeometry g = able_geometry(spec);
  std::mt19937_64 rng(22);
  for (int trial = 0; trial < 300; ++trial) {
    const Vec4 q = random_q(rng);
    set_configuration(rm, rd, VecN(q));
    const Vec3 s = frame_position(rm, rd, rm.site_shoulder);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(s[k], spec.able_misalignment[k], 1e-15);
    const Vec3 ee = frame_position(rm, rd, rm.site_ee) - s;
    const Vec3 tip = chain_tip(g, q);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(tip[k], ee[k], 1e-9) << "trial " << trial;
  }
}

TEST(ChainIk, RoundTripRecoversTheArmConfiguration) {
  const ChainGeometry g = arm_geometry(anthropometrics(75, 1.75));
  std::mt19937_64 rng(23);
  int checked = 0;
  while (checked < 500) {
    const Vec4 q = random_q(rng);
    const Vec3 p = chain_tip(g, q);
    if (near_vertical(p)) continue;
    ++checked;
    const double phi = chain_swivel(g, q);
    const auto q_ik = chain_ik(g, p, phi);
    ASSERT_TRUE(q_ik.has_value()) << "q [deg] = " << q.transpose() * 180 / kPi;
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR((*q_ik)[i], q[i], 1e-8) << "joint " << i << " q = " << q.transpose();
    }
  }
}

// With the rod tip off the forearm axis, the same tip and swivel come back, and so does q.
TEST(ChainIk, RoundTripRecoversTheAbleConfigurationWithTheRodTip) {
  const SceneSpec spec = make_scene(RobotKind::kAble, false, anthropometrics(75, 1.75));
  const ChainGeometry g = able_geometry(spec);
  std::mt19937_64 rng(24);
  int checked = 0;
  while (checked < 500) {
    const Vec4 q = random_q(rng);
    const Vec3 p = chain_tip(g, q);
    if (near_vertical(p)) continue;
    ++checked;
    const double phi = chain_swivel(g, q);
    const auto q_ik = chain_ik(g, p, phi);
    ASSERT_TRUE(q_ik.has_value()) << "q [deg] = " << q.transpose() * 180 / kPi;
    const Vec3 tip = chain_tip(g, *q_ik);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(tip[k], p[k], 1e-9);
    EXPECT_NEAR(chain_swivel(g, *q_ik), phi, 1e-8);
    const Vec3 e = chain_elbow(g, *q_ik), e0 = chain_elbow(g, q);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(e[k], e0[k], 1e-9);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR((*q_ik)[i], q[i], 1e-8) << "joint " << i;
  }
}

TEST(ChainIk, SwivelMovesTheElbowOnACircleButNotTheTip) {
  const ChainGeometry g = arm_geometry(anthropometrics(75, 1.75));
  const Vec3 p(0.35, -0.05, -0.20);
  const double d = p.norm();
  const Vec3 n = p / d;
  // Elbow circle about S-T: the elbow's projection on n is l cos(beta) (law of cosines).
  const double lt = g.t_f.norm();
  const double along = (g.l_ua * g.l_ua + d * d - lt * lt) / (2.0 * d);
  Vec3 e_first = Vec3::Zero();
  for (const double phi : {-0.6, -0.2, 0.0, 0.3, 0.8}) {
    const auto q = chain_ik(g, p, phi);
    ASSERT_TRUE(q.has_value()) << "phi " << phi;
    const Vec3 tip = chain_tip(g, *q);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(tip[k], p[k], 1e-9) << "phi " << phi;
    EXPECT_NEAR(chain_swivel(g, *q), phi, 1e-9);
    const Vec3 e = chain_elbow(g, *q);
    EXPECT_NEAR(e.norm(), g.l_ua, 1e-12);
    EXPECT_NEAR(e.dot(n), along, 1e-9);
    if (phi == -0.6) {
      e_first = e;
    } else {
      EXPECT_GT((e - e_first).norm(), 0.01) << "phi " << phi;
    }
  }
}

// Zero swivel puts the elbow at its lowest; positive swivel moves it laterally (to -y) for a
// forward reach.
TEST(ChainIk, PositiveSwivelMovesTheElbowLaterally) {
  const ChainGeometry g = arm_geometry(anthropometrics(75, 1.75));
  const Vec3 p(0.40, 0.0, -0.10);
  const auto q0 = chain_ik(g, p, 0.0);
  const auto q1 = chain_ik(g, p, 0.4);
  const auto q2 = chain_ik(g, p, -0.4);
  ASSERT_TRUE(q0 && q1 && q2);
  const Vec3 e0 = chain_elbow(g, *q0), e1 = chain_elbow(g, *q1), e2 = chain_elbow(g, *q2);
  EXPECT_LT(e1.y(), e0.y() - 0.01);
  EXPECT_GT(e2.y(), e0.y() + 0.01);
  EXPECT_LT(e0.z(), e1.z());
  EXPECT_LT(e0.z(), e2.z());
}

TEST(ChainIk, UnreachablePointsGiveNothing) {
  const ChainGeometry g = arm_geometry(anthropometrics(75, 1.75));
  const double reach = g.l_ua + g.t_f.norm();
  EXPECT_FALSE(chain_ik(g, Vec3(reach + 0.01, 0, 0), 0.0).has_value());
  EXPECT_FALSE(chain_ik(g, Vec3(0.3, 0.4, -0.6), 0.0).has_value());
  // Closer to the shoulder than |l_ua - l_fa| needs an elbow beyond pi.
  const double inner = std::abs(g.l_ua - g.t_f.norm());
  EXPECT_FALSE(chain_ik(g, Vec3(0.5 * inner, 0, 0), 0.0).has_value());
  EXPECT_FALSE(chain_ik(g, Vec3::Zero(), 0.0).has_value());
  // Straight below the shoulder the swivel is undefined.
  EXPECT_FALSE(chain_ik(g, Vec3(0, 0, -0.4), 0.0).has_value());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(chain_ik(g, Vec3(nan, 0, -0.3), 0.0).has_value());
  EXPECT_FALSE(chain_ik(g, Vec3(0.3, 0, -0.3), nan).has_value());
}

}  // namespace
}  // namespace armrehab::model
