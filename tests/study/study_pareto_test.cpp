// `reproduce --pareto` end to end on a small budget (--quick, two controllers, both tasks, 2
// draws): a run folder and a job file per controller, task and plant, the two figures per task
// well-formed SVG, findings.md's section with a sentence per task and plant, the fronts table;
// resume after an interruption inside the Pareto part gives the same fronts; and the budget's
// check names the flag.
#include "study/study.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "study/study_jobs.hpp"
#include "study/study_pareto.hpp"
#include "test_support.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/jobs/job.hpp"
#include "xml_wellformed.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using ::quadtune::testing::read_file;
using ::quadtune::testing::TempDir;

const ControllerKind kControllers[] = {ControllerKind::PC, ControllerKind::WC};
const TaskKind kTasks[] = {TaskKind::P2P, TaskKind::Helix};

// --quick with 5 nests and no robust part or TG-A, so that the study around the fronts takes
// seconds; two generations of NSGA-II's population (40 for PC's and WC's 15 gains) per front.
StudyOptions tiny(const fs::path& out) {
  StudyOptions o;
  o.out = out;
  o.data_dir = QUADTUNE_SOURCE_DIR "/data";
  o.quick = true;
  o.nests = 5;
  o.threads = 2;
  o.robust = false;
  o.compare_auto = false;
  o.pareto = true;
  o.pareto_evaluations = 80;
  o.robust_draws = 2;
  o.profiles = {"paper"};
  o.controllers = {kControllers[0], kControllers[1]};
  return o;
}

StudyResult finish(StudyResult r) {
  r.wall_s = r.total_wall_s = r.pareto_wall_s = 1.0;
  r.sessions = 1;
  write_study_outputs(r);
  return r;
}

class ParetoStudy : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("study-pareto");
    // Run once per build of this test (CTest runs each test in its own process) and resumed
    // from a copy here: every tuning and front is read back.
    const fs::path shared = testing::shared_run(
        "study-pareto-tiny", {{"/proc/self/exe", QUADTUNE_SOURCE_DIR "/data/gains"}, ""},
        [](const fs::path& d) { finish(run_study(tiny(d / "full"))); });
    fs::copy(shared / "full", dir_->path() / "full", fs::copy_options::recursive);
    StudyOptions o = tiny(dir_->path() / "full");
    o.resume = true;
    full_ = new StudyResult(finish(run_study(o)));
  }
  static void TearDownTestSuite() {
    delete full_;
    delete dir_;
  }
  static fs::path out() { return dir_->path() / "full"; }
  static TempDir* dir_;
  static StudyResult* full_;
};
TempDir* ParetoStudy::dir_ = nullptr;
StudyResult* ParetoStudy::full_ = nullptr;

TEST_F(ParetoStudy, RunsAParetoJobPerControllerTaskAndPlantInItsOwnFolder) {
  const StudyResult& r = *full_;
  ASSERT_FALSE(r.interrupted);
  ASSERT_EQ(r.pareto.size(), 8u);  // 2 controllers x 2 tasks x (nominal, robust)
  for (ControllerKind c : kControllers)
    for (TaskKind t : kTasks)
      for (const std::string plant : {"nominal", "robust"}) {
        const std::string name = pareto_run_name(c, t, plant);
        const fs::path run = out() / "pareto" / name;
        EXPECT_TRUE(fs::exists(run / "front.json")) << name;
        EXPECT_TRUE(fs::exists(run / "front.csv")) << name;
        EXPECT_TRUE(fs::exists(run / "best.json")) << name;
        const fs::path job_file = out() / "jobs" / ("pareto-" + name + ".toml");
        ASSERT_TRUE(fs::exists(job_file)) << name;
        const JobSpec job = parse_job_file(job_file);  // a job file `tune` reruns alone
        EXPECT_EQ(job.algorithm, "nsga2");
        EXPECT_EQ(job.aggregate.mode, ObjectiveMode::Pareto);
        EXPECT_EQ(job.aggregate.objectives, (std::vector{ObjectiveTerm::Tracking, ObjectiveTerm::Electrical}));
        EXPECT_EQ(job.scenarios.front().scenario.cost.electrical, ElectricalTerm::AboveHover);
        EXPECT_EQ(job.budget.max_evaluations, 80);
        EXPECT_EQ(job.uncertainty.samples, plant == "robust" ? 2u : 0u);
        EXPECT_EQ(job.aggregate.kind, plant == "robust" ? AggregateKind::CVaR : AggregateKind::Mean);
        EXPECT_EQ(job.constraints.theorem1, plant == "robust" && c == ControllerKind::PC) << name;
      }
  for (const ParetoFrontRecord& f : r.pareto) {
    EXPECT_EQ(f.evaluations, 80) << f.run_dir;
    EXPECT_FALSE(f.points.empty()) << f.run_dir;
    for (std::size_t i = 1; i < f.points.size(); ++i) {  // non-dominated, by tracking
      EXPECT_LT(f.points[i - 1][0], f.points[i][0]);
      EXPECT_GT(f.points[i - 1][1], f.points[i][1]);
    }
  }
}

