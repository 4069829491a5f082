#pragma once
// A controller made of several configured laws, one of them active, switched at the outer tick:
//
//   tau = law_a(in),   a = the active member
//
// select(b, in) deactivates law a (its safe hold), activates law b from the current input `in` and
// makes b the active member; every Controller call goes to the active member, so the set's
// parameters are those of the active law. Every member is configured up front (configure() may
// allocate and throw); select() and set_parameter() are real-time safe.
//
// Host side: the members' names, strategies and parameter specs are fixed after configure() and
// may be read from any thread. The active index and the active law's parameter values are
// published through atomics after every select() and set_parameter(), with a generation counter
// that advances each time, so that a host thread can see a change was applied without locking.
// One real-time thread calls the Controller methods and select(); host threads only read.

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "armrehab/control/controller.hpp"

namespace armrehab::control {

// One law of a set. name is what the host selects (e.g. "aan"); strategy tells apart members of
// the same law (e.g. "EEB", "JBJ"), empty for none.
struct ControllerSetMember {
  std::string name;
  std::string strategy;
  std::unique_ptr<Controller> controller;
};

// The host's copy of one parameter's spec, with owned strings.
struct ParameterInfo {
  std::string name;
  double min = 0, max = 0, value = 0;  // value: the configured one at configure()
  std::string unit;
};

class ControllerSet final : public Controller {
 public:
  static constexpr int kMaxMembers = 16;
  static constexpr int kMaxParameters = 32;  // per member

  // Throws std::invalid_argument for an empty set, more than kMaxMembers, a null controller, an
  // empty or repeated (name, strategy) pair, or `initial` out of range.
  explicit ControllerSet(std::vector<ControllerSetMember> members, int initial = 0);

  // The active member's name (the set has no name of its own).
  const char* name() const override;
  // Configures every member; throws if a member has more than kMaxParameters parameters.
  void configure(const model::RobotModel& robot) override;
  void activate(const ControlInput& in) override;
  ControlStatus update(const ControlInput& in, VecN& tau) override;
  void outer_update(const ControlInput& in) override;
  void trial_begin() override;
  void trial_end() override;
  void deactivate() override;
  const VecN& compensation() const override;
  const VecN& kp() const override;
  const VecN& kd() const override;
  int parameter_count() const override;
  ParameterSpec parameter(int i) const override;
  bool set_parameter(int i, double value) override;

  // Real-time safe. Deactivates the active member, activates member `index` from `in` and makes
  // it active. Selecting the active member re-activates it. False (and nothing changes) if index
  // is out of range.
  bool select(int index, const ControlInput& in);

  // Host side, any thread.
  int size() const { return static_cast<int>(members_.size()); }
  const std::string& member_name(int i) const { return members_.at(i).name; }
  const std::string& member_strategy(int i) const { return members_.at(i).strategy; }
  // The parameter specs of member i, as configured (valid after configure()).
  const std::vector<ParameterInfo>& member_parameters(int i) const { return specs_.at(i); }
  // First member with this name and strategy (strategy "" matches only ""), or -1.
  int find(const std::string& name, const std::string& strategy) const;
  // What the real-time side last published, read consistently (a sequence lock: the writer never
  // waits, a reader retries while a publish is in progress).
  struct Published {
    int active = 0;                                // index of the active member
    int count = 0;                                 // its parameters
    std::array<double, kMaxParameters> values{};   // their values (count)
    std::uint64_t generation = 0;                  // publishes so far
  };
  Published published() const;
  int active() const { return published().active; }

 private:
  Controller& law() const { return *members_[static_cast<std::size_t>(active_index_)].controller; }
  void publish();  // the active member's parameter values, then the generation (rt safe)

  std::vector<ControllerSetMember> members_;
  std::vector<std::vector<ParameterInfo>> specs_;
  int active_index_ = 0;  // the real-time thread's copy of active_
  // Published state: seq_ is odd while publish() writes, and advances by 2 per publish.
  std::atomic<std::uint64_t> seq_{0};
  std::atomic<int> active_{0};
  std::atomic<int> value_count_{0};
  std::array<std::atomic<double>, kMaxParameters> values_{};
};

}  // namespace armrehab::control
