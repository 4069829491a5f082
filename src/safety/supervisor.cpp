#include "armrehab/safety/supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace armrehab::safety {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Checks that latch Fault, then those that latch ProtectiveStop, each in priority order: when
// several fail on one tick, the first one names the transition. The sensors' own checks come
// before the limits computed from the sensors: a drive's velocity is differenced from its counts,
// so an encoder jump over a bus is also a velocity far over its limit on the same tick, and the
// stop must be the sensor cause's, whose output holds gravity (is_sensor_cause), not
// tau_gravity - D dq from the jumped q and dq.
constexpr Cause kFaultChecks[] = {Cause::kDriveFault,   Cause::kDriveEmcy, Cause::kDriveHeartbeat,
                                   Cause::kTpdoMissing,  Cause::kReadTimeout, Cause::kNonFiniteSensor,
                                   Cause::kActuatorFault};
constexpr Cause kProtectiveChecks[] = {
    Cause::kNonFiniteCommand, Cause::kNotHomed,       Cause::kEncoderJump,   Cause::kStaleSensor,
    Cause::kPotDisagreement,  Cause::kPositionLimit,  Cause::kVelocityLimit, Cause::kEeSpeed,
    Cause::kCuffForce,        Cause::kTorqueLimit,    Cause::kMomentumResidual, Cause::kOuterWatchdog,
    Cause::kHeartbeatLoss,    Cause::kOverrunBudget};

constexpr int idx(Cause c) { return static_cast<int>(c); }

// Causes after which q, dq and tau_gravity are not trusted: the safe output holds tau_g_held.
bool is_sensor_cause(Cause c) {
  return c == Cause::kNonFiniteSensor || c == Cause::kReadTimeout || c == Cause::kEncoderJump ||
         c == Cause::kStaleSensor || c == Cause::kPotDisagreement || c == Cause::kDriveHeartbeat ||
         c == Cause::kTpdoMissing;
}

// Unilateral spring-damper inside soft_margin of either end (header formula).
double wall_torque(const SafetyLimits& L, int i, double q, double dq) {
  const double lo = L.q_min[i] + L.soft_margin;
  const double hi = L.q_max[i] - L.soft_margin;
  if (q < lo) return std::max(0.0, L.wall_stiffness * (lo - q) - L.wall_damping * dq);
  if (q > hi) return std::min(0.0, -L.wall_stiffness * (q - hi) - L.wall_damping * dq);
  return 0.0;
}

// Index of the first non-finite entry, or -1.
int first_nonfinite(const VecN& v) {
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return i;
  }
  return -1;
}

