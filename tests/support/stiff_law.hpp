#pragma once
// The stiff joint PD of the residual tests (200 N m/rad, the AAN study's initial gain; 5 N m s/rad),
// as a session's controller: a law that pushes against a robot whose sensor stops following it.
#include <memory>

#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/protocol/session.hpp"

namespace armrehab::testing {

inline protocol::SessionParts stiff_law() {
  protocol::SessionParts parts;
  parts.controller = [](const model::RobotModel& robot) {
    control::JointImpedanceParams jp = control::transparent_params(robot.n);
    jp.kp = VecN::Constant(robot.n, 200.0);
    jp.kd = VecN::Constant(robot.n, 5.0);
    return std::make_unique<control::JointImpedanceController>(jp, "joint_impedance");
  };
  return parts;
}

}  // namespace armrehab::testing
