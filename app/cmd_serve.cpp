// quadtune serve: the live dashboard of the overnight service (docs/service.md#the-dashboard).
// This file is only the command line and the wiring of cpp-httplib to the transport-free
// Dashboard (service/dashboard_routes.hpp), where routing and every safety rule live.
//   exit 0        never (it serves until stopped)
//   exit 1        it cannot listen (the port is taken, no permission)
//   exit 2        bad flags
//   exit 130/143  stopped by SIGINT / SIGTERM (the usual way to end it)
#include <arpa/inet.h>
#include <sys/socket.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <thread>

#include <httplib.h>

#include "app/command_registry.hpp"
#include "app/exit_codes.hpp"
#include "app/http_server.hpp"
#include "app/serve_token.hpp"
#include "app/stop_signal.hpp"
#include "service/dashboard_routes.hpp"
#include "service/state_dir.hpp"

namespace quadtune::app {
namespace {

namespace fs = std::filesystem;

struct ServeFlags {
  std::string state;
  std::string bind = "127.0.0.1";
  int port = 8321;
  std::string token;       ///< --token, then replaced by the token of whichever source is used
  std::string token_file;  ///< --token-file
  double rate = 20.0;
};

bool is_ip_address(const std::string& s) {
  unsigned char buf[sizeof(struct in6_addr)];
  return inet_pton(AF_INET, s.c_str(), buf) == 1 || inet_pton(AF_INET6, s.c_str(), buf) == 1;
}

// 127.0.0.0/8 and ::1: only this machine can connect.
bool is_loopback(const std::string& s) {
  unsigned char buf[sizeof(struct in6_addr)];
  if (inet_pton(AF_INET, s.c_str(), buf) == 1) return buf[0] == 127;
  return s == "::1";
}

HttpRequest to_request(const httplib::Request& in) {
  HttpRequest r;
  r.method = in.method;
  r.path = in.path;
  for (const auto& [k, v] : in.params) r.params.emplace(k, v);  // the first of repeated keys
  for (const auto& [k, v] : in.headers) {
    std::string name = k;
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    r.headers.emplace(std::move(name), v);
  }
  // Two Host headers could smuggle a foreign host past the check: such a request has none.
  if (in.get_header_value_count("Host") > 1) r.headers.erase("host");
  r.body = in.body;
  r.remote_addr = in.remote_addr;
  return r;
}

void set_common_headers(httplib::Response& res) {
  res.set_header("X-Content-Type-Options", "nosniff");
  res.set_header("Referrer-Policy", "no-referrer");
  res.set_header("X-Frame-Options", "DENY");
}

int run_serve(const ServeFlags& f) {
  if (f.bind.empty() || !is_ip_address(f.bind)) {
    throw UsageError("--bind = " + f.bind +
                     ": expected an IP address such as 127.0.0.1 (this machine only), ::1, or "
                     "0.0.0.0 (every interface)");
  }
  DashboardOptions o;
  try {
    o.store_file = job_store_path(fs::absolute(f.state.empty() ? default_state_dir()
                                                               : fs::path(f.state)));
  } catch (const StateDirError& e) {
    std::cerr << "quadtune: error: " << e.what() << "; pass --state DIR\n";
    return exit_code(ExitCode::BadInput);
  }
  o.token = f.token;
  o.rate_per_s = f.rate;
  // A page load asks for 4 or 5 things at once; six seconds' worth lets a few reloads through.
  o.rate_burst = std::max(1.0, 6.0 * f.rate);
  o.submit_base_dir = fs::current_path();
  const bool loopback = is_loopback(f.bind);
  if (loopback) o.allowed_hosts = {"localhost", "127.0.0.1", "::1", f.bind};

  // Threads, queue, timeouts and keep-alive: app/http_server.hpp (docs/service.md, "Limits
  // under load"); its counters show in /api/info.
  HttpServer server;
  o.server_load = [&server] { return server.load(); };
  auto dashboard = std::make_shared<Dashboard>(o);
  // cpp-httplib's default sets SO_REUSEPORT, with which a second `serve` on a taken port would
  // share it silently (each getting some of the connections). SO_REUSEADDR alone still lets a
  // restarted dashboard take its port back at once.
  server.set_socket_options([](auto sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // cpp-httplib answers 413 itself, before reading a larger body.
  server.set_payload_max_length(o.max_body_bytes);
  // Every request goes to the dashboard: one handler for every path and method, no route of
  // cpp-httplib's and no mount point, so no URL can reach the file system. (Not the
  // pre-routing hook: it runs before the body is read.)
  const httplib::Server::Handler handler = [dashboard](const httplib::Request& req,
                                                       httplib::Response& res) {
    const HttpResponse out = dashboard->handle(to_request(req));
    res.status = out.status;
    for (const auto& [k, v] : out.headers) res.set_header(k, v);
    res.set_content(out.body, out.content_type);
  };
  const std::string any = ".*";
  server.Get(any, handler).Post(any, handler).Put(any, handler).Delete(any, handler);
  server.Patch(any, handler).Options(any, handler);
  // Our headers on every answer, cpp-httplib's own refusals (413, 400) included.
  server.set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    set_common_headers(res);
  });
  // cpp-httplib's own refusals (413, 400) get the same headers and a JSON error.
  server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
    if (res.body.empty()) {
      const std::string what = res.status == 413 ? "request body larger than the limit"
                               : res.status == 414 ? "request line too long"
                                                   : "bad request";
      res.set_content("{\"error\":\"" + what + " (HTTP " + std::to_string(res.status) + ")\"}",
                      "application/json");
    }
  });

