// armrehab bench serve: tick lateness of the realtime executive with and without WebSocket clients
// of the dashboard server on loopback. Two runs of the same session: the backend alone, then the
// backend with the server and `clients` clients reading every frame (plus `slow` clients that
// never read). The tick lateness p50 / p99 / p99.9 / max of each run is the executive's own
// histogram (from each tick's deadline until its command leaves for the drives).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <future>
#include <iostream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include "armrehab/server/auth.hpp"
#include "armrehab/server/executive_backend.hpp"
#include "armrehab/server/server.hpp"
#include "commands.hpp"

namespace armrehab::app {
namespace {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

struct BenchOptions {
  std::string robot = "emu";
  int clients = 20;
  int slow = 0;
  double seconds = 30;
  double telemetry_hz = 50;
  bool fifo = false;
  bool json = false;
};

struct RunResult {
  std::int64_t p50 = 0, p99 = 0, p999 = 0, max = 0;  // [ns]
  std::uint64_t ticks = 0;
  long overruns = 0;
  std::string final_state;       // before the shutdown's e-stop
  std::uint64_t frames = 0;      // telemetry frames received by the reading clients
  double min_client_hz = 0;      // the slowest reading client's frame rate
  double mean_client_hz = 0;
  server::ServerStats server;
};

struct ClientCount {
  std::atomic<std::uint64_t> frames{0};
  std::atomic<bool> connected{false};
  std::string error;
};

// One client: connects with the token, then reads every message (or, slow, reads nothing).
void run_client(unsigned short port, const std::string& token, bool read, const std::atomic<bool>& stop,
                ClientCount& count) {
  try {
    net::io_context ioc;
    tcp::resolver resolver(ioc);
    websocket::stream<tcp::socket> ws(ioc);
    net::connect(ws.next_layer(), resolver.resolve("127.0.0.1", std::to_string(port)));
    ws.handshake("127.0.0.1:" + std::to_string(port), "/ws?token=" + token);
    count.connected = true;
    if (!read) {
      while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
      beast::error_code ignored;
      ws.next_layer().close(ignored);
      return;
    }
    beast::flat_buffer buffer;
    while (!stop.load()) {
      ws.read(buffer);
      const std::string_view text(static_cast<const char*>(buffer.data().data()), buffer.size());
      if (text.find("\"type\":\"telemetry\"") != std::string_view::npos) ++count.frames;
      buffer.consume(buffer.size());
    }
  } catch (const std::exception& e) {
    if (!stop.load()) count.error = e.what();
  }
}

// Runs the command and waits for its reply.
server::Reply run_command(server::Backend& backend, server::CommandBody body) {
  std::promise<server::Reply> p;
  std::future<server::Reply> f = p.get_future();
  backend.execute(server::Command{{server::RequestId::Kind::kInteger, 1, {}}, std::move(body)},
                  [&p](server::Reply r) { p.set_value(std::move(r)); });
  return f.get();
}

RunResult run_once(const BenchOptions& o, bool with_clients) {
  server::ExecutiveBackendConfig bc;
  bc.robot = model::robot_kind_from_string(o.robot);
  if (bc.robot == model::RobotKind::kNone) throw std::invalid_argument("--robot must be emu or able");
  bc.fifo = o.fifo;
  server::ExecutiveBackend backend(bc);
  const server::Reply enabled = run_command(backend, server::Enable{});
  if (!enabled.ok) throw std::runtime_error("bench serve: enable: " + enabled.reason);

  std::unique_ptr<server::Server> http;
  std::atomic<bool> stop{false};
  std::vector<std::unique_ptr<ClientCount>> counts;
  std::vector<std::thread> threads;
  if (with_clients) {
    server::ServerConfig sc;
    sc.port = 0;
    sc.token = server::generate_token();
    sc.telemetry_hz = o.telemetry_hz;
    sc.max_connections = static_cast<std::size_t>(o.clients + o.slow + 1);
    http = std::make_unique<server::Server>(sc, backend);
    http->start();
    for (int i = 0; i < o.clients + o.slow; ++i) {
      counts.push_back(std::make_unique<ClientCount>());
      threads.emplace_back(run_client, http->port(), sc.token, i < o.clients, std::cref(stop),
                           std::ref(*counts.back()));
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  RunResult r;
  r.final_state = safety::to_string(backend.telemetry().tm.state);
  stop = true;
  if (http) {
    http->stop();
    r.server = http->stats();
  }
  for (std::thread& t : threads) t.join();
  backend.shutdown();
  const rt::Executive& ex = backend.session().executive();
  r.p50 = ex.lateness().percentile(50);
  r.p99 = ex.lateness().percentile(99);
  r.p999 = ex.lateness().percentile(99.9);
  r.max = ex.lateness().max();
  r.ticks = ex.ticks();
  r.overruns = ex.overruns();
  if (with_clients && o.clients > 0) {
    double sum = 0;
    r.min_client_hz = 1e300;
    for (int i = 0; i < o.clients; ++i) {
      const ClientCount& c = *counts[static_cast<std::size_t>(i)];
      if (!c.error.empty()) throw std::runtime_error("bench serve: client " + std::to_string(i) + ": " + c.error);
      const double hz = static_cast<double>(c.frames.load()) / elapsed;
      r.frames += c.frames.load();
      sum += hz;
      r.min_client_hz = std::min(r.min_client_hz, hz);
    }
    r.mean_client_hz = sum / o.clients;
  }
  return r;
}

nlohmann::ordered_json to_json(const RunResult& r) {
  nlohmann::ordered_json j = {
      {"lateness_ns", {{"p50", r.p50}, {"p99", r.p99}, {"p999", r.p999}, {"max", r.max}}},
      {"ticks", r.ticks},
      {"overruns", r.overruns},
      {"state_at_end", r.final_state}};
  j["frames"] = r.frames;
  j["client_hz"] = {{"min", r.min_client_hz}, {"mean", r.mean_client_hz}};
  j["server"] = {{"connections", r.server.connections},
                 {"frames_sent", r.server.frames_sent},
                 {"frames_dropped", r.server.frames_dropped},
                 {"slow_closed", r.server.slow_closed},
                 {"broadcasts", r.server.broadcasts}};
  return j;
}

void print_run(const char* name, const RunResult& r) {
  std::printf("  %-13s lateness p50 %7.1f us, p99 %7.1f us, p99.9 %7.1f us, max %8.1f us; %llu ticks, "
              "%ld overruns, %s at the end\n",
              name, r.p50 * 1e-3, r.p99 * 1e-3, r.p999 * 1e-3, r.max * 1e-3,
              static_cast<unsigned long long>(r.ticks), r.overruns, r.final_state.c_str());
}

void bench_serve(const BenchOptions& o) {
  if (o.clients < 0 || o.slow < 0 || o.clients + o.slow > 256) {
    throw std::invalid_argument("--clients and --slow must be >= 0 and at most 256 together");
  }
  if (!(o.seconds > 0 && o.seconds <= 3600)) throw std::invalid_argument("--seconds must be in (0, 3600]");
  const RunResult alone = run_once(o, false);
  const RunResult loaded = run_once(o, true);
  if (o.json) {
    nlohmann::ordered_json j = {{"robot", o.robot},
                                {"seconds", o.seconds},
                                {"clients", o.clients},
                                {"slow_clients", o.slow},
                                {"telemetry_hz", o.telemetry_hz},
                                {"fifo", o.fifo},
                                {"without_clients", to_json(alone)},
                                {"with_clients", to_json(loaded)}};
    std::cout << j.dump(2) << "\n";
    return;
  }
  std::printf("bench serve: %s, %g s per run, %d reading + %d slow WebSocket clients at %g Hz%s\n",
              o.robot.c_str(), o.seconds, o.clients, o.slow, o.telemetry_hz, o.fifo ? ", SCHED_FIFO" : "");
  print_run("no clients:", alone);
  print_run("with clients:", loaded);
  std::printf("  clients received %llu frames, per client %.1f Hz mean, %.1f Hz slowest; server sent %llu, "
              "dropped %llu for slow clients, closed %llu\n",
              static_cast<unsigned long long>(loaded.frames), loaded.mean_client_hz, loaded.min_client_hz,
              static_cast<unsigned long long>(loaded.server.frames_sent),
              static_cast<unsigned long long>(loaded.server.frames_dropped),
              static_cast<unsigned long long>(loaded.server.slow_closed));
}

}  // namespace

void register_serve_bench_command(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "serve", "Tick lateness of the realtime executive without and with WebSocket clients on loopback");
  static BenchOptions o;
  cmd->add_option("--robot", o.robot, "emu or able")->capture_default_str();
  cmd->add_option("--clients", o.clients, "clients reading every frame")->capture_default_str();
  cmd->add_option("--slow", o.slow, "extra clients that never read")->capture_default_str();
  cmd->add_option("--seconds", o.seconds, "length of each run")->capture_default_str();
  cmd->add_option("--telemetry-hz", o.telemetry_hz, "telemetry rate per client")->capture_default_str();
  cmd->add_flag("--fifo", o.fifo, "ask for SCHED_FIFO for the control loop");
  cmd->add_flag("--json", o.json, "print JSON");
  cmd->callback([] { bench_serve(o); });
}

}  // namespace armrehab::app
