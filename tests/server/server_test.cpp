// The server over loopback with real Beast clients: the token on the upgrade, hello and
// telemetry, a reply for every command and every error, the rate limit that never limits an
// e-stop, slow clients, HTTP static files and the study API; and the whole stack: an e-stop sent
// over the WebSocket brings the supervisor to ProtectiveStop.
#include <chrono>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "armrehab/server/auth.hpp"
#include "armrehab/server/executive_backend.hpp"
#include "armrehab/server/server.hpp"
#include "armrehab/store/study_store.hpp"

namespace armrehab::server {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
namespace fs = std::filesystem;
using tcp = net::ip::tcp;
using nlohmann::json;
using namespace std::chrono_literals;

const std::string kToken = "test-token-0123456789abcdef";

// Replies ok to every command at once and records them; telemetry with a rising seq and an
// optional padding that makes frames large; events as queued by the test.
class FakeBackend final : public Backend {
 public:
  void execute(const Command& c, ReplyHandler done) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      commands_.push_back(command_name(c.body));
    }
    done(Reply::success("disabled"));
  }
  TelemetryFrame telemetry() override {
    TelemetryFrame f;
    f.seq = ++seq_;
    f.tm.n = 3;
    f.controller_name = padding_;
    return f;
  }
  std::vector<Event> drain_events() override {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Event> out(events_.begin(), events_.end());
    events_.clear();
    return out;
  }
  Description describe() override {
    Description d;
    d.robot = "emu";
    d.n = 3;
    d.controllers = {{"transparent", "", {}}};
    return d;
  }
  std::vector<std::string> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  void add_event(const Event& e) {
    std::lock_guard<std::mutex> lock(mutex_);
    events_.push_back(e);
  }
  void set_padding(std::size_t bytes) { padding_ = std::string(bytes, 'x'); }

 private:
  std::mutex mutex_;
  std::vector<std::string> commands_;
  std::deque<Event> events_;
  std::atomic<std::uint64_t> seq_{0};
  std::string padding_ = "transparent";
};

