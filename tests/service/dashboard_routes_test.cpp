// The dashboard's routes and safety rules without sockets (service/dashboard_routes.hpp):
// writes need the token (403), no URL reaches the file system (404), bodies over the limit
// are 413, a client over the rate is 429, a foreign Host is 403; pages load nothing from
// elsewhere.
#include "service/dashboard_routes.hpp"

#include <stdlib.h>

#include <filesystem>
#include <regex>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dashboard_test_store.hpp"
#include "service/dashboard_pages.hpp"
#include "service/job_store.hpp"
#include "tuner/jobs/job.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using quadtune::Dashboard;
using quadtune::DashboardOptions;
using quadtune::HttpRequest;
using quadtune::HttpResponse;
using quadtune::JobStatus;
using quadtune::JobStore;
using ::testing::HasSubstr;

namespace {

constexpr const char* kToken = "s3cret-token-for-tests";

fs::path make_temp_dir(const char* stem) {
  std::string tmpl = (fs::temp_directory_path() / (std::string(stem) + "_XXXXXX")).string();
  if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

class DashboardRoutes : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir("quadtune_dashboard_routes_test");
    s_ = quadtune::testing::make_dashboard_store(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  DashboardOptions options(std::string token = "") const {
    DashboardOptions o;
    o.store_file = s_.file;
    o.token = std::move(token);
    o.rate_per_s = 0;  // the rate limit has its own test
    o.submit_base_dir = dir_;
    o.clock = [this] { return now_; };
    return o;
  }
  static HttpRequest request(std::string method, std::string path, std::string body = "") {
    HttpRequest r;
    r.method = std::move(method);
    r.path = std::move(path);
    r.body = std::move(body);
    r.remote_addr = "127.0.0.1";
    r.headers["host"] = "127.0.0.1:8321";
    return r;
  }
  static HttpRequest with_token(HttpRequest r, const std::string& token = kToken) {
    r.headers["authorization"] = "Bearer " + token;
    return r;
  }
  static json body(const HttpResponse& r) { return json::parse(r.body); }

  fs::path dir_;
  quadtune::testing::DashboardStore s_;
  double now_ = 5000.0;
};

TEST_F(DashboardRoutes, ServesThePagesTheApiAndTheDownloads) {
  Dashboard d(options());
  EXPECT_EQ(d.handle(request("GET", "/")).status, 200);
  EXPECT_EQ(d.handle(request("GET", "/jobs/1")).status, 200);
  EXPECT_EQ(d.handle(request("GET", "/static/dashboard.js")).content_type,
            "text/javascript; charset=utf-8");
  const HttpResponse jobs = d.handle(request("GET", "/api/jobs"));
  EXPECT_EQ(jobs.status, 200);
  EXPECT_EQ(body(jobs)["total"], 5);
  HttpRequest filtered = request("GET", "/api/jobs");
  filtered.params = {{"status", "done"}, {"limit", "10"}};
  EXPECT_EQ(body(d.handle(filtered))["jobs"][0]["id"], s_.done);
  filtered.params = {{"status", "finished"}};
  const HttpResponse bad = d.handle(filtered);
  EXPECT_EQ(bad.status, 400);
  EXPECT_EQ(body(bad)["error"], "status = finished: expected queued, running, done, failed or cancelled");
  filtered.params = {{"limit", "0"}};
  EXPECT_EQ(d.handle(filtered).status, 400);

  const std::string done = std::to_string(s_.done);
  EXPECT_EQ(body(d.handle(request("GET", "/api/jobs/" + done)))["best"]["cost"], 42.0);
  EXPECT_EQ(body(d.handle(request("GET", "/api/jobs/" + done + "/history")))["rows"], 11);
  const HttpResponse cpp = d.handle(request("GET", "/jobs/" + done + "/export/cpp"));
  EXPECT_EQ(cpp.status, 200);
  EXPECT_THAT(cpp.body, HasSubstr("constexpr"));
  EXPECT_THAT(cpp.headers, ::testing::Contains(std::pair<std::string, std::string>(
                               "Content-Disposition", "attachment; filename=\"tuned-one-tuned.hpp\"")));
  EXPECT_EQ(d.handle(request("GET", "/jobs/" + done + "/history.csv")).status, 200);
  EXPECT_EQ(d.handle(request("GET", "/jobs/" + std::to_string(s_.queued) + "/best.json")).status, 404);
  EXPECT_EQ(d.handle(request("GET", "/api/jobs/77")).status, 404);
  EXPECT_EQ(body(d.handle(request("GET", "/api/info")))["writable"], false);
}

TEST_F(DashboardRoutes, PagesLoadNothingFromElsewhere) {
  for (std::string_view page : {quadtune::queue_page_html(), quadtune::job_page_html()}) {
    const std::string text(page);
    const std::regex ref(R"re((src|href)="([^"]*)")re");
    int refs = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), ref); it != std::sregex_iterator(); ++it) {
      ++refs;
      const std::string target = (*it)[2];
      EXPECT_EQ(target.substr(0, 1), "/") << target;
      EXPECT_NE(target.substr(0, 2), "//") << target;
    }
    EXPECT_GE(refs, 2);
  }
  EXPECT_THAT(std::string(quadtune::dashboard_css()), ::testing::Not(HasSubstr("@import")));
  EXPECT_THAT(std::string(quadtune::dashboard_css()), ::testing::Not(HasSubstr("url(")));
  // The script fetches only paths of this server.
  const std::string js(quadtune::dashboard_js());
  const std::regex fetches(R"re((api|fetch)\('([^']*)')re");
  for (auto it = std::sregex_iterator(js.begin(), js.end(), fetches); it != std::sregex_iterator(); ++it) {
    EXPECT_EQ(std::string((*it)[2]).substr(0, 5), "/api/") << (*it)[0];
  }
  Dashboard d(options());
  const HttpResponse r = d.handle(request("GET", "/"));
  EXPECT_THAT(r.headers, ::testing::Contains(::testing::Pair(
                             "Content-Security-Policy", HasSubstr("default-src 'none'"))));
}

TEST_F(DashboardRoutes, NoUrlReachesTheFileSystem) {
  Dashboard d(options(kToken));
  quadtune::testing::write_text_file(dir_ / "secret.txt", "secret");
  const std::string done = std::to_string(s_.done);
  const std::vector<std::string> paths = {"/../secret.txt", "/static/../../secret.txt", "/jobs/" + done + "/../../secret.txt",
        "/jobs/" + done + "/..", "//etc/passwd", "/etc/passwd", dir_.string() + "/secret.txt",
        "/" + dir_.string() + "/secret.txt", "http://127.0.0.1/etc/passwd", "etc/passwd",
        "/static/dashboard.js/../../../etc/passwd", "/jobs/" + done + "/export/../../x",
        "/jobs/" + done + "/summary.json", "/jobs/" + done + "/job.toml",
        "/jobs/" + done + "/checkpoint.json", "/jobs/" + done + "/export/cpp/x",
        "/static/x.js", "/api", "/jobs", "/reports", "/static", "/api/jobs/1/x", "/api/jobs/1/history/x",
      "/reports/1/../../secret.txt", "/reports/" + (dir_ / "secret.txt").string(),
        "/jobs/%2e%2e/secret.txt", "/jobs/01", "/jobs/-1", "/jobs/1e3", "/api/jobs/0",
        "/..\\secret.txt", "/static\\dashboard.js", std::string("/\0/x", 4), ""};
  for (const std::string& path : paths) {
    const HttpResponse r = d.handle(request("GET", path));
    EXPECT_EQ(r.status, 404) << path;
    EXPECT_THAT(r.body, ::testing::Not(HasSubstr("secret"))) << path;
    EXPECT_EQ(d.handle(with_token(request("POST", path))).status, 404) << path;
  }
}

TEST_F(DashboardRoutes, WritesWithoutTheTokenAre403) {
  const std::string text = quadtune::testing::dashboard_job_text("posted");
  const std::string cancel = "/api/jobs/" + std::to_string(s_.queued) + "/cancel";
  {
    Dashboard read_only(options());
    for (const HttpRequest& r : {request("POST", "/api/jobs", text), request("POST", cancel),
                                 with_token(request("POST", "/api/jobs", text))}) {
      const HttpResponse out = read_only.handle(r);
      EXPECT_EQ(out.status, 403) << r.path;
      EXPECT_THAT(body(out)["error"].get<std::string>(), HasSubstr("read-only"));
    }
  }
  Dashboard d(options(kToken));
  for (const HttpRequest& r :
       {request("POST", "/api/jobs", text), with_token(request("POST", "/api/jobs", text), "wrong"),
        with_token(request("POST", cancel), std::string(kToken) + "x"),
        with_token(request("POST", cancel), "")}) {
    const HttpResponse out = d.handle(r);
    EXPECT_EQ(out.status, 403) << r.path;
    EXPECT_EQ(body(out)["error"], "missing or wrong token (send Authorization: Bearer <token>)");
  }
  HttpRequest basic = request("POST", cancel);
  basic.headers["authorization"] = std::string("Basic ") + kToken;
  EXPECT_EQ(d.handle(basic).status, 403);
  auto store = JobStore::open_read_only(s_.file);
  EXPECT_EQ(store.list().size(), 5u);  // nothing was queued
  EXPECT_EQ(store.get(s_.queued)->status, JobStatus::Queued);  // nothing was cancelled
}

TEST_F(DashboardRoutes, SubmitWithTheTokenQueuesTheJobAsSubmitDoes) {
  Dashboard d(options(kToken));
  HttpRequest r = with_token(request("POST", "/api/jobs", quadtune::testing::dashboard_job_text("posted")));
  r.params = {{"priority", "4"}};
  const HttpResponse out = d.handle(r);
  ASSERT_EQ(out.status, 201) << out.body;
  const auto id = body(out)["id"].get<std::int64_t>();
  EXPECT_EQ(body(out)["message"], "job " + std::to_string(id) + " 'posted' queued (priority 4)");
  auto store = JobStore::open_read_only(s_.file);
  const auto job = store.get(id);
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->status, JobStatus::Queued);
  EXPECT_EQ(job->priority, 4);
  EXPECT_EQ(job->job_toml, quadtune::testing::dashboard_job_text("posted"));
  EXPECT_EQ(job->base_dir, dir_.string());

