#pragma once
// A simple virtual subject that holds a posture, optionally swinging one joint slowly:
//
//   tau_arm = e g_arm(q) + K (q_t(t) - q) + B (dq_t(t) - dq)
//
// g_arm the gravity torque of the subject's own arm (their internal model: model::RobotModel of
// the arm chain, not knowing the robot), e the effort fraction of that support, K [N m/rad] and
// B [N m s/rad] the postural stiffness and damping (the range of Shadmehr and Mussa-Ivaldi 1994
// for the shoulder and elbow is about 10-40 N m/rad), q_t = q0 + A sin(2 pi f t) e_j.
// It stands for the subject in sessions that are not studies; the studies' subjects come later.

#include "armrehab/model/robot_model.hpp"
#include "armrehab/sim/arm_driver.hpp"

namespace armrehab::human {

struct PostureSubjectParams {
  double effort = 1.0;       // e, in [0, 1.5]
  double stiffness = 15.0;   // K [N m/rad]
  double damping = 1.5;      // B [N m s/rad]
  int joint = 1;             // swinging joint (0..3), default shoulder flexion
  double amplitude = 0.0;    // A [rad]
  double frequency = 0.25;   // f [Hz]
};

class PostureSubject final : public sim::ArmDriver {
 public:
  // q0: the posture to hold [rad]; arm: the subject's own arm model. Throws on bad params.
  PostureSubject(const model::RobotModel& arm, const sim::Vec4& q0, const PostureSubjectParams& p);
  sim::Vec4 torque(const sim::PlantOutput& out) override;

 private:
  const model::RobotModel& arm_;
  model::RobotData data_;
  sim::Vec4 q0_;
  PostureSubjectParams p_;
  VecN q_;
};

}  // namespace armrehab::human
