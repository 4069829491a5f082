#include "armrehab/model/shoulder_rhythm.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "armrehab/model/mjcf.hpp"
#include "armrehab/model/robot_model.hpp"

namespace armrehab::model {
namespace {

// The published regression (de Groot & Brand 2001), written out by hand, with the Dutch shoulder
// model's rest angles C0 = (-28.573324, 11.679804, 7.482095), S0 = (32.047376, 10.6691, -10.320259).
GirdleAngles by_hand(double hz, double hy) {
  GirdleAngles a;
  a.clavicle_deg = Vec3(-4.983 + 0.120 * hy - 0.242 * hz + 0.851 * -28.573324,
                        3.917 - 0.046 * hy + 0.123 * hz + 0.493 * 11.679804, 0.0);
  a.scapula_deg = Vec3(-1.203 + 0.140 * hy - 0.049 * hz + 0.901 * 32.047376,
                       3.095 - 0.079 * hy + 0.396 * hz + 0.414 * 10.669100,
                       0.659 - 0.028 * hy + 0.184 * hz + 0.886 * -10.320259);
  return a;
}

TEST(ShoulderRhythm, RegressionMatchesTheHandComputationFrom0To150Degrees) {
  const ShoulderRhythmParams p;
  for (double hz = 0; hz <= 150; hz += 15) {
    for (double hy : {0.0, 30.0, 90.0}) {
      const GirdleAngles a = girdle_angles(p, hz, hy);
      const GirdleAngles e = by_hand(hz, hy);
      EXPECT_NEAR((a.clavicle_deg - e.clavicle_deg).norm(), 0, 1e-12) << hz << " " << hy;
      EXPECT_NEAR((a.scapula_deg - e.scapula_deg).norm(), 0, 1e-12) << hz << " " << hy;
    }
  }
  // Two values worked on paper: 90 deg of abduction rotates the scapula upward to 43.152 deg and
  // retracts the clavicle to -51.1 deg.
  const GirdleAngles a = girdle_angles(p, 90, 0);
  EXPECT_NEAR(a.scapula_deg[1], 43.152, 1e-3);
  EXPECT_NEAR(a.clavicle_deg[0], -51.1, 0.05);
}

TEST(ShoulderRhythm, ElevationOutsideTheRangeIsAOneLineErrorNamingTheField) {
  const ShoulderRhythmParams p;
  try {
    girdle_angles(p, 151, 0);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("elevation"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("[0, 150]"), std::string::npos);
  }
  EXPECT_THROW(girdle_angles(p, -1, 0), std::invalid_argument);
  EXPECT_THROW(girdle_angles(p, 40, 200), std::invalid_argument);
  EXPECT_THROW(shoulder_model_from_string("floating"), std::invalid_argument);
  EXPECT_EQ(shoulder_model_from_string("rhythm"), ShoulderModel::kRhythm);
  ShoulderRhythmParams bad;
  bad.clavicle_length = 0.3;
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

// The girdle as MuJoCo hinges in the Dutch model's axes (X_D = -y_W, Y_D = z_W, Z_D = -x_W): the
// clavicle turns Y then Z; the scapula, child of the clavicle at AC, first undoes the clavicle's
// rotation (its angles are thorax-relative) and then turns Y, Z, X; the GH site sits at r_S.
std::string girdle_mjcf(double l_c, const Vec3& r_s_d) {
  const Vec3 r_s_w(-r_s_d.z(), -r_s_d.x(), r_s_d.y());
  return "<mujoco><compiler angle='degree'/><worldbody>"
         "<body name='clavicle'><inertial pos='0 0 0' mass='1' diaginertia='1 1 1'/>"
         "<joint name='cy' axis='0 0 1'/><joint name='cz' axis='-1 0 0'/>"
         "<body name='scapula' pos='0 " + mjcf_number(-l_c) + " 0'>"
         "<inertial pos='0 0 0' mass='1' diaginertia='1 1 1'/>"
         "<joint name='ucz' axis='-1 0 0'/><joint name='ucy' axis='0 0 1'/>"
         "<joint name='sy' axis='0 0 1'/><joint name='sz' axis='-1 0 0'/><joint name='sx' axis='0 -1 0'/>"
         "<site name='gh' pos='" + mjcf_number(r_s_w.x()) + " " + mjcf_number(r_s_w.y()) + " " +
         mjcf_number(r_s_w.z()) + "'/></body></body></worldbody></mujoco>";
}

Vec3 mujoco_gh(const mjModel* m, mjData* d, const GirdleAngles& a) {
  const double q[7] = {a.clavicle_deg[0], a.clavicle_deg[1], -a.clavicle_deg[1], -a.clavicle_deg[0],
                       a.scapula_deg[0], a.scapula_deg[1], a.scapula_deg[2]};
  for (int i = 0; i < 7; ++i) d->qpos[i] = deg2rad(q[i]);
  mj_kinematics(m, d);
  const int s = mj_name2id(m, mjOBJ_SITE, "gh");
  return Vec3(d->site_xpos[3 * s], d->site_xpos[3 * s + 1], d->site_xpos[3 * s + 2]);
}

TEST(ShoulderRhythm, GhDisplacementMatchesTheMuJoCoChainOfClavicleAndScapula) {
  ShoulderRhythmParams p;
  const ShoulderRhythm r = make_shoulder_rhythm(p);
  char error[512] = {0};
  const std::string xml = girdle_mjcf(p.clavicle_length, r.r_s);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  mj_makeEmptyFileVFS(vfs.get(), "girdle.xml", static_cast<int>(xml.size()));
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "girdle.xml")], xml.data(), xml.size());
  MjModelPtr m(mj_loadXML("girdle.xml", vfs.get(), error, sizeof(error)));
  mj_deleteVFS(vfs.get());
  ASSERT_TRUE(m) << error;
  MjDataPtr d(mj_makeData(m.get()));
  const Vec3 rest = mujoco_gh(m.get(), d.get(), girdle_angles(p, 0, 0));
  // At rest the GH centre sits gh_from_ac from AC, which is L_c from SC along the clavicle.
  EXPECT_NEAR((rest - gh_from_sc(p, girdle_angles(p, 0, 0))).norm(), 0, 1e-12);
  for (double hz = 0; hz <= 150; hz += 30) {
    for (double hy : {0.0, 45.0, 90.0}) {
      const Vec3 mj = mujoco_gh(m.get(), d.get(), girdle_angles(p, hz, hy)) - rest;
      EXPECT_NEAR((mj - gh_displacement(p, hz, hy)).norm(), 0, 1e-12) << hz << " " << hy;
    }
  }
  // Raising the arm lifts the GH centre and moves it medially and back (3-6 cm by 90 deg across
  // models, docs/models.md).
  const Vec3 d90 = gh_displacement(p, 90, 0);
  EXPECT_GT(d90.z(), 0.0);
  EXPECT_GT(d90.y(), 0.0);
  EXPECT_LT(d90.x(), 0.0);
  EXPECT_GT(d90.norm(), 0.03);
  EXPECT_LT(d90.norm(), 0.07);
}