// Configuration errors: "safety limits: <field> = <value> is outside <range>".
[[noreturn]] void fail(const std::string& field, double value, const std::string& range) {
  std::ostringstream s;
  s << "safety limits: " << field << " = " << value << " is outside the allowed range " << range;
  throw std::invalid_argument(s.str());
}

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string at(const char* field, int i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

void require_positive(const std::string& field, double v) {
  if (!(std::isfinite(v) && v > 0.0)) fail(field, v, "(0, inf)");
}
void require_nonnegative(const std::string& field, double v) {
  if (!(std::isfinite(v) && v >= 0.0)) fail(field, v, "[0, inf)");
}
void require_ticks(const std::string& field, long v) {
  if (v < 1) fail(field, static_cast<double>(v), "[1, inf) ticks");
}
void require_size(const char* field, const VecN& v, int n) {
  if (v.size() != n) {
    fail(std::string(field) + ".size()", static_cast<double>(v.size()),
         "[" + std::to_string(n) + ", " + std::to_string(n) + "] (n)");
  }
}

void validate(const SafetyLimits& L) {
  if (L.n < 1 || L.n > kMaxDof) fail("n", L.n, "[1, " + std::to_string(kMaxDof) + "]");
  require_positive("inner_dt", L.inner_dt);
  require_size("q_min", L.q_min, L.n);
  require_size("q_max", L.q_max, L.n);
  require_size("dq_max", L.dq_max, L.n);
  require_size("tau_max", L.tau_max, L.n);
  double dq_fastest = 0.0;
  for (int i = 0; i < L.n; ++i) {
    if (!std::isfinite(L.q_min[i])) fail(at("q_min", i), L.q_min[i], "(-inf, inf)");
    if (!(std::isfinite(L.q_max[i]) && L.q_max[i] > L.q_min[i])) {
      fail(at("q_max", i), L.q_max[i],
           "(q_min[" + std::to_string(i) + "] = " + num(L.q_min[i]) + ", inf)");
    }
    const double half = 0.5 * (L.q_max[i] - L.q_min[i]);
    if (!(std::isfinite(L.soft_margin) && L.soft_margin >= 0.0 && L.soft_margin < half)) {
      fail("soft_margin", L.soft_margin,
           "[0, " + num(half) + ") (half the range of joint " + std::to_string(i) + ")");
    }
    require_positive(at("dq_max", i), L.dq_max[i]);
    require_positive(at("tau_max", i), L.tau_max[i]);
    dq_fastest = std::max(dq_fastest, L.dq_max[i]);
  }
  require_nonnegative("wall_stiffness", L.wall_stiffness);
  require_nonnegative("wall_damping", L.wall_damping);
  require_positive("ee_speed_max", L.ee_speed_max);
  require_ticks("torque_saturation_ticks", L.torque_saturation_ticks);
  require_positive("cuff_force_max", L.cuff_force_max);
  // A jump threshold below the largest legitimate step would stop normal motion.
  const double step = dq_fastest * L.inner_dt;
  if (!(std::isfinite(L.encoder_jump_max) && L.encoder_jump_max > step)) {
    fail("encoder_jump_max", L.encoder_jump_max,
         "(" + num(step) + ", inf) (max dq_max * inner_dt)");
  }
  require_ticks("stale_ticks", L.stale_ticks);
  require_positive("stale_speed", L.stale_speed);
  require_positive("pot_tolerance", L.pot_tolerance);
  require_ticks("pot_persist_ticks", L.pot_persist_ticks);
  require_ticks("outer_watchdog_ticks", L.outer_watchdog_ticks);
  require_positive("heartbeat_timeout_s", L.heartbeat_timeout_s);
  if (L.overrun_budget < 0)
    fail("overrun_budget", static_cast<double>(L.overrun_budget), "[0, inf)");
  if (!(L.overrun_window_s >= 0 && L.overrun_window_s <= 3600))
    fail("overrun_window_s", L.overrun_window_s, "[0, 3600] s");
  require_positive("actuator_tolerance", L.actuator_tolerance);
  require_ticks("actuator_persist_ticks", L.actuator_persist_ticks);
  if (L.residual_max.size() != 0) {
    require_size("residual_max", L.residual_max, L.n);
    for (int i = 0; i < L.n; ++i) require_positive(at("residual_max", i), L.residual_max[i]);
  }
  require_ticks("residual_ticks", L.residual_ticks);
  require_nonnegative("stop_damping", L.stop_damping);
  require_nonnegative("ramp_time", L.ramp_time);
}

}  // namespace

const char* to_string(Cause cause) {
  switch (cause) {
    case Cause::kNone: return "none";
    case Cause::kEnableRequest: return "enable_request";
    case Cause::kDisableRequest: return "disable_request";
    case Cause::kResetRequest: return "reset_request";
    case Cause::kEstopRequest: return "estop_request";
    case Cause::kPositionLimit: return "position_limit";
    case Cause::kVelocityLimit: return "velocity_limit";
    case Cause::kEeSpeed: return "ee_speed";
    case Cause::kTorqueLimit: return "torque_limit";
    case Cause::kCuffForce: return "cuff_force";
    case Cause::kNonFiniteCommand: return "non_finite_command";
    case Cause::kEncoderJump: return "encoder_jump";
    case Cause::kStaleSensor: return "stale_sensor";
    case Cause::kPotDisagreement: return "pot_disagreement";
    case Cause::kNotHomed: return "not_homed";
    case Cause::kOuterWatchdog: return "outer_watchdog";
    case Cause::kHeartbeatLoss: return "heartbeat_loss";
    case Cause::kOverrunBudget: return "overrun_budget";
    case Cause::kNoInput: return "no_input";
    case Cause::kNonFiniteSensor: return "non_finite_sensor";
    case Cause::kReadTimeout: return "read_timeout";
    case Cause::kActuatorFault: return "actuator_fault";
    case Cause::kDriveFault: return "drive_fault";
    case Cause::kDriveEmcy: return "drive_emcy";
    case Cause::kDriveHeartbeat: return "drive_heartbeat";
    case Cause::kTpdoMissing: return "tpdo_missing";
    case Cause::kMomentumResidual: return "momentum_residual";
  }
  return "unknown";
}

