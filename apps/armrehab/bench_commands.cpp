// armrehab bench sim
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "armrehab/sim/step_benchmark.hpp"
#include "commands.hpp"

namespace armrehab::app {
namespace {

void bench_sim(long steps, bool json) {
  sim::PlantConfig config;
  config.scene = model::make_scene(model::RobotKind::kAble, true, model::anthropometrics(75, 1.75));
  const sim::Vec4 q_arm(deg2rad(20), deg2rad(30), deg2rad(10), deg2rad(60));
  const sim::StepBenchmark r = sim::benchmark_steps(config, q_arm, steps);
  if (json) {
    nlohmann::json out = {{"scene", r.scene},
                          {"steps", r.steps},
                          {"bare_us_per_step", r.bare_us_per_step},
                          {"plant_us_per_step", r.plant_us_per_step},
                          {"ratio", r.ratio}};
    std::cout << out.dump() << "\n";
  } else {
    std::printf("%s: bare mj_step %.3f us/step, Plant::step %.3f us/step, ratio %.3f, "
                "%.0f plant steps/s\n",
                r.scene.c_str(), r.bare_us_per_step, r.plant_us_per_step, r.ratio,
                1e6 / r.plant_us_per_step);
  }
}

}  // namespace

void register_bench_commands(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Measure the speed of parts of armrehab");
  bench->require_subcommand(1);
  auto* simc = bench->add_subcommand("sim", "Plant::step against bare mj_step, ABLE + arm scene");
  static long steps = 200000;
  static bool json = false;
  simc->add_option("--steps", steps, "steps timed for each")->check(CLI::Range(1000L, 100000000L));
  simc->add_flag("--json", json, "print JSON");
  simc->callback([] { bench_sim(steps, json); });
}

}  // namespace armrehab::app
