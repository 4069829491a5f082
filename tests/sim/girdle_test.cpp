// The plant with the shoulder girdle, and the fixed shoulder kept as it was.

#include <cmath>

#include <gtest/gtest.h>

#include "alloc_counter.hpp"

#include "armrehab/model/robot_model.hpp"
#include "armrehab/model/shoulder_rhythm.hpp"
#include "armrehab/sim/plant.hpp"

namespace armrehab::sim {
namespace {

PlantConfig able_arm(model::ShoulderModel shoulder) {
  PlantConfig c;
  c.scene = model::make_scene(model::RobotKind::kAble, true, model::anthropometrics(75, 1.75));
  c.scene.timestep = 2e-4;
  c.scene.shoulder = shoulder;
  return c;
}

// 500 steps of constant torques from one posture.
void run_small(Plant& plant) {
  plant.reset_aligned(Vec4(0.3, 0.5, 0.2, 0.8));
  VecN tr(4);
  tr << 1.0, -0.5, 0.3, 0.2;
  for (int k = 0; k < 500; ++k) ASSERT_EQ(plant.step(tr, Vec4(2.0, 3.0, -0.5, 1.0)), StepStatus::kOk);
}

TEST(FixedShoulder, ReproducesTheModelBeforeTheGirdleBitForBit) {
  // The numbers printed by this run on the commit before the girdle existed (ec90068).
  const PlantConfig c = able_arm(model::ShoulderModel::kFixed);
  Plant plant(c);
  run_small(plant);
  const double arm[4] = {0.24035905032828928, 0.46712721989879713, 0.16625015901023857, 0.73032384587719268};
  const double able[4] = {0.22541480438405448, 0.46100794903743841, 0.14112717247030532, 0.74051952679369659};
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(plant.output().q_arm[i], arm[i]) << i;
    EXPECT_EQ(plant.output().q_true[i], able[i]) << i;
  }
  const model::RobotModel m = model::build_robot_model(model::ChainKind::kArm, c.scene);
  EXPECT_FALSE(m.has_girdle);
  EXPECT_EQ(m.mj->nq, 4);
  model::RobotData d = model::make_data(m);
  VecN q(4);
  q << 0.3, 0.5, 0.2, 0.8;
  model::set_configuration(m, d, q);
  // MuJoCo's RNE gave these bits; gravity() now sums the subtrees (models.md), the same to rounding.
  const double g[4] = {1.9680355356775328, 6.3355403429645483, -0.77637059267052555, 2.4830301851541154};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(model::gravity(m, d)[i], g[i], 1e-14 * 8) << i;
}

TEST(Girdle, PlantAndInternalModelPlaceTheGhCentreIdentically) {
  const PlantConfig c = able_arm(model::ShoulderModel::kRhythm);
  Plant plant(c);
  const model::RobotModel m = model::build_robot_model(model::ChainKind::kArm, c.scene);
  model::RobotData d = model::make_data(m);
  const model::ShoulderRhythm r = model::make_shoulder_rhythm(c.scene.rhythm);
  const Vec4 q0(0.6, 0.7, 0.2, 1.0);
  plant.reset_aligned(q0);
  model::set_configuration(m, d, VecN(q0));
  EXPECT_NEAR((plant.output().p_shoulder - model::frame_position(m, d, m.site_shoulder)).norm(), 0, 1e-12);
  EXPECT_NEAR((plant.output().p_wrist - model::frame_position(m, d, m.site_wrist)).norm(), 0, 1e-12);
  EXPECT_GT(plant.output().p_shoulder.norm(), 0.005);  // the centre has moved from rest
  // While the arm moves, the servo keeps the plant's GH centre on the rhythm of its posture.
  VecN tr = VecN::Zero(4);
  double worst = 0;
  for (int k = 0; k < 2500; ++k) {
    const Vec4 tau(4.0 * std::sin(2e-3 * k), 5.0, 0.5, 1.5);
    const Vec4 q = plant.output().q_arm;  // p_shoulder reports the start of the step
    ASSERT_EQ(plant.step(tr, tau), StepStatus::kOk);
    model::set_configuration(m, d, VecN(q));
    const Vec3 gh_model = model::frame_position(m, d, m.site_shoulder);
    ASSERT_NEAR((gh_model - model::gh_offset(r, q)).norm(), 0, 1e-12);
    worst = std::max(worst, (plant.output().p_shoulder - gh_model).norm());
  }
  EXPECT_LT(worst, 5e-4) << "GH tracking error [m]";
  EXPECT_GT((plant.output().q_arm - q0).norm(), 0.05);  // the arm did move
}

TEST(Girdle, PlantStepWithTheGirdleDoesNotAllocate) {
  Plant plant(able_arm(model::ShoulderModel::kRhythm));
  plant.reset_aligned(Vec4(0.6, 0.7, 0.2, 1.0));
  const VecN tr = VecN::Zero(4);
  const Vec4 tau(1.0, 2.0, 0.1, 0.5);
  plant.step(tr, tau);
  long allocations = 0;
  {
    armrehab::testing::AllocationScope scope;
    for (int k = 0; k < 200; ++k) plant.step(tr, tau);
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0);
}

}  // namespace
}  // namespace armrehab::sim