  r.params = {{"name", "renamed"}};
  const HttpResponse named = d.handle(r);
  ASSERT_EQ(named.status, 201);
  EXPECT_EQ(store.get(body(named)["id"].get<std::int64_t>())->name, "renamed");
}

TEST_F(DashboardRoutes, AnInvalidJobIsRefusedWithTheParsersMessageAndNothingQueued) {
  Dashboard d(options(kToken));
  const std::string text = "name = \"x\"\n[controller]\nkind = \"pc\"\n[optimizer]\nnests = 3\n";
  std::string expected;
  try {
    (void)quadtune::parse_job_text(text, "POST /api/jobs", dir_);
  } catch (const quadtune::JobError& e) {
    expected = e.what();
  }
  ASSERT_FALSE(expected.empty());
  const HttpResponse out = d.handle(with_token(request("POST", "/api/jobs", text)));
  EXPECT_EQ(out.status, 400);
  EXPECT_EQ(body(out)["error"], expected);
  EXPECT_EQ(JobStore::open_read_only(s_.file).list().size(), 5u);
}

TEST_F(DashboardRoutes, CancelWithTheTokenAnswersAsCancelDoes) {
  Dashboard d(options(kToken));
  auto cancel = [&](std::int64_t id) {
    return d.handle(with_token(request("POST", "/api/jobs/" + std::to_string(id) + "/cancel")));
  };
  HttpResponse out = cancel(s_.queued);
  EXPECT_EQ(out.status, 200);
  EXPECT_EQ(body(out)["message"], "job " + std::to_string(s_.queued) + " cancelled (it was queued)");
  out = cancel(s_.running);
  EXPECT_EQ(out.status, 200);
  EXPECT_THAT(body(out)["message"].get<std::string>(), HasSubstr("it will stop after its current batch"));
  out = cancel(s_.done);
  EXPECT_EQ(out.status, 409);
  EXPECT_EQ(body(out)["error"], "job " + std::to_string(s_.done) + " has already finished (done); nothing to cancel");
  EXPECT_EQ(cancel(999).status, 404);
  auto store = JobStore::open_read_only(s_.file);
  EXPECT_EQ(store.get(s_.queued)->status, JobStatus::Cancelled);
  EXPECT_TRUE(store.get(s_.running)->cancel_requested);
}

