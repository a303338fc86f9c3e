#include "app/http_server.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <climits>
#include <cstring>
#include <functional>
#include <string_view>
#include <utility>

namespace quadtune::app {
namespace {

using Clock = std::chrono::steady_clock;

// 1 when fd is ready for `events` (or has an error or hang-up, which the next call reports),
// 0 when the deadline passed first, -1 on error. poll, not select: no limit on the fd's value.
int wait_ready(int fd, short events, Clock::time_point deadline) {
  for (;;) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return 0;
    pollfd p{fd, events, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), INT_MAX)));
    if (r > 0) return 1;
    if (r < 0 && errno != EINTR) return -1;
  }
}

// What a refused or timed-out client reads, if it reads at all: written without waiting, once.
std::string plain_reply(std::string_view status, std::string_view message,
                        std::string_view extra_headers) {
  const std::string body = "{\"error\":\"" + std::string(message) + "\"}";
  return "HTTP/1.1 " + std::string(status) +
         "\r\nContent-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\n" + std::string(extra_headers) +
         "Cache-Control: no-store\r\nX-Content-Type-Options: nosniff\r\nConnection: "
         "close\r\n\r\n" +
         body;
}

const std::string& busy_reply() {
  static const std::string r =
      plain_reply("503 Service Unavailable",
                  "the dashboard is serving as many connections as it can; try again shortly",
                  "Retry-After: 1\r\n");
  return r;
}

const std::string& timeout_reply() {
  static const std::string r = plain_reply(
      "408 Request Timeout", "the request line and headers did not arrive in time", "");
  return r;
}

void send_without_waiting(int fd, const std::string& bytes) {
  (void)::send(fd, bytes.data(), bytes.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
}

// The accept thread refuses: it must never wait on a client.
void refuse(int fd) {
  send_without_waiting(fd, busy_reply());
  ::shutdown(fd, SHUT_WR);
  // A close with unread bytes makes the kernel reset the connection, and a reset can discard
  // the 503 before the client reads it. A request usually arrives with its connection, so
  // reading what is there (a bounded amount) lets most refusals end with an orderly close.
  std::array<char, 4096> sink{};
  for (int i = 0; i < 16 && ::recv(fd, sink.data(), sink.size(), MSG_DONTWAIT) > 0; ++i) {
  }
  ::close(fd);
}

void ip_and_port(const sockaddr_storage& addr, socklen_t len, std::string& ip, int& port) {
  if (addr.ss_family == AF_INET) {
    port = ntohs(reinterpret_cast<const sockaddr_in*>(&addr)->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    port = ntohs(reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_port);
  } else {
    return;
  }
  std::array<char, NI_MAXHOST> host{};
  if (::getnameinfo(reinterpret_cast<const sockaddr*>(&addr), len, host.data(),
                    static_cast<socklen_t>(host.size()), nullptr, 0, NI_NUMERICHOST) == 0) {
    ip = host.data();
  }
}

// One connection's bytes, for every request on it: cpp-httplib makes a stream per request
// and loses what a client sent ahead (pipelining); this one keeps it. Reads wait until the
// deadline of the phase the request is in (head, then body), writes each up to write_timeout.
class ConnectionStream final : public httplib::Stream {
 public:
  ConnectionStream(int fd, const HttpServerLimits& limits) : fd_(fd), limits_(limits) {}

  void start_head(Clock::time_point deadline) {
    in_head_ = true;
    deadline_ = deadline;
    head_bytes_ = 0;
    timed_out_ = false;
    wrote_ = false;
  }
  // cpp-httplib has read the head; the body (if any) is read next.
  void start_body() {
    in_head_ = false;
    deadline_ = Clock::now() + limits_.body_timeout;
  }
  [[nodiscard]] bool head_timed_out() const { return in_head_ && timed_out_; }
  [[nodiscard]] bool head_started() const { return head_bytes_ > 0; }
  [[nodiscard]] bool wrote() const { return wrote_; }
  [[nodiscard]] bool buffered() const { return begin_ < end_; }

  bool is_readable() const override {
    return buffered() || wait_ready(fd_, POLLIN, deadline_) > 0;
  }
  bool is_writable() const override {
    return wait_ready(fd_, POLLOUT, Clock::now() + limits_.write_timeout) > 0;
  }

  ssize_t read(char* ptr, size_t size) override {
    if (in_head_ && head_bytes_ >= limits_.max_head_bytes) return -1;
    if (!buffered()) {
      const ssize_t got = fill();
      if (got <= 0) return got;
    }
    std::size_t n = std::min(size, end_ - begin_);
    if (in_head_) {
      n = std::min(n, limits_.max_head_bytes - head_bytes_);
      head_bytes_ += n;
    }
    std::memcpy(ptr, buffer_.data() + begin_, n);
    begin_ += n;
    return static_cast<ssize_t>(n);
  }

  ssize_t write(const char* ptr, size_t size) override {
    wrote_ = true;
    const auto deadline = Clock::now() + limits_.write_timeout;
    for (;;) {
      const ssize_t n = ::send(fd_, ptr, size, MSG_DONTWAIT | MSG_NOSIGNAL);
      if (n >= 0) return n;
      if (errno == EINTR) continue;
      if (errno != EAGAIN && errno != EWOULDBLOCK) return -1;
      if (wait_ready(fd_, POLLOUT, deadline) <= 0) return -1;
    }
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (::getpeername(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
      ip_and_port(addr, len, ip, port);
    }
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage addr{};
    socklen_t len = sizeof addr;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
      ip_and_port(addr, len, ip, port);
    }
  }
  socket_t socket() const override { return fd_; }

 private:
  ssize_t fill() {
    for (;;) {
      const int ready = wait_ready(fd_, POLLIN, deadline_);
      if (ready == 0) timed_out_ = true;
      if (ready <= 0) return -1;
      const ssize_t n = ::recv(fd_, buffer_.data(), buffer_.size(), MSG_DONTWAIT);
      if (n >= 0) {
        begin_ = 0;
        end_ = static_cast<std::size_t>(n);
        return n;
      }
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) return -1;
    }
  }

  int fd_;
  const HttpServerLimits& limits_;
  std::array<char, 4096> buffer_{};
  std::size_t begin_ = 0, end_ = 0;
  bool in_head_ = true;
  Clock::time_point deadline_{};
  std::size_t head_bytes_ = 0;
  bool timed_out_ = false;
  bool wrote_ = false;
};

// Set while the accept thread runs a task the queue refused: the task's only call is
// process_and_close_socket(sock), and this tells it to refuse the socket instead of serving
// it. cpp-httplib gives the queue a closure that holds the socket but cannot be opened.
thread_local bool t_refusing = false;

// The task queue cpp-httplib asks for on each listen: our bounded queue, and a refusal for
// what it cannot take.
class BoundedHttpTaskQueue final : public httplib::TaskQueue {
 public:
  explicit BoundedHttpTaskQueue(BoundedTaskQueue& queue) : queue_(queue) {}

  void enqueue(std::function<void()> fn) override {
    if (queue_.try_enqueue(fn)) return;
    t_refusing = true;
    fn();
    t_refusing = false;
  }
  void shutdown() override { queue_.shutdown(); }

 private:
  BoundedTaskQueue& queue_;
};

constexpr auto kIdleSlice = std::chrono::milliseconds(50);

}  // namespace

