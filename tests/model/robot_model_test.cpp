#include "armrehab/model/robot_model.hpp"

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "armrehab/model/scene.hpp"

namespace armrehab::model {
namespace {

SceneSpec scene_for(ChainKind kind) {
  const RobotKind robot = kind == ChainKind::kAble  ? RobotKind::kAble
                          : kind == ChainKind::kEmu ? RobotKind::kEmu
                                                    : RobotKind::kNone;
  return make_scene(robot, robot == RobotKind::kNone, anthropometrics(75, 1.75));
}

// A configuration inside the model's limits, 2 degrees clear of them.
VecN random_q(const RobotModel& rm, std::mt19937_64& rng) {
  VecN q(rm.n);
  for (int i = 0; i < rm.n; ++i) {
    std::uniform_real_distribution<double> u(rm.q_min[i] + deg2rad(2), rm.q_max[i] - deg2rad(2));
    q[i] = u(rng);
  }
  return q;
}

// Random passive angles for the EMU's wrist (a no-op for the other chains).
void random_passive(const RobotModel& rm, RobotData& rd, std::mt19937_64& rng) {
  if (rm.n_passive == 0) return;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecN qp(rm.n_passive);
  for (int k = 0; k < rm.n_passive; ++k) qp[k] = u(rng);
  set_passive(rm, rd, qp);
}

// Potential energy V = sum_b m_b g z_b from the body centres of mass (xipos), independent of
// MuJoCo's dynamics routines. set_configuration() runs mj_kinematics.
double potential_energy(const RobotModel& rm, RobotData& rd, const VecN& q) {
  set_configuration(rm, rd, q);
  const mjModel* m = rm.mj.get();
  double v = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    double gdotx = 0.0;
    for (int k = 0; k < 3; ++k) gdotx += m->opt.gravity[k] * rd.mj->xipos[3 * b + k];
    v -= m->body_mass[b] * gdotx;
  }
  return v;
}

// Kinetic energy of the MuJoCo model at qpos, qvel from the body velocities,
// T = sum_b (m_b |v_b|^2 + w_b' I_b w_b) / 2 + sum_dof armature v^2 / 2, on a fresh mjData.
double kinetic_energy(const mjModel* m, const std::vector<double>& qpos,
                      const std::vector<double>& qvel) {
  MjDataPtr d(mj_makeData(m));
  for (int i = 0; i < m->nq; ++i) d->qpos[i] = qpos[i];
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = qvel[i];
  mj_kinematics(m, d.get());
  mj_comPos(m, d.get());
  mj_comVel(m, d.get());
  double e = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    mjtNum vel[6];  // [angular; linear] in the inertial frame, at the centre of mass
    mj_objectVelocity(m, d.get(), mjOBJ_BODY, b, vel, 1);
    for (int k = 0; k < 3; ++k) {
      e += 0.5 * m->body_inertia[3 * b + k] * vel[k] * vel[k];
      e += 0.5 * m->body_mass[b] * vel[3 + k] * vel[3 + k];
    }
  }
  for (int v = 0; v < m->nv; ++v) e += 0.5 * m->dof_armature[v] * qvel[v] * qvel[v];
  return e;
}

class RobotModelChain : public ::testing::TestWithParam<ChainKind> {
 protected:
  RobotModelChain()
      : spec_(scene_for(GetParam())), rm_(build_robot_model(GetParam(), spec_)), rd_(make_data(rm_)) {}

  std::vector<int> sites() const {
    std::vector<int> s = {rm_.site_ee};
    if (rm_.site_elbow >= 0) s.push_back(rm_.site_elbow);
    return s;
  }

  SceneSpec spec_;
  RobotModel rm_;
  RobotData rd_;
};

TEST_P(RobotModelChain, FrameJacobianEqualsFiniteDifferencesOfFramePosition) {
  std::mt19937_64 rng(11);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    random_passive(rm_, rd_, rng);
    const VecN q = random_q(rm_, rng);
    for (const int site : sites()) {
      set_configuration(rm_, rd_, q);
      const Mat3N j = frame_jacobian(rm_, rd_, site);
      for (int c = 0; c < rm_.n; ++c) {
        VecN qp = q, qm = q;
        qp[c] += h;
        qm[c] -= h;
        set_configuration(rm_, rd_, qp);
        const Vec3 pp = frame_position(rm_, rd_, site);
        set_configuration(rm_, rd_, qm);
        const Vec3 pm = frame_position(rm_, rd_, site);
        const Vec3 fd = (pp - pm) / (2 * h);
        for (int r = 0; r < 3; ++r) {
          EXPECT_NEAR(j(r, c), fd[r], 1e-7) << "site " << site << " column " << c;
        }
      }
    }
  }
}