// A fresh directory, removed afterwards.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "armrehab_server_XXXXXX").string();
    path_ = mkdtemp(pattern.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

ServerConfig config(const std::string& web = "") {
  ServerConfig c;
  c.port = 0;
  c.token = kToken;
  c.web_dir = web;
  c.version = "test";
  return c;
}

// A blocking WebSocket client with a 10 s receive timeout.
class Client {
 public:
  // The upgrade's HTTP status: 101 on success.
  int connect(unsigned short port, const std::string& target, const std::map<std::string, std::string>& headers = {},
              const std::string& host = "") {
    tcp::resolver resolver(ioc_);
    net::connect(ws_.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    timeval tv{10, 0};
    ::setsockopt(ws_.next_layer().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ws_.set_option(websocket::stream_base::decorator([headers](websocket::request_type& req) {
      for (const auto& [k, v] : headers) req.set(k, v);
    }));
    websocket::response_type res;
    beast::error_code ec;
    ws_.handshake(res, host.empty() ? "127.0.0.1:" + std::to_string(port) : host, target, ec);
    return ec ? -1 : static_cast<int>(res.result_int());
  }
  void send(const std::string& text) {
    ws_.text(true);
    ws_.write(net::buffer(text));
  }
  void send_binary(const std::string& bytes) {
    ws_.binary(true);
    ws_.write(net::buffer(bytes));
  }
  json read() {
    beast::flat_buffer b;
    ws_.read(b);
    return json::parse(beast::buffers_to_string(b.data()));
  }
  // The next message that is not telemetry.
  json read_non_telemetry() {
    for (;;) {
      json j = read();
      if (j["type"] != "telemetry") return j;
    }
  }
  // The next reply.
  json reply() {
    for (;;) {
      json j = read();
      if (j["type"] == "reply") return j;
    }
  }
  websocket::stream<tcp::socket>& ws() { return ws_; }

 private:
  net::io_context ioc_;
  websocket::stream<tcp::socket> ws_{ioc_};
};

// The HTTP status of a WebSocket upgrade request (Beast's client keeps a refusal's response to
// itself, so the request is written by hand).
int upgrade_status(unsigned short port, const std::string& target,
                   const std::map<std::string, std::string>& headers = {}, const std::string& host = "") {
  net::io_context ioc;
  tcp::socket s(ioc);
  tcp::resolver resolver(ioc);
  net::connect(s, resolver.resolve("127.0.0.1", std::to_string(port)));
  http::request<http::empty_body> req{http::verb::get, target, 11};
  req.set(http::field::host, host.empty() ? "127.0.0.1:" + std::to_string(port) : host);
  req.set(http::field::upgrade, "websocket");
  req.set(http::field::connection, "Upgrade");
  req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
  req.set(http::field::sec_websocket_version, "13");
  for (const auto& [k, v] : headers) req.set(k, v);
  http::write(s, req);
  beast::flat_buffer b;
  http::response_parser<http::string_body> p;
  p.skip(true);
  http::read_header(s, b, p);
  return static_cast<int>(p.get().result_int());
}

struct HttpResult {
  int status = 0;
  std::string body;
  std::map<std::string, std::string> headers;
};

HttpResult http_get(unsigned short port, const std::string& target,
                    const std::map<std::string, std::string>& headers = {},
                    http::verb method = http::verb::get) {
  net::io_context ioc;
  tcp::socket s(ioc);
  tcp::resolver resolver(ioc);
  net::connect(s, resolver.resolve("127.0.0.1", std::to_string(port)));
  http::request<http::empty_body> req{method, target, 11};
  req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  for (const auto& [k, v] : headers) req.set(k, v);
  http::write(s, req);
  beast::flat_buffer b;
  http::response_parser<http::string_body> p;
  p.skip(method == http::verb::head);
  http::read(s, b, p);
  HttpResult r;
  r.status = static_cast<int>(p.get().result_int());
  r.body = p.get().body();
  for (const auto& f : p.get()) r.headers[std::string(f.name_string())] = std::string(f.value());
  return r;
}

std::string cmd(int id, const std::string& type, const std::string& fields = "") {
  return R"({"v":1,"id":)" + std::to_string(id) + R"(,"type":")" + type + "\"" + fields + "}";
}

TEST(ServerConfig, RefusesANonLoopbackBindWithoutAllowRemote) {
  ServerConfig c = config();
  c.bind = "0.0.0.0";
  try {
    validate(c);
    FAIL() << "0.0.0.0 accepted without allow_remote";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--allow-remote"), std::string::npos) << e.what();
  }
  c.allow_remote = true;
  EXPECT_NO_THROW(validate(c));
  c = config();
  c.bind = "::1";
  EXPECT_NO_THROW(validate(c));
  c.bind = "localhost";  // a name, not an address
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = config();
  c.token = "short";
  EXPECT_THROW(validate(c), std::invalid_argument);
  c = config();
  c.db_path = "/nonexistent/study.db";
  EXPECT_THROW(validate(c), std::invalid_argument);
}

TEST(ServerAuth, UpgradeNeedsTheTokenFromAnySameOriginClient) {
  FakeBackend backend;
  Server server(config(), backend);
  server.start();
  const unsigned short port = server.port();
  EXPECT_EQ(upgrade_status(port, "/ws"), 401);
  EXPECT_EQ(upgrade_status(port, "/ws?token=wrong-token-0123456789"), 403);
  EXPECT_EQ(upgrade_status(port, "/ws?token=" + kToken.substr(0, kToken.size() - 1)), 403);
  EXPECT_EQ(upgrade_status(port, "/ws", {{"Authorization", "Bearer wrong-token-0123456789"}}), 403);
  // The cookie does not open a WebSocket (cross-site WebSocket hijacking).
  EXPECT_EQ(upgrade_status(port, "/ws", {{"Cookie", std::string(kTokenCookie) + "=" + kToken}}), 401);
  // Another web page, or a DNS-rebinding host name, is refused even with the token.
  EXPECT_EQ(upgrade_status(port, "/ws?token=" + kToken, {{"Origin", "http://evil.example"}}), 403);
  EXPECT_EQ(upgrade_status(port, "/ws?token=" + kToken, {}, "evil.example:" + std::to_string(port)), 403);
  EXPECT_EQ(upgrade_status(port, "/other?token=" + kToken), 404);
  EXPECT_EQ(server.stats().refused, 7u);
  EXPECT_EQ(server.stats().connections, 0u);

  EXPECT_EQ(Client().connect(port, "/ws?token=" + kToken), 101);
  EXPECT_EQ(Client().connect(port, "/ws", {{"Authorization", "Bearer " + kToken}}), 101);
  EXPECT_EQ(Client().connect(port, "/ws?token=" + kToken,
                             {{"Origin", "http://localhost:" + std::to_string(port)}},
                             "localhost:" + std::to_string(port)),
            101);
}

TEST(ServerProtocol, HelloFirstThenTelemetryInOrderThenEvents) {
  FakeBackend backend;
  ServerConfig c = config();
  c.telemetry_hz = 100;
  Server server(c, backend);
  server.start();
  Client client;
  ASSERT_EQ(client.connect(server.port(), "/ws?token=" + kToken), 101);
  const json hello = client.read();
  EXPECT_EQ(hello["v"], 1);
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["version"], "test");
  EXPECT_EQ(hello["limits"]["max_message_bytes"], kMaxMessageBytes);
  EXPECT_EQ(hello["limits"]["telemetry_hz"], 100.0);
  EXPECT_EQ(hello["description"]["robot"], "emu");
  std::uint64_t last = 0;
  for (int k = 0; k < 20; ++k) {
    const json t = client.read();
    ASSERT_EQ(t["type"], "telemetry");
    EXPECT_EQ(t["v"], 1);
    EXPECT_GT(t["seq"].get<std::uint64_t>(), last);
    last = t["seq"];
  }
  // Events go to every client.
  Event e;
  e.kind = Event::Kind::kTrialStarted;
  e.trial = 4;
  backend.add_event(e);
  const json ev = client.read_non_telemetry();
  EXPECT_EQ(ev["type"], "event");
  EXPECT_EQ(ev["kind"], "trial_started");
  EXPECT_EQ(ev["trial"], 4);
}

TEST(ServerProtocol, EveryCommandGetsAReplyWithItsIdInOrder) {
  FakeBackend backend;
  ServerConfig c = config();
  c.rate = {100, 100};
  Server server(c, backend);
  server.start();
  Client client;
  ASSERT_EQ(client.connect(server.port(), "/ws?token=" + kToken), 101);
  const std::vector<std::pair<std::string, std::string>> commands = {
      {"enable", ""},
      {"disable", ""},
      {"estop", ""},
      {"reset", ""},
      {"select_controller", R"(,"controller":"aan","strategy":"EEB")"},
      {"start_trial", R"(,"duration":5)"},
      {"stop_trial", ""},
      {"start_protocol", R"(,"trials":3,"duration":5,"rest":1)"},
      {"stop_protocol", ""},
      {"set_support", R"(,"level":0.5)"},
      {"set_parameter", R"(,"name":"kp0","value":30)"},
      {"get_state", ""}};
  for (std::size_t k = 0; k < commands.size(); ++k) {
    client.send(cmd(static_cast<int>(100 + k), commands[k].first, commands[k].second));
  }
  for (std::size_t k = 0; k < commands.size(); ++k) {
    const json r = client.reply();
    EXPECT_EQ(r["v"], 1);
    EXPECT_EQ(r["id"], 100 + static_cast<int>(k));
    EXPECT_EQ(r["command"], commands[k].first);
    EXPECT_EQ(r["ok"], true) << r.dump();
  }
  std::vector<std::string> expected;
  for (const auto& [name, fields] : commands) expected.push_back(name);
  EXPECT_EQ(backend.commands(), expected);
}

TEST(ServerProtocol, MalformedAndUnknownMessagesGetErrorsAndTheConnectionStays) {
  FakeBackend backend;
  Server server(config(), backend);
  server.start();
  Client client;
  ASSERT_EQ(client.connect(server.port(), "/ws?token=" + kToken), 101);
  const auto error_code_of = [&](const json& r) { return r["error"]["code"].get<std::string>(); };
  client.send("not json at all");
  json r = client.reply();
  EXPECT_EQ(r["ok"], false);
  EXPECT_TRUE(r["id"].is_null());
  EXPECT_EQ(error_code_of(r), "parse_error");
  client.send(cmd(5, "fly"));
  r = client.reply();
  EXPECT_EQ(r["id"], 5);
  EXPECT_EQ(error_code_of(r), "unknown_type");
  client.send(R"({"v":2,"id":"x","type":"enable"})");
  r = client.reply();
  EXPECT_EQ(r["id"], "x");
  EXPECT_EQ(error_code_of(r), "bad_version");
  client.send(cmd(6, "start_trial", R"(,"duration":-1)"));
  r = client.reply();
  EXPECT_EQ(error_code_of(r), "out_of_range");
  client.send_binary(std::string("\x00\x01\x02", 3));
  r = client.reply();
  EXPECT_EQ(error_code_of(r), "bad_message");
  client.send(R"({"v":1,"id":7,"type":"enable","pad":")" + std::string(5000, 'a') + "\"}");
  r = client.reply();
  EXPECT_EQ(error_code_of(r), "too_large");
  // Still up: a good command gets its reply.
  client.send(cmd(8, "enable"));
  r = client.reply();
  EXPECT_EQ(r["id"], 8);
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(backend.commands(), std::vector<std::string>{"enable"});
  EXPECT_EQ(server.stats().errors, 6u);
}

