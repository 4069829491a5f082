// armrehab bench sim | jitter
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>

#include <nlohmann/json.hpp>

#include "armrehab/rt/jitter.hpp"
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

// Lateness of a paced loop thread: percentiles and overruns, warnings for refused privileges.
void bench_jitter(double rate_hz, double seconds, bool fifo, std::int64_t spin_us, bool json) {
  const rt::JitterResult r = rt::measure_jitter(rate_hz, seconds, fifo, spin_us * 1000);
  if (json) {
    nlohmann::ordered_json out = {{"rate_hz", r.rate_hz},
                          {"seconds", r.seconds},
                          {"fifo", r.fifo},
                          {"spin_us", spin_us},
                          {"ticks", r.ticks},
                          {"lateness_ns", {{"p50", r.p50}, {"p99", r.p99}, {"p999", r.p999}, {"max", r.max}}},
                          {"overruns", r.overruns},
                          {"warnings", r.warnings}};
    std::cout << out.dump() << "\n";
    return;
  }
  for (const std::string& w : r.warnings) std::fprintf(stderr, "armrehab: warning: %s\n", w.c_str());
  std::printf("%g Hz for %g s (%s, spin %lld us): %ld ticks, lateness p50 %lld ns, p99 %lld ns, "
              "p99.9 %lld ns, max %lld ns, %ld overruns\n",
              r.rate_hz, r.seconds, r.fifo ? "SCHED_FIFO" : "default scheduler",
              static_cast<long long>(spin_us), r.ticks, static_cast<long long>(r.p50),
              static_cast<long long>(r.p99), static_cast<long long>(r.p999),
              static_cast<long long>(r.max), r.overruns);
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

  auto* jitter = bench->add_subcommand("jitter", "Lateness of a paced loop thread (Pacer + apply_realtime)");
  static double rate_hz = 0;
  static double seconds = 0;
  static bool fifo = false;
  static std::int64_t spin_us = 50;
  static bool jitter_json = false;
  jitter->add_option("--rate", rate_hz, "loop rate [Hz], 1 to 100000")->required();
  jitter->add_option("--seconds", seconds, "duration [s], up to 3600")->required();
  jitter->add_flag("--fifo", fifo, "SCHED_FIFO priority 80 and mlockall (warns if refused)");
  jitter->add_option("--spin-us", spin_us, "busy-wait before each deadline [us]")->capture_default_str();
  jitter->add_flag("--json", jitter_json, "print JSON");
  jitter->callback([] { bench_jitter(rate_hz, seconds, fifo, spin_us, jitter_json); });
}

}  // namespace armrehab::app