const char* to_string(SafetyState state) {
  switch (state) {
    case SafetyState::kDisabled: return "disabled";
    case SafetyState::kEnabled: return "enabled";
    case SafetyState::kProtectiveStop: return "protective_stop";
    case SafetyState::kFault: return "fault";
  }
  return "unknown";
}

SafetyLimits default_limits(const model::RobotModel& robot, double inner_dt) {
  if (!(std::isfinite(inner_dt) && inner_dt > 0.0)) fail("inner_dt", inner_dt, "(0, inf)");
  if (robot.n < 1 || robot.n > kMaxDof)
    fail("robot.n", robot.n, "[1, " + std::to_string(kMaxDof) + "]");
  const int n = robot.n;
  SafetyLimits L;
  L.n = n;
  L.inner_dt = inner_dt;
  L.q_min = robot.q_min;
  L.q_max = robot.q_max;
  L.tau_max = robot.tau_max;
  for (int i = 0; i < n; ++i) {
    if (!(std::isfinite(L.tau_max[i]) && L.tau_max[i] > 0.0)) {
      fail(at("robot.tau_max", i), L.tau_max[i],
           "(0, inf): the supervisor guards an actuated robot");
    }
  }
  const bool emu = robot.kind == model::ChainKind::kEmu;
  const auto ticks = [inner_dt](double seconds) {
    return static_cast<int>(std::max(1L, std::lround(seconds / inner_dt)));
  };
  // Speeds: the papers' 1.5 m/s end-effector limit; joint limits above therapy speeds.
  const double dq = emu ? 4.0 : 3.0;
  L.dq_max = VecN::Constant(n, dq);
  L.ee_speed_max = 1.5;
  // Walls: 5 deg margin (at most a quarter of the smallest range); at the hard limit the
  // spring gives half the weakest joint's torque; damping time constant B/K = 0.05 s.
  const double range = (L.q_max - L.q_min).minCoeff();
  L.soft_margin = std::min(deg2rad(5.0), 0.25 * range);
  L.wall_stiffness = 0.5 * L.tau_max.minCoeff() / L.soft_margin;
  L.wall_damping = 0.05 * L.wall_stiffness;
  L.torque_saturation_ticks = ticks(0.1);
  L.cuff_force_max = 80.0;
  // Ten times the largest step at dq_max, at least 0.01 rad.
  L.encoder_jump_max = std::max(10.0 * dq * inner_dt, 0.01);
  L.stale_ticks = ticks(0.05);
  L.stale_speed = 0.2;
  L.has_pots = emu;
  L.pot_tolerance = 0.05;
  L.pot_persist_ticks = ticks(0.02);
  L.outer_watchdog_ticks = ticks(0.05);
  L.actuator_persist_ticks = ticks(0.02);
  L.heartbeat_timeout_s = 0.5;
  // 20 ms of late ticks per second may pass (a VM's descheduling of a few ms); the outer
  // watchdog (50 ms) stops the robot for a single long stall.
  L.overrun_budget = std::max<long>(10, ticks(0.02));
  L.overrun_window_s = 1.0;
  const model::Anthropometrics reference = model::anthropometrics(75.0, 1.75);
  L.residual_max = residual_limits(robot, &reference);
  L.residual_ticks = ticks(0.02);
  L.stop_damping = 2.0;
  L.ramp_time = 0.05;
  return L;
}