// frame_jacobian() keeps the J it wrote for the configuration and site it was asked: a second call
// returns it, another site or a new configuration (also set_passive()) computes afresh, and every
// answer equals the one a fresh data computes at the same configuration, bit for bit.
TEST_P(RobotModelChain, FrameJacobianAskedAgainIsTheJacobianOfAFreshData) {
  std::mt19937_64 rng(14);
  RobotData fresh = make_data(rm_);
  auto fresh_jacobian = [&](const VecN& q, const VecN& qp, int site) {
    fresh.qp = qp;
    set_configuration(rm_, fresh, q);
    return Mat3N(frame_jacobian(rm_, fresh, site));
  };
  for (int trial = 0; trial < 20; ++trial) {
    random_passive(rm_, rd_, rng);
    const VecN q = random_q(rm_, rng);
    set_configuration(rm_, rd_, q);
    for (const int site : sites()) {
      const Mat3N first = frame_jacobian(rm_, rd_, site);
      const Mat3N again = frame_jacobian(rm_, rd_, site);
      const Mat3N expected = fresh_jacobian(q, rd_.qp, site);
      EXPECT_EQ(first, expected);
      EXPECT_EQ(again, expected);
    }
    if (rm_.n_passive > 0) {
      // The passive angles move: the same q is a new configuration.
      const VecN q_passive = VecN::Constant(rm_.n_passive, 0.1 * (trial + 1));
      set_passive(rm_, rd_, q_passive);
      EXPECT_EQ(frame_jacobian(rm_, rd_, rm_.site_ee), fresh_jacobian(q, q_passive, rm_.site_ee));
    }
  }
}

// g = dV/dq: the torque that holds the chain is the gradient of the potential energy. For the
// EMU the passive wrist is held at its angles while q varies, as it is in gravity().
TEST_P(RobotModelChain, GravityEqualsTheGradientOfPotentialEnergy) {
  std::mt19937_64 rng(12);
  const double h = 1e-6;
  for (int trial = 0; trial < 50; ++trial) {
    random_passive(rm_, rd_, rng);
    const VecN q = random_q(rm_, rng);
    set_configuration(rm_, rd_, q);
    const VecN g = gravity(rm_, rd_);
    for (int c = 0; c < rm_.n; ++c) {
      VecN qp = q, qm = q;
      qp[c] += h;
      qm[c] -= h;
      const double dv = (potential_energy(rm_, rd_, qp) - potential_energy(rm_, rd_, qm)) / (2 * h);
      EXPECT_NEAR(g[c], dv, 1e-6) << "trial " << trial << " column " << c;
    }
  }
}

