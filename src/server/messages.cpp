#include "armrehab/server/messages.hpp"

#include <cmath>

#include <nlohmann/json.hpp>

namespace armrehab::server {
namespace {

using ordered_json = nlohmann::ordered_json;

// The first n entries of a joint array.
ordered_json joints(const std::array<double, kMaxDof>& a, int n) {
  ordered_json out = ordered_json::array();
  for (int i = 0; i < n && i < kMaxDof; ++i) out.push_back(a[static_cast<std::size_t>(i)]);
  return out;
}

ordered_json parameters_json(const std::vector<ParameterView>& ps) {
  ordered_json out = ordered_json::array();
  for (const ParameterView& p : ps) {
    out.push_back({{"name", p.name}, {"min", p.min}, {"max", p.max}, {"value", p.value}, {"unit", p.unit}});
  }
  return out;
}

ordered_json strategy_json(const std::string& s) {
  if (s.empty()) return nullptr;
  return s;
}

ordered_json description_json(const Description& d) {
  ordered_json controllers = ordered_json::array();
  for (const ControllerView& c : d.controllers) {
    controllers.push_back({{"name", c.name},
                           {"strategy", strategy_json(c.strategy)},
                           {"parameters", parameters_json(c.parameters)}});
  }
  return {{"robot", d.robot},
          {"n", d.n},
          {"inner_rate_hz", d.inner_rate},
          {"outer_rate_hz", d.outer_rate},
          {"controllers", std::move(controllers)},
          {"active_controller", d.active}};
}

ordered_json protocol_json(const ProtocolProgress& p) {
  ordered_json j = {{"state", to_string(p.state)},
                    {"trials", p.trials},
                    {"current", p.current},
                    {"completed", p.completed},
                    {"duration", p.duration},
                    {"rest", p.rest}};
  if (!p.reason.empty()) j["reason"] = p.reason;
  return j;
}

std::string dump(const ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

const char* to_string(ProtocolState s) {
  switch (s) {
    case ProtocolState::kIdle: return "idle";
    case ProtocolState::kRunning: return "running";
    case ProtocolState::kResting: return "resting";
    case ProtocolState::kComplete: return "complete";
    case ProtocolState::kAborted: return "aborted";
  }
  return "unknown";
}

std::string serialize_hello(const Description& d, const ServerLimits& limits,
                            const std::string& version) {
  ordered_json j;
  j["v"] = kProtocolVersion;
  j["type"] = "hello";
  j["server"] = "armrehab";
  j["version"] = version;
  j["limits"] = {{"max_message_bytes", limits.max_message_bytes},
                 {"rate_burst", limits.rate_burst},
                 {"rate_per_second", limits.rate_per_second},
                 {"telemetry_hz", limits.telemetry_hz}};
  j["description"] = description_json(d);
  return dump(j);
}

std::string serialize_description(const Description& d) { return dump(description_json(d)); }

std::string serialize_telemetry(const TelemetryFrame& f) {
  const rt::Telemetry& tm = f.tm;
  const int n = tm.n;
  ordered_json j;
  j["v"] = kProtocolVersion;
  j["type"] = "telemetry";
  j["seq"] = f.seq;
  j["t"] = tm.t;
  j["tick"] = tm.tick;
  j["n"] = n;
  j["q"] = joints(tm.q, n);
  j["dq"] = joints(tm.dq, n);
  j["tau"] = joints(tm.tau, n);
  j["q_r"] = joints(tm.q_r, n);
  j["kp"] = joints(tm.kp, n);
  j["kd"] = joints(tm.kd, n);
  j["p_ee"] = {tm.p_ee[0], tm.p_ee[1], tm.p_ee[2]};
  j["cuff_force"] = tm.cuff_force;
  j["state"] = safety::to_string(tm.state);
  j["lateness_ns"] = tm.last_lateness_ns;
  j["controller"] = {{"index", f.controller},
                     {"name", f.controller_name},
                     {"strategy", strategy_json(f.strategy)}};
  ordered_json params = ordered_json::object();
  for (const ParameterView& p : f.parameters) params[p.name] = p.value;
  j["parameters"] = std::move(params);
  j["trial"] = {{"running", tm.trial.running},
                {"index", tm.trial.index},
                {"completed", tm.trial.completed},
                {"aborted", tm.trial.aborted},
                {"elapsed", tm.trial.elapsed},
                {"duration", tm.trial.duration},
                {"last_complete", tm.trial.last_complete}};
  j["protocol"] = protocol_json(f.protocol);
  if (!f.poses.empty()) {
    // 0.1 mm and 1e-5 in the quaternion: enough to draw, a third of the frame size.
    ordered_json poses = ordered_json::array();
    for (const auto& p : f.poses) {
      ordered_json row = ordered_json::array();
      for (double x : p) row.push_back(std::round(x * 1e5) / 1e5);
      poses.push_back(std::move(row));
    }
    j["poses"] = std::move(poses);
  }
  return dump(j);
}

std::string serialize_event(const Event& e) {
  ordered_json j;
  j["v"] = kProtocolVersion;
  j["type"] = "event";
  j["t"] = e.t;
  switch (e.kind) {
    case Event::Kind::kSafety:
      j["kind"] = "safety";
      j["from"] = safety::to_string(e.safety.from);
      j["to"] = safety::to_string(e.safety.to);
      j["cause"] = safety::to_string(e.safety.cause);
      j["refused"] = e.safety.from == e.safety.to;
      j["joint"] = e.safety.joint;
      j["value"] = e.safety.value;
      j["limit"] = e.safety.limit;
      break;
    case Event::Kind::kTrialStarted:
      j["kind"] = "trial_started";
      j["trial"] = e.trial;
      break;
    case Event::Kind::kTrialEnded:
      j["kind"] = "trial_ended";
      j["trial"] = e.trial;
      j["complete"] = e.complete;
      break;
    case Event::Kind::kProtocol:
      j["kind"] = "protocol";
      j["protocol"] = protocol_json(e.protocol);
      break;
  }
  return dump(j);
}

}  // namespace armrehab::server
