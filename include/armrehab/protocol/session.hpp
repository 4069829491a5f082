#pragma once
// A session: one robot with a virtual subject strapped in, a controller, the supervisor and the
// executive, run for a fixed time in lockstep or realtime mode. The stack is assembled here and
// nowhere else, so the CLI, the server and the studies all run the same thing.

#include <cstdint>
#include <string>
#include <vector>

#include <functional>
#include <memory>
#include <optional>

#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/hw/bus_effects.hpp"
#include "armrehab/hw/canopen_hardware.hpp"
#include "armrehab/hw/drive_config.hpp"
#include "armrehab/human/posture_subject.hpp"
#include "armrehab/model/robot_model.hpp"
#include "armrehab/model/scene.hpp"
#include "armrehab/rt/executive.hpp"
#include "armrehab/rt/sim_hardware.hpp"
#include "armrehab/sim/tracker.hpp"
#include "armrehab/safety/supervisor.hpp"

namespace armrehab::protocol {

struct SessionConfig {
  model::RobotKind robot = model::RobotKind::kEmu;
  // transparent | joint_impedance | arm_support (EMU) | force_field (EMU, docs/force_field.md) |
  // host_torque (the host sets the joint torque through the parameters tau0.., control/host_torque.hpp)
  std::string controller = "transparent";
  double duration = 2.0;                   // [s], in (0, 3600]
  bool realtime = false;
  bool fifo = false;                       // realtime: ask for SCHED_FIFO
  std::vector<std::string> faults;         // "TYPE@SECONDS"
  double body_mass = 75.0;                 // subject [kg]
  double height = 1.75;                    // subject [m]
  std::uint64_t seed = 1;
  bool keep_log = false;                   // keep every outer-tick TickRecord in the result
  bool with_subject = true;                // false: the robot alone, no arm in the scene
  // arm_support: the initial support level, and the elbow sensor it reads (docs/arm_support.md).
  double support_level = 1.0;              // in [0, 1]
  // true: a host must post heartbeats (the dashboard does, every 100 ms); false: lockstep and
  // studies, where the executive stands in for the host.
  bool host_heartbeat = false;
  sim::TrackerParams elbow_tracker{100.0, 0.0005, 0.01, 1};
  // The hardware behind the executive: "sim" (SimHardware on the plant) or "canopen" (CiA 402
  // drives over CANopen; docs/canopen.md). With canopen, bus is "sim" (simulated drives on the
  // plant, behind the in-process bus) or a SocketCAN interface such as "can0", drives the drive
  // configuration (the robot's shipped one when empty) and trace a candump log of every frame.
  std::string hardware = "sim";
  std::string bus = "sim";
  std::optional<hw::CanopenConfig> drives;
  std::string trace;
  // hardware sim only: the CANopen path's effects on SimHardware, each on its own (rate, delay,
  // velocity, quantise; hw/bus_effects.hpp), with the drive configuration above. None by default.
  hw::BusEffects bus_effects;
};
// robot = none is the free arm: the subject alone, stepped at 10 kHz, no controller, supervisor
// or executive (the "Free" condition of seed 004, section III).

struct SessionResult {
  std::vector<safety::SafetyEvent> events;
  safety::SafetyState final_state = safety::SafetyState::kDisabled;
  VecN peak_torque;   // largest |tau| written per joint [N m]
  VecN torque_limit;  // [N m]
  VecN peak_residual;  // largest |momentum residual| per joint while enabled [N m]
  std::int64_t p50 = 0, p99 = 0, p999 = 0, max = 0;  // tick lateness [ns]
  long ticks = 0;
  double inner_rate = 0;       // [Hz]
  double peak_cuff_force = 0;  // [N]
  double wrist_travel = 0;     // path length of the subject's wrist [m]
  double sim_time = 0;         // [s]
  double wall_time = 0;        // [s]
  std::vector<std::string> warnings;
  std::vector<rt::TickRecord> log;  // with keep_log
  std::vector<control::ControllerNotice> notices;  // what the law reported, in order
  std::vector<std::string> hardware_log;  // the hardware lifecycle's messages, in order
};

// The RMS of the cuff force over a session's tick records [N] (0 without records). It needs
// SessionConfig::keep_log: peak_cuff_force is kept without the log, the RMS is not.
double rms_cuff_force(const SessionResult& r);

// The inner rate of each robot, as in the papers: 10 kHz for the EMU, 1 kHz for the ABLE.
double inner_rate(model::RobotKind robot);
// The inner rate a session runs at: the robot's own with SimHardware, the SYNC rate of the drive
// configuration with canopen or with bus_effects.rate (rates come from the backend).
double inner_rate(const SessionConfig& config);
// Throws std::invalid_argument on a bad config, naming the field.
void validate(const SessionConfig& config);

// What a study changes in a session: the subject, the controller, the planner, the start
// posture and the plant's time step. Each one left empty takes the default of `armrehab run`:
// a PostureSubject swinging the shoulder, the controller named in the config, a hold planner.
struct SessionParts {
  std::function<std::unique_ptr<sim::ArmDriver>(const model::RobotModel& arm)> subject;
  std::function<std::unique_ptr<control::Controller>(const model::RobotModel& robot)> controller;
  std::function<std::unique_ptr<rt::Planner>()> planner;
  std::optional<sim::Vec4> start_posture;  // arm joints [rad]; the robot alone starts there too
  std::function<void(model::SceneSpec&)> scene;  // adjusts the scene (time step, misalignment)
  // Called with the plant's output every sample_period of simulated time from the start (in
  // lockstep exactly at its multiples; in realtime mode as the host drains), e.g. by an external
  // tracker. sample_period in [1e-4, 1] s; it is also the lockstep slice.
  std::function<void(const sim::PlantOutput&)> on_sample;
  double sample_period = 0.01;
  // An external sensor on the subject's elbow (fitted anyway for the arm_support controller).
  std::optional<sim::TrackerParams> elbow_tracker;
};

// The assembled stack. Construction allocates and may throw; run() drives it.
class Session {
 public:
  explicit Session(const SessionConfig& config, const SessionParts& parts = {});
  // Homes, enables and runs for config.duration; the host side drains events and records.
  SessionResult run();

