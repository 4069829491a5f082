#include "armrehab/model/robot_model.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace armrehab::model {
namespace {

int find(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::invalid_argument("model " + std::string(m->names) + " has no " + name);
  return id;
}

void add_joint(RobotModel& r, const std::string& name, int col) {
  const mjModel* m = r.mj.get();
  const int j = find(m, mjOBJ_JOINT, name);
  r.T(m->jnt_dofadr[j], col) = 1.0;
  r.joint_names.push_back(name);
  r.q_min[col] = m->jnt_range[2 * j];
  r.q_max[col] = m->jnt_range[2 * j + 1];
  r.coulomb[col] = m->dof_frictionloss[m->jnt_dofadr[j]];
  r.viscous[col] = m->dof_damping[m->jnt_dofadr[j]];
  r.armature[col] = m->dof_armature[m->jnt_dofadr[j]];
}

void read_torque_limit(RobotModel& r, const std::string& actuator, int col) {
  const mjModel* m = r.mj.get();
  const int a = find(m, mjOBJ_ACTUATOR, actuator);
  r.tau_max[col] = m->actuator_ctrllimited[a] ? m->actuator_ctrlrange[2 * a + 1]
                                              : std::numeric_limits<double>::infinity();
}

void apply_errors(mjModel* m, const ModelErrors& e) {
  if (!(e.mass_scale > 0.0 && std::isfinite(e.mass_scale)) || !e.com_offset.allFinite()) {
    throw std::invalid_argument("model errors: mass_scale must be finite and > 0");
  }
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_mass[b] < 1e-4) continue;  // leave massless helpers (rotor discs) alone
    m->body_mass[b] *= e.mass_scale;
    for (int k = 0; k < 3; ++k) {
      m->body_inertia[3 * b + k] *= e.mass_scale;
      m->body_ipos[3 * b + k] += e.com_offset[k];
    }
  }
}

}  // namespace

const char* to_string(ChainKind kind) {
  switch (kind) {
    case ChainKind::kAble: return "able";
    case ChainKind::kEmu: return "emu";
    case ChainKind::kArm: return "arm";
  }
  return "arm";
}