TEST(ServerProtocol, AMessageBeyondTheTransportLimitClosesTheConnection) {
  FakeBackend backend;
  Server server(config(), backend);
  server.start();
  Client client;
  ASSERT_EQ(client.connect(server.port(), "/ws?token=" + kToken), 101);
  client.send(std::string(70000, ' '));
  beast::error_code ec;
  beast::flat_buffer b;
  for (int k = 0; k < 100 && !ec; ++k) client.ws().read(b, ec);
  // Closed: with the close frame 1009 if it arrived before the socket went, else a reset.
  EXPECT_TRUE(ec);
  if (ec == websocket::error::closed) {
    EXPECT_EQ(client.ws().reason().code, websocket::close_code::too_big);
  }
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (server.stats().open > 0 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(5ms);
  EXPECT_EQ(server.stats().open, 0u);
}

TEST(ServerProtocol, RateLimitRefusesABurstButNeverAnEstop) {
  FakeBackend backend;
  ServerConfig c = config();
  c.rate = {3, 0.01};
  Server server(c, backend);
  server.start();
  Client client;
  ASSERT_EQ(client.connect(server.port(), "/ws?token=" + kToken), 101);
  for (int k = 0; k < 6; ++k) client.send(cmd(k, "enable"));
  for (int k = 0; k < 5; ++k) client.send(cmd(10 + k, "estop"));
  int ok = 0, limited = 0, estops = 0;
  for (int k = 0; k < 11; ++k) {
    const json r = client.reply();
    if (r["command"] == "estop") {
      EXPECT_EQ(r["ok"], true);
      ++estops;
    } else if (r["ok"] == true) {
      ++ok;
    } else {
      EXPECT_EQ(r["error"]["code"], "rate_limited");
      EXPECT_NE(r["error"]["reason"].get<std::string>().find("e-stop is never limited"), std::string::npos);
      ++limited;
    }
  }
  EXPECT_EQ(ok, 3);
  EXPECT_EQ(limited, 3);
  EXPECT_EQ(estops, 5);
  EXPECT_EQ(server.stats().rate_limited, 3u);
}

TEST(ServerSlowClient, ASlowClientLosesTelemetryOthersDoNot) {
  FakeBackend backend;
  backend.set_padding(20000);  // 20 kB frames fill a client's socket buffers quickly
  ServerConfig c = config();
  c.telemetry_hz = 200;
  Server server(c, backend);
  server.start();
  Client slow, fast;
  ASSERT_EQ(slow.connect(server.port(), "/ws?token=" + kToken), 101);
  ASSERT_EQ(fast.connect(server.port(), "/ws?token=" + kToken), 101);
  // The fast client reads everything for a while; the slow one reads nothing.
  int frames = 0;
  std::uint64_t first = 0, last = 0;
  const auto until = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < until) {
    const json t = fast.read();
    if (t["type"] != "telemetry") continue;
    if (frames == 0) first = t["seq"];
    last = t["seq"];
    ++frames;
  }
  const ServerStats s = server.stats();
  EXPECT_GT(s.frames_dropped, 0u);
  EXPECT_EQ(s.slow_closed, 0u);  // telemetry alone never closes a connection
  EXPECT_EQ(s.open, 2u);
  // The fast client got (nearly) every frame of its window; each frame is one broadcast.
  EXPECT_GT(frames, 50);
  EXPECT_GE(static_cast<double>(frames), 0.8 * static_cast<double>(last - first + 1));
}

