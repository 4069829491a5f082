#include "armrehab/server/server.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "armrehab/server/auth.hpp"
#include "armrehab/server/static_files.hpp"
#include "armrehab/server/url.hpp"
#include "armrehab/store/study_store.hpp"

#ifndef ARMREHAB_WEB_DIR
#define ARMREHAB_WEB_DIR "web"
#endif

namespace armrehab::server {

std::string default_web_dir() { return ARMREHAB_WEB_DIR; }

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using error_code = beast::error_code;
using Text = std::shared_ptr<const std::string>;

// Beast's string_view (boost::string_view in 1.74) as a std::string_view.
std::string_view sv(beast::string_view s) { return {s.data(), s.size()}; }

constexpr std::size_t kHeaderLimit = 8192;            // HTTP request header bytes
constexpr auto kHttpTimeout = std::chrono::seconds(30);  // to read a request or write a response

}  // namespace

struct Server::Impl {
  class HttpSession;
  class WsSession;

  Impl(const ServerConfig& c, Backend& b);
  void start();
  void stop();
  void do_accept();
  void schedule_broadcast();
  void broadcast();
  void add(const std::shared_ptr<WsSession>& s);
  void remove(const WsSession* s);
  std::vector<std::shared_ptr<WsSession>> live_sessions();
  bool host_allowed(std::string_view host) const;
  std::string studies_json() const;

  ServerConfig config;
  Backend& backend;
  net::ip::address address;
  std::unique_ptr<store::StudyStore> store;
  net::io_context ioc;
  tcp::acceptor acceptor;
  net::strand<net::io_context::executor_type> broadcast_strand;
  net::steady_timer timer;
  std::chrono::steady_clock::time_point next_broadcast;
  std::vector<std::thread> threads;
  unsigned short bound_port = 0;
  bool started = false, stopped = false;
  std::atomic<bool> stopping{false};

  mutable std::mutex sessions_mutex;
  std::vector<std::weak_ptr<WsSession>> sessions;

  struct Counters {
    std::atomic<std::uint64_t> connections{0}, open{0}, refused{0}, messages{0}, errors{0},
        rate_limited{0}, frames_sent{0}, frames_dropped{0}, slow_closed{0}, broadcasts{0};
  } counters;
};

// ---- WebSocket connection -------------------------------------------------------------------

