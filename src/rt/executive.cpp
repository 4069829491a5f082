#include "armrehab/rt/executive.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <thread>

namespace armrehab::rt {

Executive::Executive(const ExecutiveConfig& config, HardwareInterface& hardware,
                     const model::RobotModel& robot, control::Controller& controller,
                     safety::Supervisor& supervisor, Planner& planner, FaultInjector* faults)
    : config_(config),
      hw_(hardware),
      robot_(robot),
      controller_(controller),
      supervisor_(supervisor),
      planner_(planner),
      faults_(faults) {
  set_ = dynamic_cast<control::ControllerSet*>(&controller);
  const double ratio = config.inner_rate / config.outer_rate;
  outer_every_ = static_cast<int>(std::lround(ratio));
  if (!(config.inner_rate >= 100 && config.inner_rate <= 40000) || outer_every_ < 1 ||
      std::abs(ratio - outer_every_) > 1e-9) {
    throw std::invalid_argument("executive: inner_rate " + std::to_string(config.inner_rate) +
                                " Hz must be in [100, 40000] and a whole multiple of outer_rate " +
                                std::to_string(config.outer_rate) + " Hz");
  }
  if (hardware.n() != robot.n) {
    throw std::invalid_argument("executive: hardware has " + std::to_string(hardware.n()) +
                                " joints, the robot model " + std::to_string(robot.n));
  }
  n_ = robot.n;
  data_ = model::make_data(robot);
  limiter_.configure(robot.tau_max);
  const VecN z = VecN::Zero(n_);
  tau_cmd_ = tau_lim_ = tau_out_ = peak_tau_ = offset_ = g_last_ = z;
  in_.q = in_.dq = in_.q_r = in_.dq_r = z;
  in_.q_passive = VecN::Zero(robot.n_passive);
  sin_.q = sin_.dq = sin_.tau_gravity = z;
  sin_.q_pot = hardware.absolute_encoders() ? VecN::Zero(0) : z;
  observer_.configure(robot, config.observer);
  const double obs_ratio = config.outer_rate / config.observer_rate;
  const int obs_every = static_cast<int>(std::lround(obs_ratio));
  if (!(config.observer_rate > 0) || obs_every < 1 || std::abs(obs_ratio - obs_every) > 1e-9) {
    throw std::invalid_argument("executive: outer_rate " + std::to_string(config.outer_rate) +
                                " Hz must be a whole multiple of observer_rate " +
                                std::to_string(config.observer_rate) + " Hz");
  }
  observer_every_ = outer_every_ * obs_every;
  if (config.observer.gain / config.observer_rate >= 1.0) {
    throw std::invalid_argument("executive: observer gain " + std::to_string(config.observer.gain) +
                                " 1/s must be below the observer rate " + std::to_string(config.observer_rate) +
                                " Hz (K_O dt < 1)");
  }
  sin_.residual = z;
  tau_sum_ = peak_residual_ = z;
}

void Executive::start(int homing_samples) {
  // Homing: incremental encoder offsets from the absolute potentiometers, drives off.
  homed_ = hw_.absolute_encoders();
  offset_.setZero();
  if (!homed_) {
    if (homing_samples < 1) throw std::invalid_argument("executive: homing needs >= 1 sample");
    VecN sum = VecN::Zero(n_);
    int got = 0;
    for (int k = 0; k < homing_samples; ++k) {
      if (hw_.read(hs_) == ReadStatus::kOk && hs_.q_pot.size() == n_ && hs_.q_pot.allFinite() &&
          hs_.q.allFinite()) {
        sum += hs_.q_pot - hs_.q;
        ++got;
      }
      hw_.write(VecN::Zero(n_));
    }
    if (got == 0) throw std::runtime_error("executive: homing failed, no valid potentiometer reading");
    offset_ = sum / got;
    homed_ = true;
  }
  if (hw_.read(hs_) != ReadStatus::kOk) throw std::runtime_error("executive: no sample at start");
  in_.q = hs_.q + offset_;
  in_.dq = hs_.dq;
  if (robot_.n_passive > 0) in_.q_passive = hs_.q_passive;
  in_.elbow = hs_.elbow;
  // Session time runs on from the hardware's clock, so that events and samples share one clock.
  t0_ = hs_.t;
  t_ = t0_;
  planner_t0_ = t0_;
  trial_ = TrialStatus{};
  tick_ = 0;
  ticks_since_outer_ = 0;
  last_heartbeat_ = t_;
  stall_until_ = -1;
  overruns_ = 0;
  lateness_.reset();
  peak_tau_.setZero();
  supervisor_.activate();
  observer_on_ = supervisor_.limits().residual_max.size() == n_;
  observer_live_ = false;
  sin_.residual.setZero();
  observer_updates_ = 0;
  peak_residual_.setZero();
  planner_.reset(in_.q);
  planner_.update(0.0, in_.q_r, in_.dq_r);
  controller_.activate(in_);
  publish();
}

void Executive::handle_command(const HostCommand& c) {
  switch (c.type) {
    case HostCommandType::kEnable:
      if (supervisor_.request_enable(t_)) {
        // Re-arm the law about the measured posture, so that enabling never jerks the arm.
        planner_.reset(in_.q);
        planner_t0_ = t_;
        planner_.update(0.0, in_.q_r, in_.dq_r);
        controller_.activate(in_);
      }
      break;
    case HostCommandType::kDisable: supervisor_.request_disable(t_); break;
    case HostCommandType::kEstop: supervisor_.request_estop(t_); break;
    case HostCommandType::kReset: supervisor_.request_reset(t_); break;
    case HostCommandType::kHeartbeat: last_heartbeat_ = t_; break;
    case HostCommandType::kStartTrial:
      // Only an enabled robot with no trial running starts one; the planner restarts with it.
      if (!trial_.running && c.value > 0 && std::isfinite(c.value) &&
          supervisor_.state() == safety::SafetyState::kEnabled) {
        trial_.running = true;
        ++trial_.index;
        trial_.t_start = t_;
        trial_.duration = c.value;
        trial_.elapsed = 0;
        planner_t0_ = t_;
        planner_.reset(in_.q);
        controller_.trial_begin();
      }
      break;
    case HostCommandType::kStopTrial:
      if (trial_.running) end_trial(false);
      break;
    case HostCommandType::kSetParameter:
      // Validated again here, whatever the host checked: a finite value, clamped to the range.
      if (std::isfinite(c.value) && c.index >= 0 && c.index < controller_.parameter_count()) {
        const control::ParameterSpec p = controller_.parameter(c.index);
        controller_.set_parameter(c.index, std::min(std::max(c.value, p.min), p.max));
      }
      break;
    case HostCommandType::kSelectController:
      // Never inside a trial; the new law starts about the measured posture, as at enable.
      if (set_ && !trial_.running && c.index >= 0 && c.index < set_->size()) {
        planner_.reset(in_.q);
        planner_t0_ = t_;
        planner_.update(0.0, in_.q_r, in_.dq_r);
        set_->select(c.index, in_);
      }
      break;
  }
}

void Executive::end_trial(bool complete) {
  trial_.running = false;
  trial_.last_complete = complete;
  if (complete) {
    ++trial_.completed;
    controller_.trial_end();
  } else {
    ++trial_.aborted;
  }
}

void Executive::outer_tick() {
  // A stalled outer tick (fault injection) simply does not run.
  if (faults_ && faults_->fire_once(FaultType::kOuterOverrun, t_)) stall_until_ = t_ + kStall;
  if (t_ < stall_until_) return;
  HostCommand c;
  while (commands_.try_pop(c)) handle_command(c);
  // Lockstep sessions stand in for the host's heartbeat unless it is made to fail.
  if (!config_.host_heartbeat && !(faults_ && faults_->active(FaultType::kHeartbeatLoss, t_)) &&
      t_ - last_heartbeat_ >= config_.simulated_heartbeat_period) {
    last_heartbeat_ = t_;
  }
  // Trial state machine: a safety stop cuts the trial; its duration completes it.
  if (trial_.running) {
    trial_.elapsed = t_ - trial_.t_start;
    if (supervisor_.state() != safety::SafetyState::kEnabled) {
      end_trial(false);
    } else if (trial_.elapsed >= trial_.duration - 1e-9) {
      end_trial(true);
    }
  }
  planner_.update(t_ - planner_t0_, in_.q_r, in_.dq_r);
  controller_.outer_update(in_);
  // The law's notices go to the host with the events (dropped, and counted, if the host lags).
  control::ControllerNotice notice;
  while (controller_.pop_notice(notice)) notices_.try_push(notice);
  ticks_since_outer_ = 0;
  const Telemetry& tm = publish();
  TickRecord rec;
  rec.t = tm.t;
  rec.q = tm.q;
  rec.dq = tm.dq;
  rec.tau = tm.tau;
  rec.q_r = tm.q_r;
  rec.cuff_force = tm.cuff_force;
  rec.state = tm.state;
  records_.try_push(rec);
}

void Executive::tick() {
  const auto t_begin = std::chrono::steady_clock::now();
  // Read; a timed-out read keeps the last measurement but is reported to the supervisor.
  const bool read_ok = hw_.read(hs_) == ReadStatus::kOk;
  if (read_ok) {
    in_.q = hs_.q + offset_;
    in_.dq = hs_.dq;
    if (robot_.n_passive > 0) in_.q_passive = hs_.q_passive;
    in_.elbow = hs_.elbow;
  }
  in_.t = t_;
  in_.model_at_q = &data_;  // the law checks that it holds in_.q (model::configured_at)
  // Safety quantities from the controller-side model: gravity at q and end-effector speed.
  const bool finite = in_.q.allFinite() && in_.dq.allFinite() && in_.q_passive.allFinite();
  double ee_speed = 0;
  if (finite) {
    if (robot_.n_passive > 0) data_.qp = in_.q_passive;  // applied by set_configuration
    model::set_configuration(robot_, data_, in_.q);
    g_last_ = model::gravity(robot_, data_);
    const Mat3N& j = model::frame_jacobian(robot_, data_, robot_.site_ee);
    ee_speed = (j * in_.dq).norm();
  }
  // Law, then injected controller faults, then the limit stage.
  controller_.update(in_, tau_cmd_);
  if (faults_ && faults_->active(FaultType::kNanCommand, t_)) {
    tau_cmd_.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  if (faults_ && faults_->active(FaultType::kRunaway, t_)) tau_cmd_ = 3.0 * robot_.tau_max;
  limiter_.limit(tau_cmd_, tau_lim_);
  // Supervisor: every check, then the torque that may reach the drives.
  sin_.t = t_;
  sin_.q = in_.q;
  sin_.dq = in_.dq;
  if (sin_.q_pot.size() > 0 && read_ok) sin_.q_pot = hs_.q_pot;
  sin_.fresh = read_ok && hs_.sample != last_sample_;
  if (read_ok) last_sample_ = hs_.sample;
  sin_.read_ok = read_ok;
  sin_.ee_speed = ee_speed;
  sin_.cuff_force = hs_.cuff_force;
  sin_.ticks_since_outer = static_cast<int>(ticks_since_outer_);
  sin_.seconds_since_heartbeat = t_ - last_heartbeat_;
  sin_.overruns = overruns_;
  sin_.tau_gravity = g_last_;
  sin_.tau_measured = hs_.tau_measured;
  sin_.homed = homed_;
  sin_.hardware_fault = hs_.fault;
  sin_.hardware_joint = hs_.fault_joint;
  sin_.hardware_code = hs_.fault_code;
  // Momentum observer at observer_rate while enabled, from the torque written meanwhile.
  if (observer_on_ && tick_ % observer_every_ == 0) {
    if (supervisor_.state() != safety::SafetyState::kEnabled) {
      observer_live_ = false;
      sin_.residual.setZero();
    } else if (!observer_live_) {
      observer_.reset(in_.q, in_.dq, in_.q_passive);
      observer_live_ = true;
    } else if (tau_count_ > 0) {
      tau_sum_ /= static_cast<double>(tau_count_);
      sin_.residual = observer_.update(in_.q, in_.dq, in_.q_passive, tau_sum_,
                                       static_cast<double>(tau_count_) / config_.inner_rate);
      ++observer_updates_;
      peak_residual_ = peak_residual_.cwiseMax(sin_.residual.cwiseAbs());
    }
    tau_sum_.setZero();
    tau_count_ = 0;
  }
  tau_out_ = supervisor_.update(sin_, tau_lim_);
  // Lateness: from the deadline until the command leaves for the drives.
  const auto run_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t_begin)
          .count();
  last_lateness_ns_ = wake_lateness_ns_ + run_ns;
  lateness_.record(last_lateness_ns_);
  hw_.command_state(supervisor_.state());
  hw_.write(tau_out_);
  tau_sum_ += tau_out_;
  ++tau_count_;
  for (int i = 0; i < n_; ++i) peak_tau_[i] = std::max(peak_tau_[i], std::abs(tau_out_[i]));
  // The outer tick runs in the same thread, after the inner tick it coincides with.
  if (tick_ % outer_every_ == 0) outer_tick();
  // Events of this tick, the host commands' included, to the host.
  safety::SafetyEvent e;
  while (supervisor_.pop_event(e)) events_.try_push(e);
  ++tick_;
  ++ticks_since_outer_;
  t_ = t0_ + static_cast<double>(tick_) / config_.inner_rate;
}

const Telemetry& Executive::publish() {
  Telemetry& tm = published_;
  tm.t = t_;
  tm.tick = tick_;
  tm.n = n_;
  for (int i = 0; i < n_; ++i) {
    tm.q[i] = in_.q[i];
    tm.dq[i] = in_.dq[i];
    tm.tau[i] = tau_out_[i];
    tm.q_r[i] = in_.q_r[i];
    tm.kp[i] = controller_.kp()[i];
    tm.kd[i] = controller_.kd()[i];
  }
  for (int k = 0; k < 3; ++k) tm.p_ee[k] = data_.mj->site_xpos[3 * robot_.site_ee + k];
  for (int k = 0; k < 3; ++k) tm.q_passive[k] = k < in_.q_passive.size() ? in_.q_passive[k] : 0.0;
  tm.elbow_valid = in_.elbow.valid;
  for (int k = 0; k < 3; ++k) tm.elbow[k] = in_.elbow.p[k];
  tm.cuff_force = hs_.cuff_force;
  tm.state = supervisor_.state();
  tm.last_lateness_ns = last_lateness_ns_;
  tm.trial = trial_;
  telemetry_.store(tm);
  return tm;
}

void Executive::run_lockstep(double seconds) {
  wake_lateness_ns_ = 0;
  const auto ticks = static_cast<std::uint64_t>(std::llround(seconds * config_.inner_rate));
  for (std::uint64_t k = 0; k < ticks; ++k) tick();
}

void Executive::start_realtime(double seconds) {
  if (running_.load()) throw std::logic_error("executive: realtime loop already running");
  if (rt_thread_.joinable()) rt_thread_.join();
  stop_requested_.store(false, std::memory_order_release);
  running_.store(true, std::memory_order_release);
  rt_thread_ = std::thread([this, seconds] {
    rt_warnings_ = apply_realtime(config_.realtime);
    Pacer pacer(static_cast<std::int64_t>(std::llround(1e9 / config_.inner_rate)),
                config_.realtime.spin_ns);
    const auto ticks = static_cast<std::uint64_t>(std::llround(seconds * config_.inner_rate));
    pacer.start();
    for (std::uint64_t k = 0; k < ticks && !stop_requested_.load(std::memory_order_acquire); ++k) {
      wake_lateness_ns_ = pacer.wait_next();
      overruns_ = pacer.overruns();
      tick();
    }
    wake_lateness_ns_ = 0;
    running_.store(false, std::memory_order_release);
  });
}

std::vector<std::string> Executive::join_realtime() {
  if (rt_thread_.joinable()) rt_thread_.join();
  return rt_warnings_;
}

std::vector<std::string> Executive::run_realtime(double seconds) {
  start_realtime(seconds);
  return join_realtime();
}

Executive::~Executive() {
  if (rt_thread_.joinable()) rt_thread_.join();
}

}  // namespace armrehab::rt