VecN residual_limits(const model::RobotModel& robot, const model::Anthropometrics* subject) {
  constexpr double kG = 9.81;  // [m/s^2]
  const int n = robot.n;
  VecN w = VecN::Zero(n);
  double noise = 0.0;
  switch (robot.kind) {
    case model::ChainKind::kAble: {
      noise = kAbleResidualNoise;
      if (subject) {
        const model::Anthropometrics& a = *subject;
        const double m_fh = model::forearm_hand_mass(a), c_fh = model::forearm_hand_com(a);
        const double shoulder = kG * (a.upper_arm.mass * a.upper_arm.com + m_fh * (a.upper_arm.length + c_fh));
        const double elbow = kG * m_fh * c_fh;
        for (int i = 0; i < n; ++i) w[i] = i < 2 ? shoulder : elbow;  // joints 0-1 shoulder
      }
      break;
    }
    case model::ChainKind::kEmu: {
      noise = kEmuResidualNoise;
      if (subject) {
        const double m_arm = subject->upper_arm.mass + model::forearm_hand_mass(*subject);
        w.setConstant(kG * m_arm * kEmuLever);
      }
      break;
    }
    default: fail("robot.kind", static_cast<double>(robot.kind), "{able, emu}: the residual guards a robot");
  }
  return (w.array() + noise).matrix();
}

void Supervisor::configure(const SafetyLimits& limits) {
  validate(limits);
  limits_ = limits;
  configured_ = true;
  activate();
}

void Supervisor::activate() {
  const int n = limits_.n;
  state_ = SafetyState::kDisabled;
  stop_cause_ = Cause::kNone;
  cond_.fill(Condition{});
  have_input_ = false;
  input_clean_ = false;
  q_prev_.setZero(n);
  q_prev_valid_ = false;
  ticks_since_sample_ = 0;
  sat_ticks_.fill(0);
  frozen_ticks_.fill(0);
  pot_ticks_.fill(0);
  actuator_ticks_.fill(0);
  residual_ticks_.fill(0);
  stale_ticks_ = 0;
  overrun_level_ = 0;
  overrun_base_valid_ = false;
  last_overruns_ = 0;
  out_.setZero(n);
  tau_trip_.setZero(n);
  tau_g_held_.setZero(n);
  ramp_ticks_ = 0;
  events_.fill(SafetyEvent{});
  head_ = 0;
  pending_ = 0;
  event_count_ = 0;
  dropped_ = 0;
  counts_.fill(0);
  last_event_ = SafetyEvent{};
}

void Supervisor::set(Cause cause, int joint, double value, double limit) {
  Condition& c = cond_[idx(cause)];
  if (c.active) return;  // the first joint to fail names the condition
  c = Condition{true, joint, value, limit};
}