// The robust fronts face TG-R's problem: its uncertainty set from TG-R's draws seed.
TEST_F(ParetoStudy, TheRobustJobsDrawTgRsSet) {
  const std::string pareto = read_file(out() / "jobs" / "pareto-pc-p2p-robust.toml");
  const GainSet untuned = read_gain_set(out() / "gains" / "untuned" / "pc.json");
  // PC on p2p is the study's first slot: TG-R's draws seed is 1000 S + 200 + 2.
  const std::string tgr =
      study_robust_job_text(tiny(out()), {"paper", ControllerKind::PC, TaskKind::P2P, "x", 1, 1, untuned}, 1202);
  auto section = [](const std::string& text, const std::string& header) {
    const std::size_t a = text.find("\n" + header + "\n");
    EXPECT_NE(a, std::string::npos) << header;
    const std::size_t b = text.find("\n[", a + header.size() + 2);
    return text.substr(a, b - a);
  };
  EXPECT_EQ(section(pareto, "[uncertainty]"), section(tgr, "[uncertainty]"));
  EXPECT_EQ(section(pareto, "[constraints]"), section(tgr, "[constraints]"));
}

TEST_F(ParetoStudy, WritesTwoWellFormedFiguresPerTaskWithEveryControllerAndItsUntunedGains) {
  for (TaskKind t : kTasks)
    for (const std::string plant : {"nominal", "robust"}) {
      const fs::path file = out() / "pareto" / ("front-" + std::string(task_kind_name(t)) + "-" + plant + ".svg");
      ASSERT_TRUE(fs::exists(file)) << file;
      const std::string svg = read_file(file);
      EXPECT_EQ(testing::xml_problem(svg), "") << file;
      EXPECT_NE(svg.find("<svg"), std::string::npos);
      for (const char* c : {"PC (", "WC ("}) EXPECT_NE(svg.find(c), std::string::npos) << file << " " << c;
      EXPECT_NE(svg.find("untuned"), std::string::npos) << file;
    }
}

TEST_F(ParetoStudy, FindingsSayWhoDominatesWhereOncePerTaskAndPlant) {
  const std::string md = read_file(out() / "findings.md");
  const std::size_t at = md.find("\n## The power–tracking fronts\n");
  ASSERT_NE(at, std::string::npos);
  std::istringstream in(md.substr(at));
  std::vector<std::string> bullets;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("- ", 0) == 0) bullets.push_back(line);
  const std::vector<std::string> starts = {"- p2p-T, nominal plant: ", "- p2p-T, robust set (TG-R's draws): ",
                                           "- helix-T, nominal plant: ", "- helix-T, robust set (TG-R's draws): "};
  ASSERT_EQ(bullets.size(), starts.size()) << md.substr(at);
  for (std::size_t i = 0; i < starts.size(); ++i) {
    EXPECT_EQ(bullets[i].rfind(starts[i], 0), 0u) << bullets[i];
    const bool compared = bullets[i].find("For a tracking error of at most ") != std::string::npos &&
                          bullets[i].find(" less than ") != std::string::npos;
    EXPECT_TRUE(compared || bullets[i].find("nothing to compare") != std::string::npos) << bullets[i];
  }
}

