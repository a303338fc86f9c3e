// quadtune serve end to end: the built binary on a test store, spoken to over a real socket
// (raw requests, so that nothing between the test and the server tidies a path up), and a
// headless Chromium driven by Selenium that watches the queue page and a job page change
// while the test advances a running job.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dashboard_test_store.hpp"
#include "service/job_store.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using quadtune::JobStore;
using quadtune::testing::read_file;
using ::testing::HasSubstr;

namespace {

using Clock = std::chrono::steady_clock;
constexpr const char* kToken = "a-token-for-the-serve-test";

struct HttpReply {
  int status = 0;
  std::string head, body;
};

// A connection to 127.0.0.1:port whose reads and writes give up after 10 s; -1 if refused.
int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  timeval tv{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Sends `raw` as it is and reads the reply until the server closes the connection.
HttpReply raw_http(int port, const std::string& raw) {
  HttpReply r;
  const int fd = connect_loopback(port);
  if (fd < 0) return r;
  std::size_t sent = 0;
  while (sent < raw.size()) {
    const ssize_t n = ::send(fd, raw.data() + sent, raw.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;  // the server may refuse a large body before reading it all
    sent += static_cast<std::size_t>(n);
  }
  std::string reply;
  char buf[8192];
  for (;;) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  const auto split = reply.find("\r\n\r\n");
  r.head = reply.substr(0, split);
  r.body = split == std::string::npos ? "" : reply.substr(split + 4);
  std::smatch m;
  if (std::regex_search(r.head, m, std::regex(R"(^HTTP/1\.[01] (\d{3}))"))) r.status = std::stoi(m[1]);
  return r;
}

std::string get_request(const std::string& target, const std::string& host = "127.0.0.1") {
  return "GET " + target + " HTTP/1.1\r\nHost: " + host + "\r\nConnection: close\r\n\r\n";
}

std::string post_request(const std::string& target, const std::string& body,
                         const std::string& extra = "") {
  return "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + extra +
         "Content-Type: text/plain\r\nContent-Length: " + std::to_string(body.size()) +
         "\r\nConnection: close\r\n\r\n" + body;
}

struct Server {
  pid_t pid = -1;
  int port = 0;
  fs::path out, err;
};

pid_t spawn(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, 1);
    dup2(e, 2);
    std::vector<std::string> copy = args;
    std::vector<char*> argv;
    std::string bin = QUADTUNE_BINARY;
    argv.push_back(bin.data());
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// The exit code, -N when killed by signal N, -1000 on timeout (after killing it).
int wait_exit(pid_t pid, double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      if (WIFEXITED(status)) return WEXITSTATUS(status);
      return WIFSIGNALED(status) ? -WTERMSIG(status) : -1000;
    }
    if (Clock::now() > end) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -1000;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

bool have_program(const std::string& name) {
  return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

class ServeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // A token exported for the developer's own dashboard would make every server here writable.
    ::unsetenv("QUADTUNE_TOKEN");
    store_ = quadtune::testing::make_dashboard_store(dir_ / "state");
  }
  void TearDown() override {
    for (pid_t p : children_) {
      kill(p, SIGKILL);
      int s = 0;
      waitpid(p, &s, 0);
    }
  }

  // `quadtune serve --state ... --port 0 extra...`, once it prints its address.
  Server start(std::vector<std::string> extra = {}) {
    Server s;
    const std::string tag = std::to_string(servers_++);
    s.out = dir_ / ("serve" + tag + ".out");
    s.err = dir_ / ("serve" + tag + ".err");
    std::vector<std::string> args = {"serve", "--state", (dir_ / "state").string(), "--port", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    s.pid = spawn(args, s.out, s.err);
    children_.push_back(s.pid);
    const auto end = Clock::now() + std::chrono::seconds(20);
    const std::regex url(R"(http://127\.0\.0\.1:(\d+)/)");
    while (Clock::now() < end) {
      std::smatch m;
      const std::string text = read_file(s.out);
      if (std::regex_search(text, m, url)) {
        s.port = std::stoi(m[1]);
        return s;
      }
      int status = 0;
      if (waitpid(s.pid, &status, WNOHANG) == s.pid) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "quadtune serve did not start; stderr: " << read_file(s.err);
    return s;
  }

  quadtune::testing::TempDir tmp_{"serve-test"};
  const fs::path dir_ = tmp_.path();
  quadtune::testing::DashboardStore store_;
  std::vector<pid_t> children_;
  int servers_ = 0;
};

TEST_F(ServeTest, HelpNamesEveryFlagAndTheSafetyRules) {
  const auto r = quadtune::testing::run_quadtune("serve --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"--state", "--bind", "--port", "--token", "--rate", "127.0.0.1",
                        "ssh -L 8321:localhost:8321", "Read-only"}) {
    EXPECT_THAT(r.out, HasSubstr(s)) << s;
  }
  EXPECT_THAT(quadtune::testing::run_quadtune("--help").out, HasSubstr("serve"));
}

TEST_F(ServeTest, BadFlagsExit2WithTheFlagNamed) {
  const std::string state = " --state '" + (dir_ / "state").string() + "'";
  struct Case {
    std::string args, message;
  };
  for (const Case& c : std::vector<Case>{
           {"--port 70000", "quadtune: error: --port = 70000: must be from 0 to 65535"},
           {"--bind nowhere", "quadtune: error: --bind = nowhere: expected an IP address"},
           {"--token short", "quadtune: error: --token: must be at least 8 characters"},
           {"--rate -1", "quadtune: error: --rate = -1"},
           {"--port x", "--port"},
           {"--frobnicate", "--frobnicate"}}) {
    const auto r = quadtune::testing::run_quadtune("serve" + state + " " + c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.message)) << c.args;
  }
}

TEST_F(ServeTest, BindsToLoopbackSaysSoAndServesTheApi) {
  const Server s = start();
  ASSERT_GT(s.port, 0);
  const std::string err = read_file(s.err);
  EXPECT_THAT(err, HasSubstr("bound to 127.0.0.1 only: no other machine can connect"));
  EXPECT_THAT(err, HasSubstr("read-only"));
  EXPECT_THAT(err, HasSubstr("ssh -L " + std::to_string(s.port) + ":localhost:" + std::to_string(s.port)));
  const HttpReply r = raw_http(s.port, get_request("/api/jobs?status=running"));
  ASSERT_EQ(r.status, 200) << r.head;
  const json j = json::parse(r.body);
  EXPECT_EQ(j["total"], 1);
  EXPECT_EQ(j["jobs"][0]["id"], store_.running);
  EXPECT_THAT(r.head, HasSubstr("X-Content-Type-Options: nosniff"));
  const HttpReply page = raw_http(s.port, get_request("/"));
  EXPECT_EQ(page.status, 200);
  EXPECT_THAT(page.body, HasSubstr("/static/dashboard.js"));
  EXPECT_EQ(raw_http(s.port, get_request("/api/jobs", "attacker.example")).status, 403)
      << "a foreign Host (DNS rebinding) must be refused";
  EXPECT_EQ(raw_http(s.port, get_request("/api/jobs", "127.0.0.1\r\nHost: attacker.example")).status, 403)
      << "a second Host header must not slip a foreign host past the check";
  EXPECT_EQ(raw_http(s.port, get_request("/api/jobs", "localhost:" + std::to_string(s.port))).status, 200);
}

TEST_F(ServeTest, NoPathOverTheWireReachesTheFileSystem) {
  quadtune::testing::write_file(dir_ / "secret.txt", "secret");
  const Server s = start();
  ASSERT_GT(s.port, 0);
  const std::string secret = (dir_ / "secret.txt").string();
  const std::vector<std::string> targets = {"/../../../../../../etc/passwd", "/static/../../../../etc/passwd",
        "/%2e%2e/%2e%2e/%2e%2e/etc/passwd", "/static/%2e%2e%2fdashboard.js", "//etc/passwd",
        "/etc/passwd", secret, "/" + secret, "/jobs/1/../../state/jobs.sqlite3",
        "http://127.0.0.1/etc/passwd", "/jobs/1/..%2f..%2fjobs.sqlite3", "/static/..\\..\\x"};
  for (const std::string& target : targets) {
    const HttpReply r = raw_http(s.port, get_request(target));
    EXPECT_EQ(r.status, 404) << target << "\n" << r.head;
    EXPECT_THAT(r.body, ::testing::Not(HasSubstr("root:"))) << target;
    EXPECT_THAT(r.body, ::testing::Not(HasSubstr("secret"))) << target;
  }
}

TEST_F(ServeTest, WritesNeedTheTokenAndOversizedBodiesAre413) {
  const std::string text = quadtune::testing::dashboard_job_text("over-the-wire");
  {
    const Server ro = start();
    ASSERT_GT(ro.port, 0);
    EXPECT_EQ(raw_http(ro.port, post_request("/api/jobs", text,
                                             std::string("Authorization: Bearer ") + kToken + "\r\n"))
                  .status,
              403);
  }
  const Server s = start({"--token", kToken});
  ASSERT_GT(s.port, 0);
  EXPECT_THAT(read_file(s.err), HasSubstr("submit and cancel allowed with the token"));
  EXPECT_EQ(raw_http(s.port, post_request("/api/jobs", text)).status, 403);
  EXPECT_EQ(raw_http(s.port, post_request("/api/jobs", text, "Authorization: Bearer nope-nope\r\n")).status, 403);
  const std::string cancel = "/api/jobs/" + std::to_string(store_.queued) + "/cancel";
  EXPECT_EQ(raw_http(s.port, post_request(cancel, "")).status, 403);

  const std::string auth = std::string("Authorization: Bearer ") + kToken + "\r\n";
  const HttpReply big = raw_http(s.port, post_request("/api/jobs", std::string(300 * 1024, '#'), auth));
  EXPECT_EQ(big.status, 413) << big.head;

  const HttpReply ok = raw_http(s.port, post_request("/api/jobs?priority=3", text, auth));
  ASSERT_EQ(ok.status, 201) << ok.body;
  const auto id = json::parse(ok.body)["id"].get<std::int64_t>();
  const HttpReply cancelled = raw_http(s.port, post_request(cancel, "", auth));
  EXPECT_EQ(cancelled.status, 200) << cancelled.body;

  auto store = JobStore::open_read_only(store_.file);
  EXPECT_EQ(store.get(id)->name, "over-the-wire");
  EXPECT_EQ(store.get(id)->priority, 3);
  EXPECT_EQ(store.get(store_.queued)->status, quadtune::JobStatus::Cancelled);
  EXPECT_EQ(store.list().size(), 6u);  // the refused requests queued nothing
}

TEST_F(ServeTest, TooManyRequestsAre429) {
  const Server s = start({"--rate", "1"});
  ASSERT_GT(s.port, 0);
  int limited = 0;
  for (int i = 0; i < 200 && limited == 0; ++i) {
    if (raw_http(s.port, get_request("/api/info")).status == 429) ++limited;
  }
  EXPECT_EQ(limited, 1);
}

TEST_F(ServeTest, ATakenPortExits1AndSigtermEndsIt) {
  const Server s = start();
  ASSERT_GT(s.port, 0);
  const auto r = quadtune::testing::run_quadtune("serve --state '" + (dir_ / "state").string() +
                                                 "' --port " + std::to_string(s.port));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("cannot listen on 127.0.0.1:" + std::to_string(s.port)));
  kill(s.pid, SIGTERM);
  EXPECT_EQ(wait_exit(s.pid, 10), 143);
  std::erase(children_, s.pid);
}

// --- under load ---------------------------------------------------------------------------
// Slow clients (app/http_server.hpp): every socket has a timeout and every loop a deadline,
// so a server that stalls fails these tests instead of hanging them.


// A client that sends half a request line and then says nothing more.
int open_slow_connection(int port) {
  const int fd = connect_loopback(port);
  if (fd >= 0) (void)::send(fd, "GET /api/in", 11, MSG_NOSIGNAL);
  return fd;
}

struct Ending {
  bool closed = false;  // the server closed it (end of stream or reset) before the deadline
  std::string bytes;    // what it sent first
  double after_s = 0;   // when, from `since`
};

// Reads every socket until the server closes it or the deadline passes.
std::vector<Ending> wait_until_closed(const std::vector<int>& fds, Clock::time_point since,
                                      Clock::time_point deadline) {
  std::vector<Ending> out(fds.size());
  std::vector<bool> open(fds.size(), true);
  std::size_t left = fds.size();
  while (left > 0 && Clock::now() < deadline) {
    std::vector<pollfd> p;
    std::vector<std::size_t> which;
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (open[i]) {
        p.push_back({fds[i], POLLIN, 0});
        which.push_back(i);
      }
    }
    if (::poll(p.data(), p.size(), 50) <= 0) continue;
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (p[k].revents == 0) continue;
      const std::size_t i = which[k];
      char buf[4096];
      const ssize_t n = ::recv(fds[i], buf, sizeof buf, MSG_DONTWAIT);
      if (n > 0) {
        out[i].bytes.append(buf, static_cast<std::size_t>(n));
        continue;
      }
      if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
      out[i].closed = n == 0 || errno == ECONNRESET;
      out[i].after_s = std::chrono::duration<double>(Clock::now() - since).count();
      open[i] = false;
      --left;
    }
  }
  return out;
}