TEST(ServerSlowClient, AClientThatSendsButNeverReadsIsClosed) {
  FakeBackend backend;
  backend.set_padding(60000);
  ServerConfig c = config();
  c.telemetry_hz = 200;
  c.max_queued_messages = 8;
  c.rate = {10000, 10000};
  Server server(c, backend);
  server.start();
  Client client;
  ASSERT_EQ(client.connect(server.port(), "/ws?token=" + kToken), 101);
  // Commands, never reading: once telemetry has filled the socket buffers, replies pile up.
  beast::error_code ec;
  const auto until = std::chrono::steady_clock::now() + 10s;
  for (int k = 0; !ec && server.stats().slow_closed == 0 && std::chrono::steady_clock::now() < until; ++k) {
    client.ws().text(true);
    client.ws().write(net::buffer(cmd(k, "get_state")), ec);
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_EQ(server.stats().slow_closed, 1u);
}

TEST(ServerHttp, ServesTheWebAppWithMimeTypesAndRefusesTraversal) {
  TempDir dir;
  fs::create_directories(dir.path() / "web" / "node_modules" / "three");
  std::ofstream(dir.path() / "web" / "index.html") << "<!doctype html><title>armrehab</title>";
  std::ofstream(dir.path() / "web" / "main.js") << "import * as THREE from './node_modules/three/three.module.js';";
  std::ofstream(dir.path() / "web" / "node_modules" / "three" / "three.module.js") << "export {};";
  std::ofstream(dir.path() / "web" / "style.css") << "body {}";
  std::ofstream(dir.path() / "secret.txt") << "secret";
  FakeBackend backend;
  Server server(config((dir.path() / "web").string()), backend);
  server.start();
  const unsigned short port = server.port();
  HttpResult r = http_get(port, "/");
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "<!doctype html><title>armrehab</title>");
  EXPECT_EQ(r.headers["Content-Type"], "text/html; charset=utf-8");
  EXPECT_EQ(r.headers["X-Content-Type-Options"], "nosniff");
  EXPECT_EQ(r.headers["Referrer-Policy"], "no-referrer");
  EXPECT_EQ(r.headers.count("Set-Cookie"), 0u);
  EXPECT_EQ(http_get(port, "/main.js").headers["Content-Type"], "text/javascript; charset=utf-8");
  EXPECT_EQ(http_get(port, "/node_modules/three/three.module.js").status, 200);
  EXPECT_EQ(http_get(port, "/style.css").headers["Content-Type"], "text/css; charset=utf-8");
  EXPECT_EQ(http_get(port, "/../secret.txt").status, 400);
  EXPECT_EQ(http_get(port, "/%2e%2e/secret.txt").status, 400);
  EXPECT_EQ(http_get(port, "/missing.js").status, 404);
  EXPECT_EQ(http_get(port, "/", {}, http::verb::post).status, 405);
  r = http_get(port, "/main.js", {}, http::verb::head);
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.headers["Content-Length"], "62");
  // The printed URL sets the cookie that /reports and /api accept.
  r = http_get(port, "/?token=" + kToken);
  EXPECT_EQ(r.headers["Set-Cookie"], std::string(kTokenCookie) + "=" + kToken + "; Path=/; HttpOnly; SameSite=Strict");
  EXPECT_EQ(http_get(port, "/", {{"Host", "evil.example"}}).status, 403);
}