TEST(ShoulderRhythm, HumerusAnglesFollowTheArmJoints) {
  // Pure abduction: plane 0; pure flexion: plane 90 deg; elevation the joint angle.
  HumerusAngles h = humerus_angles(Eigen::Vector4d(0.7, 0, 0.3, 1.0));
  EXPECT_NEAR(h.elevation, 0.7, 1e-12);
  EXPECT_NEAR(h.plane, 0.0, 1e-12);
  h = humerus_angles(Eigen::Vector4d(0, 0.9, 0, 0));
  EXPECT_NEAR(h.elevation, 0.9, 1e-12);
  EXPECT_NEAR(h.plane, kPi / 2, 1e-12);
  // cos(elevation) = cos q1 cos q2.
  h = humerus_angles(Eigen::Vector4d(0.4, 0.5, 0, 0));
  EXPECT_NEAR(std::cos(h.elevation), std::cos(0.4) * std::cos(0.5), 1e-12);
  EXPECT_NEAR(humerus_angles(Eigen::Vector4d::Zero()).plane, 0.0, 0.0);
}

// The held plane is continuous where the humerus crosses the frontal plane pointing medially
// (atan2's +-180 deg): an arm raised 40 deg towards +y gives the same offset with u_x just above
// and just below zero, equal to the regression at the plane's end, 90 deg.
TEST(ShoulderRhythm, OffsetIsContinuousAcrossTheArmPointingAcrossTheBody) {
  const ShoulderRhythm r = make_shoulder_rhythm({});
  for (const double e : {5.0, 40.0}) {
    const Eigen::Vector4d a(deg2rad(-e), 1e-7, 0, 0), b(deg2rad(-e), -1e-7, 0, 0);
    ASSERT_NEAR(std::abs(rad2deg(humerus_angles(a).plane)), 180.0, 1e-3);
    EXPECT_LT((gh_offset(r, a) - gh_offset(r, b)).norm(), 1e-8) << e;
  }
  const Eigen::Vector4d q(deg2rad(-40), 1e-7, 0, 0);
  EXPECT_NEAR((gh_offset(r, q) - gh_displacement(r.params, 40.0, 90.0)).norm(), 0, 1e-8);
}