json server_info(int port) {
  const HttpReply r = raw_http(port, get_request("/api/info"));
  EXPECT_EQ(r.status, 200) << r.head;
  return r.status == 200 ? json::parse(r.body) : json::object();
}

TEST_F(ServeTest, SlowClientsDoNotStallOthersAndAreLetGoWithinSeconds) {
  const Server s = start({"--rate", "0"});  // 400 requests from one address
  ASSERT_GT(s.port, 0);

  constexpr int kSlow = 100, kClients = 40, kRequests = 400;
  const auto opened = Clock::now();
  std::vector<int> slow;
  for (int i = 0; i < kSlow; ++i) {
    const int fd = open_slow_connection(s.port);
    ASSERT_GE(fd, 0) << "connection " << i << " was refused";
    slow.push_back(fd);
  }

  std::atomic<int> answered{0}, ok{0};
  std::vector<std::thread> clients;
  const auto give_up = opened + std::chrono::seconds(15);  // a stalled server fails, not hangs
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&] {
      for (int i = 0; i < kRequests / kClients && Clock::now() < give_up; ++i) {
        const int status = raw_http(s.port, get_request("/api/jobs?limit=5")).status;
        ++answered;
        if (status == 200) ++ok;
      }
    });
  }
  // A newcomer while the slow connections are still open (they are let go after 1 s) and
  // the clients are at it; before, it waited for the 10 s read timeouts of every slow one.
  std::vector<double> waits;
  for (int i = 0; i < 3; ++i) {
    const auto t0 = Clock::now();
    const HttpReply r = raw_http(s.port, get_request("/api/info"));
    waits.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    EXPECT_EQ(r.status, 200) << r.head;
    EXPECT_LT(waits.back(), 1.0) << "GET /api/info no. " << i + 1 << " took " << waits.back() << " s";
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(answered.load(), kRequests);
  EXPECT_EQ(ok.load(), kRequests) << "nothing here should be refused: 141 connections fit";

  // The slow ones: closed by the server (an end of stream or a reset), after about the head
  // timeout, with a 408 if it says anything.
  const std::vector<Ending> ends = wait_until_closed(slow, opened, opened + std::chrono::seconds(6));
  int closed = 0;
  for (const Ending& e : ends) {
    if (!e.closed) continue;
    ++closed;
    EXPECT_GT(e.after_s, 0.5) << "let go before the head timeout";
    if (!e.bytes.empty()) {
      EXPECT_THAT(e.bytes, ::testing::StartsWith("HTTP/1.1 408")) << e.bytes;
    }
  }
  EXPECT_EQ(closed, kSlow) << "slow connections still open 6 s after they were opened";
  for (int fd : slow) ::close(fd);

  const json info = server_info(s.port);
  ASSERT_TRUE(info.contains("server")) << info.dump();
  EXPECT_GE(info["server"]["timed_out"].get<int>(), kSlow);
  EXPECT_EQ(info["server"]["refused"].get<int>(), 0);
  EXPECT_GE(info["server"]["accepted"].get<int>(), kSlow + kRequests);
}

