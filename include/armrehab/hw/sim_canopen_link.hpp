#pragma once
// Simulated CiA 402 drives on the MuJoCo plant, behind the in-process bus: the CanopenLink of
// `--hardware canopen --bus sim`. One can::SimDrive per joint, configured by the master like a
// real one. Each cycle (after the master's RPDO1 and SYNC are on the bus):
//   1. the drives take the frames: the torque set-points act at the SYNC, the TPDOs leave with
//      the feedback sampled at the SYNC;
//   2. the plant steps one SYNC period with each drive's applied torque, quantised to per mille
//      (tau_i = permille_to_nm(drive i, m_i)), the subject acting at every plant step;
//   3. the drives' feedback for the next SYNC: encoder counts (incremental: zero at power-on),
//      potentiometers on the analogue inputs.
// So the controller sees the joints one SYNC period late, as on a real bus (docs/canopen.md).
// During start-up (idle) the bus clock runs and the plant stands still (the drives are off).
// Faults: drive_fault, heartbeat_stop, tpdo_missing at their times, on their joint's drive;
// sdo_abort makes that drive abort the write of 0x6060 (modes of operation) with 0x08000022.
// Sensor and actuator faults on the drives: frozen_encoder (the position actual held),
// encoder_jump (the position actual jumps by rt::kJump once and keeps the offset), dead_actuator
// (the drive's motor dead from the fault on: SimDrive::set_dead_motor), external_torque (on the
// plant, which no drive reports).

#include <vector>

#include "armrehab/can/sim_network.hpp"
#include "armrehab/hw/canopen_hardware.hpp"
#include "armrehab/rt/elbow_sensor.hpp"
#include "armrehab/sim/arm_driver.hpp"
#include "armrehab/sim/plant.hpp"

namespace armrehab::hw {

class SimCanopenLink final : public CanopenLink {
 public:
  // Throws std::invalid_argument when the SYNC period is not a whole multiple of the plant step
  // or the configuration does not match the plant's joints.
  SimCanopenLink(sim::Plant& plant, sim::ArmDriver* subject, const CanopenConfig& config,
                 rt::FaultInjector* faults);

  can::Bus& bus() override { return network_.master_port(); }
  double now() const override { return offset_ + plant_.output().t; }
  double sample_time() const override { return plant_.output().t; }
  void idle(double dt) override;
  void cycle() override;
  std::string name() const override { return "sim"; }
  // The plant's cuff sensors, as SimHardware reports them.
  double cuff_force() const override;
  // An elbow tracker on the plant's elbow, sampled at every plant step (allocates; before the
  // loop starts), with the tracker faults (rt/elbow_sensor.hpp).
  void fit_elbow_tracker(const sim::TrackerParams& params);
  control::ExternalPoint elbow() override;

  can::SimNetwork& network() { return network_; }
  const VecN& applied_torque() const { return tau_; }  // the drives' torque at the joints [N m]

 private:
  void feedback();
  static std::vector<can::SimDriveParams> drives(const CanopenConfig& c);

  sim::Plant& plant_;
  sim::ArmDriver* subject_;
  CanopenConfig config_;
  rt::FaultInjector* faults_;
  can::SimNetwork network_;
  int substeps_ = 1;
  double offset_ = 0;  // bus clock minus plant time [s]
  VecN enc0_;          // encoder reading at power-on [rad]
  VecN tau_;
  VecN ext_;  // external_torque: the plant's external torque [N m]
  // frozen_encoder: the joint's position actual held at its value at the fault (the drive's
  // velocity actual 0x606C is not on the bus: CanopenHardware differences the same counts).
  bool frozen_ = false;
  std::int32_t frozen_counts_ = 0;
  // encoder_jump: the offset added to the joint's position actual from the fault on [counts].
  int jump_joint_ = -1;
  double jump_counts_ = 0;
  bool has_tracker_ = false;
  rt::ElbowSensor tracker_;
};

}  // namespace armrehab::hw
