#pragma once
// The server's own messages (docs/protocol.md): hello, telemetry and events, and the description
// of the robot and its controllers that hello and get_state carry. Each serialize_* returns one
// JSON object with "v": kProtocolVersion and its "type".

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "armrehab/rt/executive.hpp"
#include "armrehab/safety/supervisor.hpp"
#include "armrehab/server/protocol.hpp"

namespace armrehab::server {

// The host-side sequence of trials started by start_protocol.
enum class ProtocolState { kIdle, kRunning, kResting, kComplete, kAborted };
const char* to_string(ProtocolState state);  // "idle", "running", "resting", "complete", "aborted"

struct ProtocolProgress {
  ProtocolState state = ProtocolState::kIdle;
  int trials = 0;          // requested
  int current = 0;         // 1-based trial of the protocol running or last run; 0 before the first
  int completed = 0;       // trials of this protocol that ran their whole duration
  double duration = 0;     // each trial [s]
  double rest = 0;         // between trials [s]
  std::string reason;      // why it was aborted
};

// One parameter of a controller: spec and current value.
struct ParameterView {
  std::string name;
  double min = 0, max = 0, value = 0;
  std::string unit;
};

struct ControllerView {
  std::string name;
  std::string strategy;  // empty: none
  std::vector<ParameterView> parameters;
};

// The robot and its controllers.
struct Description {
  std::string robot;            // "emu", "able"
  int n = 0;                    // joints
  double inner_rate = 0;        // [Hz]
  double outer_rate = 0;        // [Hz]
  std::vector<ControllerView> controllers;
  int active = 0;               // index into controllers
};

// One telemetry sample: the executive's snapshot and the host's view of the controller and the
// protocol.
struct TelemetryFrame {
  std::uint64_t seq = 0;        // frames built since the backend started
  rt::Telemetry tm;
  int controller = 0;           // active member
  std::string controller_name, strategy;
  std::vector<ParameterView> parameters;  // of the active controller, with current values
  ProtocolProgress protocol;
  // World poses of the scene's geoms (position, quaternion w x y z), in GET /api/scene's order.
  std::vector<std::array<double, 7>> poses;
};

// An event for every client: a safety event of the supervisor, or a trial or protocol boundary.
struct Event {
  enum class Kind { kSafety, kTrialStarted, kTrialEnded, kProtocol };
  Kind kind = Kind::kSafety;
  double t = 0;                  // session time [s]
  safety::SafetyEvent safety;    // kSafety
  int trial = 0;                 // kTrial*: executive trial index
  bool complete = false;         // kTrialEnded
  ProtocolProgress protocol;     // kProtocol
};

struct ServerLimits {
  std::size_t max_message_bytes = kMaxMessageBytes;
  double rate_burst = 0;         // commands
  double rate_per_second = 0;    // commands/s
  double telemetry_hz = 0;
};

// {"v":1,"type":"hello",...}: the server, the limits and the description.
std::string serialize_hello(const Description& d, const ServerLimits& limits,
                            const std::string& version);
// The description alone as a JSON object (the "result" of get_state).
std::string serialize_description(const Description& d);
std::string serialize_telemetry(const TelemetryFrame& f);
std::string serialize_event(const Event& e);

}  // namespace armrehab::server
