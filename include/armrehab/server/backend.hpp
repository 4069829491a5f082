#pragma once
// The seam between the server and the robot. The server parses and rate-limits messages and
// hands each command to a Backend; it reads telemetry and events from it for its broadcaster.
// ExecutiveBackend (executive_backend.hpp) runs the real-time executive; tests may use others.

#include <functional>
#include <string>
#include <vector>

#include "armrehab/server/messages.hpp"
#include "armrehab/server/protocol.hpp"

namespace armrehab::server {

class Backend {
 public:
  using ReplyHandler = std::function<void(Reply)>;
  virtual ~Backend() = default;

  // Runs one parsed command. `done` is called exactly once with its reply, either before
  // execute() returns or later from the backend's own thread; it must not block. Never blocks
  // on the real-time side. Any thread.
  virtual void execute(const Command& command, ReplyHandler done) = 0;
  // The latest telemetry. Any thread.
  virtual TelemetryFrame telemetry() = 0;
  // The events since the last call, oldest first. One consumer thread.
  virtual std::vector<Event> drain_events() = 0;
  // The robot and its controllers, with the current parameter values. Any thread.
  virtual Description describe() = 0;
  // The 3D scene's geoms as JSON (GET /api/scene), empty when the backend has none. Any thread.
  virtual std::string scene_json() { return {}; }
};

}  // namespace armrehab::server