class Server::Impl::WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, Impl& server)
      : ws_(std::move(socket)), server_(server), bucket_(server.config.rate) {}

  void run(http::request<http::empty_body> req) {
    net::dispatch(ws_.get_executor(), [self = shared_from_this(), req = std::move(req)]() mutable {
      self->accept(std::move(req));
    });
  }

  // Any thread: queues a message for this client.
  void deliver(const Text& text, bool telemetry) {
    net::post(ws_.get_executor(), [self = shared_from_this(), text, telemetry] { self->enqueue(text, telemetry); });
  }

  // Any thread: a normal close (server stopping).
  void close() {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      if (self->closing_) return;
      self->closing_ = true;
      self->ws_.async_close(websocket::close_code::going_away, [self](error_code) {});
    });
  }

 private:
  struct Outgoing {
    Text text;
    bool telemetry = false;
  };

  void accept(http::request<http::empty_body> req) {
    req_ = std::move(req);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "armrehab"); }));
    ws_.read_message_max(server_.config.max_transport_message);
    ws_.async_accept(req_, [self = shared_from_this()](error_code ec) { self->on_accept(ec); });
  }

  void on_accept(error_code ec) {
    if (ec) return;
    server_.add(shared_from_this());
    open_ = true;
    ServerLimits limits;
    limits.rate_burst = server_.config.rate.burst;
    limits.rate_per_second = server_.config.rate.rate;
    limits.telemetry_hz = server_.config.telemetry_hz;
    enqueue(std::make_shared<const std::string>(
                serialize_hello(server_.backend.describe(), limits, server_.config.version)),
            false);
    do_read();
  }

  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](error_code ec, std::size_t n) { self->on_read(ec, n); });
  }

  void on_read(error_code ec, std::size_t n) {
    if (ec) {
      finish();
      return;
    }
    ++server_.counters.messages;
    if (!ws_.got_text()) {
      buffer_.consume(n);
      ++server_.counters.errors;
      ProtocolError e{ErrorCode::kBadMessage, "binary messages are not accepted; send JSON text", {}, {}};
      enqueue(std::make_shared<const std::string>(serialize_error(e)), false);
    } else {
      const std::string text = beast::buffers_to_string(buffer_.data());
      buffer_.consume(n);
      handle(text);
    }
    if (!closing_) do_read();
  }

  // One client message: parse, rate-limit (never an e-stop), hand to the backend.
  void handle(const std::string& text) {
    ParseResult parsed = parse(text);
    if (auto* e = std::get_if<ProtocolError>(&parsed)) {
      ++server_.counters.errors;
      enqueue(std::make_shared<const std::string>(serialize_error(*e)), false);
      return;
    }
    const Command& command = std::get<Command>(parsed);
    const char* name = command_name(command.body);
    if (!std::holds_alternative<Estop>(command.body) && !bucket_.try_take(TokenBucket::Clock::now())) {
      ++server_.counters.rate_limited;
      char reason[160];
      std::snprintf(reason, sizeof reason,
                    "more than %g commands at once or %g per second on this connection "
                    "(e-stop is never limited)",
                    server_.config.rate.burst, server_.config.rate.rate);
      enqueue(std::make_shared<const std::string>(
                  serialize_reply(command.id, name, Reply::failure(ErrorCode::kRateLimited, reason))),
              false);
      return;
    }
    std::weak_ptr<WsSession> weak = weak_from_this();
    server_.backend.execute(command, [weak, id = command.id, name](Reply r) {
      if (std::shared_ptr<WsSession> self = weak.lock()) {
        self->deliver(std::make_shared<const std::string>(serialize_reply(id, name, r)), false);
      }
    });
  }

  // On the strand. Telemetry beyond its bound is dropped; other messages beyond theirs close the
  // connection, since the client does not read.
  void enqueue(const Text& text, bool telemetry) {
    if (closing_ || !open_) return;
    if (telemetry) {
      if (queued_telemetry_ >= server_.config.max_queued_telemetry) {
        ++server_.counters.frames_dropped;
        return;
      }
      ++queued_telemetry_;
    } else if (queue_.size() - queued_telemetry_ >= server_.config.max_queued_messages) {
      ++server_.counters.slow_closed;
      closing_ = true;
      error_code ignored;
      beast::get_lowest_layer(ws_).socket().close(ignored);
      return;
    }
    queue_.push_back({text, telemetry});
    if (!writing_) do_write();
  }

  void do_write() {
    writing_ = true;
    ws_.text(true);
    ws_.async_write(net::buffer(*queue_.front().text),
                    [self = shared_from_this()](error_code ec, std::size_t) { self->on_write(ec); });
  }

  void on_write(error_code ec) {
    writing_ = false;
    if (ec) {
      closing_ = true;
      return;
    }
    if (queue_.front().telemetry) {
      --queued_telemetry_;
      ++server_.counters.frames_sent;
    }
    queue_.pop_front();
    if (!queue_.empty() && !closing_) do_write();
  }

  void finish() {
    closing_ = true;
    if (open_) {
      open_ = false;
      server_.remove(this);
    }
  }

  websocket::stream<beast::tcp_stream> ws_;
  http::request<http::empty_body> req_;  // the upgrade request, kept until accepted
  Impl& server_;
  beast::flat_buffer buffer_;
  TokenBucket bucket_;
  std::deque<Outgoing> queue_;
  std::size_t queued_telemetry_ = 0;
  bool writing_ = false;
  bool closing_ = false;
  bool open_ = false;
};

// ---- HTTP connection ------------------------------------------------------------------------