// gravity() sums the subtrees' masses and centres; MuJoCo's RNE at rest on a fresh mjData of the
// same model (mj_kinematics, mj_comPos, mj_rne with qvel = 0) is the reference, to rounding. The
// positions, Jacobians and com-based quantities of the same data are MuJoCo's to rounding too.
// Run on each chain and on the arm with the girdle's slides.
void expect_gravity_is_the_rne(const RobotModel& rm, RobotData& rd, std::uint64_t seed) {
  const mjModel* m = rm.mj.get();
  MjDataPtr ref(mj_makeData(m));
  std::vector<double> rne(m->nv), jac(3 * m->nv);
  std::mt19937_64 rng(seed);
  // MuJoCo's pipeline on ref at rd's qpos, and g against T' of its RNE.
  auto expect_rne = [&](const VecN& g, const char* what, int trial) {
    mju_copy(ref->qpos, rd.mj->qpos, m->nq);
    mju_zero(ref->qvel, m->nv);
    mj_kinematics(m, ref.get());
    mj_comPos(m, ref.get());
    mj_rne(m, ref.get(), 0, rne.data());
    for (int i = 0; i < rm.n; ++i) {
      double e = 0;
      for (int v = 0; v < m->nv; ++v) e += rm.T(v, i) * rne[v];
      EXPECT_NEAR(g[i], e, 1e-12 * (1 + std::abs(e))) << what << ", trial " << trial << " column " << i;
    }
  };
  for (int trial = 0; trial < 50; ++trial) {
    random_passive(rm, rd, rng);
    const VecN q = random_q(rm, rng);
    set_configuration(rm, rd, q);
    expect_rne(gravity(rm, rd), "gravity", trial);
    // The Jacobian from the kinematics alone is MuJoCo's (com-based) to rounding, at every site.
    for (int site = 0; site < m->nsite; ++site) {
      const Mat3N J = frame_jacobian(rm, rd, site);
      mj_jacSite(m, ref.get(), jac.data(), nullptr, site);
      for (int i = 0; i < rm.n && !rm.has_girdle; ++i) {
        for (int r = 0; r < 3; ++r) {
          double e = 0;
          for (int v = 0; v < m->nv; ++v) e += jac[r * m->nv + v] * rm.T(v, i);
          EXPECT_NEAR(J(r, i), e, 1e-14) << "trial " << trial << " site " << site;
        }
      }
    }
    // The positions set_configuration() computes are mj_kinematics's to rounding, the geoms' on
    // demand; the com-based stage on demand (the mass matrix) follows from them.
    auto expect_close = [&](const double* a, const double* b, int count, const char* what) {
      for (int k = 0; k < count; ++k) ASSERT_NEAR(a[k], b[k], 1e-14) << what << " [" << k << "], trial " << trial;
    };
    expect_close(rd.mj->xpos, ref->xpos, 3 * m->nbody, "xpos");
    expect_close(rd.mj->xmat, ref->xmat, 9 * m->nbody, "xmat");
    expect_close(rd.mj->xipos, ref->xipos, 3 * m->nbody, "xipos");
    expect_close(rd.mj->ximat, ref->ximat, 9 * m->nbody, "ximat");
    expect_close(rd.mj->xanchor, ref->xanchor, 3 * m->njnt, "xanchor");
    expect_close(rd.mj->xaxis, ref->xaxis, 3 * m->njnt, "xaxis");
    expect_close(rd.mj->site_xpos, ref->site_xpos, 3 * m->nsite, "site_xpos");
    expect_close(rd.mj->site_xmat, ref->site_xmat, 9 * m->nsite, "site_xmat");
    ensure_geoms(rm, rd);
    expect_close(rd.mj->geom_xpos, ref->geom_xpos, 3 * m->ngeom, "geom_xpos");
    expect_close(rd.mj->geom_xmat, ref->geom_xmat, 9 * m->ngeom, "geom_xmat");
    mass_matrix(rm, rd);
    expect_close(rd.mj->cinert, ref->cinert, 10 * m->nbody, "cinert");
    expect_close(rd.mj->cdof, ref->cdof, 6 * m->nv, "cdof");
    // gravity_at() by the model's own kinematics: MuJoCo's RNE to rounding, data.mj untouched.
    const VecN q2 = random_q(rm, rng);
    const std::vector<double> qpos_before(rd.mj->qpos, rd.mj->qpos + m->nq);
    const VecN g2 = gravity_at(rm, rd, q2);
    EXPECT_FALSE(gravity_current(rd));
    EXPECT_TRUE(configured_at(rm, rd, q, rd.qp));
    EXPECT_EQ(std::vector<double>(rd.mj->qpos, rd.mj->qpos + m->nq), qpos_before);
    set_configuration(rm, rd, q2);
    expect_rne(g2, "gravity_at", trial);
  }
}

TEST_P(RobotModelChain, GravityEqualsMuJoCosRneAtRest) { expect_gravity_is_the_rne(rm_, rd_, 21); }

TEST(RobotModel, GravityOfTheArmWithTheGirdleEqualsMuJoCosRneAtRest) {
  SceneSpec spec = scene_for(ChainKind::kArm);
  spec.shoulder = ShoulderModel::kRhythm;
  const RobotModel rm = build_robot_model(ChainKind::kArm, spec);
  ASSERT_TRUE(rm.has_girdle);
  RobotData rd = make_data(rm);
  expect_gravity_is_the_rne(rm, rd, 22);
}

TEST_P(RobotModelChain, GravityIsNotAllZeroAwayFromTheHangingPosture) {
  std::mt19937_64 rng(13);
  set_configuration(rm_, rd_, random_q(rm_, rng));
  EXPECT_GT(gravity(rm_, rd_).norm(), 0.1);
}

TEST_P(RobotModelChain, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937_64 rng(14);
  for (int trial = 0; trial < 50; ++trial) {
    random_passive(rm_, rd_, rng);
    set_configuration(rm_, rd_, random_q(rm_, rng));
    const Eigen::MatrixXd mm = mass_matrix(rm_, rd_);
    ASSERT_EQ(mm.rows(), rm_.n);
    EXPECT_LT((mm - mm.transpose()).norm(), 1e-12 * mm.norm());
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(mm);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 1e-4) << mm;
  }
}