HttpServer::HttpServer(HttpServerLimits limits)
    : limits_(limits),
      queue_(std::make_unique<BoundedTaskQueue>(limits_.threads, limits_.queue_capacity)) {
  new_task_queue = [this] { return new BoundedHttpTaskQueue(*queue_); };
  // Nothing here blocks on a socket (every recv and send is MSG_DONTWAIT, after a poll); this
  // only keeps the SO_RCVTIMEO and SO_SNDTIMEO that cpp-httplib puts on each accepted socket
  // in line with our limits. Its keep-alive settings are not used at all.
  const auto seconds = [](std::chrono::milliseconds ms) {
    return std::pair<time_t, time_t>(ms.count() / 1000, (ms.count() % 1000) * 1000);
  };
  const auto [rs, rus] = seconds(std::max(limits_.head_timeout, limits_.body_timeout));
  set_read_timeout(rs, rus);
  const auto [ws, wus] = seconds(limits_.write_timeout);
  set_write_timeout(ws, wus);
}

HttpServer::~HttpServer() { queue_->shutdown(); }

int HttpServer::bind(const std::string& host, int port) {
  const int bound = port == 0 ? bind_to_any_port(host) : (bind_to_port(host, port) ? port : -1);
  if (bound < 0) return -1;
  // cpp-httplib listens with a backlog of 5. Listening again only changes the backlog, so a
  // burst of connections waits in the kernel instead of on the clients' SYN retransmits.
  ::listen(svr_sock_, limits_.listen_backlog);
  return bound;
}

ServerLoad HttpServer::load() const {
  const TaskQueueStats q = queue_->stats();
  ServerLoad l;
  l.threads = q.threads;
  l.queue_capacity = q.capacity;
  l.pending = q.pending;
  l.busy = q.busy;
  l.accepted = q.accepted;
  l.refused = q.refused;
  l.timed_out = timed_out_.load();
  return l;
}

// Between requests a connection holds its thread while it waits; when other connections
// are waiting for a thread, the idle one lets go (its client simply connects again).
bool HttpServer::wait_for_next_request(socket_t sock) const {
  const auto end = Clock::now() + limits_.keep_alive_timeout;
  for (;;) {
    const int ready = wait_ready(sock, POLLIN, std::min(end, Clock::now() + kIdleSlice));
    if (ready != 0) return ready > 0;
    if (Clock::now() >= end || svr_sock_ == INVALID_SOCKET || queue_->pending() > 0) {
      return false;
    }
  }
}

bool HttpServer::process_and_close_socket(socket_t sock) {
  if (t_refusing) {
    refuse(sock);
    return false;
  }
  ConnectionStream strm(sock, limits_);
  bool ok = false;
  // The first request's deadline counts from now, so a client that connects and sends
  // nothing is let go as soon as one that sends half a line.
  Clock::time_point head_deadline = Clock::now() + limits_.head_timeout;
  for (std::size_t n = 1; n <= limits_.keep_alive_max_requests && svr_sock_ != INVALID_SOCKET;
       ++n) {
    if (n > 1) {
      if (!strm.buffered() && !wait_for_next_request(sock)) break;
      head_deadline = Clock::now() + limits_.head_timeout;
    }
    strm.start_head(head_deadline);
    bool connection_closed = false;
    ok = process_request(strm, n == limits_.keep_alive_max_requests, connection_closed,
                         [&strm](httplib::Request&) { strm.start_body(); });
    if (strm.head_timed_out()) {
      timed_out_.fetch_add(1);
      // cpp-httplib gives up on a request line that does not come without a word.
      if (strm.head_started() && !strm.wrote()) send_without_waiting(sock, timeout_reply());
      break;
    }
    if (!ok || connection_closed) break;
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return ok;
}

}  // namespace quadtune::app