  // Stepping by a host (the Python module), in lockstep, instead of run(): advance() homes and
  // enables at its first call, then runs `seconds` (a whole number of sample periods, > 0) and
  // drains events, notices and records into the result that summary() completes. The calls below
  // post host commands, applied at the next outer tick; they throw std::invalid_argument naming
  // the value and the allowed range or names. Not for the free arm (robot none).
  void advance(double seconds);
  SessionResult summary() const;
  // Sets the active controller's parameter `name` to value, within its range.
  void set_parameter(const std::string& name, double value);
  // The active controller's parameters, with their current values.
  std::vector<control::ParameterSpec> parameters() const;
  void start_trial(double duration);
  void estop();
  // Posts any other host command (enable, disable, reset, stop trial).
  void post(rt::HostCommand command);
  // The tick records drained since the last call (with config.keep_log), oldest first.
  std::vector<rt::TickRecord> take_log();

  sim::Plant& plant() { return *plant_; }
  rt::Executive& executive() { return *executive_; }
  safety::Supervisor& supervisor() { return supervisor_; }
  rt::FaultInjector& faults() { return faults_; }
  rt::HardwareInterface& hardware() { return *hw_; }
  // The CANopen hardware and its link, when config.hardware is canopen (else null).
  hw::CanopenHardware* canopen() { return canopen_.get(); }
  hw::CanopenLink* canopen_link() { return link_.get(); }
  const model::RobotModel& robot() const { return robot_; }
  const model::RobotModel& arm_model() const { return arm_model_; }
  control::Controller& controller() { return *controller_; }
  sim::ArmDriver& subject() { return *subject_; }
  const SessionConfig& config() const { return config_; }
  // False for the free arm (robot = none): then executive(), controller() and robot() are not
  // available.
  bool has_robot() const { return executive_ != nullptr; }

 private:
  void drain(SessionResult& r);
  SessionResult run_free();
  void begin();                         // homes and enables, once
  void run_slices(double seconds);      // lockstep slices of sample_period_, draining into acc_
  void finish(SessionResult& r) const;  // the statistics of the executive so far
  void require_robot(const char* what) const;

  SessionConfig config_;
  std::unique_ptr<sim::Plant> plant_;
  model::RobotModel arm_model_;
  std::unique_ptr<sim::ArmDriver> subject_;
  model::RobotModel robot_;
  std::unique_ptr<control::Controller> controller_;
  safety::Supervisor supervisor_;
  std::unique_ptr<rt::Planner> planner_;
  rt::FaultInjector faults_;
  std::unique_ptr<rt::SimHardware> hardware_;
  std::unique_ptr<hw::CanopenLink> link_;
  std::unique_ptr<hw::CanopenHardware> canopen_;
  std::unique_ptr<hw::BusEffectsHardware> effects_;  // with config.bus_effects, around hardware_
  rt::HardwareInterface* hw_ = nullptr;  // the one of the two the executive drives
  std::unique_ptr<rt::Executive> executive_;
  Vec3 last_wrist_ = Vec3::Zero();
  bool begun_ = false;
  bool sampled_ = false;                // on_sample_ saw the start
  SessionResult acc_;                   // what the host side drained so far
  double wall_ = 0;                     // wall time of the ticks so far [s]
  std::function<void(const sim::PlantOutput&)> on_sample_;
  double sample_period_ = 0.01;
};

// Session(config).run().
SessionResult run_session(const SessionConfig& config);

}  // namespace armrehab::protocol
