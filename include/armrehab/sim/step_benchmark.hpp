#pragma once
// Cost of Plant::step against a bare mj_step on the same compiled scene, measured in one run with
// the two interleaved in blocks, so that machine noise hits both alike.

#include <string>

#include "armrehab/sim/plant.hpp"

namespace armrehab::sim {

struct StepBenchmark {
  std::string scene;        // models/ file
  long steps = 0;           // steps timed for each of the two
  double bare_us_per_step = 0;
  double plant_us_per_step = 0;
  double ratio = 0;         // plant / bare
};

// Starts both from the aligned rest posture q_arm and resets every block of block_steps.
StepBenchmark benchmark_steps(const PlantConfig& config, const Vec4& q_arm, long steps,
                              long block_steps = 2000);

}  // namespace armrehab::sim
