#pragma once
// The boundary between the controller and a robot. Controllers never see what is behind it.
//
// SimHardware (sim_hardware.hpp) puts the simulated plant here. A real driver implements the
// same two calls; for a CANopen CiA-402 drive in cyclic synchronous torque mode, read() maps the
// TxPDO (position actual value, velocity actual value, torque actual value, statusword) into
// HardwareState, and write() the target torque into the RxPDO with the controlword kept in
// "operation enabled"; the SYNC period is the inner tick. Potentiometers and cuff sensors come
// from the drive's analogue inputs or a separate acquisition card. See docs/safety.md.

#include <cstdint>

#include "armrehab/control/controller.hpp"
#include "armrehab/model/types.hpp"

namespace armrehab::rt {

struct HardwareState {
  double t = 0;              // time stamp of the sample [s]
  std::uint64_t sample = 0;  // advances with every new sample
  VecN q;                    // encoder joint angles, incremental [rad] (n)
  VecN dq;                   // joint velocity estimate [rad/s] (n)
  VecN q_pot;                // absolute potentiometers on the actuated axes [rad] (n, or 0)
  VecN q_passive;            // measured passive joints (EMU wrist) [rad] (3, or 0)
  VecN tau_measured;         // torque the drives report applying [N m] (n)
  double cuff_force = 0;     // largest cuff interaction force magnitude [N]
  control::ExternalPoint elbow;  // the subject's elbow from an external sensor, if fitted
};

enum class ReadStatus { kOk, kTimeout };

class HardwareInterface {
 public:
  virtual ~HardwareInterface() = default;
  virtual int n() const = 0;
  // True when the encoders are absolute or already homed (no potentiometer homing needed).
  virtual bool absolute_encoders() const = 0;
  // Real-time safe: the latest sample, or kTimeout when none arrived in time.
  virtual ReadStatus read(HardwareState& state) = 0;
  // Real-time safe: joint torques for the next period [N m] (n).
  virtual void write(const VecN& tau) = 0;
};

}  // namespace armrehab::rt
