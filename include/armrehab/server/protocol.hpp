#pragma once
// The dashboard's JSON-over-WebSocket protocol, version kProtocolVersion (docs/protocol.md).
//
// A client message is one JSON object of at most kMaxMessageBytes bytes:
//   {"v": 1, "id": <integer or string>, "type": "<command>", ...the command's fields}
// parse() turns it into a Command, or a ProtocolError with a code, a reason naming the field, the
// value and the allowed range, and the message's id when it could be read. Unknown fields are
// errors; numbers must be finite. Ranges that depend on the robot or the controller (a
// parameter's [min, max]) are checked by the backend, not here.
//
// Pure functions: no I/O, no global state, no exceptions escape parse(). This file and
// protocol.cpp build without the rest of the stack (fuzz/protocol_fuzz.cpp).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace armrehab::server {

inline constexpr int kProtocolVersion = 1;
inline constexpr std::size_t kMaxMessageBytes = 4096;   // a longer message is refused (too_large)
inline constexpr std::size_t kMaxIdBytes = 64;          // a string id
inline constexpr std::size_t kMaxNameBytes = 64;        // controller, strategy, parameter names
inline constexpr double kMinTrialSeconds = 0.1;         // start_trial, start_protocol: duration
inline constexpr double kMaxTrialSeconds = 3600.0;
inline constexpr int kMaxProtocolTrials = 1000;         // start_protocol: trials in [1, 1000]
inline constexpr double kMaxRestSeconds = 600.0;        // start_protocol: rest in [0, 600]

enum class ErrorCode {
  kParseError,    // not JSON
  kTooLarge,      // more than kMaxMessageBytes
  kBadMessage,    // not an object, a binary frame, or a missing or malformed id
  kBadVersion,    // "v" missing or not kProtocolVersion
  kUnknownType,   // "type" missing or not a command
  kMissingField,  // a required field is absent
  kBadField,      // a field of the wrong JSON type, or a field the command does not have
  kOutOfRange,    // a number outside its range, or not finite
  kRateLimited,   // over the connection's command rate (e-stop is never limited)
  kBusy,          // something in the way: a trial, a protocol, a controller switch, a full queue
  kRefused,       // the supervisor or the executive refused it (the reason says why)
  kNotFound,      // no such controller, strategy or parameter
  kUnsupported,   // the active controller has no such parameter (e.g. support_level)
  kTimeout,       // the executive did not confirm in time
  kUnavailable,   // the backend is stopping
};
// snake_case, e.g. "out_of_range".
const char* to_string(ErrorCode code);

// A request's id, echoed in its reply: an integer, a string, or none (could not be read).
struct RequestId {
  enum class Kind { kNone, kInteger, kString };
  Kind kind = Kind::kNone;
  std::int64_t integer = 0;
  std::string text;
  bool operator==(const RequestId&) const = default;
};

// The commands. Field ranges as in docs/protocol.md.
struct Enable {};
struct Disable {};
struct Estop {};
struct Reset {};
struct SelectController {
  std::string controller;  // a member's name, e.g. "joint_impedance"
  std::string strategy;    // empty: the controller's only member
};
struct StartTrial {
  double duration = 0;  // [s], in [kMinTrialSeconds, kMaxTrialSeconds]
};
struct StopTrial {};
struct StartProtocol {
  int trials = 0;         // in [1, kMaxProtocolTrials]
  double duration = 0;    // each trial [s], in [kMinTrialSeconds, kMaxTrialSeconds]
  double rest = 0;        // between trials [s], in [0, kMaxRestSeconds]
};
struct StopProtocol {};
struct SetSupport {
  double level = 0;  // the active controller's "support_level" parameter, finite
};
struct SetParameter {
  std::string name;  // a parameter of the active controller
  double value = 0;  // finite
};
struct GetState {};

using CommandBody = std::variant<Enable, Disable, Estop, Reset, SelectController, StartTrial,
                                 StopTrial, StartProtocol, StopProtocol, SetSupport, SetParameter,
                                 GetState>;

struct Command {
  RequestId id;
  CommandBody body;
};

struct ProtocolError {
  ErrorCode code = ErrorCode::kBadMessage;
  std::string reason;
  RequestId id;           // the message's id, if it could be read
  std::string command;    // the message's type, if it could be read
};

using ParseResult = std::variant<Command, ProtocolError>;

// Never throws.
ParseResult parse(std::string_view text);

// The wire name of a command, e.g. "select_controller".
const char* command_name(const CommandBody& body);

// The answer to one command. ok, or an error code and reason; result_json, if not empty, is a
// JSON value (built by the backend with serialize_* of messages.hpp) sent as "result".
struct Reply {
  bool ok = true;
  ErrorCode code = ErrorCode::kBadMessage;  // when !ok
  std::string reason;                       // when !ok
  std::string state;                        // the safety state after the command, if known
  std::string result_json;

  static Reply success(std::string state = {}) {
    Reply r;
    r.state = std::move(state);
    return r;
  }
  static Reply failure(ErrorCode code, std::string reason, std::string state = {}) {
    Reply r;
    r.ok = false;
    r.code = code;
    r.reason = std::move(reason);
    r.state = std::move(state);
    return r;
  }
};

// {"v":1,"type":"reply","id":..,"command":"..","ok":true[,"state":..][,"result":..]} or
// {"v":1,"type":"reply","id":..,"command":"..","ok":false,"error":{"code":..,"reason":..}}.
// An empty command name is omitted. Never throws for any input (invalid UTF-8 is replaced).
std::string serialize_reply(const RequestId& id, std::string_view command, const Reply& reply);
// The reply to a message that did not parse.
std::string serialize_error(const ProtocolError& error);

}  // namespace armrehab::server
