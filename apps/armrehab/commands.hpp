#pragma once
// Sub-command registration. Each register_* adds its sub-commands and their callbacks to app.

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "armrehab/protocol/study_hardware.hpp"

namespace armrehab::app {

void register_model_commands(CLI::App& app);
void register_bench_commands(CLI::App& app);
void register_run_commands(CLI::App& app);
void register_study_run_commands(CLI::App& app);
void register_study_commands(CLI::App& app);
void register_stats_commands(CLI::App& app);
void register_metrics_commands(CLI::App& app);
void register_serve_commands(CLI::App& app);  // serve, and bench serve (after register_bench_commands)
void register_arm_support_commands(CLI::App& app);
void register_floor_command(CLI::App& app);
void register_cluster_commands(CLI::App& app);  // bench floor (after register_bench_commands)
void register_subject_commands(CLI::App& app);  // the `subject` group: subject rhythm
void register_patient_commands(CLI::App& app);
void register_sweep_commands(CLI::App& app);  // sweep, store merge  // subject describe (creates the subject group if absent)

// --hardware and --bus of a study or a sweep: every session's hardware (docs/canopen.md).
inline void add_hardware_options(CLI::App* c, protocol::StudyHardware& h) {
  c->add_option("--hardware", h.hardware, "sim (SimHardware, default) or canopen (CiA 402 drives, docs/canopen.md)")
      ->check(CLI::IsMember({"sim", "canopen"}));
  c->add_option("--bus", h.bus, "canopen: sim, the simulated drives (default; a study's subject is simulated)");
  c->add_option("--bus-effects", h.bus_effects, "sim: the CANopen path's effects on SimHardware, any of "
                                                "rate,delay,velocity,quantise (or all; docs/canopen.md)");
}

// "a,b,c" -> numbers; throws std::invalid_argument naming the option on a non-number.
std::vector<double> parse_list(const std::string& option, const std::string& text);

}  // namespace armrehab::app