  const int port = server.bind(f.bind, f.port);
  if (port < 0) {
    std::cerr << "quadtune: error: cannot listen on " << f.bind << ":" << f.port
              << " (is another quadtune serve, or another program, using the port? choose "
                 "another with --port)\n";
    return exit_code(ExitCode::Failed);
  }
  const std::string host = f.bind.find(':') != std::string::npos ? "[" + f.bind + "]" : f.bind;
  const std::string url = "http://" + host + ":" + std::to_string(port) + "/";
  std::cerr << "quadtune serve: the dashboard of " << o.store_file.string() << " at " << url
            << (dashboard->writable() ? " (submit and cancel allowed with the token)"
                                      : " (read-only; --token allows submit and cancel)")
            << "\n";
  if (loopback) {
    std::cerr << "quadtune serve: bound to " << f.bind
              << " only: no other machine can connect. From another machine, tunnel: "
                 "ssh -L "
              << port << ":localhost:" << port << " THIS_HOST, then open http://localhost:"
              << port << "/ there (docs/service.md)\n";
  } else {
    std::cerr << "quadtune serve: bound to " << f.bind
              << ": every machine that can reach this port can read the queue"
              << (dashboard->writable() ? " (and, with the token, submit and cancel)" : "")
              << "; traffic is plain HTTP, not encrypted\n";
  }
  std::cerr << "quadtune serve: Ctrl-C stops it\n";
  std::cout << url << std::endl;  // one line on stdout, for scripts that start it on --port 0

  install_stop_handlers();
  std::atomic<bool> done{false};
  std::thread watcher([&] {
    while (!done.load() && !stop_requested()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    server.stop();
  });
  const bool ok = server.listen_after_bind();
  done = true;
  watcher.join();
  if (stop_requested()) {
    std::cerr << "quadtune serve: stopped\n";
    return 128 + stop_signal();
  }
  if (!ok) {
    std::cerr << "quadtune: error: the server on " << url << " stopped unexpectedly\n";
    return exit_code(ExitCode::Failed);
  }
  return 0;
}

CommandRegistrar serve_reg(55, [](Command& root, int& exit_code) {
  auto f = std::make_shared<ServeFlags>();
  Command* cmd = root.add_subcommand(
      "serve",
      "Serve a live dashboard of the job store in a web browser: the queue, each job's "
      "convergence, gains, validation, log and downloads, study reports, and a JSON API");
  cmd->footer(
      "Read-only unless a token is given; then POST /api/jobs (a job file's text) and POST "
      "/api/jobs/N/cancel need the header 'Authorization: Bearer TOKEN'. The token is the first "
      "line of --token-file FILE (mode 600: yours alone) or the environment variable "
      "QUADTUNE_TOKEN; --token TOKEN is for quick local trials, since a command line is visible "
      "to other users in ps. A flag beats the variable. It binds to "
      "127.0.0.1 by default, so only this machine can connect; from another one use an SSH "
      "tunnel (ssh -L 8321:localhost:8321 HOST). The store is only read (a worker is never "
      "blocked); requests are limited to 256 KiB and --rate per second per address. "
      "Pages: /, /jobs/N, /reports/N; API: /api/jobs?status=S&offset=K&limit=M, /api/jobs/N, "
      "/api/jobs/N/history?points=P, /api/reports, /api/info. See docs/service.md.");
  cmd->add_option("--state", f->state,
                  "state directory (default: $XDG_DATA_HOME/quadtune or ~/.local/share/quadtune)");
  Option* bind = cmd->add_option(
      "--bind", f->bind, "address to listen on: 127.0.0.1 (this machine only) or e.g. 0.0.0.0");
  bind->capture_default_str();
  cmd->add_option("--port", f->port, "TCP port (0: any free port, printed on start)")
      ->capture_default_str();
  Option* token = cmd->add_option(
      "--token", f->token,
      "allow submit and cancel to requests with 'Authorization: Bearer TOKEN' (at least 8 "
      "characters); other users see it in ps, so keep it for quick local trials and otherwise use "
      "--token-file or QUADTUNE_TOKEN");
  Option* token_file = cmd->add_option(
      "--token-file", f->token_file,
      "read the token from the first line of FILE, which only you may read or write (chmod 600 "
      "FILE); not with --token");
  token_file->type_name("FILE");
  cmd->add_option("--rate", f->rate, "requests per second per client address (0: no limit)")
      ->capture_default_str();
  cmd->callback([f, token, token_file, &exit_code] {
    if (f->port < 0 || f->port > 65535) {
      throw UsageError("--port = " + std::to_string(f->port) + ": must be from 0 to 65535");
    }
    TokenSources sources;
    if (token->count() > 0) sources.flag = f->token;
    if (token_file->count() > 0) sources.file = f->token_file;
    if (const char* env = std::getenv(kTokenEnv)) sources.env = env;
    f->token = resolve_serve_token(sources);
    if (!(f->rate >= 0.0) || f->rate > 1e6) {
      throw UsageError("--rate = " + std::to_string(f->rate) + ": must be from 0 to 1e6");
    }
    exit_code = run_serve(*f);
  });
});

}  // namespace
}  // namespace quadtune::app
