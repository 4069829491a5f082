#include "armrehab/hw/sim_canopen_link.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "armrehab/can/sdo.hpp"

namespace armrehab::hw {

std::vector<can::SimDriveParams> SimCanopenLink::drives(const CanopenConfig& c) {
  std::vector<can::SimDriveParams> d;
  for (const auto& j : c.joints) {
    can::SimDriveParams p;
    p.node = j.node;
    p.rated_torque = static_cast<std::uint32_t>(std::lround(j.rated_torque));
    d.push_back(p);
  }
  return d;
}

SimCanopenLink::SimCanopenLink(sim::Plant& plant, sim::ArmDriver* subject, const CanopenConfig& config,
                               rt::FaultInjector* faults)
    : plant_(plant), subject_(subject), config_(config), faults_(faults), network_(drives(config)) {
  const double ratio = config.sync_period / plant.dt();
  substeps_ = static_cast<int>(std::lround(ratio));
  if (substeps_ < 1 || std::abs(ratio - substeps_) > 1e-6) {
    throw std::invalid_argument("sim canopen: the SYNC period " + std::to_string(config.sync_period) +
                                " s is not a whole multiple of the plant step " + std::to_string(plant.dt()) + " s");
  }
  if (static_cast<int>(config.joints.size()) != plant.n_robot()) {
    throw std::invalid_argument("sim canopen: " + std::to_string(config.joints.size()) + " drives for a plant with " +
                                std::to_string(plant.n_robot()) + " joints");
  }
  const bool emu = plant.config().scene.robot == model::RobotKind::kEmu;
  enc0_ = emu ? VecN(plant.output().q_enc) : VecN::Zero(plant.n_robot());
  tau_ = VecN::Zero(plant.n_robot());
  ext_ = VecN::Zero(plant.n_robot());
  if (faults_) {
    for (int k = 0; k < faults_->size(); ++k) {
      const rt::Fault& f = faults_->at(k);
      if (f.type == rt::FaultType::kSdoAbort && f.joint < network_.size()) {
        network_.drive(f.joint).abort_write(0x6060, 0, can::sdo_abort::kDeviceState);
      }
    }
  }
  feedback();
}

void SimCanopenLink::feedback() {
  const sim::PlantOutput& out = plant_.output();
  const int n = plant_.n_robot();
  const bool pots = out.q_pot.size() >= n;
  // An encoder jump: the position actual jumps by kJump once, from the first SYNC sampled at or
  // after the fault, and keeps the offset (as on SimHardware).
  if (faults_) {
    if (const rt::Fault* f = faults_->active(rt::FaultType::kEncoderJump, out.t); f && f->joint < n) {
      if (faults_->fire_once(rt::FaultType::kEncoderJump, out.t)) {
        jump_joint_ = f->joint;
        jump_counts_ += std::round(rad_to_counts(config_.joints[f->joint], rt::kJump));
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    const JointDrive& j = config_.joints[i];
    double counts = std::round(rad_to_counts(j, out.q_enc[i] - enc0_[i]));
    if (i == jump_joint_) counts += jump_counts_;
    // A frozen encoder: the drive reports the position of the fault's start from then on.
    if (faults_) {
      if (const rt::Fault* f = faults_->active(rt::FaultType::kFrozenEncoder, out.t); f && f->joint == i) {
        if (!frozen_) frozen_counts_ = static_cast<std::int32_t>(counts);
        frozen_ = true;
        counts = frozen_counts_;
      }
    }
    const double vel = std::round(rad_to_counts(j, out.dq[i]));
    auto raw = [&](double q) {
      const double r = std::round(q / config_.pot_scale);
      return static_cast<std::int16_t>(std::clamp(r, -32768.0, 32767.0));
    };
    const std::int16_t a1 = pots ? raw(out.q_pot[i]) : 0;
    const std::int16_t a2 = pots && out.q_pot.size() > n + i ? raw(out.q_pot[n + i]) : 0;
    network_.drive(i).set_feedback(static_cast<std::int32_t>(counts), static_cast<std::int32_t>(vel), a1, a2);
  }
}

double SimCanopenLink::cuff_force() const {
  const sim::PlantOutput& out = plant_.output();
  double f = 0;
  for (int k = 0; k < out.n_cuffs; ++k) f = std::max(f, out.cuff[k].force.norm());
  return f;
}

void SimCanopenLink::idle(double dt) {
  offset_ += dt;
  network_.step(now());
}

void SimCanopenLink::cycle() {
  const double t = plant_.output().t;
  if (faults_) {
    if (const rt::Fault* f = faults_->active(rt::FaultType::kDriveFault, t)) {
      if (faults_->fire_once(rt::FaultType::kDriveFault, t) && f->joint < network_.size()) {
        network_.fault(f->joint, now(), 0x2310);  // continuous over-current
      }
    }
    if (const rt::Fault* f = faults_->active(rt::FaultType::kHeartbeatStop, t)) {
      if (f->joint < network_.size()) network_.drive(f->joint).stop_heartbeat();
    }
    if (const rt::Fault* f = faults_->active(rt::FaultType::kTpdoMissing, t)) {
      if (f->joint < network_.size()) network_.drive(f->joint).drop_tpdos(true);
    }
    // A dead actuator: the drive's motor delivers nothing from the SYNC at or after the fault.
    if (const rt::Fault* f = faults_->active(rt::FaultType::kDeadActuator, t)) {
      if (f->joint < network_.size()) network_.drive(f->joint).set_dead_motor(true);
    }
    // An external torque on the joint (a collision), which no drive reports, as on SimHardware.
    if (const rt::Fault* f = faults_->active(rt::FaultType::kExternalTorque, t)) {
      if (f->joint < plant_.n_robot() && plant_.external_torque()[f->joint] != rt::kExternalTorque) {
        ext_ = plant_.external_torque();  // sized at construction: no allocation
        ext_[f->joint] = rt::kExternalTorque;
        plant_.set_external_torque(ext_);
      }
    }
  }
  // 1. The drives take the master's frames: torques act, TPDOs leave.
  network_.step(now());
  // 2. The plant, one SYNC period with the drives' quantised torques.
  for (int i = 0; i < plant_.n_robot(); ++i) {
    tau_[i] = permille_to_nm(config_.joints[i], network_.drive(i).applied_torque());
  }
  for (int k = 0; k < substeps_; ++k) {
    const sim::Vec4 tau_arm = subject_ ? subject_->torque(plant_.output()) : sim::Vec4::Zero();
    plant_.step(tau_, tau_arm);
    if (has_tracker_) tracker_.observe(plant_.output().t, plant_.output().p_elbow);
  }
  // 3. The feedback the drives will sample at the next SYNC.
  feedback();
}

void SimCanopenLink::fit_elbow_tracker(const sim::TrackerParams& params) {
  if (!plant_.has_arm()) throw std::invalid_argument("sim canopen: an elbow tracker needs the arm in the scene");
  tracker_ = rt::ElbowSensor(params);
  has_tracker_ = true;
  tracker_.observe(plant_.output().t, plant_.output().p_elbow);
}

control::ExternalPoint SimCanopenLink::elbow() {
  return has_tracker_ ? tracker_.read(plant_.output().t, faults_) : control::ExternalPoint{};
}

}  // namespace armrehab::hw
