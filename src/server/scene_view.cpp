#include "armrehab/server/scene_view.hpp"

#include <cmath>
#include <limits>

#include <mujoco/mujoco.h>
#include <nlohmann/json.hpp>

namespace armrehab::server {
namespace {

const char* geom_type(int t) {
  switch (t) {
    case mjGEOM_SPHERE: return "sphere";
    case mjGEOM_CAPSULE: return "capsule";
    case mjGEOM_ELLIPSOID: return "ellipsoid";
    case mjGEOM_CYLINDER: return "cylinder";
    case mjGEOM_BOX: return "box";
    default: return nullptr;  // planes, meshes, height fields: not drawn
  }
}

// The drawable geoms of a model.
std::vector<int> drawable(const mjModel* m) {
  std::vector<int> g;
  for (int i = 0; i < m->ngeom; ++i) {
    if (geom_type(m->geom_type[i]) && m->geom_rgba[4 * i + 3] > 0) g.push_back(i);
  }
  return g;
}

void describe(const mjModel* m, const std::vector<int>& geoms, const char* group, nlohmann::ordered_json& out) {
  for (int i : geoms) {
    const char* name = mj_id2name(m, mjOBJ_GEOM, i);
    const char* body = mj_id2name(m, mjOBJ_BODY, m->geom_bodyid[i]);
    out.push_back({{"name", name ? name : (std::string(body ? body : "body") + "_" + std::to_string(i))},
                   {"body", body ? body : ""},
                   {"group", group},
                   {"type", geom_type(m->geom_type[i])},
                   {"size", {m->geom_size[3 * i], m->geom_size[3 * i + 1], m->geom_size[3 * i + 2]}},
                   {"rgba", {m->geom_rgba[4 * i], m->geom_rgba[4 * i + 1], m->geom_rgba[4 * i + 2], m->geom_rgba[4 * i + 3]}}});
  }
}

}  // namespace

SceneView::SceneView(const model::SceneSpec& spec, model::RobotKind robot) : kind_(robot) {
  const model::ChainKind chain = robot == model::RobotKind::kEmu ? model::ChainKind::kEmu : model::ChainKind::kAble;
  robot_ = model::build_robot_model(chain, spec);
  arm_ = model::build_robot_model(model::ChainKind::kArm, spec);
  robot_data_ = model::make_data(robot_);
  arm_data_ = model::make_data(arm_);
  robot_geoms_ = drawable(robot_.mj.get());
  arm_geoms_ = drawable(arm_.mj.get());
  wrist_.l_ua = spec.arm.upper_arm.length;
  wrist_.t_f = Vec3(0, 0, -spec.arm.forearm.length);
  nlohmann::ordered_json j;
  j["v"] = 1;
  j["robot"] = model::to_string(robot);
  nlohmann::ordered_json geoms = nlohmann::ordered_json::array();
  describe(robot_.mj.get(), robot_geoms_, "robot", geoms);
  describe(arm_.mj.get(), arm_geoms_, "arm", geoms);
  j["geoms"] = std::move(geoms);
  j["shoulder"] = {0.0, 0.0, 0.0};
  const Vec3 origin = robot == model::RobotKind::kEmu ? spec.emu_base : spec.able_misalignment;
  j["robot_origin"] = {origin.x(), origin.y(), origin.z()};
  json_ = j.dump();
}

void SceneView::place(const model::RobotModel& m, model::RobotData& d, const std::vector<int>& geoms,
                      std::vector<Pose>& out) const {
  model::ensure_geoms(m, d);
  for (int i : geoms) {
    Pose p;
    for (int k = 0; k < 3; ++k) p[k] = d.mj->geom_xpos[3 * i + k];
    double q[4];
    mju_mat2Quat(q, d.mj->geom_xmat + 9 * i);
    for (int k = 0; k < 4; ++k) p[3 + k] = q[k];
    out.push_back(p);
  }
}

model::Vec4 SceneView::arm_joints(const rt::Telemetry& tm) {
  model::Vec4 q = model::Vec4::Zero();
  if (kind_ == model::RobotKind::kAble) {
    for (int i = 0; i < 4; ++i) q[i] = tm.q[i];
    return q;
  }
  const Vec3 w(tm.p_ee[0], tm.p_ee[1], tm.p_ee[2]);
  const Vec3 e(tm.elbow[0], tm.elbow[1], tm.elbow[2]);
  // The swivel whose elbow lies nearest the measured one: a coarse sweep, then a fine one.
  double best = 0, best_d = std::numeric_limits<double>::infinity();
  bool found = false;
  auto try_phi = [&](double phi) {
    const auto sol = model::chain_ik(wrist_, w, phi);
    if (!sol) return;
    const double dist = tm.elbow_valid ? (model::chain_elbow(wrist_, *sol) - e).norm() : std::abs(phi);
    if (dist < best_d) {
      best_d = dist;
      best = phi;
      q = *sol;
      found = true;
    }
  };
  for (int k = -36; k <= 36; ++k) try_phi(k * kPi / 72);
  const double coarse = best;
  for (int k = -10; k <= 10; ++k) try_phi(coarse + k * kPi / 720);
  if (!found) q.setZero();
  return q;
}

std::vector<Pose> SceneView::poses(const rt::Telemetry& tm) {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Pose> out;
  out.reserve(robot_geoms_.size() + arm_geoms_.size());
  VecN q(robot_.n);
  for (int i = 0; i < robot_.n; ++i) q[i] = tm.q[i];
  if (!q.allFinite()) return {};
  model::set_configuration(robot_, robot_data_, q);
  if (robot_.n_passive > 0) {
    model::set_passive(robot_, robot_data_, Vec3(tm.q_passive[0], tm.q_passive[1], tm.q_passive[2]));
  }
  place(robot_, robot_data_, robot_geoms_, out);
  model::set_configuration(arm_, arm_data_, VecN(arm_joints(tm)));
  place(arm_, arm_data_, arm_geoms_, out);
  return out;
}

}  // namespace armrehab::server