void Supervisor::evaluate(const SafetyInput& in, const VecN& tau_cmd) {
  const SafetyLimits& L = limits_;
  const int n = L.n;
  cond_.fill(Condition{});
  have_input_ = true;

  // Communication.
  if (!in.read_ok) set(Cause::kReadTimeout, -1, 0.0, 0.0);
  switch (in.hardware_fault) {
    case Cause::kDriveFault: case Cause::kDriveEmcy: case Cause::kDriveHeartbeat: case Cause::kTpdoMissing:
      set(in.hardware_fault, in.hardware_joint, in.hardware_code, 0.0);
      break;
    default: break;
  }

  // Sizes, then finiteness, of every sensor signal. A wrong size is logged as joint -1 with
  // value = that vector's size and limit = n.
  const VecN* signals[] = {&in.q, &in.dq, &in.tau_gravity, L.has_pots ? &in.q_pot : nullptr};
  for (const VecN* v : signals) {
    if (v && v->size() != n) set(Cause::kNonFiniteSensor, -1, static_cast<double>(v->size()), n);
  }
  if (!cond_[idx(Cause::kNonFiniteSensor)].active) {
    for (const VecN* v : signals) {
      const int j = v ? first_nonfinite(*v) : -1;
      if (j >= 0) set(Cause::kNonFiniteSensor, j, (*v)[j], 0.0);
    }
    if (!std::isfinite(in.ee_speed)) set(Cause::kNonFiniteSensor, -1, in.ee_speed, 0.0);
    if (!std::isfinite(in.cuff_force)) set(Cause::kNonFiniteSensor, -1, in.cuff_force, 0.0);
  }
  const bool usable = in.read_ok && !cond_[idx(Cause::kNonFiniteSensor)].active;

  if (usable) {
    // Hard position limits, joint speed, end-effector speed, interaction force.
    for (int i = 0; i < n; ++i) {
      if (in.q[i] < L.q_min[i]) set(Cause::kPositionLimit, i, in.q[i], L.q_min[i]);
      if (in.q[i] > L.q_max[i]) set(Cause::kPositionLimit, i, in.q[i], L.q_max[i]);
      if (std::abs(in.dq[i]) > L.dq_max[i]) {
        set(Cause::kVelocityLimit, i, in.dq[i], std::copysign(L.dq_max[i], in.dq[i]));
      }
    }
    if (in.ee_speed > L.ee_speed_max) set(Cause::kEeSpeed, -1, in.ee_speed, L.ee_speed_max);
    if (std::abs(in.cuff_force) > L.cuff_force_max) {
      set(Cause::kCuffForce, -1, std::abs(in.cuff_force), L.cuff_force_max);
    }

    if (in.fresh) {
      stale_ticks_ = 0;
      if (q_prev_valid_) {
        // Encoder jump: |q - q_prev| > encoder_jump_max + dq_max dt (gap - 1).
        const double gap = static_cast<double>(ticks_since_sample_ + 1);
        for (int i = 0; i < n; ++i) {
          const double d = in.q[i] - q_prev_[i];
          const double lim = L.encoder_jump_max + L.dq_max[i] * L.inner_dt * (gap - 1.0);
          if (std::abs(d) > lim) set(Cause::kEncoderJump, i, d, lim);
        }
        // Frozen joint: a fresh sample identical to the previous one while |dq| > stale_speed.
        for (int i = 0; i < n; ++i) {
          const bool frozen = in.q[i] == q_prev_[i] && std::abs(in.dq[i]) > L.stale_speed;
          frozen_ticks_[i] = frozen ? frozen_ticks_[i] + 1 : 0;
          if (frozen_ticks_[i] >= L.stale_ticks)
            set(Cause::kStaleSensor, i, in.dq[i], L.stale_speed);
        }
      }
      q_prev_ = in.q;
      q_prev_valid_ = true;
      ticks_since_sample_ = 0;
    } else {
      // No fresh sample for stale_ticks ticks in a row.
      ++stale_ticks_;
      ++ticks_since_sample_;
      if (stale_ticks_ >= L.stale_ticks) {
        set(Cause::kStaleSensor, -1, static_cast<double>(stale_ticks_), L.stale_ticks);
      }
    }

    // Encoder against potentiometer: |q_pot - q| > pot_tolerance for pot_persist_ticks.
    if (L.has_pots) {
      for (int i = 0; i < n; ++i) {
        const double e = in.q_pot[i] - in.q[i];
        pot_ticks_[i] = std::abs(e) > L.pot_tolerance ? pot_ticks_[i] + 1 : 0;
        if (pot_ticks_[i] >= L.pot_persist_ticks)
          set(Cause::kPotDisagreement, i, e, L.pot_tolerance);
      }
    }
  } else {
    ++ticks_since_sample_;
  }
  input_clean_ = usable && !cond_[idx(Cause::kEncoderJump)].active &&
                 !cond_[idx(Cause::kStaleSensor)].active &&
                 !cond_[idx(Cause::kPotDisagreement)].active;

  if (!in.homed) set(Cause::kNotHomed, -1, 0.0, 1.0);

  // Actuators: the torque the drives report against the torque written on the previous tick.
  if (usable && in.tau_measured.size() == n && in.tau_measured.allFinite()) {
    for (int i = 0; i < n; ++i) {
      const double e = in.tau_measured[i] - out_[i];
      const double tol = L.actuator_tolerance + 0.1 * std::abs(out_[i]);
      actuator_ticks_[i] = std::abs(e) > tol ? actuator_ticks_[i] + 1 : 0;
      if (actuator_ticks_[i] >= L.actuator_persist_ticks) {
        set(Cause::kActuatorFault, i, in.tau_measured[i], out_[i]);
      }
    }
  }

  // Momentum residual: |r_i| > residual_max_i for residual_ticks ticks in a row. A residual of
  // the wrong size or not finite is not checked (the observer restarts on non-finite input).
  const bool residual_checked = L.residual_max.size() == n && in.residual.size() == n &&
                                in.residual.allFinite();
  for (int i = 0; i < n; ++i) {
    const bool beyond = residual_checked && std::abs(in.residual[i]) > L.residual_max[i];
    residual_ticks_[i] = beyond ? residual_ticks_[i] + 1 : 0;
    if (residual_ticks_[i] >= L.residual_ticks) {
      set(Cause::kMomentumResidual, i, in.residual[i], std::copysign(L.residual_max[i], in.residual[i]));
    }
  }

  // Command: finite, and not saturated for torque_saturation_ticks ticks in a row.
  if (tau_cmd.size() != n) {
    set(Cause::kNonFiniteCommand, -1, static_cast<double>(tau_cmd.size()), n);
  } else if (const int j = first_nonfinite(tau_cmd); j >= 0) {
    set(Cause::kNonFiniteCommand, j, tau_cmd[j], 0.0);
  } else {
    for (int i = 0; i < n; ++i) {
      sat_ticks_[i] = std::abs(tau_cmd[i]) >= L.tau_max[i] ? sat_ticks_[i] + 1 : 0;
      if (sat_ticks_[i] >= L.torque_saturation_ticks) {
        set(Cause::kTorqueLimit, i, tau_cmd[i], std::copysign(L.tau_max[i], tau_cmd[i]));
      }
    }
  }

  // Loop health: outer loop, host heartbeat (ignored if negative or NaN), overrun budget.
  if (in.ticks_since_outer > L.outer_watchdog_ticks) {
    set(Cause::kOuterWatchdog, -1, in.ticks_since_outer, L.outer_watchdog_ticks);
  }
  const double hb = in.seconds_since_heartbeat;
  if (hb > L.heartbeat_timeout_s) set(Cause::kHeartbeatLoss, -1, hb, L.heartbeat_timeout_s);
  if (!overrun_base_valid_ || in.overruns < last_overruns_) {
    // The first input, or a counter that restarted: start from it with an empty bucket.
    last_overruns_ = in.overruns;
    overrun_level_ = 0;
    overrun_base_valid_ = true;
  }
  // The bucket: new overruns in, a steady drain out (none with a window <= 0).
  overrun_level_ += static_cast<double>(in.overruns - last_overruns_);
  if (L.overrun_window_s > 0) {
    overrun_level_ = std::max(0.0, overrun_level_ - static_cast<double>(L.overrun_budget) * L.inner_dt /
                                                        L.overrun_window_s);
  }
  last_overruns_ = in.overruns;
  if (overrun_level_ > static_cast<double>(L.overrun_budget)) {
    set(Cause::kOverrunBudget, -1, overrun_level_, static_cast<double>(L.overrun_budget));
  }
}

