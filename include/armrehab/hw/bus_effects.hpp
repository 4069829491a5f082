#pragma once
// The CANopen path's effects on a control loop, each on its own, on top of SimHardware: for
// splitting a result's change over the bus into its causes (docs/canopen.md, "The EMU's loss
// over the bus, by cause"). Not a drive model (CanopenHardware on SimCanopenLink is that): each
// effect is the one named below and nothing else, so that turning them on one at a time measures
// each one's share.
//
// With drive configuration D (hw/drive_config.hpp; joint j: counts per revolution c_j, gear G_j,
// rated torque T_r,j) and period T:
//   rate:     SimHardware's inner tick becomes D's SYNC period (the EMU: 10 kHz -> 1 kHz);
//             the session applies it (protocol::SessionConfig::bus_effects).
//   delay:    read() returns the sample of the tick before: the drive samples its position at
//             the SYNC, the TPDO arrives during the period, the executive reads it one period on.
//   velocity: q_j = counts_to_rad(round(rad_to_counts(q_j))) in the drive's counts, and
//             dq_j = (q_j[k] - q_j[k-1]) / T, the backward difference of the counts over one
//             period (CanopenHardware's estimate) in place of the plant's filtered velocity.
//   quantise: tau_j = permille_to_nm(nm_to_permille(tau_j)): the per-mille step G_j T_r,j / 10^6,
//             clamped to the drive's maximum torque.
// read() and write() are real-time safe: the scratch is sized at construction.

#include <memory>
#include <string>

#include "armrehab/hw/drive_config.hpp"
#include "armrehab/rt/hardware_interface.hpp"

namespace armrehab::hw {

struct BusEffects {
  bool rate = false;
  bool delay = false;
  bool velocity = false;
  bool quantise = false;
  bool any() const { return rate || delay || velocity || quantise; }
  bool on_the_ticks() const { return delay || velocity || quantise; }  // the decorator's part
};

// "rate,delay,velocity,quantise" (any subset, comma-separated, or "all"; "" or "none" for none).
// Throws std::invalid_argument naming the unknown name and the allowed ones.
BusEffects parse_bus_effects(const std::string& list);
// The canonical list, in the order above ("none" when empty).
std::string to_string(const BusEffects& e);

class BusEffectsHardware final : public rt::HardwareInterface {
 public:
  // inner: the backend (its period is T); drives: one joint per inner joint.
  BusEffectsHardware(rt::HardwareInterface& inner, const CanopenConfig& drives, BusEffects effects);

  int n() const override { return inner_.n(); }
  bool absolute_encoders() const override { return inner_.absolute_encoders(); }
  rt::ReadStatus read(rt::HardwareState& state) override;
  void write(const VecN& tau) override;
  double period() const override { return inner_.period(); }
  void command_state(safety::SafetyState s) override { inner_.command_state(s); }
  rt::LifecycleResult startup() override { return inner_.startup(); }
  rt::LifecycleResult enable() override;
  rt::LifecycleResult disable() override { return inner_.disable(); }
  rt::LifecycleResult shutdown() override { return inner_.shutdown(); }

 private:
  rt::HardwareInterface& inner_;
  CanopenConfig drives_;
  BusEffects effects_;
  rt::HardwareState now_, before_;  // this tick's sample, and the one before (delay)
  VecN q_prev_, tau_;
  bool have_before_ = false, have_prev_ = false;
};

}  // namespace armrehab::hw
