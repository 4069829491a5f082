// armrehab model check, armrehab kinematics
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "armrehab/model/emu_kinematics.hpp"
#include "armrehab/model/robot_model.hpp"
#include "armrehab/model/scene.hpp"
#include "commands.hpp"

namespace armrehab::app {

std::vector<double> parse_list(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || !std::isfinite(v)) {
      throw std::invalid_argument(option + ": '" + item + "' is not a finite number");
    }
    out.push_back(v);
  }
  return out;
}

namespace {

void model_check() {
  using namespace model;
  const Anthropometrics arm = anthropometrics(75.0, 1.75);
  struct Item {
    const char* label;
    RobotKind robot;
    bool with_arm;
  };
  const Item items[] = {{"ABLE alone", RobotKind::kAble, false},
                        {"EMU alone", RobotKind::kEmu, false},
                        {"arm alone (free)", RobotKind::kNone, true},
                        {"ABLE + arm", RobotKind::kAble, true},
                        {"EMU + arm", RobotKind::kEmu, true}};
  std::printf("armrehab models (subject 75 kg, 1.75 m)\n");
  for (const Item& it : items) {
    const SceneSpec spec = make_scene(it.robot, it.with_arm, arm);
    const MjModelPtr m = compile_scene(spec);
    std::printf("\n%s  [%s]  nq=%d nv=%d nu=%d  dt=%g s\n", it.label, scene_file(spec).c_str(),
                m->nq, m->nv, m->nu, m->opt.timestep);
    double total = 0;
    for (int b = 1; b < m->nbody; ++b) total += m->body_mass[b];
    std::printf("  moving mass %.3f kg\n", total);
    for (int b = 1; b < m->nbody; ++b) {
      if (m->body_mass[b] < 1e-4) continue;
      std::printf("    body %-12s %7.3f kg\n", mj_id2name(m.get(), mjOBJ_BODY, b), m->body_mass[b]);
    }
    for (int j = 0; j < m->njnt; ++j) {
      const char* lim = m->jnt_limited[j] ? "" : " (unlimited)";
      std::printf("    joint %-12s range [%7.1f, %7.1f] deg%s\n", mj_id2name(m.get(), mjOBJ_JOINT, j),
                  rad2deg(m->jnt_range[2 * j]), rad2deg(m->jnt_range[2 * j + 1]), lim);
    }
    for (int t = 0; t < m->ntendon; ++t) {
      std::printf("    coord %-12s range [%7.1f, %7.1f] deg (absolute link angle)\n",
                  mj_id2name(m.get(), mjOBJ_TENDON, t), rad2deg(m->tendon_range[2 * t]),
                  rad2deg(m->tendon_range[2 * t + 1]));
    }
    for (int a = 0; a < m->nu; ++a) {
      if (!m->actuator_ctrllimited[a]) continue;
      std::printf("    motor %-12s torque limit %5.1f N m\n", mj_id2name(m.get(), mjOBJ_ACTUATOR, a),
                  m->actuator_ctrlrange[2 * a + 1]);
    }
  }
}

void kinematics(const std::string& robot, const std::string& q_text, bool deg) {
  std::vector<double> q = parse_list("--q", q_text);
  if (deg) {
    for (double& v : q) v = deg2rad(v);
  }
  nlohmann::json out;
  if (robot == "emu") {
    if (q.size() != 3) {
      throw std::invalid_argument("--q: the EMU has 3 joints, got " + std::to_string(q.size()));
    }
    const Vec3 qv(q[0], q[1], q[2]);
    for (int i = 0; i < 3; ++i) {
      if (qv[i] < model::emu::kQMin[i] - 1e-12 || qv[i] > model::emu::kQMax[i] + 1e-12) {
        std::ostringstream s;
        s << "--q: q" << i << " = " << rad2deg(qv[i]) << " deg is outside ["
          << rad2deg(model::emu::kQMin[i]) << ", " << rad2deg(model::emu::kQMax[i]) << "] deg";
        throw std::invalid_argument(s.str());
      }
    }
    const Vec3 p = model::emu::forward(qv);
    const Mat3 j = model::emu::jacobian(qv);
    out["p"] = {p.x(), p.y(), p.z()};
    for (int r = 0; r < 3; ++r) out["J"].push_back({j(r, 0), j(r, 1), j(r, 2)});
  } else if (robot == "able") {
    if (q.size() != 4) {
      throw std::invalid_argument("--q: the ABLE has 4 joints, got " + std::to_string(q.size()));
    }
    const model::SceneSpec spec =
        model::make_scene(model::RobotKind::kAble, false, model::anthropometrics(75.0, 1.75));
    const model::RobotModel rm = model::build_robot_model(model::ChainKind::kAble, spec);
    model::RobotData rd = model::make_data(rm);
    VecN qv(4);
    for (int i = 0; i < 4; ++i) {
      qv[i] = q[i];
      if (qv[i] < rm.q_min[i] - 1e-12 || qv[i] > rm.q_max[i] + 1e-12) {
        std::ostringstream s;
        s << "--q: q" << i + 1 << " = " << rad2deg(qv[i]) << " deg is outside ["
          << rad2deg(rm.q_min[i]) << ", " << rad2deg(rm.q_max[i]) << "] deg";
        throw std::invalid_argument(s.str());
      }
    }
    model::set_configuration(rm, rd, qv);
    // Base frame: the exoskeleton shoulder centre, axes as the world's.
    const Vec3 base = model::frame_position(rm, rd, rm.site_shoulder);
    const Vec3 p = model::frame_position(rm, rd, rm.site_ee) - base;
    const Mat3N& j = model::frame_jacobian(rm, rd, rm.site_ee);
    out["p"] = {p.x(), p.y(), p.z()};
    for (int r = 0; r < 3; ++r) out["J"].push_back({j(r, 0), j(r, 1), j(r, 2), j(r, 3)});
  } else {
    throw std::invalid_argument("--robot: '" + robot + "' is not emu or able");
  }
  std::cout << out.dump() << "\n";
}

}  // namespace

void register_model_commands(CLI::App& app) {
  auto* model = app.add_subcommand("model", "Inspect the MJCF models");
  model->require_subcommand(1);
  auto* check = model->add_subcommand("check", "Load every model; print DOFs, masses and limits");
  check->callback([] { model_check(); });

  auto* kin = app.add_subcommand("kinematics", "End-effector position and Jacobian, as JSON");
  static std::string robot, q_text;
  static bool deg = false;
  kin->add_option("--robot", robot, "emu or able")->required();
  kin->add_option("--q", q_text, "joint angles, comma separated")->required();
  kin->add_flag("--deg", deg, "angles in degrees (default radians)");
  kin->callback([] { kinematics(robot, q_text, deg); });
}

}  // namespace armrehab::app
