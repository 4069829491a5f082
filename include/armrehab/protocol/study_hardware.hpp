#pragma once
// The hardware every session of a study runs on (docs/canopen.md, "Studies over the bus"):
// SimHardware on the plant, or CiA 402 drives over CANopen on simulated drives behind the
// in-process bus. One value per study, set once after loading, the same for every study.

#include <string>

namespace armrehab::protocol {

struct SessionConfig;  // protocol/session.hpp

struct StudyHardware {
  std::string hardware = "sim";  // sim | canopen (SessionConfig::hardware)
  std::string bus = "sim";       // canopen: sim only in a study (SessionConfig::bus)
  // hardware sim: the CANopen path's effects on SimHardware, for splitting a change over the bus
  // into its causes (SessionConfig::bus_effects, "rate,delay,velocity,quantise"; empty: none).
  std::string bus_effects;
};

// Throws std::invalid_argument in one line naming the field: hardware not sim or canopen; a bus
// other than sim (a study's subject and plant are simulated, so its drives must be too: a real
// bus is for `armrehab run` and `serve`); --bus with hardware sim; bus_effects not a list of
// rate, delay, velocity, quantise, or given with hardware canopen.
void validate(const StudyHardware& hardware);

// The store's identity of the hardware: "sim", "canopen, bus sim", or with bus effects e.g.
// "sim, bus effects rate,delay". A study store is resumed
// only with the same (store::StudyInfo::hardware).
std::string identity(const StudyHardware& hardware);

// The line a study's recorded configuration gains: empty with sim (so a SimHardware study's
// record is unchanged), else e.g. "\n# hardware: canopen, bus: sim\n".
std::string config_record(const StudyHardware& hardware);

// Puts the hardware into a session of the study. The free arm (robot none) has no robot side,
// so it stays on the plant alone whatever the study's hardware.
void apply(const StudyHardware& hardware, SessionConfig& config);

// Validates h, sets study.hardware and appends config_record(h) to study.config_yaml. Every
// study type has the two fields.
template <class Study>
void set_hardware(Study& study, const StudyHardware& h) {
  validate(h);
  study.hardware = h;
  study.config_yaml += config_record(h);
}

}  // namespace armrehab::protocol
