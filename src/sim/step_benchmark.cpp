#include "armrehab/sim/step_benchmark.hpp"

#include <chrono>
#include <algorithm>
#include <cstring>
#include <vector>

namespace armrehab::sim {

StepBenchmark benchmark_steps(const PlantConfig& config, const Vec4& q_arm, long steps,
                              long block_steps) {
  using Clock = std::chrono::steady_clock;
  Plant plant(config);
  plant.reset_aligned(q_arm);
  const mjModel* m = plant.model();
  model::MjDataPtr bare(mj_makeData(m));
  // The bare copy starts from the plant's initial state.
  std::vector<double> qpos0(plant.data()->qpos, plant.data()->qpos + m->nq);
  const VecN zero_robot = VecN::Zero(plant.n_robot());
  const Vec4 zero_arm = Vec4::Zero();
  double bare_s = 0, plant_s = 0;
  long done = 0;
  while (done < steps) {
    const long n = std::min(block_steps, steps - done);
    mj_resetData(m, bare.get());
    std::memcpy(bare->qpos, qpos0.data(), sizeof(double) * m->nq);
    const auto t0 = Clock::now();
    for (long i = 0; i < n; ++i) mj_step(m, bare.get());
    const auto t1 = Clock::now();
    plant.reset_aligned(q_arm);
    const auto t2 = Clock::now();
    for (long i = 0; i < n; ++i) plant.step(zero_robot, zero_arm);
    const auto t3 = Clock::now();
    bare_s += std::chrono::duration<double>(t1 - t0).count();
    plant_s += std::chrono::duration<double>(t3 - t2).count();
    done += n;
  }
  StepBenchmark r;
  r.scene = model::scene_file(config.scene);
  r.steps = steps;
  r.bare_us_per_step = 1e6 * bare_s / steps;
  r.plant_us_per_step = 1e6 * plant_s / steps;
  r.ratio = plant_s / bare_s;
  return r;
}

}  // namespace armrehab::sim
