// The dashboard's job page of a px4 run (docs/service.md#the-dashboard, docs/px4.md): the files
// PX4 loads are offered beside the other exports while the validation lets the set fly, and
// neither when it refuses the set, whose px4 URLs then answer with the reason. The end-to-end
// path (submit, worker, a real run) is tests/cli/px4_commands_test.cpp.
#include <stdlib.h>

#include <filesystem>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/px4/params_file.hpp"
#include "core/px4/px4_gains.hpp"
#include "dashboard_test_store.hpp"
#include "service/dashboard_api.hpp"
#include "service/job_store.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

namespace {

constexpr const char* kJob = R"(name = "px4-page"
seed = 3
[controller]
kind = "px4"
free = ["MC_PITCHRATE_P", "MPC_XY_P"]
[airframe]
preset = "x500"
[[scenarios]]
task = "px4-step"
duration = 2
[budget]
max_evaluations = 12
)";

/// best.json of a px4 run that tuned MC_PITCHRATE_P and MPC_XY_P from the x500's values, with
/// a validation of 20 runs of which `failures` failed (the base: none).
json px4_best_json(std::size_t failures) {
  quadtune::GainSet g = quadtune::px4::x500_gain_set();
  json base_values = json::object();
  for (std::size_t i = 0; i < g.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    if (g.names[i] == "MC_PITCHRATE_P") {
      base_values[g.names[i]] = g.values[k];
      g.values[k] = static_cast<double>(0.125f);
    } else if (g.names[i] == "MPC_XY_P") {
      base_values[g.names[i]] = g.values[k];
      g.values[k] = static_cast<double>(1.25f);
    }
  }
  g.name = "px4-page (tuned)";
  json j = to_json(g);
  j["job"] = "px4-page";
  j["free"] = {"MC_PITCHRATE_P", "MPC_XY_P"};
  j["base_values"] = base_values;
  j["cost"] = 20.0;
  j["base_cost"] = 21.0;
  j["evaluations"] = 12;
  j["stop_reason"] = "max_evaluations";
  j["validation"] = {{"runs", 20},           {"failures", failures}, {"completed", 20},
                     {"failure_upper_95", failures ? 0.3 : 0.139}, {"median_L", 19.0},
                     {"worst_L", 22.0},      {"infeasible_fraction", 0.0}, {"seed", 6},
                     {"failure_reasons", {{"infeasible_current", failures}}},
                     {"subject", "the tuned gains"},
                     {"base", {{"runs", 20}, {"failures", 0}, {"completed", 20},
                               {"failure_upper_95", 0.139}, {"median_L", 19.5},
                               {"worst_L", 22.5}, {"infeasible_fraction", 0.0}}}};
  return j;
}

class Px4JobPage : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "quadtune_px4_page_XXXXXX").string();
    ASSERT_NE(mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    auto store = quadtune::JobStore::open(dir_ / "jobs.sqlite3", true);
    id_ = store.submit("px4-page", kJob, 0, {"", dir_.string()});
    ASSERT_TRUE(store.claim_next("w1", 60));
    run_ = dir_ / "runs" / (std::to_string(id_) + "-px4-page");
    store.set_result_dir(id_, run_.string());
    quadtune::testing::write_history(run_, 2);
    ASSERT_TRUE(store.finish(id_, "w1", quadtune::JobStatus::Done, "", ""));
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  void write_best(std::size_t failures) {
    quadtune::testing::write_text_file(run_ / "best.json", px4_best_json(failures).dump(2));
  }
  json detail() {
    auto store = quadtune::JobStore::open_read_only(dir_ / "jobs.sqlite3");
    const auto d = quadtune::job_detail_json(store, id_, 0.0);
    EXPECT_TRUE(d.has_value());
    return d ? *d : json();
  }
  quadtune::JobRecord job() { return *quadtune::JobStore::open_read_only(dir_ / "jobs.sqlite3").get(id_); }
  static std::vector<std::string> labels(const json& d) {
    std::vector<std::string> out;
    for (const json& x : d["downloads"]) out.push_back(x["label"]);
    return out;
  }

  fs::path dir_, run_;
  std::int64_t id_ = 0;
};

TEST_F(Px4JobPage, APassedRunOffersQGroundControlsFileAndPx4sShellLines) {
  write_best(0);
  const json d = detail();
  EXPECT_TRUE(d["problems"].empty()) << d["problems"].dump();
  EXPECT_EQ(d["controller"], "px4");
  EXPECT_TRUE(d["export_refused"].is_null());
  EXPECT_THAT(labels(d), ::testing::ElementsAre("best.json", "json", "csv", "yaml", "cpp", "ros2", "matlab",
                                                "px4-params", "px4-shell", "history.csv"));

  const auto params = quadtune::job_download(job(), "export/px4-params");
  ASSERT_TRUE(params.has_value());
  EXPECT_TRUE(params->refused.empty()) << params->refused;
  EXPECT_EQ(params->filename, "px4-page-tuned.params");
  // The rows the run tuned, nothing else: a vehicle keeps every parameter the run left alone.
  const quadtune::px4::ParamsFile f = quadtune::px4::read_params_text(params->body, "download");
  EXPECT_EQ(f.params_set, 2);
  EXPECT_EQ(f.params.real("MC_PITCHRATE_P"), 0.125f);
  EXPECT_EQ(f.params.real("MPC_XY_P"), 1.25f);
  EXPECT_THAT(params->body, HasSubstr("# job: px4-page\n"));
  EXPECT_THAT(params->body, HasSubstr("# validation passed: 0 of 20 held-out runs failed"));

  const auto shell = quadtune::job_download(job(), "export/px4-shell");
  ASSERT_TRUE(shell.has_value());
  EXPECT_TRUE(shell->refused.empty()) << shell->refused;
  EXPECT_EQ(shell->filename, "px4-page-tuned-px4-shell.txt");
  EXPECT_THAT(shell->body, HasSubstr("\nparam set MC_PITCHRATE_P 0.125\n"));
  EXPECT_THAT(shell->body, HasSubstr("\nparam set MPC_XY_P 1.25"));
}

TEST_F(Px4JobPage, ARefusedRunOffersNeitherAndItsUrlsSayWhy) {
  write_best(3);
  const json d = detail();
  EXPECT_EQ(d["verdict"]["comparison"]["refused"], true);
  EXPECT_THAT(labels(d), ::testing::ElementsAre("best.json", "history.csv"));
  for (const char* f : {"export/px4-params", "export/px4-shell"}) {
    const auto dl = quadtune::job_download(job(), f);
    ASSERT_TRUE(dl.has_value()) << f;
    EXPECT_TRUE(dl->body.empty()) << f;
    EXPECT_THAT(dl->refused, HasSubstr("--force")) << f;
  }
}

}  // namespace