TEST_F(ServeTest, AConnectionFindingEveryThreadAndTheQueueTakenIsAnswered503AndCounted) {
  const Server s = start({"--rate", "0"});
  ASSERT_GT(s.port, 0);
  const json before = server_info(s.port);
  ASSERT_TRUE(before.contains("server")) << before.dump();
  const int threads = before["server"]["threads"].get<int>();
  const int capacity = before["server"]["queue_capacity"].get<int>();
  ASSERT_GT(threads, 0);
  ASSERT_GT(capacity, 0);
  ASSERT_LT(threads + capacity, 2000) << "too many sockets for this test";

  // Every thread busy with a slow client and every place in the queue taken, then more.
  const int extra = 30;
  const auto opened = Clock::now();
  std::vector<int> fds;
  for (int i = 0; i < threads + capacity + extra; ++i) {
    const int fd = open_slow_connection(s.port);
    ASSERT_GE(fd, 0) << "connection " << i << " was refused by the kernel";
    fds.push_back(fd);
  }
  const double open_s = std::chrono::duration<double>(Clock::now() - opened).count();
  ASSERT_LT(open_s, 0.8) << "opening took so long that the first slow clients may have been let go";

  const std::vector<Ending> ends = wait_until_closed(fds, opened, opened + std::chrono::seconds(15));
  int refused = 0, still_open = 0;
  for (const Ending& e : ends) {
    if (!e.closed) ++still_open;
    if (e.bytes.starts_with("HTTP/1.1 503")) {
      ++refused;
      EXPECT_THAT(e.bytes, HasSubstr("Retry-After: 1"));
      EXPECT_THAT(e.bytes, HasSubstr("Connection: close"));
      EXPECT_LT(e.after_s, 1.0) << "a refusal must not wait";
    }
  }
  for (int fd : fds) ::close(fd);
  EXPECT_EQ(still_open, 0);
  // A refused client may see a reset before it reads the 503; most read it.
  EXPECT_GE(refused, extra / 2);

  const json after = server_info(s.port);
  ASSERT_TRUE(after.contains("server")) << after.dump();
  EXPECT_GE(after["server"]["refused"].get<int>(), refused);
  EXPECT_GE(after["server"]["refused"].get<int>(), extra / 2);
  EXPECT_LE(after["server"]["refused"].get<int>(), extra + threads)
      << "refused far more than what could not fit";
  EXPECT_EQ(after["server"]["pending"].get<int>(), 0);
}