class Server::Impl::HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, Impl& server) : stream_(std::move(socket)), server_(server) {}

  void run() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->do_read(); });
  }

 private:
  using Request = http::request<http::empty_body>;

  void do_read() {
    parser_.emplace();
    parser_->header_limit(kHeaderLimit);
    parser_->body_limit(0);
    stream_.expires_after(kHttpTimeout);
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(error_code ec) {
    if (ec == http::error::end_of_stream) {
      stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
      return;
    }
    if (ec) {
      // A request too large or malformed: say so, then close.
      if (ec.category() == http::make_error_code(http::error::bad_target).category()) {
        send(text_response(http::status::bad_request, "bad request\n", 11, false));
      }
      return;
    }
    Request req = parser_->release();
    if (websocket::is_upgrade(req)) {
      upgrade(std::move(req));
      return;
    }
    route(req);
  }

  static http::response<http::string_body> text_response(http::status status, std::string body,
                                                         unsigned version, bool keep_alive,
                                                         const char* type = "text/plain; charset=utf-8") {
    http::response<http::string_body> res{status, version};
    res.set(http::field::server, "armrehab");
    res.set(http::field::content_type, type);
    res.set(http::field::cache_control, "no-store");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("Referrer-Policy", "no-referrer");
    res.keep_alive(keep_alive);
    res.body() = std::move(body);
    res.prepare_payload();
    return res;
  }

  // The token of a request: query, Authorization header, or (HTTP only) the cookie.
  enum class Auth { kMissing, kWrong, kOk };
  Auth authenticate(const Request& req, bool allow_cookie, bool* from_query = nullptr) const {
    std::optional<std::string> given = token_from_target(sv(req.target()));
    if (from_query) *from_query = given.has_value();
    if (!given) given = token_from_authorization(sv(req[http::field::authorization]));
    if (!given && allow_cookie) given = token_from_cookie(sv(req[http::field::cookie]));
    if (!given) return Auth::kMissing;
    return tokens_equal(server_.config.token, *given) ? Auth::kOk : Auth::kWrong;
  }

  void refuse_auth(Auth a, const Request& req, bool ws) {
    const bool missing = a == Auth::kMissing;
    auto res = text_response(missing ? http::status::unauthorized : http::status::forbidden,
                             missing ? "a token is required: ?token=... or Authorization: Bearer ...\n"
                                     : "the token is not valid\n",
                             req.version(), false);
    if (missing) res.set(http::field::www_authenticate, "Bearer realm=\"armrehab\"");
    if (ws) ++server_.counters.refused;
    send(std::move(res));
  }

  void upgrade(Request req) {
    const Target t = split_target(sv(req.target()));
    if (t.path != "/ws") {
      send(text_response(http::status::not_found, "no WebSocket here; use /ws\n", req.version(), false));
      return;
    }
    if (!server_.host_allowed(sv(req[http::field::host]))) {
      ++server_.counters.refused;
      send(text_response(http::status::forbidden, "unexpected Host header\n", req.version(), false));
      return;
    }
    // A browser's Origin must be this server (defends the socket against other web pages).
    const std::string_view origin = sv(req[http::field::origin]);
    const std::string host(sv(req[http::field::host]));
    if (!origin.empty() && origin != "http://" + host && origin != "https://" + host) {
      ++server_.counters.refused;
      send(text_response(http::status::forbidden, "cross-origin WebSocket refused\n", req.version(), false));
      return;
    }
    const Auth a = authenticate(req, /*allow_cookie=*/false);
    if (a != Auth::kOk) {
      refuse_auth(a, req, true);
      return;
    }
    if (server_.counters.open.load() >= server_.config.max_connections) {
      ++server_.counters.refused;
      send(text_response(http::status::service_unavailable, "too many connections\n", req.version(), false));
      return;
    }
    stream_.expires_never();
    std::make_shared<WsSession>(stream_.release_socket(), server_)->run(std::move(req));
  }

  void route(const Request& req) {
    const unsigned v = req.version();
    const bool keep = req.keep_alive();
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      auto res = text_response(http::status::method_not_allowed, "only GET and HEAD\n", v, keep);
      res.set(http::field::allow, "GET, HEAD");
      send(std::move(res));
      return;
    }
    if (!server_.host_allowed(sv(req[http::field::host]))) {
      send(text_response(http::status::forbidden, "unexpected Host header\n", v, false));
      return;
    }
    const Target t = split_target(sv(req.target()));
    bool from_query = false;
    const Auth a = authenticate(req, /*allow_cookie=*/true, &from_query);
    if (t.path == "/api/studies" || t.path.rfind("/api/", 0) == 0) {
      if (a != Auth::kOk) {
        refuse_auth(a, req, false);
        return;
      }
      if (t.path == "/api/scene") {
        std::string scene = server_.backend.scene_json();
        if (scene.empty()) {
          send(text_response(http::status::not_found, "no scene\n", v, keep));
          return;
        }
        auto res = text_response(http::status::ok, std::move(scene), v, keep, "application/json");
        if (req.method() == http::verb::head) res.body().clear();
        send(std::move(res));
        return;
      }
      if (t.path != "/api/studies") {
        send(text_response(http::status::not_found, "no such API\n", v, keep));
        return;
      }
      std::string body;
      try {
        body = server_.studies_json();
      } catch (const std::exception& e) {
        send(text_response(http::status::internal_server_error, std::string("study store: ") + e.what() + "\n", v, keep));
        return;
      }
      auto res = text_response(http::status::ok, std::move(body), v, keep, "application/json");
      if (req.method() == http::verb::head) res.body().clear();
      send(std::move(res));
      return;
    }
    std::string root = server_.config.web_dir;
    std::string_view rel = t.path;
    if (t.path == "/reports" || t.path.rfind("/reports/", 0) == 0) {
      if (a != Auth::kOk) {
        refuse_auth(a, req, false);
        return;
      }
      if (server_.config.reports_dir.empty()) {
        send(text_response(http::status::not_found, "no reports directory (--reports)\n", v, keep));
        return;
      }
      root = server_.config.reports_dir;
      rel = t.path.substr(std::string_view("/reports").size());
      if (rel.empty()) rel = "/";
    }
    const StaticLookup f = resolve_static(root, rel);
    if (f.status == 301) {
      auto res = text_response(http::status::moved_permanently, "", v, keep);
      std::string location = std::string(t.path) + "/";
      if (!t.query.empty()) location += "?" + std::string(t.query);
      res.set(http::field::location, location);
      send(std::move(res));
      return;
    }
    if (f.status != 200) {
      const http::status s = f.status == 400 ? http::status::bad_request
                             : f.status == 403 ? http::status::forbidden
                                               : http::status::not_found;
      send(text_response(s, std::string(http::obsolete_reason(s)) + "\n", v, keep));
      return;
    }
    http::file_body::value_type file;
    error_code ec;
    file.open(f.file.c_str(), beast::file_mode::scan, ec);
    if (ec) {
      send(text_response(http::status::not_found, "Not Found\n", v, keep));
      return;
    }
    http::response<http::file_body> res{http::status::ok, v};
    res.set(http::field::server, "armrehab");
    res.set(http::field::content_type, f.mime);
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("X-Frame-Options", "DENY");
    res.set("Referrer-Policy", "no-referrer");
    // The printed URL carries the token: remember it for /reports and /api (HTTP only).
    if (from_query && a == Auth::kOk) {
      res.set(http::field::set_cookie,
              std::string(kTokenCookie) + "=" + server_.config.token + "; Path=/; HttpOnly; SameSite=Strict");
    }
    res.keep_alive(keep);
    if (req.method() == http::verb::head) {
      http::response<http::empty_body> head{res.base()};
      head.content_length(file.size());
      send(std::move(head));
      return;
    }
    res.body() = std::move(file);
    res.prepare_payload();
    send(std::move(res));
  }

  template <class Body>
  void send(http::response<Body>&& msg) {
    auto sp = std::make_shared<http::response<Body>>(std::move(msg));
    const bool close = sp->need_eof();
    stream_.expires_after(kHttpTimeout);
    http::async_write(stream_, *sp, [self = shared_from_this(), sp, close](error_code ec, std::size_t) {
      if (ec) return;
      if (close) {
        self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
        return;
      }
      self->do_read();
    });
  }

  beast::tcp_stream stream_;
  Impl& server_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> parser_;
};

