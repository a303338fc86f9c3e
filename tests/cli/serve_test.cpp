// quadtune serve end to end: the built binary on a test store, spoken to over a real socket
// (raw requests, so that nothing between the test and the server tidies a path up), and a
// headless Chromium driven by Selenium that watches the queue page and a job page change
// while the test advances a running job.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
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

// Sends `raw` as it is and reads the reply until the server closes the connection.
HttpReply raw_http(int port, const std::string& raw) {
  HttpReply r;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return r;
  }
  timeval tv{10, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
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
  void SetUp() override { store_ = quadtune::testing::make_dashboard_store(dir_ / "state"); }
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

}  // namespace