// 0.5 dq' M dq equals the kinetic energy of all bodies (and rotor armatures) moving with
// qvel = T dq, computed from body velocities on a separate mjData. Checks M = T' M_mj T.
TEST_P(RobotModelChain, MassMatrixGivesTheKineticEnergyOfTheBodies) {
  std::mt19937_64 rng(15);
  std::normal_distribution<double> nd(0.0, 1.0);
  const mjModel* m = rm_.mj.get();
  for (int trial = 0; trial < 50; ++trial) {
    random_passive(rm_, rd_, rng);
    const VecN q = random_q(rm_, rng);
    set_configuration(rm_, rd_, q);
    const Eigen::MatrixXd mm = mass_matrix(rm_, rd_);
    Eigen::VectorXd dq(rm_.n);
    for (int i = 0; i < rm_.n; ++i) dq[i] = nd(rng);
    const Eigen::VectorXd v = rm_.T * dq;
    const std::vector<double> qpos(rd_.mj->qpos, rd_.mj->qpos + m->nq);
    const std::vector<double> qvel(v.data(), v.data() + v.size());
    const double expected = kinetic_energy(m, qpos, qvel);
    EXPECT_NEAR(0.5 * dq.dot(mm * dq), expected, 1e-10 * (1.0 + expected)) << "trial " << trial;
  }
}

TEST_P(RobotModelChain, MassScaleOfModelErrorsScalesGravity) {
  ModelErrors errors;
  errors.mass_scale = 1.1;
  const RobotModel heavy = build_robot_model(GetParam(), spec_, errors);
  RobotData hd = make_data(heavy);
  std::mt19937_64 rng(16);
  for (int trial = 0; trial < 20; ++trial) {
    const VecN q = random_q(rm_, rng);
    set_configuration(rm_, rd_, q);
    set_configuration(heavy, hd, q);
    const VecN g = gravity(rm_, rd_);
    const VecN gh = gravity(heavy, hd);
    // The EMU's 1e-6 kg rotor disc is left unscaled: at most 1e-6 kg * 9.81 * 1 m * 0.1.
    for (int i = 0; i < rm_.n; ++i) EXPECT_NEAR(gh[i], 1.1 * g[i], 1e-6) << "joint " << i;
  }
}

TEST_P(RobotModelChain, ComOffsetOfModelErrorsChangesGravity) {
  ModelErrors errors;
  errors.com_offset = Vec3(0.01, 0.0, -0.01);
  const RobotModel shifted = build_robot_model(GetParam(), spec_, errors);
  RobotData sd = make_data(shifted);
  std::mt19937_64 rng(17);
  const VecN q = random_q(rm_, rng);
  set_configuration(rm_, rd_, q);
  set_configuration(shifted, sd, q);
  EXPECT_GT((gravity(shifted, sd) - gravity(rm_, rd_)).norm(), 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Chains, RobotModelChain,
                         ::testing::Values(ChainKind::kAble, ChainKind::kEmu, ChainKind::kArm),
                         [](const ::testing::TestParamInfo<ChainKind>& info) {
                           return std::string(to_string(info.param));
                         });

TEST(RobotModel, RejectsNonPositiveMassScale) {
  const SceneSpec spec = scene_for(ChainKind::kAble);
  ModelErrors errors;
  errors.mass_scale = 0.0;
  EXPECT_THROW(build_robot_model(ChainKind::kAble, spec, errors), std::invalid_argument);
  errors.mass_scale = std::nan("");
  EXPECT_THROW(build_robot_model(ChainKind::kAble, spec, errors), std::invalid_argument);
}

TEST(RobotModel, AbleTorqueLimitsAreReadFromTheMjcf) {
  const RobotModel rm = build_robot_model(ChainKind::kAble, scene_for(ChainKind::kAble));
  ASSERT_EQ(rm.n, 4);
  EXPECT_DOUBLE_EQ(rm.tau_max[0], 18.0);
  EXPECT_DOUBLE_EQ(rm.tau_max[1], 18.0);
  EXPECT_DOUBLE_EQ(rm.tau_max[2], 13.0);
  EXPECT_DOUBLE_EQ(rm.tau_max[3], 13.0);
}

TEST(RobotModel, EmuTorqueLimitsArePeakTorqueOnEveryAxis) {
  const RobotModel rm = build_robot_model(ChainKind::kEmu, scene_for(ChainKind::kEmu));
  ASSERT_EQ(rm.n, 3);
  EXPECT_EQ(rm.n_passive, 3);
  for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(rm.tau_max[i], 48.5);
}

TEST(RobotModel, ArmHasNoTorqueLimit) {
  const RobotModel rm = build_robot_model(ChainKind::kArm, scene_for(ChainKind::kArm));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isinf(rm.tau_max[i]));
}

