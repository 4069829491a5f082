#pragma once
// The dashboard server (Boost.Beast): static files, the study API and the JSON-over-WebSocket
// protocol of docs/protocol.md, in front of a Backend. Security: docs/security.md.
//
// Routes (GET and HEAD only):
//   /ws              WebSocket upgrade; needs the token (query `token` or Authorization: Bearer)
//   /api/studies     the study store of --db as JSON; needs the token (or the session cookie)
//   /reports/...     files under the reports directory; needs the token (or the session cookie)
//   anything else    files under the web directory (index.html for "/"), no token needed
//
// Threads: `threads` I/O threads run every connection (one strand each) and a broadcaster timer
// that, at telemetry_hz, reads the backend's telemetry and events, serializes each once and hands
// the text to every connection's bounded queue. A connection whose client reads too slowly loses
// telemetry frames (never replies or events); one whose replies and events pile up beyond
// max_queued_messages is closed. Nothing here waits on a client or on the real-time side.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "armrehab/server/backend.hpp"
#include "armrehab/server/rate_limit.hpp"

namespace armrehab::server {

// The web/ folder of the source tree, fixed at build time.
std::string default_web_dir();

struct ServerConfig {
  std::string bind = "127.0.0.1";      // an IP address; a non-loopback one needs allow_remote
  unsigned short port = 8080;          // 0: any free port (see Server::port())
  bool allow_remote = false;
  std::string token;                   // required: valid_token() (auth.hpp)
  std::string web_dir = default_web_dir();
  std::string reports_dir;             // empty: no /reports
  std::string db_path;                 // empty: /api/studies lists none; else must exist
  std::string version;                 // reported in hello
  double telemetry_hz = 50;            // [1, 500]
  RateLimit rate;                      // commands per connection (e-stop exempt)
  std::size_t max_connections = 32;    // open WebSockets; beyond, the upgrade gets 503
  std::size_t max_queued_telemetry = 4;    // telemetry frames waiting per connection
  std::size_t max_queued_messages = 256;   // replies and events waiting per connection
  std::size_t max_transport_message = 65536;  // a larger WebSocket message closes (1009)
  int threads = 1;                     // I/O threads, [1, 16]
};

struct ServerStats {
  std::uint64_t connections = 0;        // WebSockets accepted
  std::uint64_t open = 0;               // WebSockets open now
  std::uint64_t refused = 0;            // upgrades refused (token, origin, host, limit)
  std::uint64_t messages = 0;           // client messages received
  std::uint64_t errors = 0;             // error replies to messages that did not parse
  std::uint64_t rate_limited = 0;       // commands refused by the rate limit
  std::uint64_t frames_sent = 0;        // telemetry frames written
  std::uint64_t frames_dropped = 0;     // telemetry frames dropped for slow clients
  std::uint64_t slow_closed = 0;        // connections closed for not reading
  std::uint64_t broadcasts = 0;         // broadcaster ticks
};

// The checks of Server's constructor, without building one: the bind address (a non-loopback one
// without allow_remote is refused, naming --allow-remote), the token, the rates, sizes and
// directories. Throws std::invalid_argument with the reason.
void validate(const ServerConfig& config);

class Server {
 public:
  // validate(config), then opens the study store (std::runtime_error if it cannot). Nothing
  // listens before start().
  Server(const ServerConfig& config, Backend& backend);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds, listens and starts the threads. Throws std::runtime_error if the address cannot be
  // bound.
  void start();
  // Closes the listener and every connection, then joins the threads. Idempotent.
  void stop();

  unsigned short port() const;  // the bound port (after start())
  // http://ADDRESS:PORT/?token=TOKEN (IPv6 addresses in brackets).
  std::string url() const;
  ServerStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace armrehab::server