Cause Supervisor::first_failing(bool fault_only) const {
  for (Cause c : kFaultChecks) {
    if (cond_[idx(c)].active) return c;
  }
  if (fault_only) return Cause::kNone;
  for (Cause c : kProtectiveChecks) {
    if (cond_[idx(c)].active) return c;
  }
  return Cause::kNone;
}

bool Supervisor::condition_active(Cause cause) const {
  const int i = idx(cause);
  return i >= 0 && i < kCauseCount && cond_[i].active;
}

long Supervisor::count(Cause cause) const {
  const int i = idx(cause);
  return i >= 0 && i < kCauseCount ? counts_[i] : 0;
}

void Supervisor::record(double t, SafetyState to, Cause cause, int joint, double value,
                        double limit) {
  const SafetyEvent e{t, state_, to, cause, joint, value, limit};
  if (pending_ == kEventCapacity) {
    head_ = (head_ + 1) % kEventCapacity;
    --pending_;
    ++dropped_;
  }
  events_[(head_ + pending_) % kEventCapacity] = e;
  ++pending_;
  ++event_count_;
  ++counts_[idx(cause)];
  last_event_ = e;
}

void Supervisor::enter_stop(double t, SafetyState to, Cause cause) {
  const Condition& c = cond_[idx(cause)];
  if (c.active) {
    record(t, to, cause, c.joint, c.value, c.limit);
  } else {
    record(t, to, cause, -1, 0.0, 0.0);
  }
  state_ = to;
  stop_cause_ = cause;
  // Blend from the output last written, so the torque never steps.
  tau_trip_ = out_;
  ramp_ticks_ = 0;
}

