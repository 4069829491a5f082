#include "armrehab/protocol/session.hpp"

#include "armrehab/control/arm_support.hpp"
#include "armrehab/control/force_field.hpp"
#include "armrehab/control/host_torque.hpp"
#include "armrehab/control/joint_impedance.hpp"
#include "armrehab/human/posture_subject.hpp"
#include "armrehab/hw/sim_canopen_link.hpp"
#include "armrehab/hw/socketcan_link.hpp"
#include "armrehab/sim/work_tally.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include <thread>

#include <spdlog/spdlog.h>

namespace armrehab::protocol {
namespace {

// The executive's outer (controller) rate [Hz]: the rate of the log's records.
constexpr double kOuterRate = 1000.0;

// Start postures of the subject's arm [rad]: abduction, flexion, internal rotation, elbow.
sim::Vec4 start_posture(model::RobotKind robot) {
  if (robot == model::RobotKind::kEmu) {
    return sim::Vec4(deg2rad(10), deg2rad(35), deg2rad(0), deg2rad(55));
  }
  return sim::Vec4(deg2rad(15), deg2rad(30), deg2rad(10), deg2rad(60));
}

}  // namespace

double inner_rate(model::RobotKind robot) {
  return robot == model::RobotKind::kEmu ? 10000.0 : 1000.0;
}

double inner_rate(const SessionConfig& c) {
  if ((c.hardware != "canopen" && !c.bus_effects.rate) || c.robot == model::RobotKind::kNone) return inner_rate(c.robot);
  const hw::CanopenConfig d = c.drives ? *c.drives : hw::default_canopen_config(c.robot);
  return 1.0 / d.sync_period;
}

void validate(const SessionConfig& c) {
  if (c.hardware != "sim" && c.hardware != "canopen") {
    throw std::invalid_argument("session: hardware '" + c.hardware + "' is not sim or canopen");
  }
  if (c.hardware == "canopen") {
    if (c.robot == model::RobotKind::kNone) {
      throw std::invalid_argument("session: hardware canopen needs a robot (robot none is the free arm)");
    }
    if (c.controller == "arm_support" && c.bus != "sim") {
      throw std::invalid_argument("session: arm_support reads a simulated elbow tracker, which --bus " + c.bus +
                                  " does not have (use --bus sim)");
    }
    if (c.bus.empty()) throw std::invalid_argument("session: bus is empty (sim, or an interface such as can0)");
    // SimHardware's sensor faults that the simulated drives cannot have: refused, not ignored. A count
    // cannot be NaN, the velocity is not on the bus (CanopenHardware differences the counts), and the
    // bus's own timeouts are master_silent and tpdo_missing.
    for (const std::string& f : c.faults) {
      const std::string type = f.substr(0, f.find('@'));
      for (const char* sim_only : {"nan_encoder", "velocity_spike", "read_timeout"}) {
        if (type == sim_only) {
          throw std::invalid_argument("session: fault " + type + " acts on SimHardware only; over canopen the "
                                      "simulated drives take frozen_encoder, encoder_jump, dead_actuator, "
                                      "external_torque, drive_fault, heartbeat_stop, tpdo_missing, sdo_abort, "
                                      "master_silent");
        }
      }
    }
  } else if (!c.trace.empty()) {
    throw std::invalid_argument("session: trace '" + c.trace + "' needs hardware canopen");
  }
  if (c.bus_effects.any() && (c.hardware != "sim" || c.robot == model::RobotKind::kNone)) {
    throw std::invalid_argument("session: bus_effects " + hw::to_string(c.bus_effects) +
                                " act on SimHardware: they need hardware sim and a robot (canopen has the bus itself)");
  }
  if (c.robot == model::RobotKind::kNone && !c.with_subject) {
    throw std::invalid_argument("session: robot none (the free arm) needs the subject");
  }
  if (c.controller != "transparent" && c.controller != "joint_impedance" &&
      c.controller != "arm_support" && c.controller != "host_torque" && c.controller != "force_field") {
    throw std::invalid_argument("session: controller '" + c.controller +
                                "' is not transparent, joint_impedance, arm_support, host_torque or force_field");
  }
  if (c.controller == "arm_support" && (c.robot != model::RobotKind::kEmu || !c.with_subject)) {
    throw std::invalid_argument("session: arm_support needs the EMU with the subject attached");
  }
  if (!(c.support_level >= 0 && c.support_level <= 1)) {
    throw std::invalid_argument("session: support_level " + std::to_string(c.support_level) + " is outside [0, 1]");
  }
  sim::validate(c.elbow_tracker);
  if (!(c.duration > 0 && c.duration <= 3600)) {
    throw std::invalid_argument("session: duration " + std::to_string(c.duration) +
                                " s is outside (0, 3600] s");
  }
}

Session::Session(const SessionConfig& c, const SessionParts& parts)
    : config_(c), on_sample_(parts.on_sample), sample_period_(parts.sample_period) {
  validate(c);
  if (!(parts.sample_period >= 1e-4 && parts.sample_period <= 1)) {
    throw std::invalid_argument("session: sample_period " + std::to_string(parts.sample_period) +
                                " s is outside [1e-4, 1] s");
  }
  const model::Anthropometrics arm = model::anthropometrics(c.body_mass, c.height);
  sim::PlantConfig pc;
  pc.scene = model::make_scene(c.robot, c.with_subject, arm);
  if (parts.scene) parts.scene(pc.scene);
  pc.seed = c.seed;
  plant_ = std::make_unique<sim::Plant>(pc);
  const sim::Vec4 q0 = parts.start_posture ? *parts.start_posture : start_posture(c.robot);
  if (c.with_subject) {
    plant_->reset_aligned(q0);
  } else if (c.robot == model::RobotKind::kAble) {
    plant_->reset(q0, Vec3::Zero(), sim::Vec4::Zero());
  } else {
    throw std::invalid_argument("session: the EMU alone has no start posture (attach a subject)");
  }

  // The subject; by default one who holds the start posture and swings the shoulder slowly.
  arm_model_ = model::build_robot_model(model::ChainKind::kArm, pc.scene);
  human::PostureSubjectParams sp;
  sp.joint = 1;
  sp.amplitude = deg2rad(10);
  sp.frequency = 0.25;
  if (!c.with_subject) {
    subject_.reset();
  } else if (parts.subject) {
    const std::int64_t t0 = sim::WorkTally::now_ns();
    subject_ = parts.subject(arm_model_);
    sim::add_subject_setup(sim::WorkTally::now_ns() - t0);
  } else {
    subject_ = std::make_unique<human::PostureSubject>(arm_model_, q0, sp);
  }
  // The sample instants must fall on ticks (the free arm: on plant steps).
  const double period = c.robot == model::RobotKind::kNone ? plant_->dt() : 1.0 / inner_rate(c);
  const double ratio = sample_period_ / period;
  if (std::abs(ratio - std::round(ratio)) > 1e-6) {
    throw std::invalid_argument("session: sample_period " + std::to_string(sample_period_) +
                                " s is not a multiple of the tick " + std::to_string(period) + " s");
  }
  if (c.robot == model::RobotKind::kNone) return;  // the free arm: no robot side

  const model::ChainKind chain =
      c.robot == model::RobotKind::kEmu ? model::ChainKind::kEmu : model::ChainKind::kAble;
  robot_ = model::build_robot_model(chain, pc.scene);
  if (parts.controller) {
    controller_ = parts.controller(robot_);
  } else if (c.controller == "arm_support") {
    control::ArmSupportParams ap;
    ap.arm = control::arm_weight_params(arm);
    ap.lengths = control::arm_lengths(arm);
    ap.shoulder = Vec3::Zero();  // the world origin is the calibrated shoulder centre
    // With the girdle the law follows the GH centre on the published mean rhythm (de Groot &
    // Brand 2001): it does not know the subject's own clavicle length or rhythm scale.
    ap.shoulder_rhythm = pc.scene.shoulder == model::ShoulderModel::kRhythm;
    ap.support = c.support_level;
    controller_ = std::make_unique<control::ArmSupport>(ap);
  } else if (c.controller == "host_torque") {
    controller_ = std::make_unique<control::HostTorqueController>();
  } else if (c.controller == "force_field") {
    controller_ = std::make_unique<control::ForceFieldController>(control::ForceFieldParams{});
  } else {
    control::JointImpedanceParams jp = control::transparent_params(robot_.n);
    if (c.controller == "joint_impedance") {
      jp.kp = VecN::Constant(robot_.n, 20.0);
      jp.kd = VecN::Constant(robot_.n, 1.0);
    }
    controller_ = std::make_unique<control::JointImpedanceController>(
        jp, c.controller == "transparent" ? "transparent" : "joint_impedance");
  }
  controller_->configure(robot_);

  for (const std::string& f : c.faults) faults_.schedule(f);
  // The hardware: its period is the inner tick.
  if (c.hardware == "canopen") {
    const hw::CanopenConfig drives = c.drives ? *c.drives : hw::default_canopen_config(c.robot);
    if (c.bus == "sim") {
      link_ = std::make_unique<hw::SimCanopenLink>(*plant_, subject_.get(), drives, &faults_);
    } else {
      link_ = std::make_unique<hw::SocketCanLink>(c.bus);
    }
    canopen_ = std::make_unique<hw::CanopenHardware>(drives, robot_.n_passive, *link_, &faults_);
    if (!c.trace.empty()) canopen_->trace(c.trace, 0.0, c.realtime);
    hw_ = canopen_.get();
  } else {
    hardware_ = std::make_unique<rt::SimHardware>(*plant_, 1.0 / inner_rate(c), subject_.get(), &faults_);
    hw_ = hardware_.get();
    if (c.bus_effects.on_the_ticks()) {
      const hw::CanopenConfig drives = c.drives ? *c.drives : hw::default_canopen_config(c.robot);
      effects_ = std::make_unique<hw::BusEffectsHardware>(*hardware_, drives, c.bus_effects);
      hw_ = effects_.get();
    }
  }
  const double rate = 1.0 / hw_->period();
  safety::SafetyLimits limits = safety::default_limits(robot_, 1.0 / rate);
  // The momentum residual's limit allows the weight of this subject's relaxed arm.
  limits.residual_max = safety::residual_limits(robot_, c.with_subject ? &arm : nullptr);
  supervisor_.configure(limits);
  if (parts.planner) {
    planner_ = parts.planner();
  } else {
    // The ABLE's reference follows the subject's intended swing; the EMU holds its start.
    const bool able = c.robot == model::RobotKind::kAble;
    planner_ = std::make_unique<rt::HoldPlanner>(able ? 1 : 0, able ? sp.amplitude : 0.0,
                                                 sp.frequency);
  }
  // The elbow sensor: on the simulated plant, whichever backend drives it. A real bus has no
  // simulated tracker (on a robot it has its own link, docs/canopen.md).
  std::optional<sim::TrackerParams> tracker = parts.elbow_tracker;
  if (!tracker && c.controller == "arm_support") {
    tracker = c.elbow_tracker;
    tracker->seed ^= c.seed * 0x9e3779b97f4a7c15ULL;  // the sensor's noise is the session's own
  }
  if (tracker) {
    if (hardware_) {
      hardware_->fit_elbow_tracker(*tracker);
    } else if (auto* sim_link = dynamic_cast<hw::SimCanopenLink*>(link_.get())) {
      sim_link->fit_elbow_tracker(*tracker);
    } else {
      throw std::invalid_argument("session: the elbow tracker is simulated; over --bus " + c.bus +
                                  " it needs its own link, which is not built");
    }
  }

  rt::ExecutiveConfig ec;
  ec.inner_rate = rate;
  ec.outer_rate = kOuterRate;
  ec.realtime.fifo = c.fifo;
  ec.host_heartbeat = c.host_heartbeat;
  executive_ = std::make_unique<rt::Executive>(ec, *hw_, robot_, *controller_, supervisor_,
                                               *planner_, &faults_);
}

double rms_cuff_force(const SessionResult& r) {
  double sum = 0;
  for (const auto& rec : r.log) sum += rec.cuff_force * rec.cuff_force;
  return r.log.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(r.log.size()));
}