RobotModel build_robot_model(ChainKind kind, const SceneSpec& spec, const ModelErrors& errors) {
  RobotModel r;
  r.kind = kind;
  const RobotKind robot = kind == ChainKind::kAble  ? RobotKind::kAble
                          : kind == ChainKind::kEmu ? RobotKind::kEmu
                                                    : RobotKind::kNone;
  r.mj = compile_robot_only(robot, spec);
  mjModel* m = r.mj.get();
  r.n = kind == ChainKind::kEmu ? 3 : 4;
  r.T = Eigen::MatrixXd::Zero(m->nv, r.n);
  r.q_min = r.q_max = r.tau_max = r.coulomb = r.viscous = r.armature = VecN::Zero(r.n);

  if (kind == ChainKind::kAble) {
    for (int i = 0; i < 4; ++i) {
      const std::string name = "able_j" + std::to_string(i + 1);
      add_joint(r, name, i);
      read_torque_limit(r, name, i);
    }
    r.site_ee = find(m, mjOBJ_SITE, "able_ee");
    r.site_shoulder = find(m, mjOBJ_SITE, "able_shoulder");
    r.site_elbow = find(m, mjOBJ_SITE, "able_elbow");
    r.site_wrist = find(m, mjOBJ_SITE, "able_wrist");
  } else if (kind == ChainKind::kArm) {
    const char* names[4] = {"arm_sh_abd", "arm_sh_flex", "arm_sh_rot", "arm_elbow"};
    for (int i = 0; i < 4; ++i) {
      add_joint(r, names[i], i);
      r.tau_max[i] = std::numeric_limits<double>::infinity();
    }
    r.site_ee = find(m, mjOBJ_SITE, "arm_wrist");
    r.site_shoulder = find(m, mjOBJ_SITE, "arm_shoulder");
    r.site_elbow = find(m, mjOBJ_SITE, "arm_elbow");
    r.site_wrist = r.site_ee;
    if (spec.shoulder == ShoulderModel::kRhythm) {
      r.has_girdle = true;
      const char* gh[3] = {"arm_gh_x", "arm_gh_y", "arm_gh_z"};
      for (int k = 0; k < 3; ++k) r.girdle_dof[k] = m->jnt_dofadr[find(m, mjOBJ_JOINT, gh[k])];
      r.rhythm = make_shoulder_rhythm(spec.rhythm);
    }
  } else {
    add_joint(r, "emu_q0", 0);
    add_joint(r, "emu_q1", 1);
    // q2 is absolute: emu_q1 and emu_q2rel both move with it, emu_q2rel against q1.
    const int j2 = find(m, mjOBJ_JOINT, "emu_q2rel");
    r.T(m->jnt_dofadr[j2], 1) = -1.0;
    r.T(m->jnt_dofadr[j2], 2) = 1.0;
    r.joint_names.push_back("emu_q2");
    const int t = find(m, mjOBJ_TENDON, "emu_q2");
    r.q_min[2] = m->tendon_range[2 * t];
    r.q_max[2] = m->tendon_range[2 * t + 1];
    r.coulomb[2] = m->tendon_frictionloss[t];
    r.viscous[2] = m->tendon_damping[t];
    r.armature[2] = 0.0;  // the q2 rotor is the emu_rotor2 body
    for (int i = 0; i < 3; ++i) read_torque_limit(r, "emu_q" + std::to_string(i), i);
    for (const char* w : {"emu_w1", "emu_w2", "emu_w3"}) {
      r.passive_dof.push_back(m->jnt_dofadr[find(m, mjOBJ_JOINT, w)]);
    }
    r.n_passive = 3;
    r.site_ee = find(m, mjOBJ_SITE, "emu_ee");
    r.site_wrist = r.site_ee;
  }
  apply_errors(m, errors);
  bool tree_of_hinges_and_slides = true;
  for (int j = 0; j < m->njnt; ++j) {
    tree_of_hinges_and_slides &= m->jnt_type[j] == mjJNT_HINGE || m->jnt_type[j] == mjJNT_SLIDE;
  }
  if (tree_of_hinges_and_slides) {
    r.body_rot.assign(9 * m->nbody, 0.0);
    r.body_irot.assign(9 * m->nbody, 0.0);
    for (int b = 0; b < m->nbody; ++b) {
      mju_quat2Mat(r.body_rot.data() + 9 * b, m->body_quat + 4 * b);
      mju_quat2Mat(r.body_irot.data() + 9 * b, m->body_iquat + 4 * b);
    }
    r.site_rot.assign(9 * m->nsite, 0.0);
    for (int i = 0; i < m->nsite; ++i) mju_quat2Mat(r.site_rot.data() + 9 * i, m->site_quat + 4 * i);
    r.geom_rot.assign(9 * m->ngeom, 0.0);
    for (int i = 0; i < m->ngeom; ++i) mju_quat2Mat(r.geom_rot.data() + 9 * i, m->geom_quat + 4 * i);
    auto identity = [](const double* R) {
      for (int k = 0; k < 9; ++k)
        if (R[k] != ((k == 0 || k == 4 || k == 8) ? 1.0 : 0.0)) return false;
      return true;
    };
    for (int b = 0; b < m->nbody; ++b) {
      r.body_rot_identity.push_back(identity(r.body_rot.data() + 9 * b) ? 1 : 0);
      r.body_irot_identity.push_back(identity(r.body_irot.data() + 9 * b) ? 1 : 0);
    }
    for (int i = 0; i < m->nsite; ++i) r.site_rot_identity.push_back(identity(r.site_rot.data() + 9 * i) ? 1 : 0);
    for (int j = 0; j < m->njnt; ++j) {
      const double* a = m->jnt_axis + 3 * j;
      const double* p = m->jnt_pos + 3 * j;
      int k = -1;
      for (int i = 0; i < 3; ++i) {
        if ((a[i] == 1.0 || a[i] == -1.0) && a[(i + 1) % 3] == 0.0 && a[(i + 2) % 3] == 0.0) k = i;
      }
      r.jnt_axis_k.push_back(k);
      r.jnt_pos_zero.push_back(p[0] == 0.0 && p[1] == 0.0 && p[2] == 0.0 ? 1 : 0);
    }
  }
  // Recompute the constants that derive from the (possibly perturbed) masses.
  MjDataPtr scratch(mj_makeData(m));
  mj_setConst(m, scratch.get());
  return r;
}