// ---- Server ---------------------------------------------------------------------------------

Server::Impl::Impl(const ServerConfig& c, Backend& b)
    : config(c),
      backend(b),
      ioc(std::max(1, c.threads)),
      acceptor(net::make_strand(ioc)),
      broadcast_strand(net::make_strand(ioc)),
      timer(broadcast_strand) {
  validate(c);
  address = net::ip::make_address(c.bind);
  if (!c.db_path.empty()) store = std::make_unique<store::StudyStore>(c.db_path);
}

void validate(const ServerConfig& c) {
  error_code ec;
  const net::ip::address address = net::ip::make_address(c.bind, ec);
  if (ec) throw std::invalid_argument("--bind " + c.bind + " is not an IP address");
  if (!address.is_loopback() && !c.allow_remote) {
    throw std::invalid_argument("--bind " + c.bind +
                                " is not a loopback address: anyone on the network could reach the "
                                "robot's controls; pass --allow-remote to bind to it anyway");
  }
  if (!valid_token(c.token)) {
    throw std::invalid_argument("server: the token must have " + std::to_string(kMinTokenBytes) + " to " +
                                std::to_string(kMaxTokenBytes) + " characters of A-Z a-z 0-9 . _ ~ -");
  }
  if (!(c.telemetry_hz >= 1 && c.telemetry_hz <= 500)) {
    throw std::invalid_argument("--telemetry-hz " + std::to_string(c.telemetry_hz) + " is outside [1, 500]");
  }
  TokenBucket check(c.rate);  // throws on a bad rate
  if (c.max_connections < 1 || c.max_queued_telemetry < 1 || c.max_queued_messages < 1 ||
      c.max_transport_message < kMaxMessageBytes || c.threads < 1 || c.threads > 16) {
    throw std::invalid_argument("server: connection and queue limits must be >= 1, threads in [1, 16], "
                                "the transport message limit >= " + std::to_string(kMaxMessageBytes));
  }
  namespace fs = std::filesystem;
  if (!c.reports_dir.empty() && !fs::is_directory(c.reports_dir)) {
    throw std::invalid_argument("--reports " + c.reports_dir + ": not a directory");
  }
  if (!c.db_path.empty() && !fs::is_regular_file(c.db_path)) {
    throw std::invalid_argument("--db " + c.db_path + ": no such file");
  }
}