TEST_F(ServeTest, KeepAliveIsBoundedInRequestsAndIdleTime) {
  const Server s = start({"--rate", "0"});
  ASSERT_GT(s.port, 0);
  const std::string req = "GET /api/info HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";

  // Requests one after another on one connection: the server ends it after a bounded number,
  // saying so in the last answer.
  const int fd = connect_loopback(s.port);
  ASSERT_GE(fd, 0);
  int answers = 0;
  bool said_close = false, closed = false;
  std::string buf;
  for (int i = 0; i < 200 && !closed; ++i) {
    if (::send(fd, req.data(), req.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(req.size())) break;
    // One answer: its head, then Content-Length bytes.
    for (;;) {
      const auto head_end = buf.find("\r\n\r\n");
      if (head_end != std::string::npos) {
        std::smatch m;
        const std::string head = buf.substr(0, head_end);
        const std::size_t length = std::regex_search(head, m, std::regex(R"(Content-Length: (\d+))"))
                                       ? std::stoul(m[1])
                                       : 0;
        if (buf.size() >= head_end + 4 + length) {
          ++answers;
          said_close = head.find("Connection: close") != std::string::npos;
          buf.erase(0, head_end + 4 + length);
          break;
        }
      }
      char chunk[8192];
      const ssize_t n = ::recv(fd, chunk, sizeof chunk, 0);
      if (n <= 0) {
        closed = true;
        break;
      }
      buf.append(chunk, static_cast<std::size_t>(n));
    }
    if (said_close) break;
  }
  ::close(fd);
  EXPECT_GT(answers, 1) << "keep-alive should serve more than one request";
  EXPECT_LT(answers, 200) << "a connection must not be kept alive for ever";
  EXPECT_TRUE(said_close) << "the last answer should say Connection: close";

  // An idle kept-alive connection is closed after the keep-alive timeout (3 s).
  const int idle = connect_loopback(s.port);
  ASSERT_GE(idle, 0);
  ASSERT_EQ(::send(idle, req.data(), req.size(), MSG_NOSIGNAL), static_cast<ssize_t>(req.size()));
  const auto sent = Clock::now();
  const std::vector<Ending> end = wait_until_closed({idle}, sent, sent + std::chrono::seconds(10));
  ::close(idle);
  EXPECT_THAT(end[0].bytes, ::testing::StartsWith("HTTP/1.1 200"));
  EXPECT_TRUE(end[0].closed) << "an idle connection was kept for 10 s";
  EXPECT_GT(end[0].after_s, 1.0);
  EXPECT_LT(end[0].after_s, 6.0);
}

// --- in a browser -------------------------------------------------------------------------

// The queue page must show the running job's progress advancing, and its job page a plot
// whose points grow, while the test plays the worker: every 300 ms it reports 10 more
// evaluations and appends a batch to the run's history and evaluation log. Selenium reads the
// DOM at intervals (a single --dump-dom could not see a change).
constexpr const char* kSeleniumScript = R"py(
import json, sys, time
from selenium import webdriver
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.support.ui import WebDriverWait

base, job = sys.argv[1], sys.argv[2]
opts = webdriver.ChromeOptions()
for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
          "--window-size=1280,900"):
    opts.add_argument(a)
driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=opts)
out = {"queue": [], "widths": [], "plot": [], "errors": []}

# Each read is one script run in the page, so a re-render between finding an element and
# reading it (the page replaces its rows on every poll) cannot make the element stale.
def text_of(sel):
    return driver.execute_script(
        "const e = document.querySelector(arguments[0]); return e ? e.textContent : null;", sel)
def style_of(sel):
    return driver.execute_script(
        "const e = document.querySelector(arguments[0]); return e ? e.getAttribute('style') : null;", sel)
def count_of(sel):
    return driver.execute_script("return document.querySelectorAll(arguments[0]).length;", sel)

try:
    driver.get(base + "/")
    row = "tr[data-job-id='%s']" % job
    WebDriverWait(driver, 15).until(lambda d: text_of(row + " .progress-text"))
    for _ in range(14):
        out["queue"].append(text_of(row + " .progress-text") or "")
        out["widths"].append(style_of(row + " .bar .fill") or "")
        time.sleep(0.5)
    driver.get(base + "/jobs/" + job)
    WebDriverWait(driver, 15).until(lambda d: count_of("svg#convergence circle.pt-best") > 0)
    for _ in range(14):
        out["plot"].append(count_of("svg#convergence circle.pt-best"))
        time.sleep(0.5)
    out["spread"] = count_of("svg#convergence rect.spread")
    out["title"] = text_of("#title")
