#pragma once
// The dashboard's HTTP side without the transport: a request in, a response out. app/cmd_serve.cpp
// hands every request cpp-httplib parses to Dashboard::handle, so routing and every safety
// rule (docs/service.md#the-dashboard) are unit-tested without sockets:
//   - a URL never names a file: each route is a fixed pattern whose only variable is a job or
//     report id, and what it serves is found through the store (anything else is 404, and a
//     path with "..", "//", a backslash or any character outside [A-Za-z0-9/._-] is 404
//     before routing);
//   - read-only unless a token was given; then POST /api/jobs and POST /api/jobs/N/cancel need
//     "Authorization: Bearer <token>" (403 otherwise; without a token every write is 403);
//   - bodies larger than max_body_bytes are 413; more requests from one address than the rate
//     limit allows are 429;
//   - with allowed_hosts set (a loopback bind), a Host header naming another host is 403: a
//     web page elsewhere cannot reach the dashboard through DNS rebinding;
//   - the store is read through JobStore::open_read_only, one short read per request; only a
//     write (submit, cancel) opens it for writing, and only for that call.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace quadtune {

struct HttpRequest {
  std::string method;                         ///< "GET", "POST", ...
  std::string path;                           ///< decoded, without the query
  std::map<std::string, std::string> params;  ///< query parameters
  std::map<std::string, std::string> headers;  ///< names in lower case
  std::string body;
  std::string remote_addr;  ///< the client's address (rate limit key)
};

struct HttpResponse {
  int status = 200;
  std::string content_type = "text/plain; charset=utf-8";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;
};

/// What the HTTP server in front of the dashboard reports of its connections, for /api/info
/// (docs/service.md#limits-under-load). The server fills it; the dashboard only shows it.
struct ServerLoad {
  std::size_t threads = 0;         ///< worker threads, each serving one connection at a time
  std::size_t queue_capacity = 0;  ///< connections that may wait for a worker
  std::size_t pending = 0;         ///< connections waiting for a worker now
  std::size_t busy = 0;            ///< connections being served now
  std::uint64_t accepted = 0;      ///< connections taken since the start
  std::uint64_t refused = 0;       ///< answered 503 and closed: threads and queue were full
  std::uint64_t timed_out = 0;     ///< closed because a request's head did not arrive in time
};

struct DashboardOptions {
  std::filesystem::path store_file;  ///< <state>/jobs.sqlite3 (need not exist yet)
  std::string token;                 ///< empty: read-only (every write is 403)
  std::size_t max_body_bytes = 256 * 1024;  ///< larger bodies are 413 [bytes]
  double rate_per_s = 20.0;  ///< requests per second per address, sustained; 0 = no limit
  double rate_burst = 120.0;  ///< requests an address may make at once
  /// Host names a request's Host header may name (any port); empty = any host.
  std::vector<std::string> allowed_hosts;
  /// Relative paths in a job submitted by POST /api/jobs (base_gains) resolve against it.
  std::filesystem::path submit_base_dir;
  /// Unix time [s]; empty = the system clock. Tests inject their own.
  std::function<double()> clock;
  /// The transport's counters for /api/info ("server"); empty = no "server" member. Called
  /// from any request thread.
  std::function<ServerLoad()> server_load;

  /// Empty when valid; otherwise e.g. "dashboard.rate_burst = 0: must be at least 1".
  [[nodiscard]] std::optional<std::string> validate() const;
};

class Dashboard {
 public:
  /// Throws std::invalid_argument when the options are invalid.
  explicit Dashboard(DashboardOptions options);

  /// Safe to call from several threads at once (cpp-httplib's pool): each call opens its own
  /// store connection; only the rate limiter is shared, behind a mutex.
  HttpResponse handle(const HttpRequest& request);

  [[nodiscard]] bool writable() const { return !options_.token.empty(); }
  [[nodiscard]] const DashboardOptions& options() const { return options_; }

 private:
  double now() const;
  bool admit(const std::string& address);
  HttpResponse route(const HttpRequest& request);
  HttpResponse get(const HttpRequest& request);
  HttpResponse post(const HttpRequest& request);

  struct Bucket {
    double tokens = 0.0;
    double updated_at = 0.0;
  };
  DashboardOptions options_;
  std::mutex rate_mutex_;
  std::unordered_map<std::string, Bucket> buckets_;
};

}  // namespace quadtune
