// armrehab command line: parsing and printing only; the work is done by the libraries.
#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"armrehab: control and simulation for upper-limb rehabilitation robots"};
  app.require_subcommand(1);
  armrehab::app::register_model_commands(app);
  armrehab::app::register_bench_commands(app);
  armrehab::app::register_run_commands(app);
  armrehab::app::register_study_run_commands(app);
  armrehab::app::register_study_commands(app);
  armrehab::app::register_stats_commands(app);
  armrehab::app::register_metrics_commands(app);
  armrehab::app::register_serve_commands(app);
  armrehab::app::register_arm_support_commands(app);
  armrehab::app::register_floor_command(app);
  armrehab::app::register_cluster_commands(app);
  armrehab::app::register_subject_commands(app);
  armrehab::app::register_patient_commands(app);
  armrehab::app::register_sweep_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print as CLI11 does; a bad command line is one error line.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::fprintf(stderr, "armrehab: error: %s (see --help)\n", e.what());
    return e.get_exit_code();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "armrehab: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
