// The dashboard's JSON API on a test store with a job of every status (dashboard_test_store.hpp):
// the queue page's list, one job's detail, its history (downsampled), its downloads, and the
// read-only store the dashboard reads through.
#include "service/dashboard_api.hpp"

#include <stdlib.h>

#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dashboard_test_store.hpp"
#include "service/job_store.hpp"
#include "tuner/jobs/gain_export.hpp"
#include "tuner/jobs/pareto_run.hpp"
#include "tuner/jobs/run_history.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using quadtune::JobQuery;
using quadtune::JobStatus;
using quadtune::JobStore;
using ::testing::HasSubstr;

namespace {

fs::path make_temp_dir(const char* stem) {
  std::string tmpl = (fs::temp_directory_path() / (std::string(stem) + "_XXXXXX")).string();
  if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

class DashboardApi : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = make_temp_dir("quadtune_dashboard_api_test");
    s_ = quadtune::testing::make_dashboard_store(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  JobStore reader() { return JobStore::open_read_only(s_.file); }
  json detail(std::int64_t id) {
    auto store = reader();
    auto d = quadtune::job_detail_json(store, id, 2000.0);
    EXPECT_TRUE(d.has_value());
    return d ? *d : json();
  }

  fs::path dir_;
  quadtune::testing::DashboardStore s_;
};

TEST_F(DashboardApi, JobsCountsEveryStatusAndListsNewestFirst) {
  auto store = reader();
  const json page = quadtune::jobs_json(store, JobQuery{}, 2000.0);
  EXPECT_EQ(page["total"], 5);
  for (const char* s : {"queued", "running", "done", "failed", "cancelled"}) {
    EXPECT_EQ(page["counts"][s], 1) << s;
  }
  ASSERT_EQ(page["jobs"].size(), 5u);
  EXPECT_EQ(page["jobs"][0]["id"], s_.queued);  // the newest
  EXPECT_EQ(page["jobs"][4]["id"], s_.done);
  EXPECT_FALSE(page["jobs"][0].contains("job_toml"));  // the list never carries job texts
}

TEST_F(DashboardApi, JobsPagesAndFiltersByStatus) {
  auto store = reader();
  json page = quadtune::jobs_json(store, JobQuery{std::nullopt, 1, 2}, 2000.0);
  EXPECT_EQ(page["total"], 5);
  ASSERT_EQ(page["jobs"].size(), 2u);
  EXPECT_EQ(page["jobs"][0]["id"], s_.running);
  EXPECT_EQ(page["jobs"][1]["id"], s_.cancelled);

  page = quadtune::jobs_json(store, JobQuery{JobStatus::Failed, 0, 50}, 2000.0);
  EXPECT_EQ(page["total"], 1);
  ASSERT_EQ(page["jobs"].size(), 1u);
  EXPECT_EQ(page["jobs"][0]["id"], s_.failed);
  EXPECT_EQ(page["jobs"][0]["status"], "failed");
  EXPECT_EQ(page["jobs"][0]["error"], "tuning failed: the optimizer gave up (test)");
}

TEST_F(DashboardApi, RunningJobShowsProgressEtaAndWorker) {
  auto store = reader();
  const json page = quadtune::jobs_json(store, JobQuery{JobStatus::Running, 0, 50}, 0.0);
  ASSERT_EQ(page["jobs"].size(), 1u);
  const json& j = page["jobs"][0];
  EXPECT_EQ(j["progress_evaluations"], 40);
  EXPECT_EQ(j["planned_evaluations"], 110);
  EXPECT_NEAR(j["progress"].get<double>(), 40.0 / 110.0, 1e-12);
  EXPECT_EQ(j["best_cost"], 43.5);
  EXPECT_EQ(j["worker_id"], "w2");
  EXPECT_EQ(j["attempts"], 1);
  EXPECT_EQ(j["display_status"], "running");

  const json d = detail(s_.running);
  EXPECT_TRUE(d["best"].is_null());        // not finished: no best.json yet
  EXPECT_TRUE(d["validation"].is_null());
  EXPECT_THAT(d["log_tail"].get<std::string>(), HasSubstr("starting job 'in-flight'"));
  ASSERT_EQ(d["downloads"].size(), 1u);  // only history.csv so far
  EXPECT_EQ(d["downloads"][0]["href"], "/jobs/" + std::to_string(s_.running) + "/history.csv");
}

TEST_F(DashboardApi, DoneJobHasTunedAgainstBaseGainsValidationAndDownloads) {
  const json d = detail(s_.done);
  EXPECT_EQ(d["status"], "done");
  EXPECT_EQ(d["best"]["cost"], 42.0);
  EXPECT_EQ(d["best"]["base_cost"], 44.0);
  EXPECT_NEAR(d["best"]["improvement_percent"].get<double>(), 100.0 * 2.0 / 44.0, 1e-12);
  EXPECT_EQ(d["stop_sentence"], "the generation limit of 5 was reached");
  EXPECT_EQ(d["controller"], "pc");

  ASSERT_EQ(d["scenarios"].size(), 1u);
  EXPECT_EQ(d["scenarios"][0]["L"], 42.0);
  EXPECT_EQ(d["scenarios"][0]["diverged"], false);

  const quadtune::GainSet paper = quadtune::paper_gains(quadtune::ControllerKind::PC);
  ASSERT_EQ(d["gains"].size(), paper.names.size());
  EXPECT_EQ(d["gains"][0]["name"], "kp_x");
  EXPECT_EQ(d["gains"][0]["free"], true);
  EXPECT_DOUBLE_EQ(d["gains"][0]["base"].get<double>(), paper.values[0]);
  EXPECT_DOUBLE_EQ(d["gains"][0]["tuned"].get<double>(), 1.5 * paper.values[0]);
  EXPECT_EQ(d["gains"][1]["free"], false);  // kp_y is not in the job's `free`

  EXPECT_EQ(d["validation"]["runs"], 200);
  EXPECT_EQ(d["validation"]["failures"], 1);
  EXPECT_EQ(d["validation"]["histogram_L"]["counts"], json({20, 150, 30}));

  std::vector<std::string> labels;
  for (const json& x : d["downloads"]) labels.push_back(x["label"]);
  EXPECT_THAT(labels, ::testing::ElementsAre("best.json", "json", "csv", "yaml", "cpp", "ros2",
                                             "matlab", "history.csv"));
  EXPECT_TRUE(d["problems"].empty()) << d["problems"].dump();
}

/// best.json of the done job with a validation against its base: tuned median `median`,
/// base median 62.9, `failures` tuned failures and none of the base.
void write_validated_best(const fs::path& dir, double median, std::size_t failures) {
  json best = quadtune::testing::tuned_best_json("tuned-one");
  json reasons = {{"diverged", failures}};
  best["validation"] = {{"runs", 200},        {"failures", failures},   {"completed", 200 - failures},
                        {"failure_upper_95", failures ? 0.05 : 0.0149}, {"median_L", median},
                        {"worst_L", median + 1}, {"infeasible_fraction", 0.01}, {"seed", 2},
                        {"failure_reasons", reasons}, {"subject", "the tuned gains"},
                        {"base", {{"runs", 200}, {"failures", 0}, {"completed", 200},
                                  {"failure_upper_95", 0.0149}, {"median_L", 62.9},
                                  {"worst_L", 63.9}, {"infeasible_fraction", 0.006}}}};
  quadtune::testing::write_text_file(dir / "best.json", best.dump(2));
}

TEST_F(DashboardApi, AJobWorseThanItsBaseLeadsWithTheWarningAndOffersNoExport) {
  auto store = reader();
  const auto job = *store.get(s_.done);
  write_validated_best(job.result_dir, 90.1, 0);
  const json d = detail(s_.done);
  ASSERT_TRUE(d["verdict"].is_object()) << d.dump();
  const json& c = d["verdict"]["comparison"];
  EXPECT_EQ(c["verdict"], "worse than base");
  EXPECT_EQ(c["refused"], true);
  ASSERT_EQ(c["warnings"].size(), 1u);
  EXPECT_THAT(c["warnings"][0].get<std::string>(), HasSubstr("cost 43 % more than the base gains"));
  EXPECT_EQ(c["lines"].size(), 2u);  // tuned and base side by side
  EXPECT_THAT(d["export_refused"].get<std::string>(), HasSubstr("--force"));
  std::vector<std::string> labels;
  for (const json& x : d["downloads"]) labels.push_back(x["label"]);
  EXPECT_THAT(labels, ::testing::ElementsAre("best.json", "history.csv"));
  const auto cpp = quadtune::job_download(job, "export/cpp");
  ASSERT_TRUE(cpp.has_value());
  EXPECT_TRUE(cpp->body.empty());
  EXPECT_THAT(cpp->refused, HasSubstr("do not fly them"));

  // Better than its base and no failure: the exports carry the verdict in their header.
  write_validated_best(job.result_dir, 55.0, 0);
  const json ok = detail(s_.done);
  EXPECT_EQ(ok["verdict"]["comparison"]["verdict"], "passed");
  EXPECT_TRUE(ok["export_refused"].is_null());
  const auto hpp = quadtune::job_download(job, "export/cpp");
  ASSERT_TRUE(hpp.has_value() && hpp->refused.empty());
  EXPECT_THAT(hpp->body, HasSubstr("// validation passed: 0 of 200 held-out runs failed"));
  EXPECT_THAT(hpp->body, HasSubstr("//   base gains"));

  // One failure refuses it as well, though its median is lower.
  write_validated_best(job.result_dir, 55.0, 1);
  EXPECT_EQ(detail(s_.done)["verdict"]["comparison"]["verdict"], "worse than base");
}

TEST_F(DashboardApi, FailedJobCarriesItsErrorAndNoResult) {
  const json d = detail(s_.failed);
  EXPECT_EQ(d["status"], "failed");
  EXPECT_EQ(d["error"], "tuning failed: the optimizer gave up (test)");
  EXPECT_TRUE(d["best"].is_null());
  EXPECT_TRUE(d["downloads"].empty());
  EXPECT_EQ(d["log_tail"], "");
  // What it asked for is still shown.
  EXPECT_EQ(d["gains"].size(), 15u);
  EXPECT_EQ(d["scenarios"].size(), 1u);
}

TEST_F(DashboardApi, QueuedAndCancelledJobsHaveNoRunYet) {
  for (auto id : {s_.queued, s_.cancelled}) {
    const json d = detail(id);
    EXPECT_EQ(d["result_dir"], "");
    EXPECT_TRUE(d["best"].is_null());
    EXPECT_TRUE(d["downloads"].empty());
    EXPECT_TRUE(d["problems"].empty());
  }
  EXPECT_EQ(detail(s_.cancelled)["status"], "cancelled");
  auto store = reader();
  EXPECT_FALSE(quadtune::job_detail_json(store, 99, 0.0).has_value());
}

TEST_F(DashboardApi, AJobTextThatNoLongerParsesIsAProblemNotAnError) {
  JobStore store = JobStore::open(s_.file, false);
  const auto id = store.submit("bad", "name = \"bad\"\n[controller]\nkind = \"xx\"\n");
  auto r = reader();
  const json d = *quadtune::job_detail_json(r, id, 0.0);
  ASSERT_EQ(d["problems"].size(), 1u);
  EXPECT_THAT(d["problems"][0].get<std::string>(), HasSubstr("controller.kind"));
  EXPECT_TRUE(d["gains"].empty());
}

TEST_F(DashboardApi, HistoryHasEveryRowAndEachBatchSpread) {
  auto store = reader();
  const json h = quadtune::history_json(store.get(s_.done)->result_dir, 600);
  EXPECT_EQ(h["rows"], 11);
  EXPECT_EQ(h["downsampled"], false);
  ASSERT_EQ(h["points"].size(), 11u);
  EXPECT_EQ(h["points"][0]["evaluations"], 10);
  EXPECT_EQ(h["points"][10]["evaluations"], 110);
  ASSERT_EQ(h["spread"].size(), 11u);
  // Batch 1: costs 41..49 and a penalty.
  EXPECT_DOUBLE_EQ(h["spread"][0]["min"].get<double>(), 41.0);
  EXPECT_DOUBLE_EQ(h["spread"][0]["max"].get<double>(), 1.5e6);
  EXPECT_DOUBLE_EQ(h["spread"][0]["median"].get<double>(), 45.5);
  EXPECT_DOUBLE_EQ(h["spread"][1]["q1"].get<double>(), 42.0 + 2.25);
}

TEST_F(DashboardApi, HistoryOfARunningJobIgnoresTheHalfWrittenLastLine) {
  auto store = reader();
  const json h = quadtune::history_json(store.get(s_.running)->result_dir, 600);
  EXPECT_EQ(h["rows"], 4);
  EXPECT_EQ(h["spread"].size(), 4u);
  EXPECT_EQ(h["spread"][3]["evaluations"], 40);
}

TEST_F(DashboardApi, LargeHistoryIsDownsampledKeepingTheCurvesEnds) {
  const fs::path run = dir_ / "big";
  quadtune::testing::write_history(run, 10'000);
  quadtune::testing::write_evaluation_log(run, 10'000);
  const json h = quadtune::history_json(run, 500);
  EXPECT_EQ(h["rows"], 10'000);
  EXPECT_EQ(h["downsampled"], true);
  ASSERT_EQ(h["points"].size(), 500u);
  ASSERT_EQ(h["spread"].size(), 500u);
  const auto rows = quadtune::read_history(run / "history.csv");
  EXPECT_EQ(h["points"][499]["evaluations"], rows.back().evaluations);
  EXPECT_DOUBLE_EQ(h["points"][499]["best"].get<double>(), rows.back().best);
  EXPECT_DOUBLE_EQ(h["points"][0]["best"].get<double>(), rows[19].best);  // end of bucket 1
  EXPECT_DOUBLE_EQ(h["spread"][0]["max"].get<double>(), 1.5e6);  // extremes survive
  EXPECT_DOUBLE_EQ(h["spread"][0]["min"].get<double>(), 41.0);
}

TEST_F(DashboardApi, HistoryWithoutEvaluationLogUsesTheMedian) {
  const fs::path run = dir_ / "nolog";
  quadtune::testing::write_history(run, 3);
  const json h = quadtune::history_json(run, 600);
  ASSERT_EQ(h["spread"].size(), 3u);
  EXPECT_EQ(h["spread"][0]["q1"], h["spread"][0]["q3"]);
  EXPECT_DOUBLE_EQ(h["spread"][0]["median"].get<double>(), 55.0);
  EXPECT_TRUE(quadtune::history_json("", 600)["points"].empty());
}

TEST_F(DashboardApi, AParetoRunsHistoryIsItsHypervolumeAndItsFront) {
  // A real (small) Pareto run: its history.csv and front.json as the job page reads them.
  const std::string text = R"(name = "pareto-page"
[controller]
kind = "pc"
base_gains = "paper"
free = ["kp_x", "kd_x"]
[task]
kind = "p2p"
traj = "T"
profile = "paper"
[objective]
mode = "pareto"
objectives = ["tracking", "electrical"]
[optimizer]
population = 8
[validation]
runs = 0
[budget]
max_evaluations = 24
)";
  const quadtune::JobSpec job = quadtune::parse_job_text(text, (dir_ / "job.toml").string(), dir_);
  quadtune::TuneOptions o;
  o.threads = 1;
  o.out = dir_ / "pareto";
  o.log_to_file = false;
  const quadtune::ParetoTuneResult r = quadtune::run_pareto_job(job, text, o);
  ASSERT_TRUE(r.finished);
  const json h = quadtune::history_json(dir_ / "pareto", 600);
  ASSERT_TRUE(h.contains("pareto")) << h.dump();
  EXPECT_EQ(h["rows"], 3);  // 24 / 8 generations
  ASSERT_EQ(h["pareto"]["generations"].size(), 3u);
  EXPECT_EQ(h["pareto"]["generations"][2]["evaluations"], 24);
  EXPECT_DOUBLE_EQ(h["pareto"]["generations"][2]["hypervolume"].get<double>(), r.optimizer.history.back().hypervolume);
  EXPECT_EQ(h["pareto"]["reference"], json(r.optimizer.reference));
  const json& f = h["pareto"]["front"];
  EXPECT_EQ(f["objectives"], json({"tracking", "electrical"}));
  ASSERT_EQ(f["points"].size(), r.front.size());
  EXPECT_DOUBLE_EQ(f["points"][0][1].get<double>(), r.front[0].score.objectives[1]);
  EXPECT_EQ(f["knee"], *r.knee);
  EXPECT_TRUE(h["points"].empty());  // no single-objective curve
  quadtune::JobRecord rec;
  rec.name = "pareto-page";
  rec.result_dir = (dir_ / "pareto").string();
  const auto csv = quadtune::job_download(rec, "front.csv");
  ASSERT_TRUE(csv.has_value());
  EXPECT_EQ(csv->filename, "pareto-page-front.csv");
  EXPECT_TRUE(csv->body.starts_with("point,kp_x,kd_x,tracking,electrical,"));
}

TEST_F(DashboardApi, DownloadsEveryExportFormatOfTheTunedGains) {
  auto store = reader();
  const auto job = *store.get(s_.done);
  const auto best = quadtune::job_download(job, "best.json");
  ASSERT_TRUE(best.has_value());
  EXPECT_EQ(best->filename, "tuned-one-best.json");
  EXPECT_EQ(json::parse(best->body)["cost"], 42.0);
  const quadtune::GainSet g =
      quadtune::read_gain_set(fs::path(job.result_dir) / "best.json");
  // This best.json carries no validation: each export says so, as `quadtune export` writes it.
  quadtune::ExportOptions o;
  o.validation = quadtune::ExportValidation{};
  for (const char* f : {"json", "csv", "yaml", "cpp", "ros2", "matlab"}) {
    const auto d = quadtune::job_download(job, std::string("export/") + f);
    ASSERT_TRUE(d.has_value()) << f;
    EXPECT_TRUE(d->refused.empty()) << f;
    const auto fmt = quadtune::export_format_table().parse(f);
    EXPECT_EQ(d->body, quadtune::export_gain_set(g, *fmt, o)) << f;
    if (*fmt != quadtune::ExportFormat::Csv) EXPECT_THAT(d->body, HasSubstr("carries no held-out validation")) << f;
  }
  EXPECT_EQ(quadtune::job_download(job, "export/cpp")->filename, "tuned-one-tuned.hpp");
  EXPECT_FALSE(quadtune::job_download(job, "export/pdf").has_value());
  EXPECT_FALSE(quadtune::job_download(job, "summary.json").has_value());
  EXPECT_FALSE(quadtune::job_download(job, "../jobs.sqlite3").has_value());
  EXPECT_FALSE(quadtune::job_download(*store.get(s_.running), "best.json").has_value());
}

TEST_F(DashboardApi, TailOfFileKeepsTheLastLines) {
  const fs::path f = dir_ / "log.txt";
  std::string text;
  for (int i = 1; i <= 100; ++i) text += "line " + std::to_string(i) + "\n";
  quadtune::testing::write_text_file(f, text);
  EXPECT_EQ(quadtune::tail_of_file(f, 2), "line 99\nline 100\n");
  EXPECT_EQ(quadtune::tail_of_file(f, 1000), text);
  EXPECT_EQ(quadtune::tail_of_file(dir_ / "absent", 5), "");
}

// --- the store as the dashboard reads it ---------------------------------------------------

TEST_F(DashboardApi, ReadOnlyStoreRefusesEveryWrite) {
  auto store = reader();
  EXPECT_EQ(store.list().size(), 5u);
  EXPECT_THROW(store.submit("x", "y"), quadtune::JobStoreError);
  EXPECT_THROW((void)store.request_cancel(s_.queued), quadtune::JobStoreError);
  EXPECT_EQ(JobStore::open(s_.file, false).get(s_.queued)->status, JobStatus::Queued);
}

TEST_F(DashboardApi, ReadOnlyStoreSeesAWritersCommitsAndDoesNotBlockIt) {
  auto r = reader();
  const auto before = r.list_page(JobQuery{}).total;
  auto writer = JobStore::open(s_.file, false, {3, 200, {}});  // a short busy timeout
  // A reader between two reads holds no lock: the writer goes ahead at once.
  EXPECT_NO_THROW(writer.submit("more", "text"));
  EXPECT_EQ(r.list_page(JobQuery{}).total, before + 1);
}

TEST_F(DashboardApi, ReadOnlyOpenOfAMissingStoreSaysSo) {
  try {
    (void)JobStore::open_read_only(dir_ / "nothing" / "jobs.sqlite3");
    FAIL() << "no throw";
  } catch (const quadtune::JobStoreError& e) {
    EXPECT_THAT(e.what(), HasSubstr("no job store here"));
  }
  EXPECT_FALSE(fs::exists(dir_ / "nothing"));
}

TEST_F(DashboardApi, ReportsAreRegisteredAndReadBackNewestFirst) {
  {
    auto store = JobStore::open(s_.file, false);
    EXPECT_EQ(store.register_report("first", "/a/report.html"), 1);
    EXPECT_EQ(store.register_report("second", "/b/report.html"), 2);
  }
  auto store = reader();
  const auto reports = store.list_reports();
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(reports[0].title, "second");
  EXPECT_EQ(store.get_report(1)->path, "/a/report.html");
  EXPECT_FALSE(store.get_report(3).has_value());
}

}  // namespace