TEST(ServerHttp, StudyApiAndReportsNeedTheToken) {
  TempDir dir;
  const fs::path db = dir.path() / "study.db";
  {
    store::StudyStore s(db.string());
    s.set_meta("study", "aan_comparison");
    store::SubjectRecord subject;
    subject.name = "S1";
    subject.body_mass = 70;
    subject.height = 1.7;
    subject.parameters_json = "{}";
    store::SessionRecord session;
    session.subject_id = s.ensure_subject(subject);
    session.job_key = "S1/EEB";
    session.robot = "able";
    session.controller = "aan";
    session.condition = "EEB";
    s.ensure_session(session);
    s.replace_claims({{"aan.1", "gains fall", "seed 000", "yes", true}});
  }
  fs::create_directories(dir.path() / "reports" / "aan");
  std::ofstream(dir.path() / "reports" / "aan" / "index.html") << "report";
  FakeBackend backend;
  ServerConfig c = config();
  c.db_path = db.string();
  c.reports_dir = (dir.path() / "reports").string();
  Server server(c, backend);
  server.start();
  const unsigned short port = server.port();
  HttpResult r = http_get(port, "/api/studies");
  EXPECT_EQ(r.status, 401);
  EXPECT_EQ(r.headers["WWW-Authenticate"], "Bearer realm=\"armrehab\"");
  EXPECT_EQ(http_get(port, "/api/studies?token=nope-nope-nope-nope").status, 403);
  r = http_get(port, "/api/studies", {{"Authorization", "Bearer " + kToken}});
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.headers["Content-Type"], "application/json");
  const json j = json::parse(r.body);
  EXPECT_EQ(j["v"], 1);
  ASSERT_EQ(j["studies"].size(), 1u);
  EXPECT_EQ(j["studies"][0]["meta"]["study"], "aan_comparison");
  ASSERT_EQ(j["studies"][0]["sessions"].size(), 1u);
  EXPECT_EQ(j["studies"][0]["sessions"][0]["job_key"], "S1/EEB");
  EXPECT_EQ(j["studies"][0]["sessions"][0]["completed_trials"], 0);
  EXPECT_EQ(j["studies"][0]["claims"][0]["id"], "aan.1");
  EXPECT_EQ(http_get(port, "/api/nothing", {{"Authorization", "Bearer " + kToken}}).status, 404);

  EXPECT_EQ(http_get(port, "/reports/aan/index.html").status, 401);
  EXPECT_EQ(http_get(port, "/reports/aan/index.html?token=" + kToken).body, "report");
  const std::string cookie = std::string(kTokenCookie) + "=" + kToken;
  EXPECT_EQ(http_get(port, "/reports/aan/index.html", {{"Cookie", cookie}}).status, 200);
  r = http_get(port, "/reports/aan?token=" + kToken);
  EXPECT_EQ(r.status, 301);
  EXPECT_EQ(r.headers["Location"], "/reports/aan/?token=" + kToken);
  EXPECT_EQ(http_get(port, "/reports/../study.db", {{"Cookie", cookie}}).status, 400);
}