except Exception as e:
    out["errors"].append(repr(e))
finally:
    driver.quit()
print(json.dumps(out))
)py";

long leading_number(const std::string& s) { return std::atol(s.c_str()); }

TEST_F(ServeTest, BrowserSeesTheRunningJobAdvanceOnTheQueueAndItsPlot) {
  if (!have_program("chromium")) GTEST_SKIP() << "chromium is not installed (scripts/setup --test)";
  ASSERT_TRUE(have_program("chromedriver") &&
              std::system("/usr/bin/python3 -c 'import selenium' >/dev/null 2>&1") == 0)
      << "chromium is installed but chromium-driver or python3-selenium is not: run "
         "scripts/setup --test";
  const Server s = start();
  ASSERT_GT(s.port, 0);

  // The test is the running job's worker ("w2" in the test store).
  std::atomic<bool> stop{false};
  std::thread worker([&] {
    auto store = JobStore::open(store_.file, false);
    const fs::path run = store.get(store_.running)->result_dir;
    long batches = 4;
    while (!stop.load()) {
      ++batches;
      quadtune::testing::write_history(run, batches);
      quadtune::testing::write_evaluation_log(run, batches);
      (void)store.update_progress(store_.running, "w2",
                                  quadtune::JobProgressReport{10 * batches, 43.0 - 0.01 * batches, 510, 30.0});
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
  });
  const fs::path script = dir_ / "watch.py";
  quadtune::testing::write_file(script, kSeleniumScript);
  const std::string cmd = "/usr/bin/python3 '" + script.string() + "' http://127.0.0.1:" +
                          std::to_string(s.port) + " " + std::to_string(store_.running) + " >'" +
                          (dir_ / "watch.out").string() + "' 2>'" + (dir_ / "watch.err").string() + "'";
  const int rc = std::system(cmd.c_str());
  stop = true;
  worker.join();
  ASSERT_EQ(rc, 0) << read_file(dir_ / "watch.err");
  const json out = json::parse(read_file(dir_ / "watch.out"));
  ASSERT_TRUE(out["errors"].empty()) << out.dump(1);

  // The queue: "N / 510", N growing without a reload, and a bar as wide as N/510.
  std::vector<long> seen;
  for (const auto& t : out["queue"]) seen.push_back(leading_number(t.get<std::string>()));
  ASSERT_FALSE(seen.empty());
  EXPECT_THAT(out["queue"][0].get<std::string>(), ::testing::EndsWith(" / 510"));
  EXPECT_GE(seen.front(), 40);
  EXPECT_GT(seen.back(), seen.front()) << out.dump(1);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end())) << out.dump(1);
  EXPECT_THAT(out["widths"].back().get<std::string>(), HasSubstr("width:"));

  // The job page: a plot with a point per history row, more of them as the run goes on.
  const auto& plot = out["plot"];
  ASSERT_FALSE(plot.empty());
  EXPECT_GE(plot.front().get<int>(), 4);
  EXPECT_GT(plot.back().get<int>(), plot.front().get<int>()) << out.dump(1);
  EXPECT_GE(out["spread"].get<int>(), plot.back().get<int>() - 1);
  EXPECT_THAT(out["title"].get<std::string>(), HasSubstr("in-flight"));
}

