#include "armrehab/protocol/study_hardware.hpp"

#include <stdexcept>

#include "armrehab/hw/bus_effects.hpp"
#include "armrehab/protocol/session.hpp"

namespace armrehab::protocol {

void validate(const StudyHardware& h) {
  if (h.hardware != "sim" && h.hardware != "canopen") {
    throw std::invalid_argument("study: --hardware '" + h.hardware + "' is not sim or canopen");
  }
  if (h.hardware == "sim" && h.bus != "sim") {
    throw std::invalid_argument("study: --bus " + h.bus + " needs --hardware canopen");
  }
  if (!h.bus_effects.empty()) {
    if (h.hardware != "sim") {
      throw std::invalid_argument("study: --bus-effects " + h.bus_effects + " act on SimHardware (--hardware sim); "
                                  "canopen has the bus itself");
    }
    (void)hw::parse_bus_effects(h.bus_effects);
  }
  if (h.bus != "sim") {
    throw std::invalid_argument("study: --bus " + h.bus + ": a study's subject and plant are simulated, so its drives "
                                "are too (--bus sim); a real bus is for `armrehab run` and `serve`");
  }
}

namespace {

bool has_effects(const StudyHardware& h) { return hw::parse_bus_effects(h.bus_effects).any(); }

}  // namespace

std::string identity(const StudyHardware& h) {
  if (h.hardware != "sim") return h.hardware + ", bus " + h.bus;
  return has_effects(h) ? "sim, bus effects " + hw::to_string(hw::parse_bus_effects(h.bus_effects)) : "sim";
}

std::string config_record(const StudyHardware& h) {
  if (h.hardware != "sim") return "\n# hardware: " + h.hardware + ", bus: " + h.bus + "\n";
  if (!has_effects(h)) return std::string();
  return "\n# hardware: sim, bus effects: " + hw::to_string(hw::parse_bus_effects(h.bus_effects)) + "\n";
}

void apply(const StudyHardware& h, SessionConfig& c) {
  if (c.robot == model::RobotKind::kNone) return;
  c.hardware = h.hardware;
  c.bus = h.bus;
  c.bus_effects = hw::parse_bus_effects(h.bus_effects);
}

}  // namespace armrehab::protocol