// The whole stack: the ABLE in realtime, the server, a client over loopback.
TEST(ServerEndToEnd, EstopOverTheWebSocketReachesProtectiveStop) {
  ExecutiveBackendConfig bc;
  bc.robot = model::RobotKind::kAble;
  bc.fifo = true;  // see executive_backend_test.cpp: a loaded machine skips
  ExecutiveBackend backend(bc);
  Server server(config(), backend);
  server.start();
  EXPECT_EQ(upgrade_status(server.port(), "/ws"), 401);
  Client client;
  ASSERT_EQ(client.connect(server.port(), "/ws?token=" + kToken), 101);
  const json hello = client.read();
  EXPECT_EQ(hello["description"]["robot"], "able");
  json t;
  do {
    t = client.read();
  } while (t["type"] != "telemetry");
  EXPECT_EQ(t["n"], 4);
  EXPECT_EQ(t["q"].size(), 4u);
  EXPECT_EQ(t["state"], "disabled");

  client.send(cmd(1, "enable"));
  json r = client.reply();
  if (r["ok"] == false && r["error"]["reason"].get<std::string>().find("overrun_budget") != std::string::npos) {
    GTEST_SKIP() << "the loop overran too often on this machine: " << r.dump();
  }
  ASSERT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["state"], "enabled");
  client.send(cmd(2, "estop"));
  r = client.reply();
  EXPECT_EQ(r["id"], 2);
  EXPECT_EQ(r["ok"], true) << r.dump();
  EXPECT_EQ(r["state"], "protective_stop");
  // Telemetry and the safety event say so too.
  bool saw_event = false, saw_state = false;
  for (int k = 0; k < 200 && !(saw_event && saw_state); ++k) {
    const json m = client.read();
    if (m["type"] == "event" && m["kind"] == "safety" && m["to"] == "protective_stop") {
      EXPECT_EQ(m["cause"], "estop_request");
      saw_event = true;
    }
    if (m["type"] == "telemetry" && m["state"] == "protective_stop") saw_state = true;
  }
  EXPECT_TRUE(saw_event);
  EXPECT_TRUE(saw_state);
  server.stop();
  backend.shutdown();
  EXPECT_EQ(backend.session().supervisor().state(), safety::SafetyState::kProtectiveStop);
}

}  // namespace
}  // namespace armrehab::server
