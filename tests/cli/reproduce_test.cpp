// quadtune reproduce --quick end to end: every table and plot written, tables parse with finite
// numbers, the report is self-contained, tuned gains beat untuned ones, and a resumed study
// gives the same tables as an uninterrupted one.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <regex>
#include <thread>

#include "service/job_store.hpp"
#include "service/state_dir.hpp"
#include "test_support.hpp"
#include "xml_wellformed.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::run_quadtune;
using testing::TempDir;

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    else if (c == ',' && !quoted) {
      cells.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  cells.push_back(cur);
  return cells;
}

bool looks_numeric(const std::string& s) {
  static const std::regex num(R"(^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?\s*%?\s*$)");
  return std::regex_match(s, num);
}

class Reproduce : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("repro");
    full_ = testing::quick_study() / "full";
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path full() { return full_; }
  static inline fs::path full_;
  static TempDir* dir_;
};
TempDir* Reproduce::dir_ = nullptr;

TEST_F(Reproduce, QuickRunWritesEveryTablePlotAndGainSet) {
  for (const char* f : {"report.html", "findings.md"}) EXPECT_TRUE(fs::exists(full() / f)) << f;
  long csv = 0, md = 0;
  for (const auto& e : fs::directory_iterator(full() / "tables")) {
    csv += e.path().extension() == ".csv";
    md += e.path().extension() == ".md";
  }
  EXPECT_GE(csv, 4);
  EXPECT_EQ(csv, md);
  for (const char* profile : {"paper", "default"})
    for (const char* c : {"pc", "wc", "mc", "sc"})
      for (const char* t : {"p2p", "helix"})
        EXPECT_TRUE(fs::exists(full() / "gains" / profile / (std::string(c) + "-" + t + ".json")))
            << profile << " " << c << " " << t;
  const std::string html = read_file(full() / "report.html");
  long svgs = 0;
  for (size_t p = 0; (p = html.find("<svg", p)) != std::string::npos; ++p) ++svgs;
  EXPECT_GE(svgs, 5);  // references, convergence, L(t), errors in TG-P, PC's currents
  EXPECT_NE(html.find("quick run"), std::string::npos);
}

TEST_F(Reproduce, WithStateTheReportIsRegisteredForTheDashboardByIdOnly) {
  auto store = JobStore::open(job_store_path(full().parent_path() / "state"));
  const std::vector<ReportRecord> reports = store.list_reports();
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_EQ(fs::path(reports[0].path), fs::absolute(full() / "report.html"));
  EXPECT_NE(reports[0].title.find("study in"), std::string::npos) << reports[0].title;
  ASSERT_TRUE(store.get_report(reports[0].id));
}

TEST_F(Reproduce, EveryTableParsesAndEveryNumberIsFinite) {
  for (const auto& e : fs::directory_iterator(full() / "tables")) {
    if (e.path().extension() != ".csv") continue;
    SCOPED_TRACE(e.path().filename().string());
    std::istringstream in(read_file(e.path()));
    std::string line;
    ASSERT_TRUE(static_cast<bool>(std::getline(in, line)));
    const size_t cols = split_csv_line(line).size();
    long rows = 0, numbers = 0;
    while (std::getline(in, line)) {
      if (line.empty() || line == "\r") continue;
      const auto cells = split_csv_line(line);
      ASSERT_EQ(cells.size(), cols) << line;
      for (const auto& c : cells) {
        std::string lower = c;
        for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        for (const char* bad : {"nan", "-nan", "inf", "-inf", "+inf", "infinity", "-infinity"})
          EXPECT_NE(lower, bad) << c;
        if (looks_numeric(c)) {
          ++numbers;
          EXPECT_TRUE(std::isfinite(std::stod(c))) << c;
        }
      }
      ++rows;
    }
    EXPECT_GT(rows, 0);
    EXPECT_GT(numbers, 0);
  }
  // The Markdown twins: a header, a separator, rows.
  for (const auto& e : fs::directory_iterator(full() / "tables")) {
    if (e.path().extension() != ".md") continue;
    const std::string text = read_file(e.path());
    EXPECT_NE(text.find("| ---"), std::string::npos) << e.path();
  }
}

TEST_F(Reproduce, TheReportIsWellFormedAndReferencesNothingOutside) {
  const std::string html = read_file(full() / "report.html");
  EXPECT_EQ(quadtune::testing::xml_problem(html), "");
  std::string rest = html;
  for (const char* ns : {"http://www.w3.org/1999/xhtml", "http://www.w3.org/2000/svg"}) {
    for (size_t p; (p = rest.find(ns)) != std::string::npos;) rest.erase(p, std::string(ns).size());
  }
  EXPECT_EQ(rest.find("http://"), std::string::npos);
  EXPECT_EQ(rest.find("https://"), std::string::npos);
  EXPECT_EQ(rest.find("<script"), std::string::npos);
  EXPECT_EQ(rest.find("<link"), std::string::npos);
  EXPECT_EQ(rest.find("<img"), std::string::npos);
}

TEST_F(Reproduce, TunedGainsBeatUntunedGainsOnLForEveryController) {
  for (const char* profile : {"paper", "default"})
    for (const auto& e : fs::directory_iterator(full() / "gains" / profile)) {
      const auto j = nlohmann::json::parse(read_file(e.path()));
      EXPECT_LT(j.at("cost").get<double>(), j.at("base_cost").get<double>()) << e.path();
    }
}

TEST_F(Reproduce, AResumedStudyWritesTheSameTablesAsAnUninterruptedOne) {
  const fs::path out = *dir_ / "resumed";
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, 1);
    dup2(devnull, 2);
    // Without the robust part (tests/study/study_robust_test.cpp resumes that): the tables
    // it shares with the full run are the same either way.
    execl(QUADTUNE_BINARY, QUADTUNE_BINARY, "reproduce", "--quick", "--no-robust", "--quiet", "--threads",
          "2", "--out", out.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Interrupt inside the third tuning run.
  const fs::path third = out / "tuning" / "paper-wc-p2p" / "checkpoint.json";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  while (!fs::exists(third) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(fs::exists(out / "report.html"));

  const auto r =
      run_quadtune("reproduce --quick --no-robust --quiet --threads 1 --resume --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& e : fs::directory_iterator(full() / "tables")) {
    if (e.path().extension() != ".csv") continue;
    const std::string stem = e.path().stem().string();
    if (stem == "fragility" || stem == "robust_tuning") continue;  // the robust part's own
    EXPECT_EQ(read_file(out / "tables" / e.path().filename()), read_file(e.path())) << e.path().filename();
  }
  EXPECT_EQ(read_file(out / "findings.md").size() > 0, true);
}

TEST(ReproduceCli, AnExistingOutputDirectoryIsRefusedWithoutResume) {
  TempDir d("repro-exists");
  testing::write_file(d / "something", "x");
  const auto r = run_quadtune("reproduce --quick --quiet --out " + d.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("already exists; continue it with --resume"), std::string::npos) << r.err;
}

TEST(ReproduceCli, BadRobustFlagsAreRefusedAndNothingIsWritten) {
  TempDir d("repro-flags");
  for (const char* flags : {"--seeds 0", "--validation-runs 0", "--robust-evaluations 0",
                            "--robust-profiles paper,nominal"}) {
    const auto r = run_quadtune(std::string("reproduce --quick --quiet ") + flags + " --out " +
                                (d / "out").string());
    EXPECT_EQ(r.exit_code, 2) << flags;
    EXPECT_NE(r.err.find(std::string(flags).substr(0, std::string(flags).find(' '))), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(d / "out")) << flags;
  }
}

}  // namespace
}  // namespace quadtune
