// libFuzzer target of the dashboard protocol's parser (include/armrehab/server/protocol.hpp).
// Every input must give either a Command whose fields hold their documented ranges, or a
// ProtocolError with a reason; either must serialize to valid JSON. Any other outcome, a crash,
// or an address or undefined-behaviour error found by the sanitizers is a failure.
//
//   clang++ -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -Iinclude \
//       fuzz/protocol_fuzz.cpp src/server/protocol.cpp -o protocol_fuzz
//   ./protocol_fuzz -dict=fuzz/protocol.dict fuzz/corpus
// tests/e2e/fuzz_test.sh does this for a bounded time; CMake builds it with -DARMREHAB_FUZZ=ON.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

#include "armrehab/server/protocol.hpp"

namespace {

using namespace armrehab::server;

void check(bool condition) {
  if (!condition) __builtin_trap();
}

bool in(double x, double lo, double hi) { return std::isfinite(x) && x >= lo && x <= hi; }

// The ranges docs/protocol.md promises for a parsed command.
void check_fields(const CommandBody& body) {
  if (const auto* s = std::get_if<SelectController>(&body)) {
    check(!s->controller.empty() && s->controller.size() <= kMaxNameBytes);
    check(s->strategy.size() <= kMaxNameBytes);
  } else if (const auto* t = std::get_if<StartTrial>(&body)) {
    check(in(t->duration, kMinTrialSeconds, kMaxTrialSeconds));
  } else if (const auto* p = std::get_if<StartProtocol>(&body)) {
    check(p->trials >= 1 && p->trials <= kMaxProtocolTrials);
    check(in(p->duration, kMinTrialSeconds, kMaxTrialSeconds));
    check(in(p->rest, 0.0, kMaxRestSeconds));
  } else if (const auto* l = std::get_if<SetSupport>(&body)) {
    check(std::isfinite(l->level));
  } else if (const auto* v = std::get_if<SetParameter>(&body)) {
    check(!v->name.empty() && v->name.size() <= kMaxNameBytes && std::isfinite(v->value));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const ParseResult r = parse(text);
  std::string out;
  if (const auto* e = std::get_if<ProtocolError>(&r)) {
    check(!e->reason.empty());
    check(e->id.kind != RequestId::Kind::kString || e->id.text.size() <= kMaxIdBytes);
    out = serialize_error(*e);
  } else {
    const Command& c = std::get<Command>(r);
    check(size <= kMaxMessageBytes);
    check(c.id.kind != RequestId::Kind::kNone);
    check_fields(c.body);
    out = serialize_reply(c.id, command_name(c.body), Reply::failure(ErrorCode::kRefused, std::string(text)));
  }
  check(nlohmann::json::accept(out));
  return 0;
}
