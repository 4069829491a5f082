#include "armrehab/control/controller_set.hpp"

#include <algorithm>
#include <thread>
#include <stdexcept>
#include <string>
#include <utility>

namespace armrehab::control {

static_assert(std::atomic<double>::is_always_lock_free, "ControllerSet: needs lock-free atomic<double>");

ControllerSet::ControllerSet(std::vector<ControllerSetMember> members, int initial)
    : members_(std::move(members)) {
  if (members_.empty()) throw std::invalid_argument("controller set: no members");
  if (size() > kMaxMembers) {
    throw std::invalid_argument("controller set: " + std::to_string(size()) +
                                " members, at most " + std::to_string(kMaxMembers));
  }
  for (int i = 0; i < size(); ++i) {
    const ControllerSetMember& m = members_[static_cast<std::size_t>(i)];
    if (!m.controller) {
      throw std::invalid_argument("controller set: member " + std::to_string(i) + " has no controller");
    }
    if (m.name.empty()) {
      throw std::invalid_argument("controller set: member " + std::to_string(i) + " has no name");
    }
    if (find(m.name, m.strategy) != i) {
      throw std::invalid_argument("controller set: member " + std::to_string(i) + " repeats '" +
                                  m.name + (m.strategy.empty() ? "" : "/" + m.strategy) + "'");
    }
  }
  if (initial < 0 || initial >= size()) {
    throw std::invalid_argument("controller set: initial member " + std::to_string(initial) +
                                " is outside [0, " + std::to_string(size() - 1) + "]");
  }
  active_index_ = initial;
  active_.store(initial, std::memory_order_relaxed);
}

int ControllerSet::find(const std::string& name, const std::string& strategy) const {
  for (int i = 0; i < size(); ++i) {
    const ControllerSetMember& m = members_[static_cast<std::size_t>(i)];
    if (m.name == name && m.strategy == strategy) return i;
  }
  return -1;
}

const char* ControllerSet::name() const { return law().name(); }

void ControllerSet::configure(const model::RobotModel& robot) {
  // Every member, then the host's copy of its parameter specs.
  specs_.assign(members_.size(), {});
  for (std::size_t i = 0; i < members_.size(); ++i) {
    Controller& c = *members_[i].controller;
    c.configure(robot);
    if (c.parameter_count() > kMaxParameters) {
      throw std::invalid_argument("controller set: member '" + members_[i].name + "' has " +
                                  std::to_string(c.parameter_count()) + " parameters, at most " +
                                  std::to_string(kMaxParameters));
    }
    for (int p = 0; p < c.parameter_count(); ++p) {
      const ParameterSpec s = c.parameter(p);
      specs_[i].push_back({s.name, s.min, s.max, s.value, s.unit});
    }
  }
  publish();
}

void ControllerSet::activate(const ControlInput& in) { law().activate(in); }
ControlStatus ControllerSet::update(const ControlInput& in, VecN& tau) { return law().update(in, tau); }
void ControllerSet::outer_update(const ControlInput& in) { law().outer_update(in); }
void ControllerSet::trial_begin() { law().trial_begin(); }
void ControllerSet::trial_end() { law().trial_end(); }
void ControllerSet::deactivate() { law().deactivate(); }
const VecN& ControllerSet::compensation() const { return law().compensation(); }
const VecN& ControllerSet::kp() const { return law().kp(); }
const VecN& ControllerSet::kd() const { return law().kd(); }
int ControllerSet::parameter_count() const { return law().parameter_count(); }
ParameterSpec ControllerSet::parameter(int i) const { return law().parameter(i); }

bool ControllerSet::set_parameter(int i, double value) {
  if (!law().set_parameter(i, value)) return false;
  publish();
  return true;
}

bool ControllerSet::select(int index, const ControlInput& in) {
  if (index < 0 || index >= size()) return false;
  // The old law to its safe hold, the new one armed about the current input.
  law().deactivate();
  active_index_ = index;
  law().activate(in);
  publish();
  return true;
}

void ControllerSet::publish() {
  const Controller& c = law();
  const int n = std::min(c.parameter_count(), kMaxParameters);
  // Odd sequence while writing (one writer: load and store, no read-modify-write).
  const std::uint64_t s = seq_.load(std::memory_order_relaxed);
  seq_.store(s + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  active_.store(active_index_, std::memory_order_relaxed);
  value_count_.store(n, std::memory_order_relaxed);
  for (int p = 0; p < n; ++p) {
    values_[static_cast<std::size_t>(p)].store(c.parameter(p).value, std::memory_order_relaxed);
  }
  seq_.store(s + 2, std::memory_order_release);
}

ControllerSet::Published ControllerSet::published() const {
  Published out;
  for (;;) {
    // Even sequence before the copy and the same one after it: one publish's values.
    const std::uint64_t s0 = seq_.load(std::memory_order_acquire);
    if ((s0 & 1U) == 0) {
      out.active = active_.load(std::memory_order_relaxed);
      out.count = value_count_.load(std::memory_order_relaxed);
      for (int p = 0; p < out.count; ++p) {
        out.values[static_cast<std::size_t>(p)] =
            values_[static_cast<std::size_t>(p)].load(std::memory_order_relaxed);
      }
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) {
        out.generation = s0 / 2;
        return out;
      }
    }
    std::this_thread::yield();
  }
}

}  // namespace armrehab::control