bool Supervisor::pop_event(SafetyEvent& out) {
  if (pending_ == 0) return false;
  out = events_[head_];
  head_ = (head_ + 1) % kEventCapacity;
  --pending_;
  return true;
}

std::size_t Supervisor::drain(SafetyEvent* out, std::size_t max) {
  std::size_t k = 0;
  while (k < max && pop_event(out[k])) ++k;
  return k;
}

bool Supervisor::request_enable(double t) {
  if (!configured_) return false;
  if (state_ == SafetyState::kEnabled) return true;
  if (state_ != SafetyState::kDisabled) {
    record(t, state_, Cause::kEnableRequest, -1, 0.0, 0.0);
    return false;
  }
  if (!have_input_) {
    record(t, state_, Cause::kNoInput, -1, 0.0, 0.0);
    return false;
  }
  Cause blocking = cond_[idx(Cause::kNotHomed)].active ? Cause::kNotHomed : first_failing(false);
  if (blocking != Cause::kNone) {
    const Condition& c = cond_[idx(blocking)];
    record(t, state_, blocking, c.joint, c.value, c.limit);
    return false;
  }
  record(t, SafetyState::kEnabled, Cause::kEnableRequest, -1, 0.0, 0.0);
  state_ = SafetyState::kEnabled;
  return true;
}

bool Supervisor::request_disable(double t) {
  if (!configured_) return false;
  switch (state_) {
    case SafetyState::kDisabled: return true;
    case SafetyState::kEnabled:
      record(t, SafetyState::kDisabled, Cause::kDisableRequest, -1, 0.0, 0.0);
      state_ = SafetyState::kDisabled;
      return true;
    default:
      // A latched stop leaves only through request_reset().
      record(t, state_, Cause::kDisableRequest, -1, 0.0, 0.0);
      return false;
  }
}

bool Supervisor::request_estop(double t) {
  if (!configured_) return false;
  if (state_ == SafetyState::kEnabled) {
    enter_stop(t, SafetyState::kProtectiveStop, Cause::kEstopRequest);
  } else {
    record(t, state_, Cause::kEstopRequest, -1, 0.0, 0.0);
  }
  return true;
}

