#include "armrehab/hw/bus_effects.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace armrehab::hw {

BusEffects parse_bus_effects(const std::string& list) {
  BusEffects e;
  if (list.empty() || list == "none") return e;
  if (list == "all") return {true, true, true, true};
  std::stringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (name == "rate") e.rate = true;
    else if (name == "delay") e.delay = true;
    else if (name == "velocity") e.velocity = true;
    else if (name == "quantise") e.quantise = true;
    else {
      throw std::invalid_argument("bus_effects: '" + name + "' is not rate, delay, velocity or quantise (or all, none)");
    }
  }
  return e;
}

std::string to_string(const BusEffects& e) {
  std::string s;
  auto add = [&](bool on, const char* name) {
    if (on) s += (s.empty() ? "" : ",") + std::string(name);
  };
  add(e.rate, "rate");
  add(e.delay, "delay");
  add(e.velocity, "velocity");
  add(e.quantise, "quantise");
  return s.empty() ? "none" : s;
}

BusEffectsHardware::BusEffectsHardware(rt::HardwareInterface& inner, const CanopenConfig& drives, BusEffects effects)
    : inner_(inner), drives_(drives), effects_(effects) {
  const int n = inner.n();
  if (static_cast<int>(drives.joints.size()) != n) {
    throw std::invalid_argument("bus_effects: " + std::to_string(drives.joints.size()) + " drives for " +
                                std::to_string(n) + " joints");
  }
  q_prev_ = VecN::Zero(n);
  tau_ = VecN::Zero(n);
}

rt::LifecycleResult BusEffectsHardware::enable() {
  have_before_ = have_prev_ = false;
  return inner_.enable();
}

rt::ReadStatus BusEffectsHardware::read(rt::HardwareState& s) {
  const rt::ReadStatus status = inner_.read(now_);
  if (status != rt::ReadStatus::kOk) return status;
  const double T = inner_.period();
  if (effects_.velocity) {
    for (int i = 0; i < n(); ++i) {
      const JointDrive& j = drives_.joints[static_cast<std::size_t>(i)];
      if (!std::isfinite(now_.q[i])) continue;  // a NaN reading passes on as it is
      const double q = counts_to_rad(j, std::round(rad_to_counts(j, now_.q[i])));
      now_.dq[i] = have_prev_ ? (q - q_prev_[i]) / T : 0.0;
      q_prev_[i] = q;
      now_.q[i] = q;
    }
    have_prev_ = true;
  }
  if (!effects_.delay) {
    s = now_;
    return status;
  }
  // One period late: the sample of the tick before (the first tick has only its own).
  if (!have_before_) before_ = now_;
  s = before_;
  before_ = now_;
  have_before_ = true;
  return status;
}

void BusEffectsHardware::write(const VecN& tau) {
  if (!effects_.quantise) {
    inner_.write(tau);
    return;
  }
  for (int i = 0; i < n(); ++i) {
    const JointDrive& j = drives_.joints[static_cast<std::size_t>(i)];
    tau_[i] = permille_to_nm(j, nm_to_permille(j, tau[i]));
  }
  inner_.write(tau_);
}

}  // namespace armrehab::hw
