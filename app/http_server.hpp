#pragma once
// quadtune serve's HTTP transport: cpp-httplib parses requests and writes responses, but the
// connections are ours (docs/service.md#limits-under-load). cpp-httplib 0.11.4 (Debian 12)
// serves each connection on one of 8 threads fed by an unbounded queue, and gives a
// connection its read timeout per read, for the head and the body alike; so a few dozen
// clients that send half a request line and wait hold every thread, and everyone else waits
// behind them, without limit. Here:
//   - a fixed number of threads serve connections from a bounded queue (BoundedTaskQueue); a
//     connection that finds both full is answered 503 at once and closed, and counted;
//   - a request's head (request line and headers) must be complete within head_timeout of the
//     moment a thread takes the connection up (or, on a kept-alive connection, of its first
//     byte): a deadline, so sending a byte at a time does not stretch it; the body, which may
//     be a job file of up to 256 KiB, gets body_timeout of its own;
//   - a kept-alive connection serves at most keep_alive_max_requests requests and waits at
//     most keep_alive_timeout for the next, less when other connections wait for a thread;
//   - a head larger than max_head_bytes ends the connection, so memory per connection is
//     bounded (cpp-httplib would grow a request line without bound before checking it).
// cpp-httplib's own connection loop is private; HttpServer overrides its virtual
// process_and_close_socket and calls the protected process_request for each request.
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "service/bounded_task_queue.hpp"
#include "service/dashboard_routes.hpp"

namespace quadtune::app {

struct HttpServerLimits {
  /// Connections served at once. Above the number of clients expected to stall at the same
  /// time: a stalled head holds its thread for up to head_timeout.
  std::size_t threads = 128;
  /// Connections that may wait for a thread; more are refused (503).
  std::size_t queue_capacity = 256;
  std::chrono::milliseconds head_timeout{1000};
  /// From the end of the head to the end of the body.
  std::chrono::milliseconds body_timeout{10000};
  /// The longest one write may wait for the client to read.
  std::chrono::milliseconds write_timeout{10000};
  std::chrono::milliseconds keep_alive_timeout{3000};
  std::size_t keep_alive_max_requests = 20;
  std::size_t max_head_bytes = 64 * 1024;
  int listen_backlog = 512;
};

class HttpServer : public httplib::Server {
 public:
  explicit HttpServer(HttpServerLimits limits = {});
  ~HttpServer() override;

  /// Binds host:port (port 0: any free port) and listens; the port, or -1 when it cannot.
  int bind(const std::string& host, int port);

  /// Threads, queue and counters; callable from any thread, at any time.
  [[nodiscard]] ServerLoad load() const;
  [[nodiscard]] const HttpServerLimits& limits() const { return limits_; }

 private:
  bool process_and_close_socket(socket_t sock) override;
  bool wait_for_next_request(socket_t sock) const;

  HttpServerLimits limits_;
  // Outlives the task queue cpp-httplib makes of it (new_task_queue) for each listen.
  std::unique_ptr<BoundedTaskQueue> queue_;
  std::atomic<std::uint64_t> timed_out_{0};
};

}  // namespace quadtune::app