void Session::drain(SessionResult& r) {
  safety::SafetyEvent e;
  while (executive_->pop_event(e)) r.events.push_back(e);
  control::ControllerNotice notice;
  while (executive_->pop_notice(notice)) r.notices.push_back(notice);
  rt::TickRecord rec;
  while (executive_->pop_record(rec)) {
    r.peak_cuff_force = std::max(r.peak_cuff_force, rec.cuff_force);
    if (config_.keep_log) r.log.push_back(rec);
  }
}

SessionResult Session::run_free() {
  SessionResult r;
  const auto w0 = std::chrono::steady_clock::now();
  const VecN no_robot;
  last_wrist_ = plant_->output().p_wrist;
  if (on_sample_) on_sample_(plant_->output());
  const long steps_per_sample = std::lround(sample_period_ / plant_->dt());
  const long samples = std::lround(config_.duration / sample_period_);
  sim::WorkTally tally;  // the subject's share of the time, for `bench floor`
  for (long k = 0; k < samples; ++k) {
    for (long j = 0; j < steps_per_sample; ++j) {
      const sim::Vec4 tau = tally.timed_driver([&] { return subject_->torque(plant_->output()); });
      plant_->step(no_robot, tau);
    }
    const Vec3 w = plant_->output().p_wrist;
    r.wrist_travel += (w - last_wrist_).norm();
    last_wrist_ = w;
    if (on_sample_) on_sample_(plant_->output());
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  r.ticks = samples * steps_per_sample;
  r.inner_rate = 1.0 / plant_->dt();
  r.sim_time = plant_->output().t;
  r.final_state = safety::SafetyState::kDisabled;
  return r;
}

void Session::begin() {
  if (begun_) return;
  // The hardware's lifecycle: start-up and enable here, disable and shut down at the end of run().
  for (auto step : {&rt::HardwareInterface::startup, &rt::HardwareInterface::enable}) {
    const rt::LifecycleResult lr = (hw_->*step)();
    if (!lr.ok()) throw std::runtime_error(lr.message);
    acc_.hardware_log.push_back(lr.message);
  }
  executive_->start();
  executive_->post({rt::HostCommandType::kEnable});
  last_wrist_ = plant_->output().p_wrist;
  // The log's records at the outer rate, reserved once: growing it would copy it about 14 times.
  if (config_.keep_log) acc_.log.reserve(static_cast<std::size_t>(std::ceil(config_.duration * kOuterRate)) + 16);
  begun_ = true;
}

void Session::run_slices(double seconds) {
  // Lockstep in slices, the host side draining between them.
  const auto w0 = std::chrono::steady_clock::now();
  if (on_sample_ && !sampled_) on_sample_(plant_->output());
  sampled_ = true;
  const double slice = sample_period_;
  const long slices = std::lround(seconds / slice);
  for (long k = 0; k < slices; ++k) {
    executive_->run_lockstep(slice);
    drain(acc_);
    const Vec3 w = plant_->output().p_wrist;
    acc_.wrist_travel += (w - last_wrist_).norm();
    last_wrist_ = w;
    if (on_sample_) on_sample_(plant_->output());
  }
  wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
}

void Session::finish(SessionResult& r) const {
  r.wall_time = wall_;
  r.final_state = supervisor_.state();
  r.peak_torque = executive_->peak_torque();
  r.torque_limit = robot_.tau_max;
  r.peak_residual = executive_->peak_residual();
  const rt::LatenessHistogram& h = executive_->lateness();
  r.p50 = h.percentile(50);
  r.p99 = h.percentile(99);
  r.p999 = h.percentile(99.9);
  r.max = h.max();
  r.ticks = static_cast<long>(executive_->ticks());
  r.inner_rate = 1.0 / hw_->period();
  r.sim_time = executive_->time() - executive_->start_time();
}

SessionResult Session::run() {
  if (!has_robot()) return run_free();
  begin();
  if (config_.realtime) {
    const auto w0 = std::chrono::steady_clock::now();
    executive_->start_realtime(config_.duration);
    while (executive_->running()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      drain(acc_);
      // The wrist's path as in lockstep, sampled as the host drains.
      const Vec3 w = plant_->output().p_wrist;
      acc_.wrist_travel += (w - last_wrist_).norm();
      last_wrist_ = w;
      if (on_sample_) on_sample_(plant_->output());
    }
    acc_.warnings = executive_->join_realtime();
    // The loop fell back where a privilege was refused: say so, outside the loop.
    for (const std::string& w : acc_.warnings) spdlog::warn("realtime: {}", w);
    wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  } else {
    run_slices(config_.duration);
  }
  drain(acc_);
  if (config_.realtime) {
    const Vec3 w = plant_->output().p_wrist;
    acc_.wrist_travel += (w - last_wrist_).norm();
    last_wrist_ = w;
  }
  for (auto step : {&rt::HardwareInterface::disable, &rt::HardwareInterface::shutdown}) {
    acc_.hardware_log.push_back((hw_->*step)().message);
  }
  SessionResult r = std::move(acc_);
  acc_ = {};
  finish(r);
  return r;
}

void Session::require_robot(const char* what) const {
  if (!has_robot()) {
    throw std::invalid_argument(std::string("session: ") + what +
                                " needs a robot (robot none is the free arm)");
  }
}

void Session::advance(double seconds) {
  require_robot("stepping");
  const double slices = seconds / sample_period_;
  if (!(seconds > 0 && seconds <= 3600) || std::abs(slices - std::round(slices)) > 1e-6) {
    throw std::invalid_argument("session: step of " + std::to_string(seconds) +
                                " s is not a positive multiple of the sample period " +
                                std::to_string(sample_period_) + " s, at most 3600 s");
  }
  begin();
  run_slices(seconds);
}

SessionResult Session::summary() const {
  require_robot("summary");
  SessionResult r = acc_;
  finish(r);
  return r;
}

std::vector<control::ParameterSpec> Session::parameters() const {
  require_robot("parameters");
  std::vector<control::ParameterSpec> out;
  for (int i = 0; i < controller_->parameter_count(); ++i) out.push_back(controller_->parameter(i));
  return out;
}

void Session::post(rt::HostCommand command) {
  require_robot("a host command");
  begin();
  if (!executive_->post(command)) {
    throw std::runtime_error("session: the command queue is full; step before posting more");
  }
}

void Session::set_parameter(const std::string& name, double value) {
  const std::vector<control::ParameterSpec> ps = parameters();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (name != ps[i].name) continue;
    if (!(value >= ps[i].min && value <= ps[i].max)) {
      const std::string unit = *ps[i].unit ? std::string(" ") + ps[i].unit : "";
      throw std::invalid_argument(name + " = " + std::to_string(value) + unit + " is outside [" +
                                  std::to_string(ps[i].min) + ", " + std::to_string(ps[i].max) +
                                  "]" + unit);
    }
    post({rt::HostCommandType::kSetParameter, value, static_cast<int>(i)});
    return;
  }
  std::string names;
  for (const auto& p : ps) names += (names.empty() ? "" : ", ") + std::string(p.name);
  throw std::invalid_argument("the controller (" + std::string(controller_->name()) +
                              ") has no parameter '" + name + "'" +
                              (names.empty() ? "; it has none" : "; it has " + names));
}

void Session::start_trial(double duration) {
  if (!(duration > 0 && duration <= 3600)) {
    throw std::invalid_argument("trial duration " + std::to_string(duration) +
                                " s is outside (0, 3600] s");
  }
  post({rt::HostCommandType::kStartTrial, duration, 0});
}

std::vector<rt::TickRecord> Session::take_log() {
  std::vector<rt::TickRecord> out = std::move(acc_.log);
  acc_.log.clear();
  return out;
}

void Session::estop() { post({rt::HostCommandType::kEstop, 0, 0}); }

SessionResult run_session(const SessionConfig& config) { return Session(config).run(); }

}  // namespace armrehab::protocol