TEST(RobotModel, AbleShoulderAxesSpan110DegreesAndElbow130) {
  const RobotModel rm = build_robot_model(ChainKind::kAble, scene_for(ChainKind::kAble));
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(rad2deg(rm.q_max[i] - rm.q_min[i]), 110.0, 1e-9);
  EXPECT_NEAR(rad2deg(rm.q_max[3] - rm.q_min[3]), 130.0, 1e-9);
  // The elbow flexes from straight.
  EXPECT_NEAR(rm.q_min[3], 0.0, 1e-12);
}

TEST(RobotModel, EmuLimitsAreTheActuatedCoordinateRanges) {
  const RobotModel rm = build_robot_model(ChainKind::kEmu, scene_for(ChainKind::kEmu));
  const double lo[3] = {-45, -15, 0}, hi[3] = {45, 70, 95};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(rad2deg(rm.q_min[i]), lo[i], 1e-9) << "q" << i;
    EXPECT_NEAR(rad2deg(rm.q_max[i]), hi[i], 1e-9) << "q" << i;
  }
}

// q2 is link 3's absolute angle: emu_q2rel = q2 - q1, and emu_q1 moves with q1 alone.
TEST(RobotModel, EmuMapsAbsoluteLinkAngleToTheRelativeJoint) {
  const RobotModel rm = build_robot_model(ChainKind::kEmu, scene_for(ChainKind::kEmu));
  RobotData rd = make_data(rm);
  const mjModel* m = rm.mj.get();
  set_configuration(rm, rd, VecN(Vec3(0.1, 0.3, 0.7)));
  const int q1 = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "emu_q1")];
  const int q2rel = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, "emu_q2rel")];
  EXPECT_DOUBLE_EQ(rd.mj->qpos[q1], 0.3);
  EXPECT_NEAR(rd.mj->qpos[q2rel], 0.4, 1e-15);
}

TEST(RobotModel, SiteIdThrowsForAnUnknownSite) {
  const RobotModel rm = build_robot_model(ChainKind::kArm, scene_for(ChainKind::kArm));
  EXPECT_EQ(site_id(rm, "arm_wrist"), rm.site_wrist);
  EXPECT_THROW(site_id(rm, "no_such_site"), std::invalid_argument);
}

// configured_at(): the data holds the model's kinematics at exactly q and the passive angles,
// for that model only; one ulp, -0 for +0, another model or passive angles, or data never
// configured say no. gravity_current() holds until the next configuration.
TEST(RobotModel, ConfiguredAtNamesExactlyTheLastConfiguration) {
  const SceneSpec spec = scene_for(ChainKind::kEmu);
  const RobotModel rm = build_robot_model(ChainKind::kEmu, spec);
  const RobotModel other = build_robot_model(ChainKind::kEmu, spec);
  RobotData rd = make_data(rm);
  VecN q(3), qp(3);
  q << 0.2, 0.0, 0.9;
  qp << 0.1, -0.2, 0.3;
  EXPECT_FALSE(configured_at(rm, rd, rd.q, rd.qp));  // never configured
  rd.qp = qp;
  set_configuration(rm, rd, q);
  EXPECT_TRUE(configured_at(rm, rd, q, qp));
  EXPECT_FALSE(configured_at(other, rd, q, qp));
  VecN q_ulp = q;
  q_ulp[2] = std::nextafter(q[2], 1.0);
  EXPECT_FALSE(configured_at(rm, rd, q_ulp, qp));
  VecN q_neg = q;
  q_neg[1] = -0.0;
  EXPECT_FALSE(configured_at(rm, rd, q_neg, qp));
  VecN qp2 = qp;
  qp2[0] += 1e-9;
  EXPECT_FALSE(configured_at(rm, rd, q, qp2));
  rd.qp = qp2;  // set, not yet applied: the data still holds qp
  EXPECT_TRUE(configured_at(rm, rd, q, qp));
  EXPECT_FALSE(gravity_current(rd));
  gravity(rm, rd);
  EXPECT_TRUE(gravity_current(rd));
  set_configuration(rm, rd, q);
  EXPECT_FALSE(gravity_current(rd));
  EXPECT_TRUE(configured_at(rm, rd, q, qp2));
}

}  // namespace
}  // namespace armrehab::model