bool Supervisor::request_reset(double t) {
  if (!configured_) return false;
  if (state_ == SafetyState::kDisabled) return true;
  if (state_ == SafetyState::kEnabled) {
    record(t, state_, Cause::kResetRequest, -1, 0.0, 0.0);
    return false;
  }
  // Refused while any check other than homing (not needed to be Disabled) and the overrun
  // budget (which a reset renews) still fails.
  Cause blocking = Cause::kNone;
  for (Cause c : kFaultChecks) {
    if (blocking == Cause::kNone && cond_[idx(c)].active) blocking = c;
  }
  for (Cause c : kProtectiveChecks) {
    if (c == Cause::kNotHomed || c == Cause::kOverrunBudget) continue;
    if (blocking == Cause::kNone && cond_[idx(c)].active) blocking = c;
  }
  if (blocking != Cause::kNone) {
    const Condition& c = cond_[idx(blocking)];
    record(t, state_, blocking, c.joint, c.value, c.limit);
    return false;
  }
  record(t, SafetyState::kDisabled, Cause::kResetRequest, -1, 0.0, 0.0);
  state_ = SafetyState::kDisabled;
  stop_cause_ = Cause::kNone;
  overrun_level_ = 0;  // a reset renews the budget
  cond_[idx(Cause::kOverrunBudget)] = Condition{};
  return true;
}

void Supervisor::write_safe_output(const SafetyInput& in) {
  const SafetyLimits& L = limits_;
  const int n = L.n;
  // r = min(1, k dt / ramp_time), k = 1 on the tick the stop is entered.
  if (ramp_ticks_ < std::numeric_limits<long>::max()) ++ramp_ticks_;
  const double r = L.ramp_time > 0.0
                       ? std::min(1.0, static_cast<double>(ramp_ticks_) * L.inner_dt / L.ramp_time)
                       : 1.0;
  const bool held = state_ == SafetyState::kFault || is_sensor_cause(stop_cause_) ||
                    cond_[idx(Cause::kReadTimeout)].active ||
                    cond_[idx(Cause::kNonFiniteSensor)].active;
  for (int i = 0; i < n; ++i) {
    // tau_safe = tau_gravity - D dq, or the held gravity torque when the sensors are not trusted.
    double safe = held ? tau_g_held_[i] : in.tau_gravity[i] - L.stop_damping * in.dq[i];
    safe = std::clamp(safe, -L.tau_max[i], L.tau_max[i]);
    out_[i] = (1.0 - r) * tau_trip_[i] + r * safe;
  }
}

void Supervisor::clamp_output() {
  for (int i = 0; i < out_.size(); ++i) {
    const double m = limits_.tau_max[i];
    out_[i] = std::isfinite(out_[i]) ? std::clamp(out_[i], -m, m) : 0.0;
  }
}

const VecN& Supervisor::update(const SafetyInput& in, const VecN& tau_cmd) {
  if (!configured_) {
    out_.setZero(tau_cmd.size());
    return out_;
  }
  evaluate(in, tau_cmd);

  // Hold the gravity torque of the last clean tick, unless the current stop distrusts sensors.
  const bool distrust = state_ == SafetyState::kFault ||
                        (state_ == SafetyState::kProtectiveStop && is_sensor_cause(stop_cause_));
  if (input_clean_ && !distrust) tau_g_held_ = in.tau_gravity;

  // Transitions: fault checks latch Fault from Enabled or ProtectiveStop; protective checks
  // latch ProtectiveStop from Enabled. Disabled and Fault only record the conditions.
  if (state_ == SafetyState::kEnabled || state_ == SafetyState::kProtectiveStop) {
    const Cause fault = first_failing(true);
    if (fault != Cause::kNone) {
      enter_stop(in.t, SafetyState::kFault, fault);
    } else if (state_ == SafetyState::kEnabled) {
      const Cause stop = first_failing(false);
      if (stop != Cause::kNone) enter_stop(in.t, SafetyState::kProtectiveStop, stop);
    }
  }

  switch (state_) {
    case SafetyState::kDisabled: out_.setZero(limits_.n); break;
    case SafetyState::kEnabled:
      // tau = tau_cmd + tau_wall(q, dq); every input is finite here, or a check has tripped.
      for (int i = 0; i < limits_.n; ++i) {
        out_[i] = tau_cmd[i] + wall_torque(limits_, i, in.q[i], in.dq[i]);
      }
      break;
    default: write_safe_output(in); break;
  }
  clamp_output();
  return out_;
}

}  // namespace armrehab::safety
