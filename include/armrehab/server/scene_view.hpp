#pragma once
// The 3D scene of the dashboard: the robot's and the arm's MJCF geoms, placed from telemetry.
//
// The robot's geoms come from its controller-side model (model::RobotModel) at the measured
// joints and passive wrist: what the robot itself knows. The arm is estimated as a real host
// would: on the ABLE the arm's joints are the exoskeleton's (joint-aligned); on the EMU the wrist
// is the EMU's and the elbow the external sensor's, turned into the arm's joints by inverse
// kinematics (the swivel angle that puts the elbow nearest the measured one; the lowest elbow when
// there is no sensor). Host side only: not real-time, guarded by its own mutex.

#include <array>
#include <mutex>
#include <string>
#include <vector>

#include "armrehab/model/chain_ik.hpp"
#include "armrehab/model/robot_model.hpp"
#include "armrehab/rt/executive.hpp"

namespace armrehab::server {

using Pose = std::array<double, 7>;  // position [m], quaternion (w, x, y, z), world frame

class SceneView {
 public:
  // Compiles the robot-only and arm-only models of the scene. Throws on a bad scene.
  SceneView(const model::SceneSpec& spec, model::RobotKind robot);
  // {"v":1,"robot":..,"geoms":[{"name","group","type","size","rgba"}],"shoulder","robot_origin"}
  const std::string& json() const { return json_; }
  // One pose per geom of json(), in its order.
  std::vector<Pose> poses(const rt::Telemetry& tm);
  // The arm's joints estimated from the telemetry [rad] (abduction, flexion, rotation, elbow).
  model::Vec4 arm_joints(const rt::Telemetry& tm);
  int size() const { return static_cast<int>(robot_geoms_.size() + arm_geoms_.size()); }

 private:
  void place(const model::RobotModel& m, model::RobotData& d, const std::vector<int>& geoms,
             std::vector<Pose>& out) const;

  model::RobotKind kind_;
  model::RobotModel robot_, arm_;
  model::RobotData robot_data_, arm_data_;
  model::ChainGeometry wrist_;  // the arm's shoulder-wrist chain
  std::vector<int> robot_geoms_, arm_geoms_;
  std::string json_;
  std::mutex mutex_;
};

}  // namespace armrehab::server