// The girdle's IK from the hanging arm: wrist points a few nanometres to micrometres from the
// start, in every horizontal direction (the start of a reach), are solved, and the forward
// kinematics gh_offset(q) + chain_tip(q) gives them back.
TEST(ShoulderRhythm, GirdleIkConvergesJustOffTheHangingArm) {
  const ShoulderRhythm r = make_shoulder_rhythm({});
  ChainGeometry g;
  g.l_ua = 0.35;
  g.t_f = Vec3(0, 0, -0.27);
  const Vec4 q0(0, 0, 0, deg2rad(80));
  const Vec3 w0 = chain_tip(g, q0);
  for (const double d : {1e-9, 1e-8, 1e-7, 1e-6, 1e-5})
    for (int k = 0; k < 16; ++k) {
      const double a = 2 * kPi * k / 16;
      const Vec3 p = w0 + d * Vec3(std::cos(a), std::sin(a), 0.05);
      const auto q = chain_ik(g, r, p, chain_swivel(g, q0));
      ASSERT_TRUE(q.has_value()) << d << " " << k;
      EXPECT_LT((gh_offset(r, *q) + chain_tip(g, *q) - p).norm(), 1e-9);
    }
}

TEST(ShoulderRhythm, OffsetIsTheRegressionAboveTheFadeAndItsJacobianMatchesDifferences) {
  const ShoulderRhythm r = make_shoulder_rhythm({});
  const Eigen::Vector4d q(deg2rad(50), deg2rad(40), 0.2, 1.0);
  const HumerusAngles h = humerus_angles(q);
  EXPECT_NEAR((gh_offset(r, q) - gh_displacement(r.params, rad2deg(h.elevation), rad2deg(h.plane))).norm(),
              0, 1e-12);
  EXPECT_NEAR(gh_offset(r, Eigen::Vector4d::Zero()).norm(), 0, 1e-15);
  const auto j = gh_offset_jacobian(r, q);
  const double eps = 1e-5;
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector4d a = q;
    a[i] += eps;
    const Vec3 fd = (gh_offset(r, a) - gh_offset(r, q)) / eps;
    EXPECT_NEAR((fd - j.col(i)).norm(), 0, 1e-5) << i;
  }
  const Eigen::Vector4d dq(0.3, -0.2, 0.5, 0.1);
  EXPECT_NEAR((gh_offset_rate(r, q, dq) - j * dq).norm(), 0, 1e-8);
}

TEST(ShoulderRhythm, IkPutsTheTipOnTargetWithTheMovingCentre) {
  const ShoulderRhythm r = make_shoulder_rhythm({});
  ChainGeometry g;
  g.l_ua = 0.33;
  g.t_f = Vec3(0.10, 0, -0.34);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int solved = 0;
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector4d q0(deg2rad(40 + 30 * u(rng)), deg2rad(45 + 25 * u(rng)), deg2rad(20 * u(rng)),
                             deg2rad(70 + 30 * u(rng)));
    const Vec3 p = gh_offset(r, q0) + chain_tip(g, q0);
    const double phi = chain_swivel(g, q0);
    const auto q = chain_ik(g, r, p, phi);
    ASSERT_TRUE(q) << k;
    ++solved;
    EXPECT_NEAR((gh_offset(r, *q) + chain_tip(g, *q) - p).norm(), 0, 1e-9);
    EXPECT_NEAR(chain_swivel(g, *q), phi, 1e-6);
    EXPECT_NEAR((*q - q0).norm(), 0, 1e-6);
  }
  EXPECT_EQ(solved, 50);
}