RobotData make_data(const RobotModel& model) {
  RobotData d;
  const mjModel* m = model.mj.get();
  d.mj = MjDataPtr(mj_makeData(m));
  d.q = VecN::Zero(model.n);
  d.qp = VecN::Zero(model.n_passive);
  d.p.setZero();
  d.J = Mat3N::Zero(3, model.n);
  d.g = VecN::Zero(model.n);
  d.M = MatN::Zero(model.n, model.n);
  d.jac_buf.assign(3 * m->nv, 0.0);
  d.vec_buf.assign(m->nv, 0.0);
  d.mass_buf.assign(m->nv * m->nv, 0.0);
  d.body_buf.assign(4 * m->nbody, 0.0);
  d.fk_buf.assign(15 * m->nbody + 6 * m->njnt + m->nq, 0.0);
  d.geoms_current = false;
  d.of = m;
  d.qp_set = VecN::Zero(model.n_passive);
  return d;
}

namespace {

// Bit-for-bit equality (so that -0 and 0 differ, and a NaN never matches).
bool same_bits(const VecN& a, const VecN& b) {
  return a.size() == b.size() &&
         std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

void kinematics_of_bodies(const RobotModel& model, const double* qpos, double* xmat, double* xpos, double* xipos,
                          double* xanchor, double* xaxis);
void place_object(const double* xmat, const double* xpos, int body, const double* pos, const double* rot,
                  bool rot_identity, double* p, double* r);
void mul3(const double* A, const double* B, double* C);
void mul3_or_copy(const double* A, const double* B, bool b_identity, double* C);

// MuJoCo's qpos for the chain at q with the passive angles qp: qpos = T q, the passive joints at
// qp, the GH slides on the rhythm. All chain joints are hinges or slides, so qpos and dof indices
// coincide.
void compose_qpos(const RobotModel& model, const VecN& q, const VecN& qp, double* qpos) {
  const int nv = model.mj->nv;
  for (int v = 0; v < nv; ++v) {
    double x = 0.0;
    for (int i = 0; i < model.n; ++i) x += model.T(v, i) * q[i];
    qpos[v] = x;
  }
  for (int k = 0; k < model.n_passive; ++k) qpos[model.passive_dof[k]] = qp[k];
  if (model.has_girdle) {
    const Vec3 gh = gh_offset(model.rhythm, Eigen::Vector4d(q.head<4>()));
    for (int k = 0; k < 3; ++k) qpos[model.girdle_dof[k]] = gh[k];
  }
}

void write_qpos(const RobotModel& model, RobotData& data) {
  const mjModel* m = model.mj.get();
  mjData* d = data.mj.get();
  compose_qpos(model, data.q, data.qp, d->qpos);
  mju_zero(d->qvel, m->nv);
  // Positions; the geoms' frames and the com-based stage on first use (ensure_geoms(), ensure_com()).
  if (model.body_rot.empty()) {
    mj_kinematics(m, d);
    data.geoms_current = true;
  } else {
    kinematics_of_bodies(model, d->qpos, d->xmat, d->xpos, d->xipos, d->xanchor, d->xaxis);
    for (int b = 0; b < m->nbody; ++b) {
      mul3_or_copy(d->xmat + 9 * b, model.body_irot.data() + 9 * b, model.body_irot_identity[b], d->ximat + 9 * b);
    }
    for (int i = 0; i < m->nsite; ++i) {
      place_object(d->xmat, d->xpos, m->site_bodyid[i], m->site_pos + 3 * i, model.site_rot.data() + 9 * i,
                   model.site_rot_identity[i], d->site_xpos + 3 * i, d->site_xmat + 9 * i);
    }
    data.geoms_current = false;
  }
  data.com_current = false;
  data.qp_set = data.qp;
  ++data.configurations;
}
}  // namespace

void set_configuration(const RobotModel& model, RobotData& data, const VecN& q) {
  data.q = q;
  write_qpos(model, data);
}

void set_passive(const RobotModel& model, RobotData& data, const VecN& qp) {
  data.qp = qp;
  write_qpos(model, data);
}

bool configured_at(const RobotModel& model, const RobotData& data, const VecN& q, const VecN& qp) {
  return data.of == model.mj.get() && data.configurations > 0 && same_bits(data.q, q) &&
         same_bits(data.qp_set, qp);
}

const Vec3& frame_position(const RobotModel& model, RobotData& data, int site) {
  (void)model;
  const double* x = data.mj->site_xpos + 3 * site;
  data.p = Vec3(x[0], x[1], x[2]);
  return data.p;
}

void ensure_geoms(const RobotModel& model, RobotData& data) {
  if (data.geoms_current) return;
  const mjModel* m = model.mj.get();
  mjData* d = data.mj.get();
  for (int i = 0; i < m->ngeom; ++i) {
    place_object(d->xmat, d->xpos, m->geom_bodyid[i], m->geom_pos + 3 * i, model.geom_rot.data() + 9 * i, false,
                 d->geom_xpos + 3 * i, d->geom_xmat + 9 * i);
  }
  data.geoms_current = true;
}

void ensure_com(const RobotModel& model, RobotData& data) {
  if (data.com_current) return;
  mj_comPos(model.mj.get(), data.mj.get());
  data.com_current = true;
}

namespace {

// The site's translational Jacobian (3 x nv, row-major, into jac) from the kinematics alone: for
// each joint on the path from the site's body to the world, a hinge's column is a x (p - anchor)
// and a slide's is a; every other column is zero. mj_jacSite gives the same to rounding from the
// com-based dof frames, which need mj_comPos first.
void site_jacobian(const mjModel* m, const mjData* d, int site, double* jac) {
  const int nv = m->nv;
  for (int k = 0; k < 3 * nv; ++k) jac[k] = 0.0;
  const double* p = d->site_xpos + 3 * site;
  for (int b = m->site_bodyid[site]; b > 0; b = m->body_parentid[b]) {
    for (int n = 0; n < m->body_jntnum[b]; ++n) {
      const int j = m->body_jntadr[b] + n;
      const int v = m->jnt_dofadr[j];
      const double* a = d->xaxis + 3 * j;
      if (m->jnt_type[j] == mjJNT_SLIDE) {
        for (int r = 0; r < 3; ++r) jac[r * nv + v] = a[r];
      } else {
        const double* c = d->xanchor + 3 * j;
        const double r0 = p[0] - c[0], r1 = p[1] - c[1], r2 = p[2] - c[2];
        jac[v] = a[1] * r2 - a[2] * r1;
        jac[nv + v] = a[2] * r0 - a[0] * r2;
        jac[2 * nv + v] = a[0] * r1 - a[1] * r0;
      }
    }
  }
}

}  // namespace

const Mat3N& frame_jacobian(const RobotModel& model, RobotData& data, int site) {
  if (data.jacobian_of == data.configurations && data.jacobian_site == site && data.configurations > 0) return data.J;
  const mjModel* m = model.mj.get();
  const int nv = m->nv;
  if (!model.body_rot.empty()) {
    site_jacobian(m, data.mj.get(), site, data.jac_buf.data());
  } else {
    ensure_com(model, data);
    mj_jacSite(m, data.mj.get(), data.jac_buf.data(), nullptr, site);
  }
  // J = J_mj T
  for (int r = 0; r < 3; ++r) {
    for (int i = 0; i < model.n; ++i) {
      double s = 0.0;
      for (int v = 0; v < nv; ++v) s += data.jac_buf[r * nv + v] * model.T(v, i);
      data.J(r, i) = s;
    }
  }
  // The GH slides move with q: J += J_mj,gh (d gh_offset / d q).
  if (model.has_girdle) {
    const Eigen::Matrix<double, 3, 4> jg = gh_offset_jacobian(model.rhythm, Eigen::Vector4d(data.q.head<4>()));
    for (int r = 0; r < 3; ++r)
      for (int i = 0; i < 4; ++i)
        for (int k = 0; k < 3; ++k) data.J(r, i) += data.jac_buf[r * nv + model.girdle_dof[k]] * jg(k, i);
  }
  data.jacobian_of = data.configurations;
  data.jacobian_site = site;
  return data.J;
}

namespace {

// g_mj by MuJoCo's RNE at zero velocity and acceleration. mj_rne reads cvel and cdof_dot, which
// code may have left non-zero (mj_comVel on the same data), so they are zeroed first.
void gravity_by_rne(const RobotModel& model, RobotData& data) {
  const mjModel* m = model.mj.get();
  mjData* d = data.mj.get();
  ensure_com(model, data);
  mju_zero(d->cvel, 6 * m->nbody);
  mju_zero(d->cdof_dot, 6 * m->nv);
  mj_rne(m, d, 0, data.vec_buf.data());
}

// g_mj from the subtrees' masses and centres (the header's formula), from the bodies' centres
// xipos (3 x nbody) and the joints' anchors and axes (3 x njnt).
void gravity_by_subtrees(const mjModel* m, const double* xipos, const double* xanchor, const double* xaxis,
                         RobotData& data) {
  double* s = data.body_buf.data();  // per body: mass, then mass x centre (3)
  for (int b = 0; b < m->nbody; ++b) {
    const double mb = m->body_mass[b];
    s[4 * b] = mb;
    for (int k = 0; k < 3; ++k) s[4 * b + 1 + k] = mb * xipos[3 * b + k];
  }
  // MuJoCo orders bodies so that a parent comes before its children.
  for (int b = m->nbody - 1; b > 0; --b) {
    const int p = m->body_parentid[b];
    for (int k = 0; k < 4; ++k) s[4 * p + k] += s[4 * b + k];
  }
  const double* g0 = m->opt.gravity;
  const bool off = (m->opt.disableflags & mjDSBL_GRAVITY) != 0;
  for (int v = 0; v < m->nv; ++v) {
    const int j = m->dof_jntid[v];
    const double* sub = s + 4 * m->jnt_bodyid[j];
    const double* a = xaxis + 3 * j;
    double f[3];  // the subtree's weight (slide) or its moment about the anchor (hinge)
    if (m->jnt_type[j] == mjJNT_SLIDE) {
      for (int k = 0; k < 3; ++k) f[k] = sub[0] * g0[k];
    } else {
      const double* p = xanchor + 3 * j;
      const double r[3] = {sub[1] - sub[0] * p[0], sub[2] - sub[0] * p[1], sub[3] - sub[0] * p[2]};
      f[0] = r[1] * g0[2] - r[2] * g0[1];
      f[1] = r[2] * g0[0] - r[0] * g0[2];
      f[2] = r[0] * g0[1] - r[1] * g0[0];
    }
    data.vec_buf[v] = off ? 0.0 : -(a[0] * f[0] + a[1] * f[1] + a[2] * f[2]);
  }
}

// y = R x, R row-major 3 x 3.
inline void rotate(const double* R, const double* x, double* y) {
  for (int i = 0; i < 3; ++i) y[i] = R[3 * i] * x[0] + R[3 * i + 1] * x[1] + R[3 * i + 2] * x[2];
}
// C = A B, 3 x 3 row-major; C may not alias A or B.
void mul3(const double* A, const double* B, double* C) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

// C = A B, or C = A when B is the identity.
void mul3_or_copy(const double* A, const double* B, bool b_identity, double* C) {
  if (b_identity) {
    for (int k = 0; k < 9; ++k) C[k] = A[k];
  } else {
    mul3(A, B, C);
  }
}

// R <- R B for B = Rot(e_k, t) (a hinge about +-e_k, B formed by Rodrigues): column k of R is
// scaled by B_kk, and the other two are combined by B's 2 x 2 block, each sum in index order,
// so that the result is the full product's without the terms that are exact zeros.
void turn_about_axis(double* R, const double* B, int k) {
  const int i1 = k == 0 ? 1 : 0, i2 = k == 2 ? 1 : 2;  // the other two indices, ascending
  for (int r = 0; r < 3; ++r) {
    double* row = R + 3 * r;
    const double a1 = row[i1], a2 = row[i2];
    row[k] = row[k] * B[3 * k + k];
    row[i1] = a1 * B[3 * i1 + i1] + a2 * B[3 * i2 + i1];
    row[i2] = a1 * B[3 * i1 + i2] + a2 * B[3 * i2 + i2];
  }
}

// The bodies' frames (xmat row-major 3 x 3 and xpos per body), centres, and the joints' anchors and
// axes at qpos, by the body-tree recursion of mj_kinematics: a body's frame is its parent's times
// its fixed offset, then each of its joints in order (a slide moves it along the axis, a hinge
// turns it about the anchor). Hinges and slides only.
void kinematics_of_bodies(const RobotModel& model, const double* qpos, double* xmat, double* xpos, double* xipos,
                          double* xanchor, double* xaxis) {
  const mjModel* m = model.mj.get();
  for (int k = 0; k < 9; ++k) xmat[k] = (k == 0 || k == 4 || k == 8) ? 1.0 : 0.0;
  for (int k = 0; k < 3; ++k) xpos[k] = xipos[k] = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    const int parent = m->body_parentid[b];
    const double* P = xmat + 9 * parent;
    double* R = xmat + 9 * b;
    double* x = xpos + 3 * b;
    mul3_or_copy(P, model.body_rot.data() + 9 * b, model.body_rot_identity[b], R);
    rotate(P, m->body_pos + 3 * b, x);
    for (int k = 0; k < 3; ++k) x[k] += xpos[3 * parent + k];
    for (int n = 0; n < m->body_jntnum[b]; ++n) {
      const int j = m->body_jntadr[b] + n;
      const double* a = m->jnt_axis + 3 * j;
      const double* pj = m->jnt_pos + 3 * j;
      const bool at_origin = model.jnt_pos_zero[j] != 0;
      const int ak = model.jnt_axis_k[j];
      double* anchor = xanchor + 3 * j;
      double* axis = xaxis + 3 * j;
      if (at_origin) {
        for (int k = 0; k < 3; ++k) anchor[k] = x[k];
      } else {
        rotate(R, pj, anchor);
        for (int k = 0; k < 3; ++k) anchor[k] += x[k];
      }
      if (ak >= 0) {
        for (int k = 0; k < 3; ++k) axis[k] = R[3 * k + ak] * a[ak];
      } else {
        rotate(R, a, axis);
      }
      const double t = qpos[m->jnt_qposadr[j]] - m->qpos0[m->jnt_qposadr[j]];
      if (m->jnt_type[j] == mjJNT_SLIDE) {
        for (int k = 0; k < 3; ++k) x[k] += axis[k] * t;
        continue;
      }
      // R <- R Rot(a, t), Rot(a, t) = c I + s [a]x + (1 - c) a a' (Rodrigues).
      const double s = std::sin(t), c = std::cos(t), u = 1.0 - c;
      const double rot[9] = {c + u * a[0] * a[0],        u * a[0] * a[1] - s * a[2], u * a[0] * a[2] + s * a[1],
                             u * a[1] * a[0] + s * a[2], c + u * a[1] * a[1],        u * a[1] * a[2] - s * a[0],
                             u * a[2] * a[0] - s * a[1], u * a[2] * a[1] + s * a[0], c + u * a[2] * a[2]};
      if (ak >= 0) {
        turn_about_axis(R, rot, ak);
      } else {
        double turned[9];
        mul3(R, rot, turned);
        for (int k = 0; k < 9; ++k) R[k] = turned[k];
      }
      if (at_origin) {
        for (int k = 0; k < 3; ++k) x[k] = anchor[k];
      } else {
        double arm[3];
        rotate(R, pj, arm);
        for (int k = 0; k < 3; ++k) x[k] = anchor[k] - arm[k];
      }
    }
    rotate(R, m->body_ipos + 3 * b, xipos + 3 * b);
    for (int k = 0; k < 3; ++k) xipos[3 * b + k] += x[k];
  }
}

// An object's world frame from its body's and its fixed offset: p = x_b + R_b pos, R = R_b rot
// (R = R_b when rot is the identity).
void place_object(const double* xmat, const double* xpos, int body, const double* pos, const double* rot,
                  bool rot_identity, double* p, double* r) {
  rotate(xmat + 9 * body, pos, p);
  for (int k = 0; k < 3; ++k) p[k] += xpos[3 * body + k];
  mul3_or_copy(xmat + 9 * body, rot, rot_identity, r);
}

// g = T' g_mj.
void project_gravity(const RobotModel& model, RobotData& data) {
  const int nv = model.mj->nv;
  for (int i = 0; i < model.n; ++i) {
    double s = 0.0;
    for (int v = 0; v < nv; ++v) s += model.T(v, i) * data.vec_buf[v];
    data.g[i] = s;
  }
}

}  // namespace

