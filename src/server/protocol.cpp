#include "armrehab/server/protocol.hpp"

#include <cmath>
#include <cstdio>
#include <exception>
#include <initializer_list>
#include <limits>

#include <nlohmann/json.hpp>

namespace armrehab::server {
namespace {

using json = nlohmann::json;
using ordered_json = nlohmann::ordered_json;

// A user-supplied string, cut for quoting in a reason.
std::string quote_input(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out = "'";
  out.append(s.substr(0, kMax));
  if (s.size() > kMax) out += "...";
  out += "'";
  return out;
}

std::string number_text(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

const char* type_name(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

// The checks of one message's fields; the first failure is kept, with the id and type.
class Reader {
 public:
  Reader(const json& obj, RequestId id, std::string command)
      : obj_(obj), id_(std::move(id)), command_(std::move(command)) {}

  bool failed() const { return error_.has_value(); }
  ProtocolError error() const { return *error_; }
  const RequestId& id() const { return id_; }

  void fail(ErrorCode code, std::string reason) {
    if (!error_) error_ = ProtocolError{code, std::move(reason), id_, command_};
  }

  // Every key is one of v, id, type or the command's fields.
  void only(std::initializer_list<const char*> fields) {
    for (auto it = obj_.begin(); it != obj_.end(); ++it) {
      const std::string& key = it.key();
      if (key == "v" || key == "id" || key == "type") continue;
      bool known = false;
      for (const char* f : fields) known = known || key == f;
      if (!known) {
        fail(ErrorCode::kBadField, "unknown field " + quote_input(key) + " for command " + command_);
        return;
      }
    }
  }

  // A finite number in [lo, hi], in `unit`; nullopt if absent and optional.
  std::optional<double> number(const char* key, bool required, double lo, double hi,
                               const char* unit) {
    const auto it = obj_.find(key);
    if (it == obj_.end()) {
      if (required) fail(ErrorCode::kMissingField, std::string("missing field ") + key);
      return std::nullopt;
    }
    if (!it->is_number()) {
      fail(ErrorCode::kBadField, std::string(key) + " must be a number, got " + type_name(*it));
      return std::nullopt;
    }
    const double x = it->get<double>();
    if (!std::isfinite(x)) {
      fail(ErrorCode::kOutOfRange, std::string(key) + " is not a finite number");
      return std::nullopt;
    }
    if (!(x >= lo && x <= hi)) {
      fail(ErrorCode::kOutOfRange, std::string(key) + " = " + number_text(x) + unit +
                                       " is outside [" + number_text(lo) + ", " +
                                       number_text(hi) + "]" + unit);
      return std::nullopt;
    }
    return x;
  }

  // An integer in [lo, hi].
  std::optional<int> integer(const char* key, int lo, int hi) {
    const auto it = obj_.find(key);
    if (it == obj_.end()) {
      fail(ErrorCode::kMissingField, std::string("missing field ") + key);
      return std::nullopt;
    }
    if (!it->is_number_integer()) {
      fail(ErrorCode::kBadField, std::string(key) + " must be an integer, got " +
                                     (it->is_number() ? "a fraction" : type_name(*it)));
      return std::nullopt;
    }
    // Unsigned values above the int64 range count as too large.
    const bool too_large = it->is_number_unsigned() &&
                           it->get<std::uint64_t>() > static_cast<std::uint64_t>(hi);
    const std::int64_t x = too_large ? std::numeric_limits<std::int64_t>::max() : it->get<std::int64_t>();
    if (too_large || x < lo || x > hi) {
      fail(ErrorCode::kOutOfRange, std::string(key) + " = " + it->dump() + " is outside [" +
                                       std::to_string(lo) + ", " + std::to_string(hi) + "]");
      return std::nullopt;
    }
    return static_cast<int>(x);
  }

  // A string of 1 .. kMaxNameBytes bytes; nullopt if absent and optional.
  std::optional<std::string> name(const char* key, bool required) {
    const auto it = obj_.find(key);
    if (it == obj_.end()) {
      if (required) fail(ErrorCode::kMissingField, std::string("missing field ") + key);
      return std::nullopt;
    }
    if (!it->is_string()) {
      fail(ErrorCode::kBadField, std::string(key) + " must be a string, got " + type_name(*it));
      return std::nullopt;
    }
    const std::string& s = it->get_ref<const std::string&>();
    if (s.empty() || s.size() > kMaxNameBytes) {
      fail(ErrorCode::kOutOfRange, std::string(key) + " must have 1 to " +
                                       std::to_string(kMaxNameBytes) + " bytes, got " +
                                       std::to_string(s.size()));
      return std::nullopt;
    }
    return s;
  }

 private:
  const json& obj_;
  RequestId id_;
  std::string command_;
  std::optional<ProtocolError> error_;
};

ProtocolError error(ErrorCode code, std::string reason, RequestId id = {}, std::string command = {}) {
  return ProtocolError{code, std::move(reason), std::move(id), std::move(command)};
}

// The fields of each command, checked by r; nullopt after a failure.
std::optional<CommandBody> read_body(const std::string& type, Reader& r) {
  const auto none = [&](auto body) -> std::optional<CommandBody> {
    r.only({});
    if (r.failed()) return std::nullopt;
    return CommandBody{body};
  };
  if (type == "enable") return none(Enable{});
  if (type == "disable") return none(Disable{});
  if (type == "estop") return none(Estop{});
  if (type == "reset") return none(Reset{});
  if (type == "stop_trial") return none(StopTrial{});
  if (type == "stop_protocol") return none(StopProtocol{});
  if (type == "get_state") return none(GetState{});
  if (type == "select_controller") {
    r.only({"controller", "strategy"});
    SelectController c;
    const auto controller = r.name("controller", true);
    const auto strategy = r.name("strategy", false);
    if (r.failed()) return std::nullopt;
    c.controller = *controller;
    c.strategy = strategy.value_or("");
    return CommandBody{c};
  }
  if (type == "start_trial") {
    r.only({"duration"});
    const auto d = r.number("duration", true, kMinTrialSeconds, kMaxTrialSeconds, " s");
    if (r.failed()) return std::nullopt;
    return CommandBody{StartTrial{*d}};
  }
  if (type == "start_protocol") {
    r.only({"trials", "duration", "rest"});
    const auto trials = r.integer("trials", 1, kMaxProtocolTrials);
    const auto d = r.number("duration", true, kMinTrialSeconds, kMaxTrialSeconds, " s");
    const auto rest = r.number("rest", false, 0.0, kMaxRestSeconds, " s");
    if (r.failed()) return std::nullopt;
    return CommandBody{StartProtocol{*trials, *d, rest.value_or(0.0)}};
  }
  if (type == "set_support") {
    r.only({"level"});
    const double inf = std::numeric_limits<double>::infinity();
    const auto level = r.number("level", true, -inf, inf, "");
    if (r.failed()) return std::nullopt;
    return CommandBody{SetSupport{*level}};
  }
  if (type == "set_parameter") {
    r.only({"name", "value"});
    const double inf = std::numeric_limits<double>::infinity();
    const auto name = r.name("name", true);
    const auto value = r.number("value", true, -inf, inf, "");
    if (r.failed()) return std::nullopt;
    return CommandBody{SetParameter{*name, *value}};
  }
  r.fail(ErrorCode::kUnknownType, "unknown command " + quote_input(type));
  return std::nullopt;
}

ParseResult parse_object(const json& j) {
  if (!j.is_object()) return error(ErrorCode::kBadMessage, "a message must be a JSON object");
  // The id first, so that every later error can echo it.
  RequestId id;
  const auto idit = j.find("id");
  if (idit == j.end()) return error(ErrorCode::kBadMessage, "missing field id");
  if (idit->is_number_integer()) {
    if (idit->is_number_unsigned() &&
        idit->get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      return error(ErrorCode::kBadMessage, "id " + idit->dump() + " is outside the 64-bit signed range");
    }
    id.kind = RequestId::Kind::kInteger;
    id.integer = idit->get<std::int64_t>();
  } else if (idit->is_string()) {
    const std::string& s = idit->get_ref<const std::string&>();
    if (s.empty() || s.size() > kMaxIdBytes) {
      return error(ErrorCode::kBadMessage, "a string id must have 1 to " +
                                               std::to_string(kMaxIdBytes) + " bytes, got " +
                                               std::to_string(s.size()));
    }
    id.kind = RequestId::Kind::kString;
    id.text = s;
  } else {
    return error(ErrorCode::kBadMessage,
                 std::string("id must be an integer or a string, got ") + type_name(*idit));
  }
  // The type, echoed from here on if it is a string.
  std::string type;
  const auto tit = j.find("type");
  if (tit != j.end() && tit->is_string()) type = tit->get<std::string>();
  // The version.
  const auto vit = j.find("v");
  if (vit == j.end()) {
    return error(ErrorCode::kBadVersion,
                 "missing field v (the protocol version, " + std::to_string(kProtocolVersion) + ")",
                 id, type);
  }
  if (!vit->is_number_integer() || vit->get<std::int64_t>() != kProtocolVersion ||
      (vit->is_number_unsigned() && vit->get<std::uint64_t>() != static_cast<std::uint64_t>(kProtocolVersion))) {
    return error(ErrorCode::kBadVersion, "protocol version " + vit->dump().substr(0, 40) +
                                             " is not supported; this server speaks version " +
                                             std::to_string(kProtocolVersion),
                 id, type);
  }
  if (tit == j.end()) return error(ErrorCode::kUnknownType, "missing field type", id);
  if (!tit->is_string()) {
    return error(ErrorCode::kUnknownType, std::string("type must be a string, got ") + type_name(*tit), id);
  }
  Reader r(j, id, type);
  std::optional<CommandBody> body = read_body(type, r);
  if (!body) return r.error();
  return Command{id, std::move(*body)};
}

ordered_json id_json(const RequestId& id) {
  switch (id.kind) {
    case RequestId::Kind::kInteger: return id.integer;
    case RequestId::Kind::kString: return id.text;
    case RequestId::Kind::kNone: break;
  }
  return nullptr;
}

std::string dump(const ordered_json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kParseError: return "parse_error";
    case ErrorCode::kTooLarge: return "too_large";
    case ErrorCode::kBadMessage: return "bad_message";
    case ErrorCode::kBadVersion: return "bad_version";
    case ErrorCode::kUnknownType: return "unknown_type";
    case ErrorCode::kMissingField: return "missing_field";
    case ErrorCode::kBadField: return "bad_field";
    case ErrorCode::kOutOfRange: return "out_of_range";
    case ErrorCode::kRateLimited: return "rate_limited";
    case ErrorCode::kBusy: return "busy";
    case ErrorCode::kRefused: return "refused";
    case ErrorCode::kNotFound: return "not_found";
    case ErrorCode::kUnsupported: return "unsupported";
    case ErrorCode::kTimeout: return "timeout";
    case ErrorCode::kUnavailable: return "unavailable";
  }
  return "unknown";
}

const char* command_name(const CommandBody& body) {
  struct Names {
    const char* operator()(const Enable&) const { return "enable"; }
    const char* operator()(const Disable&) const { return "disable"; }
    const char* operator()(const Estop&) const { return "estop"; }
    const char* operator()(const Reset&) const { return "reset"; }
    const char* operator()(const SelectController&) const { return "select_controller"; }
    const char* operator()(const StartTrial&) const { return "start_trial"; }
    const char* operator()(const StopTrial&) const { return "stop_trial"; }
    const char* operator()(const StartProtocol&) const { return "start_protocol"; }
    const char* operator()(const StopProtocol&) const { return "stop_protocol"; }
    const char* operator()(const SetSupport&) const { return "set_support"; }
    const char* operator()(const SetParameter&) const { return "set_parameter"; }
    const char* operator()(const GetState&) const { return "get_state"; }
  };
  return std::visit(Names{}, body);
}

ParseResult parse(std::string_view text) {
  if (text.size() > kMaxMessageBytes) {
    return error(ErrorCode::kTooLarge, "message of " + std::to_string(text.size()) +
                                           " bytes exceeds the limit of " +
                                           std::to_string(kMaxMessageBytes) + " bytes");
  }
  try {
    const json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return error(ErrorCode::kParseError, "not valid JSON");
    return parse_object(j);
  } catch (const std::exception& e) {
    return error(ErrorCode::kParseError, std::string("not a valid message: ") + e.what());
  }
}

std::string serialize_reply(const RequestId& id, std::string_view command, const Reply& reply) {
  ordered_json j;
  j["v"] = kProtocolVersion;
  j["type"] = "reply";
  j["id"] = id_json(id);
  if (!command.empty()) j["command"] = std::string(command);
  j["ok"] = reply.ok;
  if (!reply.state.empty()) j["state"] = reply.state;
  if (!reply.ok) j["error"] = {{"code", to_string(reply.code)}, {"reason", reply.reason}};
  if (!reply.result_json.empty()) {
    ordered_json result = ordered_json::parse(reply.result_json, nullptr, false);
    if (!result.is_discarded()) j["result"] = std::move(result);
  }
  return dump(j);
}

std::string serialize_error(const ProtocolError& e) {
  return serialize_reply(e.id, e.command, Reply::failure(e.code, e.reason));
}

}  // namespace armrehab::server
