#include "armrehab/sim/work_tally.hpp"

#include <gtest/gtest.h>

#include "armrehab/sim/plant.hpp"

namespace armrehab::sim {
namespace {

TEST(WorkTally, TimesOneStepInSixtyThreeAndScalesTheSamplesToEveryStep) {
  reset_work_totals();
  const long steps = 10 * WorkTally::kSampleEvery + 5;
  long timed = 0;
  {
    WorkTally tally;
    for (long i = 0; i < steps; ++i) {
      if (!tally.count_step()) continue;
      ++timed;
      tally.add_step_sample(4000, 1000);  // 4 us MuJoCo, 1 us models
    }
  }
  // 63 does not divide 10: the samples visit every phase of a 10-step outer tick.
  EXPECT_NE(WorkTally::kSampleEvery % 10, 0);
  EXPECT_EQ(timed, 10);
  const WorkTotals t = work_totals();
  EXPECT_EQ(t.plant_steps, steps);
  EXPECT_EQ(t.step_samples, 10);
  EXPECT_DOUBLE_EQ(t.mujoco_sampled_s, 10 * 4e-6);
  // The sampled means times the steps: 4 us and 1 us per step.
  EXPECT_NEAR(t.mujoco_s(), 4e-6 * static_cast<double>(steps), 1e-15);
  EXPECT_NEAR(t.plant_models_s(), 1e-6 * static_cast<double>(steps), 1e-15);
  reset_work_totals();
  EXPECT_EQ(work_totals().step_samples, 0);
  EXPECT_EQ(work_totals().mujoco_s(), 0.0);
}

TEST(WorkTally, APlantTimesItsStepsAndAddsThemWhenItEnds) {
  reset_work_totals();
  const long steps = 5 * WorkTally::kSampleEvery;
  {
    PlantConfig c;
    c.scene = model::make_scene(model::RobotKind::kAble, true, model::anthropometrics(75, 1.75));
    Plant plant(c);
    const VecN zero = VecN::Zero(plant.n_robot());
    for (long i = 0; i < steps; ++i) plant.step(zero, Vec4::Zero());
    EXPECT_EQ(work_totals().plant_steps, 0);  // added at the plant's end, not per step
  }
  const WorkTotals t = work_totals();
  EXPECT_EQ(t.plant_steps, steps);
  EXPECT_EQ(t.step_samples, 5);
  EXPECT_GT(t.mujoco_sampled_s, 0.0);
  EXPECT_GT(t.models_sampled_s, 0.0);
  reset_work_totals();
}

}  // namespace
}  // namespace armrehab::sim