void Server::Impl::start() {
  if (started) throw std::logic_error("server: already started");
  const tcp::endpoint ep(address, config.port);
  error_code ec;
  acceptor.open(ep.protocol(), ec);
  if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(ep, ec);
  if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error("cannot listen on " + config.bind + ":" + std::to_string(config.port) + ": " +
                             ec.message());
  }
  bound_port = acceptor.local_endpoint().port();
  started = true;
  do_accept();
  next_broadcast = std::chrono::steady_clock::now();
  net::dispatch(broadcast_strand, [this] { schedule_broadcast(); });
  for (int i = 0; i < config.threads; ++i) threads.emplace_back([this] { ioc.run(); });
}

void Server::Impl::do_accept() {
  acceptor.async_accept(net::make_strand(ioc), [this](error_code ec, tcp::socket socket) {
    if (ec) {
      if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
    } else {
      std::make_shared<HttpSession>(std::move(socket), *this)->run();
    }
    do_accept();
  });
}

void Server::Impl::schedule_broadcast() {
  // On a fixed grid, so that the rate does not drift with the time a broadcast takes.
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / config.telemetry_hz));
  next_broadcast += period;
  const auto now = std::chrono::steady_clock::now();
  if (next_broadcast < now) next_broadcast = now;
  timer.expires_at(next_broadcast);
  timer.async_wait([this](error_code ec) {
    if (ec || stopping.load()) return;
    broadcast();
    schedule_broadcast();
  });
}

void Server::Impl::broadcast() {
  ++counters.broadcasts;
  const Text frame = std::make_shared<const std::string>(serialize_telemetry(backend.telemetry()));
  std::vector<Text> events;
  for (const Event& e : backend.drain_events()) events.push_back(std::make_shared<const std::string>(serialize_event(e)));
  for (const std::shared_ptr<WsSession>& s : live_sessions()) {
    for (const Text& e : events) s->deliver(e, false);
    s->deliver(frame, true);
  }
}

void Server::Impl::add(const std::shared_ptr<WsSession>& s) {
  std::lock_guard<std::mutex> lock(sessions_mutex);
  sessions.push_back(s);
  ++counters.connections;
  ++counters.open;
}

void Server::Impl::remove(const WsSession* s) {
  std::lock_guard<std::mutex> lock(sessions_mutex);
  sessions.erase(std::remove_if(sessions.begin(), sessions.end(),
                                [s](const std::weak_ptr<WsSession>& w) {
                                  const std::shared_ptr<WsSession> p = w.lock();
                                  return !p || p.get() == s;
                                }),
                 sessions.end());
  counters.open = sessions.size();
}

