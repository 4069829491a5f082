// The dashboard's 3D scene: the geoms of the MJCF, placed from telemetry, against the simulated
// plant's own geometry (MuJoCo's forward kinematics of the full scene).
#include "armrehab/server/scene_view.hpp"

#include <gtest/gtest.h>

#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "armrehab/sim/plant.hpp"

namespace armrehab::server {
namespace {

rt::Telemetry telemetry_of(const sim::Plant& plant, bool with_elbow) {
  const sim::PlantOutput& o = plant.output();
  rt::Telemetry tm;
  tm.n = plant.n_robot();
  for (int i = 0; i < tm.n; ++i) tm.q[i] = o.q_true[i];
  for (int k = 0; k < 3; ++k) {
    tm.p_ee[k] = o.p_ee[k];
    tm.q_passive[k] = o.q_wrist[k];
    tm.elbow[k] = o.p_elbow[k];
  }
  tm.elbow_valid = with_elbow;
  return tm;
}

TEST(SceneView, EmuArmEstimateMatchesThePlantsArm) {
  const model::SceneSpec spec = model::make_scene(model::RobotKind::kEmu, true, model::anthropometrics(75, 1.75));
  sim::PlantConfig pc;
  pc.scene = spec;
  sim::Plant plant(pc);
  const model::Vec4 q_arm(0.2, 0.5, 0.3, 1.1);
  plant.reset_aligned(q_arm);
  SceneView view(spec, model::RobotKind::kEmu);
  const nlohmann::json j = nlohmann::json::parse(view.json());
  ASSERT_EQ(static_cast<int>(j["geoms"].size()), view.size());
  EXPECT_EQ(j["robot"], "emu");
  int arm = 0;
  for (const auto& g : j["geoms"]) arm += g["group"] == "arm";
  EXPECT_GE(arm, 2);
  // With the elbow sensor: the arm's joints from the EMU's wrist and the measured elbow.
  const model::Vec4 est = view.arm_joints(telemetry_of(plant, true));
  EXPECT_NEAR((est - q_arm).norm(), 0.0, 5e-3) << est.transpose();
  const auto poses = view.poses(telemetry_of(plant, true));
  ASSERT_EQ(static_cast<int>(poses.size()), view.size());
  for (const auto& p : poses) {
    EXPECT_NEAR(p[3] * p[3] + p[4] * p[4] + p[5] * p[5] + p[6] * p[6], 1.0, 1e-9);  // unit quaternion
  }
  // The arm's last geom (the hand) sits where the plant's is: same MJCF, same posture.
  const mjModel* m = plant.model();
  const int hand = mj_name2id(m, mjOBJ_BODY, "arm_hand");
  ASSERT_GE(hand, 0);
  int hand_geom = -1;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == hand) hand_geom = g;
  ASSERT_GE(hand_geom, 0);
  const Vec3 truth(plant.data()->geom_xpos + 3 * hand_geom);
  const Vec3 drawn(poses.back()[0], poses.back()[1], poses.back()[2]);
  EXPECT_NEAR((truth - drawn).norm(), 0.0, 2e-3);
}

TEST(SceneView, AbleArmFollowsTheExoskeletonsJoints) {
  const model::SceneSpec spec = model::make_scene(model::RobotKind::kAble, true, model::anthropometrics(70, 1.70));
  sim::PlantConfig pc;
  pc.scene = spec;
  sim::Plant plant(pc);
  const model::Vec4 q_arm(0.3, 0.6, 0.1, 0.9);
  plant.reset_aligned(q_arm);
  SceneView view(spec, model::RobotKind::kAble);
  EXPECT_NEAR((view.arm_joints(telemetry_of(plant, false)) - q_arm).norm(), 0.0, 1e-12);
  // Every robot geom at the plant's geom of the same body (same MJCF, so the same order).
  const auto poses = view.poses(telemetry_of(plant, false));
  const nlohmann::json j = nlohmann::json::parse(view.json());
  const mjModel* m = plant.model();
  std::map<std::string, int> seen;
  int compared = 0;
  for (size_t i = 0; i < j["geoms"].size(); ++i) {
    if (j["geoms"][i]["group"] != "robot") continue;
    const std::string body = j["geoms"][i]["body"];
    const int b = mj_name2id(m, mjOBJ_BODY, body.c_str());
    ASSERT_GE(b, 0) << body;
    int nth = seen[body]++, g = -1;
    for (int k = 0; k < m->ngeom && g < 0; ++k) {
      if (m->geom_bodyid[k] == b && m->geom_rgba[4 * k + 3] > 0 && nth-- == 0) g = k;
    }
    ASSERT_GE(g, 0) << body;
    const Vec3 truth(plant.data()->geom_xpos + 3 * g);
    EXPECT_NEAR((truth - Vec3(poses[i][0], poses[i][1], poses[i][2])).norm(), 0.0, 1e-9) << body;
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

}  // namespace
}  // namespace armrehab::server
