// The message parser and the serializers against docs/protocol.md: every command with its fields,
// every error code parse() gives, the limits, and replies, telemetry and events as JSON.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "armrehab/server/messages.hpp"
#include "armrehab/server/protocol.hpp"

namespace armrehab::server {
namespace {

using nlohmann::json;

Command parse_ok(const std::string& text) {
  ParseResult r = parse(text);
  if (auto* e = std::get_if<ProtocolError>(&r)) {
    ADD_FAILURE() << text << " -> " << to_string(e->code) << ": " << e->reason;
    return {};
  }
  return std::get<Command>(r);
}

ProtocolError parse_error(const std::string& text) {
  ParseResult r = parse(text);
  if (!std::holds_alternative<ProtocolError>(r)) {
    ADD_FAILURE() << text << " parsed, expected an error";
    return {};
  }
  return std::get<ProtocolError>(r);
}

TEST(ProtocolParse, EveryCommandWithItsFields) {
  EXPECT_TRUE(std::holds_alternative<Enable>(parse_ok(R"({"v":1,"id":1,"type":"enable"})").body));
  EXPECT_TRUE(std::holds_alternative<Disable>(parse_ok(R"({"v":1,"id":1,"type":"disable"})").body));
  EXPECT_TRUE(std::holds_alternative<Estop>(parse_ok(R"({"v":1,"id":1,"type":"estop"})").body));
  EXPECT_TRUE(std::holds_alternative<Reset>(parse_ok(R"({"v":1,"id":1,"type":"reset"})").body));
  EXPECT_TRUE(std::holds_alternative<StopTrial>(parse_ok(R"({"v":1,"id":1,"type":"stop_trial"})").body));
  EXPECT_TRUE(std::holds_alternative<StopProtocol>(parse_ok(R"({"v":1,"id":1,"type":"stop_protocol"})").body));
  EXPECT_TRUE(std::holds_alternative<GetState>(parse_ok(R"({"v":1,"id":1,"type":"get_state"})").body));

  const Command sel = parse_ok(R"({"v":1,"id":2,"type":"select_controller","controller":"aan","strategy":"EEB"})");
  ASSERT_TRUE(std::holds_alternative<SelectController>(sel.body));
  EXPECT_EQ(std::get<SelectController>(sel.body).controller, "aan");
  EXPECT_EQ(std::get<SelectController>(sel.body).strategy, "EEB");
  const Command sel2 = parse_ok(R"({"v":1,"id":2,"type":"select_controller","controller":"transparent"})");
  EXPECT_EQ(std::get<SelectController>(sel2.body).strategy, "");

  const Command st = parse_ok(R"({"v":1,"id":3,"type":"start_trial","duration":12.5})");
  EXPECT_EQ(std::get<StartTrial>(st.body).duration, 12.5);

  const Command sp = parse_ok(R"({"v":1,"id":4,"type":"start_protocol","trials":10,"duration":5,"rest":2})");
  EXPECT_EQ(std::get<StartProtocol>(sp.body).trials, 10);
  EXPECT_EQ(std::get<StartProtocol>(sp.body).duration, 5.0);
  EXPECT_EQ(std::get<StartProtocol>(sp.body).rest, 2.0);
  const Command sp2 = parse_ok(R"({"v":1,"id":4,"type":"start_protocol","trials":1,"duration":0.1})");
  EXPECT_EQ(std::get<StartProtocol>(sp2.body).rest, 0.0);

  const Command ss = parse_ok(R"({"v":1,"id":5,"type":"set_support","level":0.75})");
  EXPECT_EQ(std::get<SetSupport>(ss.body).level, 0.75);

  const Command pm = parse_ok(R"({"v":1,"id":6,"type":"set_parameter","name":"kp0","value":-3})");
  EXPECT_EQ(std::get<SetParameter>(pm.body).name, "kp0");
  EXPECT_EQ(std::get<SetParameter>(pm.body).value, -3.0);
}

TEST(ProtocolParse, IdIsAnIntegerOrAStringAndIsKeptForErrors) {
  const Command a = parse_ok(R"({"v":1,"id":-9007199254740993,"type":"enable"})");
  EXPECT_EQ(a.id.kind, RequestId::Kind::kInteger);
  EXPECT_EQ(a.id.integer, -9007199254740993LL);
  const Command b = parse_ok(R"({"v":1,"id":"abc-1","type":"enable"})");
  EXPECT_EQ(b.id.kind, RequestId::Kind::kString);
  EXPECT_EQ(b.id.text, "abc-1");
  // Later errors echo the id and the type.
  const ProtocolError e = parse_error(R"({"v":1,"id":"x7","type":"start_trial"})");
  EXPECT_EQ(e.code, ErrorCode::kMissingField);
  EXPECT_EQ(e.id.text, "x7");
  EXPECT_EQ(e.command, "start_trial");
}

struct ErrorCase {
  const char* text;
  ErrorCode code;
  const char* reason_part;
};

class ProtocolErrors : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(ProtocolErrors, GiveTheirCodeAndAReason) {
  const ErrorCase& c = GetParam();
  const ProtocolError e = parse_error(c.text);
  EXPECT_EQ(e.code, c.code) << c.text << ": " << e.reason;
  EXPECT_NE(e.reason.find(c.reason_part), std::string::npos) << c.text << ": " << e.reason;
}

INSTANTIATE_TEST_SUITE_P(
    EveryCode, ProtocolErrors,
    ::testing::Values(
        ErrorCase{"", ErrorCode::kParseError, "not valid JSON"},
        ErrorCase{"{\"v\":1,", ErrorCode::kParseError, "not valid JSON"},
        ErrorCase{"{\"v\":NaN}", ErrorCode::kParseError, "not valid JSON"},
        ErrorCase{"[1,2]", ErrorCode::kBadMessage, "object"},
        ErrorCase{"\"enable\"", ErrorCode::kBadMessage, "object"},
        ErrorCase{R"({"v":1,"type":"enable"})", ErrorCode::kBadMessage, "missing field id"},
        ErrorCase{R"({"v":1,"id":null,"type":"enable"})", ErrorCode::kBadMessage, "integer or a string"},
        ErrorCase{R"({"v":1,"id":1.5,"type":"enable"})", ErrorCode::kBadMessage, "integer or a string"},
        ErrorCase{R"({"v":1,"id":"","type":"enable"})", ErrorCode::kBadMessage, "1 to 64 bytes"},
        ErrorCase{R"({"v":1,"id":18446744073709551615,"type":"enable"})", ErrorCode::kBadMessage,
                  "64-bit"},
        ErrorCase{R"({"id":1,"type":"enable"})", ErrorCode::kBadVersion, "missing field v"},
        ErrorCase{R"({"v":2,"id":1,"type":"enable"})", ErrorCode::kBadVersion, "version 2"},
        ErrorCase{R"({"v":"1","id":1,"type":"enable"})", ErrorCode::kBadVersion, "not supported"},
        ErrorCase{R"({"v":1.0,"id":1,"type":"enable"})", ErrorCode::kBadVersion, "not supported"},
        ErrorCase{R"({"v":1,"id":1})", ErrorCode::kUnknownType, "missing field type"},
        ErrorCase{R"({"v":1,"id":1,"type":7})", ErrorCode::kUnknownType, "must be a string"},
        ErrorCase{R"({"v":1,"id":1,"type":"launch"})", ErrorCode::kUnknownType, "unknown command 'launch'"},
        ErrorCase{R"({"v":1,"id":1,"type":"enable","force":true})", ErrorCode::kBadField,
                  "unknown field 'force'"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_trial"})", ErrorCode::kMissingField,
                  "missing field duration"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_trial","duration":"5"})", ErrorCode::kBadField,
                  "duration must be a number"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_trial","duration":0})", ErrorCode::kOutOfRange,
                  "outside [0.1, 3600]"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_trial","duration":3600.5})", ErrorCode::kOutOfRange,
                  "outside [0.1, 3600]"},
        // JSON has no inf or NaN; a literal that overflows a double is not valid JSON either.
        ErrorCase{R"({"v":1,"id":1,"type":"start_trial","duration":1e999})", ErrorCode::kParseError,
                  "not valid JSON"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_protocol","duration":5})", ErrorCode::kMissingField,
                  "missing field trials"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_protocol","trials":2.5,"duration":5})",
                  ErrorCode::kBadField, "trials must be an integer"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_protocol","trials":0,"duration":5})",
                  ErrorCode::kOutOfRange, "outside [1, 1000]"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_protocol","trials":99999999999999999999,"duration":5})",
                  ErrorCode::kBadField, "trials must be an integer"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_protocol","trials":18446744073709551615,"duration":5})",
                  ErrorCode::kOutOfRange, "outside [1, 1000]"},
        ErrorCase{R"({"v":1,"id":1,"type":"start_protocol","trials":3,"duration":5,"rest":-1})",
                  ErrorCode::kOutOfRange, "rest = -1 s"},
        ErrorCase{R"({"v":1,"id":1,"type":"select_controller"})", ErrorCode::kMissingField,
                  "missing field controller"},
        ErrorCase{R"({"v":1,"id":1,"type":"select_controller","controller":3})", ErrorCode::kBadField,
                  "must be a string"},
        ErrorCase{R"({"v":1,"id":1,"type":"select_controller","controller":""})", ErrorCode::kOutOfRange,
                  "1 to 64 bytes"},
        ErrorCase{R"({"v":1,"id":1,"type":"set_support","level":-1e400})", ErrorCode::kParseError,
                  "not valid JSON"},
        ErrorCase{R"({"v":1,"id":1,"type":"set_support","level":null})", ErrorCode::kBadField,
                  "level must be a number, got null"},
        ErrorCase{R"({"v":1,"id":1,"type":"set_parameter","value":1})", ErrorCode::kMissingField,
                  "missing field name"},
        ErrorCase{R"({"v":1,"id":1,"type":"set_parameter","name":"kp0"})", ErrorCode::kMissingField,
                  "missing field value"},
        ErrorCase{R"({"v":1,"id":1,"type":"set_parameter","name":"kp0","value":[1]})",
                  ErrorCode::kBadField, "value must be a number, got an array"}));

TEST(ProtocolParse, RefusesMessagesOverTheSizeLimitBeforeParsing) {
  // A valid command padded with white space to one byte over the limit.
  std::string text = R"({"v":1,"id":1,"type":"enable"})";
  const std::string at_limit = text + std::string(kMaxMessageBytes - text.size(), ' ');
  EXPECT_TRUE(std::holds_alternative<Command>(parse(at_limit)));
  const ProtocolError e = parse_error(at_limit + " ");
  EXPECT_EQ(e.code, ErrorCode::kTooLarge);
  EXPECT_NE(e.reason.find("4097 bytes"), std::string::npos) << e.reason;
}

TEST(ProtocolParse, DeepNestingAndInvalidUtf8AreErrorsNotCrashes) {
  const std::string deep = std::string(2000, '[') + std::string(2000, ']');
  EXPECT_EQ(parse_error(deep).code, ErrorCode::kBadMessage);
  EXPECT_EQ(parse_error("{\"v\":1,\"id\":\"\xff\xfe\",\"type\":\"enable\"}").code, ErrorCode::kParseError);
}

TEST(ProtocolSerialize, ReplyEchoesTheIdAndCarriesTheErrorOrTheResult) {
  RequestId id;
  id.kind = RequestId::Kind::kString;
  id.text = "a1";
  const json ok = json::parse(serialize_reply(id, "enable", Reply::success("enabled")));
  EXPECT_EQ(ok["v"], kProtocolVersion);
  EXPECT_EQ(ok["type"], "reply");
  EXPECT_EQ(ok["id"], "a1");
  EXPECT_EQ(ok["command"], "enable");
  EXPECT_EQ(ok["ok"], true);
  EXPECT_EQ(ok["state"], "enabled");
  EXPECT_FALSE(ok.contains("error"));

  id = {RequestId::Kind::kInteger, 42, {}};
  Reply r = Reply::failure(ErrorCode::kRefused, "enable refused in protective_stop", "protective_stop");
  const json bad = json::parse(serialize_reply(id, "enable", r));
  EXPECT_EQ(bad["id"], 42);
  EXPECT_EQ(bad["ok"], false);
  EXPECT_EQ(bad["error"]["code"], "refused");
  EXPECT_EQ(bad["error"]["reason"], "enable refused in protective_stop");

  Reply with = Reply::success();
  with.result_json = R"({"robot":"emu"})";
  EXPECT_EQ(json::parse(serialize_reply(id, "get_state", with))["result"]["robot"], "emu");

  // An error for a message without a readable id has "id": null and no command.
  const json e = json::parse(serialize_error(parse_error("[]")));
  EXPECT_TRUE(e["id"].is_null());
  EXPECT_FALSE(e.contains("command"));
  EXPECT_EQ(e["error"]["code"], "bad_message");
}

TEST(ProtocolSerialize, InvalidUtf8InAReasonIsReplacedNotThrown) {
  const std::string s = serialize_reply({}, "x", Reply::failure(ErrorCode::kBusy, "cut \xe2\x82"));
  EXPECT_TRUE(json::accept(s));
}

TEST(ProtocolSerialize, ErrorCodeNamesAreTheDocumentedOnes) {
  const std::vector<std::pair<ErrorCode, const char*>> names = {
      {ErrorCode::kParseError, "parse_error"}, {ErrorCode::kTooLarge, "too_large"},
      {ErrorCode::kBadMessage, "bad_message"}, {ErrorCode::kBadVersion, "bad_version"},
      {ErrorCode::kUnknownType, "unknown_type"}, {ErrorCode::kMissingField, "missing_field"},
      {ErrorCode::kBadField, "bad_field"}, {ErrorCode::kOutOfRange, "out_of_range"},
      {ErrorCode::kRateLimited, "rate_limited"}, {ErrorCode::kBusy, "busy"},
      {ErrorCode::kRefused, "refused"}, {ErrorCode::kNotFound, "not_found"},
      {ErrorCode::kUnsupported, "unsupported"}, {ErrorCode::kTimeout, "timeout"},
      {ErrorCode::kUnavailable, "unavailable"}};
  for (const auto& [code, name] : names) EXPECT_STREQ(to_string(code), name);
}

TEST(MessagesSerialize, TelemetryHasEveryDocumentedFieldWithNJointEntries) {
  TelemetryFrame f;
  f.seq = 9;
  f.tm.t = 1.5;
  f.tm.tick = 15000;
  f.tm.n = 3;
  for (int i = 0; i < kMaxDof; ++i) {
    f.tm.q[i] = 0.1 * i;
    f.tm.kp[i] = 20;
  }
  f.tm.p_ee = {0.1, 0.2, 0.3};
  f.tm.cuff_force = 4.5;
  f.tm.state = safety::SafetyState::kEnabled;
  f.tm.last_lateness_ns = 1234;
  f.tm.trial.running = true;
  f.tm.trial.index = 2;
  f.controller = 1;
  f.controller_name = "joint_impedance";
  f.parameters = {{"kp0", 0, 200, 20, "N m/rad"}};
  f.protocol.state = ProtocolState::kRunning;
  f.protocol.trials = 5;
  f.protocol.current = 2;
  const json j = json::parse(serialize_telemetry(f));
  EXPECT_EQ(j["v"], 1);
  EXPECT_EQ(j["type"], "telemetry");
  EXPECT_EQ(j["seq"], 9);
  EXPECT_EQ(j["t"], 1.5);
  EXPECT_EQ(j["tick"], 15000);
  for (const char* key : {"q", "dq", "tau", "q_r", "kp", "kd"}) {
    ASSERT_TRUE(j[key].is_array()) << key;
    EXPECT_EQ(j[key].size(), 3u) << key;
  }
  EXPECT_EQ(j["q"][2], 0.2);
  EXPECT_EQ(j["p_ee"].size(), 3u);
  EXPECT_EQ(j["cuff_force"], 4.5);
  EXPECT_EQ(j["state"], "enabled");
  EXPECT_EQ(j["lateness_ns"], 1234);
  EXPECT_EQ(j["controller"]["name"], "joint_impedance");
  EXPECT_TRUE(j["controller"]["strategy"].is_null());
  EXPECT_EQ(j["parameters"]["kp0"], 20);
  EXPECT_EQ(j["trial"]["running"], true);
  EXPECT_EQ(j["trial"]["index"], 2);
  EXPECT_EQ(j["protocol"]["state"], "running");
  EXPECT_EQ(j["protocol"]["current"], 2);
}

TEST(MessagesSerialize, NonFiniteTelemetryBecomesNullAndStaysValidJson) {
  TelemetryFrame f;
  f.tm.n = 1;
  f.tm.q[0] = std::numeric_limits<double>::quiet_NaN();
  const json j = json::parse(serialize_telemetry(f));
  EXPECT_TRUE(j["q"][0].is_null());
}

TEST(MessagesSerialize, SafetyEventsNameTheirStatesAndCause) {
  Event e;
  e.kind = Event::Kind::kSafety;
  e.t = 2.0;
  e.safety.from = safety::SafetyState::kEnabled;
  e.safety.to = safety::SafetyState::kProtectiveStop;
  e.safety.cause = safety::Cause::kEstopRequest;
  const json j = json::parse(serialize_event(e));
  EXPECT_EQ(j["type"], "event");
  EXPECT_EQ(j["kind"], "safety");
  EXPECT_EQ(j["from"], "enabled");
  EXPECT_EQ(j["to"], "protective_stop");
  EXPECT_EQ(j["cause"], "estop_request");
  EXPECT_EQ(j["refused"], false);
  Event t;
  t.kind = Event::Kind::kTrialEnded;
  t.trial = 3;
  t.complete = true;
  const json jt = json::parse(serialize_event(t));
  EXPECT_EQ(jt["kind"], "trial_ended");
  EXPECT_EQ(jt["trial"], 3);
  EXPECT_EQ(jt["complete"], true);
}

}  // namespace
}  // namespace armrehab::server
