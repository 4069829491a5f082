#include "armrehab/human/posture_subject.hpp"

#include <cmath>
#include <stdexcept>

namespace armrehab::human {

PostureSubject::PostureSubject(const model::RobotModel& arm, const sim::Vec4& q0,
                               const PostureSubjectParams& p)
    : arm_(arm), q0_(q0), p_(p) {
  if (arm.kind != model::ChainKind::kArm) throw std::invalid_argument("subject: needs the arm model");
  if (!(p.effort >= 0 && p.effort <= 1.5) || !(p.stiffness >= 0 && p.stiffness <= 200) ||
      !(p.damping >= 0 && p.damping <= 20) || p.joint < 0 || p.joint > 3 ||
      !std::isfinite(p.amplitude) || !(p.frequency >= 0 && p.frequency <= 5)) {
    throw std::invalid_argument(
        "subject: effort in [0, 1.5], stiffness in [0, 200] N m/rad, damping in [0, 20] N m s/rad, "
        "joint in 0..3, frequency in [0, 5] Hz");
  }
  data_ = model::make_data(arm);
  q_ = VecN::Zero(4);
}

sim::Vec4 PostureSubject::torque(const sim::PlantOutput& out) {
  // Target posture and its rate.
  sim::Vec4 qt = q0_, dqt = sim::Vec4::Zero();
  const double w = 2.0 * kPi * p_.frequency;
  qt[p_.joint] += p_.amplitude * std::sin(w * out.t);
  dqt[p_.joint] = p_.amplitude * w * std::cos(w * out.t);
  // Own-arm gravity support from the internal model, then the postural impedance.
  q_ = out.q_arm;
  const VecN& g = model::gravity_at(arm_, data_, q_);
  sim::Vec4 tau;
  for (int i = 0; i < 4; ++i) {
    tau[i] = p_.effort * g[i] + p_.stiffness * (qt[i] - out.q_arm[i]) +
             p_.damping * (dqt[i] - out.dq_arm[i]);
  }
  return tau;
}

}  // namespace armrehab::human
