#pragma once
// Arm-weight support on the EMU (seed 004, section IV): the robot's own compensation plus the
// least-norm wrist force that carries the subject's arm about the shoulder,
//
//   tau = u_comp(q, dq) + J_W(q)ᵀ F,   F = s · g · F_eq(S, E, W)   (control/arm_weight.hpp, eq. 3)
//
// with the posture from sensors: W the wrist centre from the EMU's kinematics (the splint holds
// the subject's wrist centre at the EMU's), E the elbow from an external sensor
// (ControlInput::elbow: a tracker or IMU, with noise and latency), S the shoulder centre from
// calibration, or, with shoulder_rhythm, the GH centre on the scapulohumeral rhythm: the
// calibrated centre at rest plus model::gh_offset of the humerus direction E - S,
//   S_{k+1} = S_0 + gh_offset(rhythm, q_h(E - S_k)),  S_0 = shoulder, 10 iterations,
// with q_h the abduction and flexion that point the humerus along E - S (the offset does not depend
// on q3, q4; each iterate contracts the error by about |d gh_offset / d q| / |SE|, under 0.2).
// s in [0, 1] is the support level, set by the host (parameter "support_level") and
// moved towards its target at most level_rate per second. g in [0, 1] is the posture gate:
//   - each tick the posture is checked: an elbow sample missing, older than max_age, not finite,
//     or segment lengths |SE|, |EW| off the subject's by more than length_tolerance, or the wrist
//     too close to the shoulder;
//   - on a bad posture g falls to 0 in fault_ramp_time and F keeps the direction and size of the
//     last good F_eq (a wrong posture never yields a force); a notice names the cause;
//   - when the posture is good again for recover_time, g rises back at level_rate;
//   - before the first sample after activation (the sensor's latency) F is zero: no notice.
// J_Wᵀ F is scaled down, keeping its direction, so that u_comp + J_Wᵀ F stays within the actuator
// limits; a notice ("support_saturated") reports when the requested force exceeds what the robot
// can give at that point, with the requested and the given magnitudes.
// No allocation, exception or I/O after configure().

#include <array>

#include "armrehab/control/arm_weight.hpp"
#include "armrehab/control/compensation.hpp"
#include "armrehab/control/controller.hpp"
#include "armrehab/model/shoulder_rhythm.hpp"

namespace armrehab::control {

struct ArmSupportParams {
  CompensationParams compensation;
  ArmWeightParams arm;            // masses and centres of mass (paper's arm by default)
  ArmLengths lengths;             // the subject's |SE| and |EW| [m]
  Vec3 shoulder = Vec3::Zero();   // calibrated shoulder centre (at rest with the rhythm), world [m]
  bool shoulder_rhythm = false;   // S moves on the rhythm below (the subject has a girdle)
  model::ShoulderRhythmParams rhythm;  // the regression the law assumes (validated when used)
  double support = 0.0;           // initial level s, in [0, 1]
  double level_rate = 0.5;        // [1/s], in (0, 10]
  double fault_ramp_time = 0.3;   // g from 1 to 0 [s], in (0, 5]
  double recover_time = 0.5;      // good posture needed before g rises again [s], in [0, 10]
  double length_tolerance = 0.04; // [m], in (0, 0.2]
  double max_age = 0.1;           // oldest usable elbow sample [s], in (0, 1]
};

// Throws std::invalid_argument naming the field, the value and the allowed range.
void validate(const ArmSupportParams& params);

// The GH centre S on the rhythm for the elbow at E, with S0 the centre at rest (world [m]): the
// fixed-point iteration above. No allocation, no exception.
Vec3 shoulder_on_rhythm(const model::ShoulderRhythm& rhythm, const Vec3& S0, const Vec3& E);

class ArmSupport final : public Controller {
 public:
  explicit ArmSupport(const ArmSupportParams& params);
  const char* name() const override { return "arm_support"; }
  // The EMU only (needs the wrist centre and the passive wrist); throws otherwise.
  void configure(const model::RobotModel& robot) override;
  void activate(const ControlInput& in) override;
  ControlStatus update(const ControlInput& in, VecN& tau) override;
  void deactivate() override;
  const VecN& compensation() const override { return u_; }
  const VecN& kp() const override { return zero_; }
  const VecN& kd() const override { return zero_; }
  // One parameter: "support_level" in [0, 1], the target of s.
  int parameter_count() const override { return 1; }
  ParameterSpec parameter(int i) const override;
  bool set_parameter(int i, double value) override;
  bool pop_notice(ControllerNotice& notice) override;

  // The state after the last update.
  double level() const { return s_; }          // s
  double gate() const { return gate_; }        // g
  const Vec3& force() const { return force_; } // F applied, after saturation [N]
  const Vec3& requested_force() const { return requested_; }  // s g F_eq [N]
  const Vec3& shoulder() const { return shoulder_; }  // S used in the last update [m]
  PostureStatus posture() const { return posture_; }
  bool saturated() const { return saturated_; }
  long notices_dropped() const { return dropped_; }

 private:
  void notify(double t, const char* what, double value, double limit);

  ArmSupportParams p_;
  model::ShoulderRhythm rhythm_;  // derived from p_.rhythm when p_.shoulder_rhythm
  Vec3 shoulder_ = Vec3::Zero();
  // The elbow sample shoulder_ was placed for: the sensor's samples come at its rate (100 Hz), far
  // below the loop's, and S depends on E alone, so S is solved again only for a new sample.
  Vec3 shoulder_for_ = Vec3::Zero();
  bool shoulder_solved_ = false;
  Compensation comp_;
  const model::RobotModel* robot_ = nullptr;
  VecN u_, zero_, q_last_, tau_support_;
  Vec3 force_ = Vec3::Zero(), requested_ = Vec3::Zero(), last_good_ = Vec3::Zero();
  double s_ = 0, s_target_ = 0, gate_ = 0, good_for_ = 0, t_last_ = 0;
  bool active_ = false, have_t_ = false, saturated_ = false;
  bool have_good_ = false;          // a good posture seen since activation
  bool posture_ok_ = true;          // the last verdict (good until a tick says otherwise)
  PostureStatus posture_ = PostureStatus::kOk;
  const char* last_bad_ = "";
  // Notices, same thread as update(); the oldest is dropped when full.
  std::array<ControllerNotice, 32> notices_{};
  size_t head_ = 0, count_ = 0;
  long dropped_ = 0;
};

}  // namespace armrehab::control
