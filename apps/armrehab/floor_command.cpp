// armrehab bench floor: a study's wall time against its physics floor, and where the rest goes.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "armrehab/model/model_cache.hpp"
#include "armrehab/protocol/study_plan.hpp"
#include "armrehab/sim/work_tally.hpp"
#include "armrehab/store/study_sink.hpp"
#include "commands.hpp"

#ifndef ARMREHAB_VERSION
#define ARMREHAB_VERSION "unknown"
#endif

namespace armrehab::app {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t ns_since(Clock::time_point t0) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
}

// The study sink, timing each call.
class TimedSink final : public protocol::ResultSink {
 public:
  explicit TimedSink(protocol::ResultSink& inner) : inner_(inner) {}
  std::vector<int> open_job(const protocol::Job& job) override { return inner_.open_job(job); }
  std::optional<protocol::GainState> resume_gains(const protocol::Job& job) override {
    return inner_.resume_gains(job);
  }
  void commit(const protocol::Job& job, const protocol::TrialOutput& trial) override {
    const auto t0 = Clock::now();
    inner_.commit(job, trial);
    commit_ns.fetch_add(ns_since(t0));
  }
  std::atomic<std::int64_t> commit_ns{0};

 private:
  protocol::ResultSink& inner_;
};

// Bare mj_step on one compiled scene, from its reference posture, reset every block, on `threads`
// threads at once, each with its own mjData: the cost of a step when as many steps run side by
// side as the study ran workers (the cores share caches and memory) [us/step, mean over threads].
double bare_us_per_step(const mjModel* m, long steps, int threads) {
  const long block = 2000;
  const long blocks = (steps + block - 1) / block;
  std::vector<double> seconds(static_cast<size_t>(threads), 0.0);
  std::atomic<int> ready{0};
  auto stepper = [&](int k) {
    model::MjDataPtr d(mj_makeData(m));
    ready.fetch_add(1);
    while (ready.load() < threads) std::this_thread::yield();  // start together
    double s = 0;
    for (long b = 0; b < blocks; ++b) {
      mj_resetData(m, d.get());
      const auto t0 = Clock::now();
      for (long i = 0; i < block; ++i) mj_step(m, d.get());
      s += 1e-9 * static_cast<double>(ns_since(t0));
    }
    seconds[static_cast<size_t>(k)] = s;
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k) pool.emplace_back(stepper, k);
  stepper(0);
  for (auto& t : pool) t.join();
  double s = 0;
  for (double v : seconds) s += v;
  return 1e6 * s / static_cast<double>(threads) / static_cast<double>(blocks * block);
}

struct FloorOptions {
  std::string study;
  protocol::StudyPlanOptions plan;
  int workers = 0;
  long bare_steps = 50000;
  bool json = false;
};