// --- where the token comes from -----------------------------------------------------------

// Sets an environment variable for this scope; the servers started meanwhile inherit it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) { ::setenv(name, value.c_str(), 1); }
  ~ScopedEnv() { ::unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

class ServeTokenTest : public ServeTest {
 protected:
  fs::path token_file(const std::string& text, fs::perms mode, const std::string& name = "token") {
    const fs::path p = dir_ / name;
    quadtune::testing::write_file(p, text);
    fs::permissions(p, mode, fs::perm_options::replace);
    return p;
  }

  // `serve` with flags that must stop it before it listens: its exit code and stderr (a
  // server that starts after all is killed after 20 s: -1000).
  std::pair<int, std::string> refused(const std::vector<std::string>& extra) {
    std::vector<std::string> args = {"serve", "--state", (dir_ / "state").string(), "--port", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    const fs::path out = dir_ / "refused.out", err = dir_ / "refused.err";
    const pid_t pid = spawn(args, out, err);
    const int code = wait_exit(pid, 20);
    return {code, read_file(err)};
  }

  // 201 for a submit with `token`, 403 without it or with another.
  void expect_writes_need(const Server& s, const std::string& token) {
    const std::string text = quadtune::testing::dashboard_job_text("by-token");
    EXPECT_EQ(raw_http(s.port, post_request("/api/jobs", text)).status, 403);
    EXPECT_EQ(raw_http(s.port, post_request("/api/jobs", text, "Authorization: Bearer not-" + token + "\r\n")).status,
              403);
    const HttpReply ok = raw_http(s.port, post_request("/api/jobs", text, "Authorization: Bearer " + token + "\r\n"));
    EXPECT_EQ(ok.status, 201) << ok.body;
  }

  static constexpr fs::perms kOwnerOnly = fs::perms::owner_read | fs::perms::owner_write;
};

TEST_F(ServeTokenTest, ATokenFileOfMode600AllowsWritesWithItsFirstLine) {
  // Trailing blanks and a CRLF are an editor's, not the token's; later lines are ignored.
  const fs::path file = token_file(std::string(kToken) + " \t\r\nsecond line\n", kOwnerOnly);
  const Server s = start({"--token-file", file.string()});
  ASSERT_GT(s.port, 0);
  EXPECT_THAT(read_file(s.err), HasSubstr("submit and cancel allowed with the token"));
  expect_writes_need(s, kToken);
}

TEST_F(ServeTokenTest, ABadTokenFileExits2WithTheFileAndTheFixNamed) {
  const std::string good = std::string(kToken) + "\n";
  struct Case {
    fs::path file;
    std::vector<std::string> messages;
  };
  const fs::path group_readable = token_file(good, kOwnerOnly | fs::perms::group_read, "group-readable");
  const std::vector<Case> cases = {
      {group_readable,
       {"readable or writable by group or others (mode 0640)", "chmod 600 " + group_readable.string()}},
      {token_file(good, kOwnerOnly | fs::perms::others_read, "world-readable"), {"(mode 0604)", "chmod 600 "}},
      {token_file(good, kOwnerOnly | fs::perms::group_write, "group-writable"), {"(mode 0620)", "chmod 600 "}},
      {dir_ / "missing", {"cannot read it: No such file or directory"}},
      {token_file("\n" + good, kOwnerOnly, "empty-first-line"), {"its first line is empty"}},
      {token_file("", kOwnerOnly, "empty"), {"its first line is empty"}},
      {token_file("short\n", kOwnerOnly, "short"), {"must be at least 8 characters"}},
      {dir_, {"not a regular file"}},
  };
  for (const Case& c : cases) {
    const auto [code, err] = refused({"--token-file", c.file.string()});
    EXPECT_EQ(code, 2) << c.file << "\n" << err;
    EXPECT_THAT(err, HasSubstr("quadtune: error: --token-file = " + c.file.string() + ": ")) << c.file;
    for (const std::string& m : c.messages) EXPECT_THAT(err, HasSubstr(m)) << c.file;
  }
}

TEST_F(ServeTokenTest, TheEnvironmentVariableAllowsWrites) {
  const ScopedEnv env("QUADTUNE_TOKEN", kToken);
  const Server s = start();
  ASSERT_GT(s.port, 0);
  EXPECT_THAT(read_file(s.err), HasSubstr("submit and cancel allowed with the token"));
  expect_writes_need(s, kToken);
}

TEST_F(ServeTokenTest, AShortEnvironmentTokenExits2) {
  const ScopedEnv env("QUADTUNE_TOKEN", "short");
  const auto [code, err] = refused({});
  EXPECT_EQ(code, 2) << err;
  EXPECT_THAT(err, HasSubstr("quadtune: error: QUADTUNE_TOKEN: must be at least 8 characters"));
}

TEST_F(ServeTokenTest, AFlagBeatsTheEnvironmentAndSaysSo) {
  const ScopedEnv env("QUADTUNE_TOKEN", "the-environment-token");
  const Server s = start({"--token-file", token_file(std::string(kToken) + "\n", kOwnerOnly).string()});
  ASSERT_GT(s.port, 0);
  EXPECT_THAT(read_file(s.err), HasSubstr("QUADTUNE_TOKEN is ignored: --token-file is given"));
  expect_writes_need(s, kToken);
  const std::string text = quadtune::testing::dashboard_job_text("by-environment");
  EXPECT_EQ(raw_http(s.port, post_request("/api/jobs", text, "Authorization: Bearer the-environment-token\r\n"))
                .status,
            403);
}

TEST_F(ServeTokenTest, TokenAndTokenFileTogetherExit2) {
  const fs::path file = token_file(std::string(kToken) + "\n", kOwnerOnly);
  const auto [code, err] = refused({"--token", kToken, "--token-file", file.string()});
  EXPECT_EQ(code, 2) << err;
  EXPECT_THAT(err, HasSubstr("quadtune: error: --token and --token-file: give one of them"));
}

TEST_F(ServeTokenTest, HelpNamesTheTokenSources) {
  const auto r = quadtune::testing::run_quadtune("serve --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* s : {"--token-file", "QUADTUNE_TOKEN", "chmod 600", "visible to other users in ps"}) EXPECT_THAT(r.out, HasSubstr(s)) << s;
}

}  // namespace