TEST_F(ParetoStudy, TabulatesEachFrontsSizeHypervolumeAndKnee) {
  const std::string md = read_file(out() / "pareto" / "fronts.md");
  EXPECT_EQ(md.rfind("# The power-tracking fronts", 0), 0u);
  int rows = 0;
  for (std::size_t p = 0; (p = md.find("\n| ", p)) != std::string::npos; ++p)
    if (md.compare(p + 3, 3, "p2p") == 0 || md.compare(p + 3, 5, "helix") == 0) ++rows;
  EXPECT_EQ(rows, 8);
  EXPECT_TRUE(fs::exists(out() / "pareto" / "fronts.csv"));
  // One reference per task and plant: every controller's hypervolume there is positive (each
  // front reaches inside 1.1 x the common nadir).
  for (TaskKind t : kTasks)
    for (const std::string plant : {"nominal", "robust"}) ASSERT_TRUE(pareto_reference(*full_, t, plant).has_value());
}

TEST_F(ParetoStudy, AnInterruptedParetoPartResumesToTheSameFronts) {
  const fs::path other = dir_->path() / "interrupted";
  fs::copy(out(), other, fs::copy_options::recursive);
  // The last two fronts are to be made again; the tunings and the other fronts are read back.
  for (const char* name : {"wc-helix-nominal", "wc-helix-robust"}) fs::remove_all(other / "pareto" / name);
  StudyOptions o = tiny(other);
  o.resume = true;
  // Once wc-helix-nominal has checkpointed its first batch.
  const fs::path checkpoint = EvaluationLog::checkpoint_file(other / "pareto" / "wc-helix-nominal");
  o.should_stop = [&] { return fs::exists(checkpoint); };
  const StudyResult stopped = run_study(o);
  ASSERT_TRUE(stopped.interrupted);
  EXPECT_FALSE(fs::exists(other / "pareto" / "wc-helix-nominal" / "best.json"));
  o.should_stop = nullptr;
  finish(run_study(o));
  for (const char* name : {"wc-helix-nominal", "wc-helix-robust", "pc-p2p-nominal"})
    for (const char* file : {"front.json", "front.csv"})
      EXPECT_EQ(read_file(other / "pareto" / name / file), read_file(out() / "pareto" / name / file))
          << name << "/" << file;
  for (const char* file : {"front-helix-nominal.svg", "front-helix-robust.svg", "fronts.md", "fronts.csv"})
    EXPECT_EQ(read_file(other / "pareto" / file), read_file(out() / "pareto" / file)) << file;
}

TEST(ParetoStudyOptions, ABudgetBelowTheSmallestPopulationNamesTheFlag) {
  StudyOptions o;
  o.pareto = true;
  o.pareto_evaluations = 7;
  ASSERT_TRUE(o.validate().has_value());
  EXPECT_EQ(*o.validate(), "reproduce.pareto-evaluations = 7: below NSGA-II's smallest population; expected at least 8");
  // 50 affords SC's 24 gains a population of 8 (at most a 25th of the budget), not the 60 of
  // its dimension.
  o.pareto_evaluations = 50;
  EXPECT_FALSE(o.validate().has_value());
  o.pareto = false;
  o.pareto_evaluations = 1;
  EXPECT_FALSE(o.validate().has_value());  // no Pareto part, no check
  StudyOptions q;
  q.quick = true;
  EXPECT_EQ(q.effective_pareto_evaluations(ControllerKind::PC), 80);
  EXPECT_EQ(q.effective_pareto_evaluations(ControllerKind::SC), 120);
  EXPECT_EQ(StudyOptions{}.effective_pareto_evaluations(ControllerKind::SC), StudyOptions{}.pareto_evaluations);
}

}  // namespace
}  // namespace quadtune
