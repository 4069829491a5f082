// armrehab run
#include <algorithm>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "armrehab/protocol/drive_config_file.hpp"
#include "armrehab/protocol/session.hpp"
#include "commands.hpp"

namespace armrehab::app {
namespace {

nlohmann::json to_json_vec(const VecN& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

void print_text(const protocol::SessionConfig& c, const protocol::SessionResult& r) {
  std::printf("Session: %s, %s controller, %.1f s %s at %.0f Hz, subject %.0f kg / %.2f m\n",
              model::to_string(c.robot), c.controller.c_str(), r.sim_time,
              c.realtime ? "realtime" : "lockstep", r.inner_rate, c.body_mass, c.height);
  std::printf("  hardware %s%s%s%s%s\n", c.hardware.c_str(), c.hardware == "canopen" ? ", bus " : "",
              c.hardware == "canopen" ? c.bus.c_str() : "", c.bus_effects.any() ? ", bus effects " : "",
              c.bus_effects.any() ? hw::to_string(c.bus_effects).c_str() : "");
  for (const auto& m : r.hardware_log) std::printf("  hardware: %s\n", m.c_str());
  std::printf("  wall time %.2f s (%.1fx real time), %ld ticks\n", r.wall_time,
              r.sim_time / std::max(r.wall_time, 1e-9), r.ticks);
  std::printf("  subject's wrist travelled %.3f m; largest cuff force %.2f N\n", r.wrist_travel,
              r.peak_cuff_force);
  std::printf("  peak torque / limit [N m]:");
  for (int i = 0; i < r.peak_torque.size(); ++i) {
    std::printf(" %.2f/%.1f", r.peak_torque[i], r.torque_limit[i]);
  }
  std::printf("\n  peak momentum residual [N m]:");
  for (int i = 0; i < r.peak_residual.size(); ++i) std::printf(" %.2f", r.peak_residual[i]);
  std::printf("\n  tick lateness p50 %.1f us, p99 %.1f us, p99.9 %.1f us, max %.1f us\n",
              r.p50 * 1e-3, r.p99 * 1e-3, r.p999 * 1e-3, r.max * 1e-3);
  for (const auto& e : r.events) {
    std::printf("  safety t=%.4f s: %s -> %s (%s)\n", e.t, safety::to_string(e.from),
                safety::to_string(e.to), safety::to_string(e.cause));
  }
  for (const auto& n : r.notices) {
    std::printf("  controller t=%.4f s: %s (value %.4g, limit %.4g)\n", n.t, n.what, n.value, n.limit);
  }
  std::printf("  final state: %s\n", safety::to_string(r.final_state));
}

struct HardwareOptions {
  std::string hardware = "sim", bus = "sim", trace, drives, bus_effects;
};

void run(const std::string& robot, const std::string& controller, double duration, bool realtime,
         bool fifo, const std::vector<std::string>& faults, std::uint64_t seed, bool text, double support,
         const HardwareOptions& h) {
  protocol::SessionConfig c;
  c.hardware = h.hardware;
  c.bus = h.bus;
  c.trace = h.trace;
  c.bus_effects = hw::parse_bus_effects(h.bus_effects);
  if (!h.drives.empty()) c.drives = protocol::load_drive_config(h.drives);
  c.support_level = support;
  c.robot = model::robot_kind_from_string(robot);
  c.controller = controller;
  c.duration = duration;
  c.realtime = realtime;
  c.fifo = fifo;
  c.faults = faults;
  c.seed = seed;
  const protocol::SessionResult r = protocol::run_session(c);
  if (text) {
    print_text(c, r);
    return;
  }
  nlohmann::json out;
  out["safety_events"] = nlohmann::json::array();
  for (const auto& e : r.events) {
    out["safety_events"].push_back({{"time", e.t},
                                    {"cause", safety::to_string(e.cause)},
                                    {"state", safety::to_string(e.to)},
                                    {"from", safety::to_string(e.from)},
                                    {"joint", e.joint},
                                    {"value", e.value},
                                    {"limit", e.limit}});
  }
  out["controller_notices"] = nlohmann::json::array();
  for (const auto& n : r.notices) {
    out["controller_notices"].push_back({{"time", n.t}, {"what", n.what}, {"value", n.value}, {"limit", n.limit}});
  }
  out["final_state"] = safety::to_string(r.final_state);
  out["peak_torque"] = to_json_vec(r.peak_torque);
  out["torque_limit"] = to_json_vec(r.torque_limit);
  out["peak_residual"] = to_json_vec(r.peak_residual);
  out["lateness_ns"] = {{"p50", r.p50}, {"p99", r.p99}, {"p999", r.p999}, {"max", r.max}};
  out["ticks"] = r.ticks;
  out["inner_rate_hz"] = r.inner_rate;
  out["mode"] = realtime ? "realtime" : "lockstep";
  out["hardware"] = c.hardware;
  if (c.hardware == "canopen") out["bus"] = c.bus;
  if (c.bus_effects.any()) out["bus_effects"] = hw::to_string(c.bus_effects);
  out["hardware_log"] = r.hardware_log;
  out["sim_time_s"] = r.sim_time;
  out["wall_time_s"] = r.wall_time;
  out["peak_cuff_force_n"] = r.peak_cuff_force;
  out["wrist_travel_m"] = r.wrist_travel;
  out["warnings"] = r.warnings;
  std::cout << out.dump(2) << "\n";
}

}  // namespace

void register_run_commands(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run a session with the virtual subject attached; JSON summary");
  static std::string robot = "emu", controller = "transparent";
  static double duration = 2.0;
  static bool realtime = false, fifo = false;
  static std::vector<std::string> faults;
  static std::uint64_t seed = 1;
  cmd->add_option("--robot", robot, "emu or able")->required();
  cmd->add_option("--controller", controller, "transparent, joint_impedance, arm_support (EMU), host_torque, or force_field (the curl field of docs/force_field.md)")->required();
  static double support = 1.0;
  cmd->add_option("--support", support, "arm_support: support level in [0, 1] (default 1)")->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--duration", duration, "seconds of session")->required();
  cmd->add_flag("--realtime", realtime, "pace on the wall clock (default: lockstep)");
  cmd->add_flag("--fifo", fifo, "realtime: ask for SCHED_FIFO");
  cmd->add_option("--fault", faults, "TYPE@SECONDS[:JOINT], repeatable (joint 1 by default): nan_encoder, encoder_jump, "
                                     "frozen_encoder, velocity_spike, dead_actuator, read_timeout, "
                                     "heartbeat_loss, outer_overrun, nan_command, runaway, tracker_loss, tracker_freeze, "
                                     "tracker_offset, external_torque; with --hardware canopen --bus sim also drive_fault, "
                                     "heartbeat_stop, tpdo_missing, sdo_abort, master_silent (JOINT picks the drive)");
  static HardwareOptions hw;
  cmd->add_option("--hardware", hw.hardware, "sim (SimHardware, default) or canopen (CiA 402 drives over CANopen)")
      ->check(CLI::IsMember({"sim", "canopen"}));
  cmd->add_option("--bus", hw.bus, "canopen: sim (simulated drives, default) or a SocketCAN interface such as can0");
  cmd->add_option("--trace", hw.trace, "canopen: write every CAN frame to FILE in the candump log format");
  cmd->add_option("--drives", hw.drives, "canopen (or --bus-effects): the drive configuration YAML (default: the "
                                         "robot's built-in, as drives/<robot>.yaml)");
  cmd->add_option("--bus-effects", hw.bus_effects, "sim: the CANopen path's effects on SimHardware, any of "
                                                   "rate,delay,velocity,quantise (or all; docs/canopen.md)");
  static bool text = false;
  cmd->add_option("--seed", seed, "random seed");
  cmd->add_flag("--text", text, "print a readable summary instead of JSON");
  cmd->callback([] { run(robot, controller, duration, realtime, fifo, faults, seed, text, support, hw); });
}

}  // namespace armrehab::app