TEST(ShoulderRhythm, InternalArmModelPlacesTheGhCentreOnTheRhythm) {
  SceneSpec spec = make_scene(RobotKind::kAble, true, anthropometrics(75, 1.75));
  spec.shoulder = ShoulderModel::kRhythm;
  const RobotModel arm = build_robot_model(ChainKind::kArm, spec);
  ASSERT_TRUE(arm.has_girdle);
  RobotData d = make_data(arm);
  VecN q(4);
  q << deg2rad(50), deg2rad(40), 0.2, 1.0;
  set_configuration(arm, d, q);
  EXPECT_NEAR((frame_position(arm, d, arm.site_shoulder) - gh_offset(arm.rhythm, q)).norm(), 0, 1e-12);
  // The wrist Jacobian includes the GH motion: against central differences of the position.
  const Mat3N j = frame_jacobian(arm, d, arm.site_wrist);
  for (int i = 0; i < 4; ++i) {
    VecN a = q, b = q;
    a[i] += 1e-6;
    b[i] -= 1e-6;
    set_configuration(arm, d, a);
    const Vec3 pa = frame_position(arm, d, arm.site_wrist);
    set_configuration(arm, d, b);
    const Vec3 pb = frame_position(arm, d, arm.site_wrist);
    EXPECT_NEAR(((pa - pb) / 2e-6 - j.col(i)).norm(), 0, 1e-6) << i;
  }
}

// The same number to the bit (EXPECT_EQ on doubles would take -0 for +0).
void expect_same_bits(const Vec3& a, const Vec3& b, const char* what) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(a[k]), std::bit_cast<std::uint64_t>(b[k]))
        << what << " [" << k << "]: " << a[k] << " vs " << b[k];
  }
}

// The rotations R_Y R_Z R_X as Eigen's general angle-axis formula gives them, which the rhythm
// used before its rotations were applied to the vectors one by one (models.md): the same chain, to
// rounding.
Mat3 yzx_by_angle_axis(const Vec3& deg) {
  const Mat3 ry = Eigen::AngleAxisd(deg2rad(deg[0]), Vec3::UnitY()).toRotationMatrix();
  const Mat3 rz = Eigen::AngleAxisd(deg2rad(deg[1]), Vec3::UnitZ()).toRotationMatrix();
  const Mat3 rx = Eigen::AngleAxisd(deg2rad(deg[2]), Vec3::UnitX()).toRotationMatrix();
  return ry * rz * rx;
}

TEST(ShoulderRhythm, GirdleChainEqualsTheAngleAxisComputationToRounding) {
  const ShoulderRhythmParams p;
  const ShoulderRhythm r = make_shoulder_rhythm(p);
  Mat3 w_from_d;
  w_from_d << 0, 0, -1, -1, 0, 0, 0, 1, 0;
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> deg(-180, 180);
  for (int trial = 0; trial < 2000; ++trial) {
    GirdleAngles a;
    a.clavicle_deg = Vec3(deg(rng), deg(rng), trial % 3 == 0 ? -0.0 : (trial % 3 == 1 ? 0.0 : deg(rng)));
    a.scapula_deg = Vec3(deg(rng), trial % 5 == 0 ? 0.0 : deg(rng), deg(rng));
    const Vec3 p_d = yzx_by_angle_axis(a.clavicle_deg) * Vec3(p.clavicle_length, 0, 0) +
                     yzx_by_angle_axis(a.scapula_deg) * r.r_s;
    EXPECT_NEAR((gh_from_sc(p, a) - w_from_d * p_d).norm(), 0.0, 1e-15) << trial;
  }
}

// gh_offset() keeps the thread's last result: equal rhythms (two objects) at the same q give the
// same bits, and another rhythm or a q 1e-7 rad away gets its own value, not the kept one.
TEST(ShoulderRhythm, OffsetOfEqualRhythmsIsTheSameAndAnyOtherInputGetsItsOwn) {
  ShoulderRhythmParams p;
  const ShoulderRhythm r1 = make_shoulder_rhythm(p);
  const ShoulderRhythm r2 = make_shoulder_rhythm(p);
  p.clavicle_length = 0.16;
  const ShoulderRhythm r3 = make_shoulder_rhythm(p);
  const Eigen::Vector4d q(0.4, 0.7, 0.1, 1.0), q_far(1.0, 0.2, 0.0, 0.5);
  Eigen::Vector4d q_near = q;
  q_near[1] += 1e-7;
  // Each reference is taken right after another input, so that it is computed afresh.
  auto fresh = [&](const ShoulderRhythm& r, const Eigen::Vector4d& at) {
    gh_offset(r, q_far);
    return gh_offset(r, at);
  };
  const Vec3 a1 = fresh(r1, q), a3 = fresh(r3, q), a_near = fresh(r1, q_near);
  EXPECT_GT((a3 - a1).norm(), 1e-4);  // the clavicle's length moves the GH centre
  gh_offset(r1, q);
  expect_same_bits(gh_offset(r2, q), a1, "an equal rhythm");
  expect_same_bits(gh_offset(r3, q), a3, "another rhythm at the same q");
  gh_offset(r1, q);
  expect_same_bits(gh_offset(r1, q_near), a_near, "q 1e-7 rad away");
  EXPECT_GT((a_near - a1).norm(), 0.0);
}