TEST_F(DashboardRoutes, OversizedBodiesAre413) {
  DashboardOptions o = options(kToken);
  o.max_body_bytes = 1000;
  Dashboard d(o);
  const HttpResponse out = d.handle(with_token(request("POST", "/api/jobs", std::string(1001, '#'))));
  EXPECT_EQ(out.status, 413);
  EXPECT_EQ(body(out)["error"], "request body of 1001 bytes is larger than the limit of 1000");
  EXPECT_EQ(d.handle(request("POST", "/api/jobs", std::string(1001, '#'))).status, 413);
  EXPECT_EQ(JobStore::open_read_only(s_.file).list().size(), 5u);
}

TEST_F(DashboardRoutes, AClientOverTheRateIs429UntilItsBucketRefills) {
  DashboardOptions o = options();
  o.rate_per_s = 2;
  o.rate_burst = 5;
  Dashboard d(o);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(d.handle(request("GET", "/api/info")).status, 200) << i;
  const HttpResponse out = d.handle(request("GET", "/api/info"));
  EXPECT_EQ(out.status, 429);
  EXPECT_THAT(out.headers, ::testing::Contains(std::pair<std::string, std::string>("Retry-After", "1")));
  HttpRequest other = request("GET", "/api/info");
  other.remote_addr = "127.0.0.2";
  EXPECT_EQ(d.handle(other).status, 200);  // per address
  now_ += 1.0;  // two more
  EXPECT_EQ(d.handle(request("GET", "/api/info")).status, 200);
  EXPECT_EQ(d.handle(request("GET", "/api/info")).status, 200);
  EXPECT_EQ(d.handle(request("GET", "/api/info")).status, 429);
}