std::vector<std::shared_ptr<Server::Impl::WsSession>> Server::Impl::live_sessions() {
  std::lock_guard<std::mutex> lock(sessions_mutex);
  std::vector<std::shared_ptr<WsSession>> out;
  for (const std::weak_ptr<WsSession>& w : sessions) {
    if (std::shared_ptr<WsSession> p = w.lock()) out.push_back(std::move(p));
  }
  return out;
}

bool Server::Impl::host_allowed(std::string_view host) const {
  // Remote binds accept any host name (the token is the defence); loopback binds only loopback
  // names, which defeats DNS rebinding.
  if (config.allow_remote && !address.is_loopback()) return true;
  const std::string port = std::to_string(bound_port);
  for (const char* name : {"127.0.0.1", "localhost", "[::1]"}) {
    if (host == name || host == std::string(name) + ":" + port) return true;
  }
  return false;
}

std::string Server::Impl::studies_json() const {
  nlohmann::ordered_json out;
  out["v"] = kProtocolVersion;
  out["studies"] = nlohmann::ordered_json::array();
  if (!store) return out.dump();
  nlohmann::ordered_json s;
  s["path"] = store->path();
  s["schema_version"] = store->schema_version();
  nlohmann::ordered_json meta = nlohmann::ordered_json::object();
  for (const char* key : {"study", "description", "software_version"}) {
    if (const std::optional<std::string> v = store->meta(key)) meta[key] = *v;
  }
  s["meta"] = std::move(meta);
  s["sessions"] = nlohmann::ordered_json::array();
  for (const store::SessionRecord& r : store->sessions()) {
    s["sessions"].push_back({{"id", r.id},
                             {"subject_id", r.subject_id},
                             {"job_key", r.job_key},
                             {"robot", r.robot},
                             {"controller", r.controller},
                             {"condition", r.condition},
                             {"software_version", r.software_version},
                             {"seed", r.seed},
                             {"created_unix", r.created_unix},
                             {"completed_trials", store->completed_indices(r.id).size()}});
  }
  s["claims"] = nlohmann::ordered_json::array();
  for (const store::Claim& c : store->claims()) {
    s["claims"].push_back({{"id", c.id},
                           {"statement", c.statement},
                           {"source", c.source},
                           {"value", c.value},
                           {"holds", c.holds}});
  }
  out["studies"].push_back(std::move(s));
  return out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

void Server::Impl::stop() {
  if (!started || stopped) return;
  stopped = true;
  stopping = true;
  net::post(acceptor.get_executor(), [this] {
    error_code ignored;
    acceptor.close(ignored);
  });
  net::post(broadcast_strand, [this] { timer.cancel(); });
  for (const std::shared_ptr<WsSession>& s : live_sessions()) s->close();
  // Give the closing handshakes a moment, then stop whatever is left.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
  while (counters.open.load() > 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ioc.stop();
  for (std::thread& t : threads) t.join();
  threads.clear();
}

Server::Server(const ServerConfig& config, Backend& backend)
    : impl_(std::make_unique<Impl>(config, backend)) {}

Server::~Server() { stop(); }

void Server::start() { impl_->start(); }
void Server::stop() { impl_->stop(); }
unsigned short Server::port() const { return impl_->bound_port; }

std::string Server::url() const {
  const std::string host =
      impl_->address.is_v6() ? "[" + impl_->address.to_string() + "]" : impl_->address.to_string();
  return "http://" + host + ":" + std::to_string(impl_->bound_port) + "/?token=" + impl_->config.token;
}

ServerStats Server::stats() const {
  const Impl::Counters& c = impl_->counters;
  ServerStats s;
  s.connections = c.connections;
  s.open = c.open;
  s.refused = c.refused;
  s.messages = c.messages;
  s.errors = c.errors;
  s.rate_limited = c.rate_limited;
  s.frames_sent = c.frames_sent;
  s.frames_dropped = c.frames_dropped;
  s.slow_closed = c.slow_closed;
  s.broadcasts = c.broadcasts;
  return s;
}

}  // namespace armrehab::server