// gh_offset() runs on a scalar that may be a dual number (so that the same code gives the exact
// rate); its values are those gh_displacement() gives from the regression's angles, to the bit,
// with the fade and the plane's hold applied as gh_offset() documents them. Random postures, the
// plane faded (elevation under 30 deg) and full, the hanging arm and -0 among them.
TEST(ShoulderRhythm, OffsetEqualsTheDisplacementOfItsAnglesBitForBit) {
  const ShoulderRhythmParams p;
  const ShoulderRhythm r = make_shoulder_rhythm(p);
  std::mt19937_64 rng(47);
  std::uniform_real_distribution<double> angle(-1.6, 1.6);
  int checked = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    Eigen::Vector4d q(angle(rng), angle(rng), angle(rng), angle(rng));
    if (trial % 7 == 0) q[0] = q[1] = 0.0;
    if (trial % 11 == 0) q[1] = -0.0;
    const HumerusAngles h = humerus_angles(q);
    const double hz = std::clamp(rad2deg(h.elevation), 0.0, p.max_elevation_deg);
    double plane = rad2deg(h.plane);
    if (plane < -135.0) plane += 360.0;
    const double s = std::clamp(hz / p.plane_fade_deg, 0.0, 1.0);
    const double hy = s * s * (3 - 2 * s) * std::clamp(plane, 0.0, 90.0);
    expect_same_bits(gh_offset(r, q), gh_displacement(p, hz, hy), "gh_offset");
    Vec3 offset, rate;
    gh_offset_and_rate(r, q, Eigen::Vector4d(0.3, -0.7, 0.2, 0.1), offset, rate);
    expect_same_bits(offset, gh_offset(r, q), "gh_offset_and_rate's offset");
    ++checked;
  }
  EXPECT_EQ(checked, 4000);
}

// The rate by dual numbers against a central difference with a step where its truncation and
// rounding errors balance (about 1e-9 m/s here), on random postures and velocities away from the
// clamps' kinks; and the Jacobian's columns are the rates along the unit directions.
TEST(ShoulderRhythm, RateEqualsTheCentralDifferenceOnRandomPostures) {
  const ShoulderRhythm r = make_shoulder_rhythm({});
  std::mt19937_64 rng(53);
  std::uniform_real_distribution<double> angle(-1.4, 1.4), speed(-3, 3);
  double worst = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector4d q(angle(rng), angle(rng), angle(rng), angle(rng));
    const double elevation = rad2deg(humerus_angles(q).elevation), plane = rad2deg(humerus_angles(q).plane);
    if (elevation < 1 || std::abs(elevation - 30) < 1 || std::abs(plane) < 1 || std::abs(plane - 90) < 1 ||
        std::abs(plane + 135) < 1) {
      continue;  // within a degree of a kink of the fade or the plane's hold
    }
    const Eigen::Vector4d dq(speed(rng), speed(rng), speed(rng), speed(rng));
    const double h = 1e-5;
    const Vec3 fd = (gh_offset(r, q + h * dq) - gh_offset(r, q - h * dq)) / (2 * h);
    const Vec3 rate = gh_offset_rate(r, q, dq);
    worst = std::max(worst, (rate - fd).norm());
    EXPECT_NEAR((rate - fd).norm(), 0, 1e-8) << trial;
    const auto j = gh_offset_jacobian(r, q);
    EXPECT_NEAR((j * dq - rate).norm(), 0, 1e-15 + 1e-12 * rate.norm()) << trial;
    EXPECT_EQ(j.col(2).norm() + j.col(3).norm(), 0.0);
  }
  EXPECT_GT(worst, 0.0);
}

}  // namespace
}  // namespace armrehab::model