void bench_floor(const FloorOptions& o) {
  const protocol::StudyPlan plan = protocol::plan_study(o.study, o.plan);
  const int workers = o.workers > 0 ? o.workers : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const std::filesystem::path db = std::filesystem::temp_directory_path() /
                                   ("armrehab_floor_" + std::to_string(::getpid()) + ".db");
  std::filesystem::remove(db);

  // The run, into a temporary store, with the job function and the sink timed.
  model::ModelCache& cache = model::ModelCache::shared();
  cache.clear();
  cache.reset_stats();
  sim::reset_work_totals();
  std::atomic<std::int64_t> busy_ns{0};
  protocol::RunReport run;
  {
    store::StudyStore st(db.string());
    store::StudySink study_sink(st, {plan.name, plan.config_yaml, ARMREHAB_VERSION, plan.subjects});
    TimedSink sink(study_sink);
    const protocol::JobFunction timed = [&](const protocol::Job& job, protocol::JobContext& ctx) {
      const auto t0 = Clock::now();
      plan.job(job, ctx);
      busy_ns.fetch_add(ns_since(t0));
    };
    protocol::RunnerOptions ro;
    ro.workers = workers;
    ro.progress = !o.json;
    run = protocol::run_jobs(plan.jobs, timed, sink, ro);
    const sim::WorkTotals w = sim::work_totals();
    const model::ModelCacheStats cs = cache.stats();
    const double store_s = 1e-9 * static_cast<double>(sink.commit_ns.load());

    // Bare mj_step on the scenes the plants ran, averaged over the compiled models of each: on as
    // many threads at once as the study ran workers (the floor), and on one thread alone.
    const int used = std::min<int>(workers, static_cast<int>(plan.jobs.size()));
    std::map<std::string, std::vector<std::pair<double, double>>> bare_by_scene;
    for (const auto& [file, m] : cache.snapshot()) {
      const int slot = sim::scene_slot(file);
      if (slot == sim::kSceneSlots - 1 || w.steps_by_scene[slot] == 0) continue;
      if (bare_by_scene[file].size() >= 3) continue;  // three subjects' models are enough
      // Five rounds, each timed with all threads and then with one, and the median of each: a
      // burst of other load on the machine moves one round, not the result.
      constexpr int kRounds = 5;
      std::array<double, kRounds> together{}, alone{};
      for (int r = 0; r < kRounds; ++r) {
        together[r] = bare_us_per_step(m.get(), o.bare_steps / kRounds, used);
        alone[r] = used > 1 ? bare_us_per_step(m.get(), o.bare_steps / kRounds, 1) : together[r];
      }
      std::sort(together.begin(), together.end());
      std::sort(alone.begin(), alone.end());
      bare_by_scene[file].emplace_back(together[kRounds / 2], alone[kRounds / 2]);
    }
    double physics_s = 0, physics_alone_s = 0;  // plant steps x bare cost, summed over scenes [s]
    nlohmann::ordered_json scenes = nlohmann::ordered_json::object();
    for (int slot = 0; slot < sim::kSceneSlots; ++slot) {
      const long n = w.steps_by_scene[slot];
      if (n == 0) continue;
      const std::string file = sim::scene_slot_name(slot);
      const auto it = bare_by_scene.find(file);
      if (it == bare_by_scene.end()) throw std::runtime_error("bench floor: no compiled model of " + file + " to step");
      double us = 0, us_alone = 0;
      for (const auto& [together, alone] : it->second) {
        us += together;
        us_alone += alone;
      }
      us /= static_cast<double>(it->second.size());
      us_alone /= static_cast<double>(it->second.size());
      physics_s += 1e-6 * us * static_cast<double>(n);
      physics_alone_s += 1e-6 * us_alone * static_cast<double>(n);
      scenes[file] = {{"plant_steps", n}, {"bare_us_per_step", us}, {"bare_alone_us_per_step", us_alone}};
    }
    const auto per_step_us = [&](double s) {
      return w.plant_steps > 0 ? 1e6 * s / static_cast<double>(w.plant_steps) : 0.0;
    };
    const double floor_s = physics_s / used;
    const double busy_s = 1e-9 * static_cast<double>(busy_ns.load());
    const double compile_s = cs.compile_s + cs.copy_s;
    const double subject_s = w.driver_s();
    const double setup_s = w.subject_setup_s;
    const double mujoco_s = w.mujoco_s();              // the plants' own mj_step1 + mj_step2, sampled
    const double plant_models_s = w.plant_models_s();  // cuffs, girdle, inputs, sensors, sampled
    // The rest of the workers' busy time: executive, controller, safety, the study's own set-up
    // and metrics.
    const double rest_s = busy_s - mujoco_s - plant_models_s - compile_s - subject_s - setup_s - store_s;
    const double idle_s = run.wall_s * used - busy_s;
    const double ratio_alone = run.wall_s * used / physics_alone_s;
    const double ratio_in_study = mujoco_s > 0 ? run.wall_s * used / mujoco_s : 0.0;
    const double ratio_models = (mujoco_s + plant_models_s + subject_s + setup_s) / physics_s;

    nlohmann::ordered_json out;
    out["study"] = plan.name;
    out["workers"] = used;
    out["jobs"] = plan.jobs.size();
    out["trials"] = run.trials_done;
    out["plant_steps"] = w.plant_steps;
    out["bare_us_per_step"] = per_step_us(physics_s);
    out["bare_threads"] = used;
    out["floor_s"] = floor_s;
    out["wall_s"] = run.wall_s;
    out["ratio"] = run.wall_s / floor_s;
    // The same bare step timed on one thread alone, the other cores idle.
    out["bare_alone_us_per_step"] = per_step_us(physics_alone_s);
    out["ratio_alone"] = ratio_alone;
    // The plants' MuJoCo step as timed inside the study, and the wall over it.
    out["in_study_us_per_step"] = per_step_us(mujoco_s);
    out["ratio_in_study"] = ratio_in_study;
    // The ratio with the executive, controller, safety, store, compile and the study's set-up at
    // no cost: the plants' MuJoCo steps, their own models and the subjects, over the floor.
    out["ratio_models_only"] = ratio_models;
    out["scenes"] = scenes;
    // Seconds summed over the workers (wall_s x workers = busy + idle).
    out["profile_worker_s"] = {{"physics_bare", physics_s},
                               {"physics_in_study_excess", mujoco_s - physics_s},
                               {"plant_models", plant_models_s},
                               {"subject", subject_s},
                               {"subject_setup", setup_s},
                               {"compile", compile_s},
                               {"store", store_s},
                               {"executive_and_rest", rest_s},
                               {"idle", idle_s}};
    out["model_cache"] = {{"hits", cs.hits}, {"misses", cs.misses}, {"compile_s", cs.compile_s},
                          {"copy_s", cs.copy_s}};
    out["errors"] = run.errors;
    if (o.json) {
      std::cout << out.dump(2) << "\n";
    } else {
      std::printf("%s on %d workers: %ld trials, %ld plant steps at %.3f us bare (%d at once): floor %.2f s, "
                  "wall %.2f s, ratio %.3f\n",
                  plan.name.c_str(), used, run.trials_done, w.plant_steps, per_step_us(physics_s), used, floor_s,
                  run.wall_s, run.wall_s / floor_s);
      std::printf("  bare step alone %.3f us: ratio %.3f; in the study %.3f us: ratio %.3f; models only: %.3f\n",
                  per_step_us(physics_alone_s), ratio_alone, per_step_us(mujoco_s), ratio_in_study, ratio_models);
      std::printf("  worker seconds: physics %.2f (%+.2f in the study), plant models %.2f, subject %.2f (set-up %.2f), "
                  "compile %.2f, store %.2f, executive and rest %.2f, idle %.2f\n",
                  physics_s, mujoco_s - physics_s, plant_models_s, subject_s, setup_s, compile_s, store_s, rest_s,
                  idle_s);
    }
  }
  std::filesystem::remove(db);
  std::filesystem::remove(db.string() + "-wal");
  std::filesystem::remove(db.string() + "-shm");
  if (!run.errors.empty()) throw std::runtime_error("bench floor: " + run.errors.front());
}

}  // namespace

void register_floor_command(CLI::App& app) {
  CLI::App* bench = app.get_subcommand("bench");
  auto* c = bench->add_subcommand("floor", "A study's wall time against its physics floor (plant steps x bare mj_step)");
  static FloorOptions o;
  std::string names;
  for (const auto& n : protocol::study_names()) names += (names.empty() ? "" : ", ") + n;
  c->add_option("--study", o.study, "study: " + names)->required();
  c->add_option("--config", o.plan.config, "study YAML (default: the built-in one)");
  c->add_option("--subjects", o.plan.subjects, "number of subjects (default: the configuration's)")
      ->check(CLI::Range(1, 100));
  c->add_option("--repetitions", o.plan.repetitions, "transparency: repetitions per target")
      ->check(CLI::Range(1, 100));
  c->add_option("--workers", o.workers, "worker threads (default: the number of cores)")
      ->check(CLI::Range(0, 256));
  c->add_option("--bare-steps", o.bare_steps, "bare mj_step steps per scene model and thread, in 5 rounds (default 50000)")
      ->check(CLI::Range(10000L, 10000000L));
  c->add_flag("--json", o.json, "JSON output");
  c->callback([] { bench_floor(o); });
}

}  // namespace armrehab::app