const VecN& gravity(const RobotModel& model, RobotData& data) {
  const mjModel* m = model.mj.get();
  if (!model.body_rot.empty()) {
    const mjData* d = data.mj.get();
    gravity_by_subtrees(m, d->xipos, d->xanchor, d->xaxis, data);
  } else {
    gravity_by_rne(model, data);
  }
  project_gravity(model, data);
  data.gravity_of = data.configurations;
  return data.g;
}

const VecN& gravity_at(const RobotModel& model, RobotData& data, const VecN& q) {
  if (model.body_rot.empty()) {
    set_configuration(model, data, q);
    return gravity(model, data);
  }
  const mjModel* m = model.mj.get();
  double* xmat = data.fk_buf.data();
  double* xpos = xmat + 9 * m->nbody;
  double* xipos = xpos + 3 * m->nbody;
  double* xanchor = xipos + 3 * m->nbody;
  double* xaxis = xanchor + 3 * m->njnt;
  double* qpos = xaxis + 3 * m->njnt;
  compose_qpos(model, q, data.qp, qpos);
  kinematics_of_bodies(model, qpos, xmat, xpos, xipos, xanchor, xaxis);
  gravity_by_subtrees(m, xipos, xanchor, xaxis, data);
  project_gravity(model, data);
  data.gravity_of = -1;
  return data.g;
}

const MatN& mass_matrix(const RobotModel& model, RobotData& data) {
  const mjModel* m = model.mj.get();
  const int nv = m->nv;
  ensure_com(model, data);
  mj_crb(m, data.mj.get());
  mj_fullM(m, data.mass_buf.data(), data.mj->qM);
  // M = T' M_mj T
  for (int i = 0; i < model.n; ++i) {
    for (int j = 0; j < model.n; ++j) {
      double s = 0.0;
      for (int a = 0; a < nv; ++a) {
        if (model.T(a, i) == 0.0) continue;
        for (int b = 0; b < nv; ++b) s += model.T(a, i) * data.mass_buf[a * nv + b] * model.T(b, j);
      }
      data.M(i, j) = s;
    }
  }
  return data.M;
}

int site_id(const RobotModel& model, const std::string& name) {
  return find(model.mj.get(), mjOBJ_SITE, name);
}

}  // namespace armrehab::model
