// armrehab bench sim | jitter | rt
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "alloc_counter.hpp"
#include "armrehab/human/posture_subject.hpp"
#include "armrehab/protocol/session.hpp"
#include "armrehab/protocol/tick_bench.hpp"
#include "armrehab/rt/jitter.hpp"
#include "armrehab/sim/step_benchmark.hpp"
#include "commands.hpp"

namespace armrehab::app {
namespace {

using protocol::PlantOnly;
using protocol::IdleDriveStack;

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

// ---- bench rt: the executive's ticks over a idle drive, and its overhead over the plant.

using Clock = std::chrono::steady_clock;




struct Percentiles {
  std::int64_t median = 0, p99 = 0;  // [ns]
  std::size_t samples = 0;
};

// Nearest-rank median and 99th percentile.
Percentiles percentiles(std::vector<std::int64_t> v) {
  Percentiles p;
  p.samples = v.size();
  if (v.empty()) return p;
  const auto rank = [&](double q) {
    const auto r = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    std::nth_element(v.begin(), v.begin() + (std::max<std::size_t>(r, 1) - 1), v.end());
    return v[std::max<std::size_t>(r, 1) - 1];
  };
  p.median = rank(0.5);
  p.p99 = rank(0.99);
  return p;
}

struct TickTiming {
  Percentiles inner;       // the executive's own timing of the inner stage, read to write
  Percentiles outer;       // whole tick() on ticks that carry the outer tick
  Percentiles tick;        // whole tick(), all ticks
  Percentiles inner_tick;  // whole tick() on ticks without an outer tick (none on the ABLE)
  long allocations = 0;    // during the timed ticks
  bool enabled = false;    // still enabled afterwards
  std::uint64_t every = 1;
};

TickTiming time_ticks(model::RobotKind robot, long ticks) {
  IdleDriveStack s(robot);
  rt::Executive& ex = *s.executive;
  std::vector<std::int64_t> ns(static_cast<std::size_t>(ticks));
  std::vector<char> outer(static_cast<std::size_t>(ticks));
  const long a0 = testing::allocation_count();
  for (long k = 0; k < ticks; ++k) {
    outer[k] = ex.ticks() % s.every == 0;
    const auto t0 = Clock::now();
    ex.tick();
    const auto t1 = Clock::now();
    ns[k] = std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
  }
  TickTiming r;
  r.allocations = testing::allocation_count() - a0;
  r.enabled = s.supervisor.state() == safety::SafetyState::kEnabled;
  r.every = s.every;
  std::vector<std::int64_t> with_outer, without_outer;
  for (long k = 0; k < ticks; ++k) (outer[k] ? with_outer : without_outer).push_back(ns[k]);
  r.tick = percentiles(ns);
  r.outer = percentiles(with_outer);
  r.inner_tick = percentiles(without_outer);
  r.inner.median = ex.lateness().percentile(50);
  r.inner.p99 = ex.lateness().percentile(99);
  r.inner.samples = ex.lateness().count();
  return r;
}

// The plant alone on the Session's ABLE + arm scene: the same subject, SimHardware::write with the
// robot's gravity torque at the start posture held, reset to the start before every block.

struct Overhead {
  double ratio = 0;            // executive / plant, same plant steps
  double ratio_block_median = 0;  // median of that ratio over the block pairs
  double executive_us = 0;     // per tick
  double plant_us = 0;         // per tick's plant steps
  int plant_steps_per_tick = 0;
  long allocations = 0;        // during the timed blocks
  bool enabled = false;
};

// Lockstep Executive::tick of an enabled ABLE + arm Session against the plant alone, in
// alternating blocks (the order swapping every block) so that machine noise hits both alike.
Overhead measure_overhead(long ticks, long block = 500) {
  protocol::Session s(protocol::bench_session_config(model::RobotKind::kAble));
  rt::Executive& ex = s.executive();
  ex.start();
  ex.post({rt::HostCommandType::kEnable});
  for (int k = 0; k < 10; ++k) ex.tick();
  PlantOnly p;
  double exec_s = 0, plant_s = 0;
  long allocations = 0;
  std::vector<double> block_ratios;  // executive / plant time of each block pair
  block_ratios.reserve(static_cast<std::size_t>(ticks / block + 1));
  bool executive_first = true;
  for (long done = 0; done < ticks; done += block) {
    const long n = std::min(block, ticks - done);
    p.reset();
    double dt[2] = {0, 0};  // executive, plant [s]
    for (int part = 0; part < 2; ++part) {
      const bool executive = (part == 0) == executive_first;
      const long a0 = testing::allocation_count();
      const auto t0 = Clock::now();
      if (executive) {
        for (long k = 0; k < n; ++k) ex.tick();
      } else {
        for (long k = 0; k < n; ++k) p.hardware.write(p.tau);
      }
      dt[executive ? 0 : 1] = std::chrono::duration<double>(Clock::now() - t0).count();
      allocations += testing::allocation_count() - a0;
    }
    executive_first = !executive_first;
    exec_s += dt[0];
    plant_s += dt[1];
    block_ratios.push_back(dt[0] / dt[1]);
  }
  Overhead r;
  r.ratio = exec_s / plant_s;
  // The median over block pairs shrugs off a block that another process interrupted.
  std::nth_element(block_ratios.begin(), block_ratios.begin() + block_ratios.size() / 2,
                   block_ratios.end());
  r.ratio_block_median = block_ratios[block_ratios.size() / 2];
  r.executive_us = 1e6 * exec_s / static_cast<double>(ticks);
  r.plant_us = 1e6 * plant_s / static_cast<double>(ticks);
  r.plant_steps_per_tick = p.hardware.substeps();
  r.allocations = allocations;
  r.enabled = s.supervisor().state() == safety::SafetyState::kEnabled;
  return r;
}

nlohmann::ordered_json to_json(const Percentiles& p) {
  return {{"median", p.median}, {"p99", p.p99}};
}

nlohmann::ordered_json to_json(const TickTiming& t) {
  nlohmann::ordered_json j = {{"inner_ns", to_json(t.inner)},
                              {"outer_ns", to_json(t.outer)},
                              {"tick_ns", to_json(t.tick)}};
  if (t.inner_tick.samples > 0) j["inner_tick_ns"] = to_json(t.inner_tick);
  j["outer_every"] = t.every;
  j["enabled"] = t.enabled;
  return j;
}

void bench_rt(long ticks, bool json) {
  const TickTiming able = time_ticks(model::RobotKind::kAble, ticks);
  const TickTiming emu = time_ticks(model::RobotKind::kEmu, ticks);
  const Overhead o = measure_overhead(ticks);
  const long allocations = able.allocations + emu.allocations + o.allocations;
  if (json) {
    nlohmann::ordered_json out = {{"able", to_json(able)},
                                  {"emu", to_json(emu)},
                                  {"allocations_in_ticks", allocations},
                                  {"allocation_free", allocations == 0},
                                  {"executive_overhead_ratio", o.ratio},
                                  {"executive_overhead_ratio_block_median", o.ratio_block_median},
                                  {"executive_us_per_tick", o.executive_us},
                                  {"plant_us_per_tick", o.plant_us},
                                  {"plant_steps_per_tick", o.plant_steps_per_tick},
                                  {"lockstep_enabled", o.enabled},
                                  {"ticks", ticks}};
    std::cout << out.dump() << "\n";
    return;
  }
  const auto line = [](const char* name, const TickTiming& t) {
    std::printf("%s (outer tick every %llu): inner stage median %lld ns, p99 %lld ns; ticks with "
                "the outer tick median %lld ns, p99 %lld ns%s\n",
                name, static_cast<unsigned long long>(t.every), static_cast<long long>(t.inner.median),
                static_cast<long long>(t.inner.p99), static_cast<long long>(t.outer.median),
                static_cast<long long>(t.outer.p99), t.enabled ? "" : " (left Enabled!)");
  };
  std::printf("%ld ticks each, idle drive (controller, model and supervisor only)\n", ticks);
  line("ABLE", able);
  line("EMU ", emu);
  std::printf("allocations in the timed ticks: %ld (%s)\n", allocations,
              allocations == 0 ? "allocation-free" : "NOT allocation-free");
  std::printf("lockstep ABLE + arm: executive %.2f us/tick, plant alone %.2f us per %d steps, "
              "ratio %.3f (median over blocks %.3f)\n",
              o.executive_us, o.plant_us, o.plant_steps_per_tick, o.ratio, o.ratio_block_median);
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

  auto* rtc = bench->add_subcommand(
      "rt", "Executive tick times over a idle drive (inner stage; ticks with the outer tick), "
            "allocation count, and lockstep overhead over the plant alone (ABLE + arm)");
  static long rt_ticks = 20000;
  static bool rt_json = false;
  rtc->add_option("--ticks", rt_ticks, "ticks timed for each robot and for each side of the overhead")
      ->check(CLI::Range(1000L, 10000000L))
      ->capture_default_str();
  rtc->add_flag("--json", rt_json, "print JSON");
  rtc->callback([] { bench_rt(rt_ticks, rt_json); });
}

}  // namespace armrehab::app