TEST_F(DashboardRoutes, AForeignHostIs403WhenHostsAreRestricted) {
  DashboardOptions o = options();
  o.allowed_hosts = {"localhost", "127.0.0.1", "::1"};
  Dashboard d(o);
  HttpRequest r = request("GET", "/api/jobs");
  for (const char* host : {"localhost:8321", "127.0.0.1:9000", "[::1]:8321", "LOCALHOST"}) {
    r.headers["host"] = host;
    EXPECT_EQ(d.handle(r).status, 200) << host;
  }
  for (const char* host : {"evil.example:8321", "", "127.0.0.1.evil.example"}) {
    r.headers["host"] = host;
    EXPECT_EQ(d.handle(r).status, 403) << host;
  }
}

TEST_F(DashboardRoutes, ReportsAreServedByIdOnly) {
  const fs::path report = dir_ / "study" / "report.html";
  quadtune::testing::write_text_file(report, "<html><body>the study</body></html>");
  {
    auto store = JobStore::open(s_.file, false);
    ASSERT_EQ(store.register_report("study", report), 1);
    ASSERT_EQ(store.register_report("gone", dir_ / "gone" / "report.html"), 2);
  }
  Dashboard d(options());
  const HttpResponse r = d.handle(request("GET", "/reports/1"));
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "<html><body>the study</body></html>");
  EXPECT_EQ(r.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(d.handle(request("GET", "/reports/2")).status, 404);
  EXPECT_EQ(d.handle(request("GET", "/reports/3")).status, 404);
  EXPECT_EQ(d.handle(request("GET", "/reports/study")).status, 404);
  const json list = body(d.handle(request("GET", "/api/reports")));
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1]["href"], "/reports/1");
  EXPECT_FALSE(list[1].contains("path"));  // the file's location is not published
}

TEST_F(DashboardRoutes, WithoutAStoreTheQueueIsEmpty) {
  DashboardOptions o = options();
  o.store_file = dir_ / "none" / "jobs.sqlite3";
  Dashboard d(o);
  const HttpResponse r = d.handle(request("GET", "/api/jobs"));
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(body(r)["total"], 0);
  EXPECT_THAT(body(r)["note"].get<std::string>(), HasSubstr("no job store"));
  EXPECT_EQ(d.handle(request("GET", "/api/jobs/1")).status, 404);
  EXPECT_FALSE(fs::exists(dir_ / "none"));  // reading never creates it
}

TEST_F(DashboardRoutes, OtherMethodsAre405) {
  Dashboard d(options(kToken));
  EXPECT_EQ(d.handle(request("DELETE", "/api/jobs/1")).status, 405);
  EXPECT_EQ(d.handle(request("PUT", "/api/jobs")).status, 405);
}

TEST_F(DashboardRoutes, OptionsAreValidated) {
  DashboardOptions o = options();
  o.rate_burst = 0;
  EXPECT_EQ(o.validate(), "dashboard.rate_burst = 0: must be finite and at least 1");
  EXPECT_THROW(Dashboard{o}, std::invalid_argument);
  EXPECT_FALSE(options().validate().has_value());
}

}  // namespace
