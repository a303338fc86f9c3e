// A Pareto job (objective.mode = "pareto", docs/pareto.md): what the job reader accepts and
// refuses, and what a run writes — a front of feasible, mutually non-dominated gain sets whose
// objectives are the job's own aggregates of each run's terms, the knee as best.json, the
// hypervolume per generation, the same front at any thread count and after a resume.
#include "tuner/jobs/pareto_run.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/pareto/pareto_history.hpp"

namespace quadtune {
namespace {

using testing::read_file;
using testing::TempDir;

std::string job_text(const std::string& objective, const std::string& optimizer = "",
                     const std::string& budget = "max_evaluations = 48") {
  return R"(name = "pareto-test"
[controller]
kind = "pc"
base_gains = "paper"
free = ["kp_x", "kd_x", "kp_z", "kd_z"]
[task]
kind = "p2p"
traj = "T"
profile = "paper"
[cost]
electrical = "above_hover"
[[scenarios]]
plant = "nominal"
[objective]
)" + objective + "\n" + optimizer + R"(
[validation]
runs = 4
[budget]
)" + budget + "\n";
}

const std::string kPareto = "mode = \"pareto\"\nobjectives = [\"tracking\", \"electrical\"]";

JobSpec parse(const std::string& text) { return parse_job_text(text, "pareto.toml", "."); }

std::string refusal(const std::string& text) {
  try {
    (void)parse(text);
  } catch (const JobError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ParetoJob, ReadsTheObjectivesAndDefaultsToNsga2) {
  const JobSpec j = parse(job_text(kPareto));
  EXPECT_EQ(j.aggregate.mode, ObjectiveMode::Pareto);
  ASSERT_EQ(j.aggregate.objectives.size(), 2u);
  EXPECT_EQ(j.aggregate.objectives[0], ObjectiveTerm::Tracking);
  EXPECT_EQ(j.aggregate.objectives[1], ObjectiveTerm::Electrical);
  EXPECT_EQ(j.algorithm, "nsga2");
  EXPECT_EQ(parse(job_text("")).algorithm, "auto");  // a single-objective job keeps its default
}

TEST(ParetoJob, BadCombinationsExitWithTheKeyPath) {
  EXPECT_NE(refusal(job_text("mode = \"pareto\"\nobjectives = [\"tracking\"]")).find(
                "objective.objectives: a Pareto job needs two or more objectives (got 1)"),
            std::string::npos);
  EXPECT_NE(refusal(job_text("mode = \"pareto\"\nobjectives = [\"tracking\", \"power\"]"))
                .find("objective.objectives: \"power\" is not a term; expected"),
            std::string::npos);
  EXPECT_NE(refusal(job_text("mode = \"pareto\"\nobjectives = [\"L\", \"l\"]")).find("\"L\" is listed twice"),
            std::string::npos);
  EXPECT_NE(refusal(job_text("objectives = [\"tracking\", \"electrical\"]"))
                .find("objective.objectives: applies to mode = \"pareto\" only"),
            std::string::npos);
  EXPECT_NE(refusal(job_text(kPareto, "[optimizer]\nalgorithm = \"cmaes\""))
                .find("optimizer.algorithm = \"cmaes\": a single-objective algorithm cannot make a front"),
            std::string::npos);
  EXPECT_NE(refusal(job_text("", "[optimizer]\nalgorithm = \"nsga2\""))
                .find("optimizer.algorithm = \"nsga2\": a multi-objective algorithm needs objective.mode = \"pareto\""),
            std::string::npos);
  EXPECT_NE(refusal(job_text(kPareto, "", "max_evaluations = 48\ntarget_cost = 1"))
                .find("budget.target_cost: a single-objective rule"),
            std::string::npos);
  EXPECT_NE(refusal(job_text(kPareto, "", "max_evaluations = 4")).find("below NSGA-II's initial population"),
            std::string::npos);
  EXPECT_NE(refusal(job_text(kPareto, "[optimizer]\npopulation = 6")).find("optimizer.population"),
            std::string::npos);
  // The default population is the job's (its gains and budget): an offspring above it is refused
  // before the run, like a budget below it.
  EXPECT_NE(refusal(job_text(kPareto, "[optimizer]\nalgorithm = \"nsga2\"\noffspring = 1000"))
                .find("optimizer.offspring = 1000: more than the population of"),
            std::string::npos);
}

struct ParetoRunFiles {
  ParetoTuneResult result;
  nlohmann::json front;
  std::string front_csv, history;
};

ParetoRunFiles tune(const TempDir& dir, const std::string& name, const std::string& text, int threads, bool resume = false,
         std::function<bool()> stop = {}) {
  const JobSpec job = parse_job_text(text, (dir / "job.toml").string(), dir.path());
  TuneOptions o;
  o.threads = threads;
  o.out = dir / name;
  o.log_to_file = false;
  o.resume = resume;
  o.should_stop = std::move(stop);
  ParetoRunFiles r;
  r.result = run_pareto_job(job, text, o);
  if (r.result.finished) {
    r.front = nlohmann::json::parse(read_file(dir / name / "front.json"));
    r.front_csv = read_file(dir / name / "front.csv");
  }
  r.history = read_file(dir / name / "history.csv");
  return r;
}

TEST(ParetoRun, TheFrontIsFeasibleNonDominatedAndScoredByTheJobsOwnTerms) {
  const TempDir dir("pareto-run");
  const std::string text = job_text(kPareto, "[optimizer]\npopulation = 8");
  const ParetoRunFiles r = tune(dir, "run", text, 2);
  ASSERT_TRUE(r.result.finished);
  const auto& front = r.result.front;
  ASSERT_GE(front.size(), 2u);
  for (std::size_t a = 0; a < front.size(); ++a) {
    EXPECT_TRUE(front[a].score.feasible());
    for (std::size_t b = 0; b < front.size(); ++b)
      if (a != b) EXPECT_FALSE(constrained_dominates(front[a].score, front[b].score)) << a << " " << b;
  }
  // Sorted by the first objective: the trade-off reads left to right.
  for (std::size_t a = 1; a < front.size(); ++a)
    EXPECT_LE(front[a - 1].score.objectives[0], front[a].score.objectives[0]);

  // Each point's objectives are the tracking term and the above-hover electrical power of
  // its own run, simulated again here.
  const JobSpec job = parse_job_text(text, (dir / "job.toml").string(), dir.path());
  TuningObjective objective(job, 1);
  for (const FrontEntry& e : front) {
    const std::vector<RunSummary> runs = objective.summaries_of_params(e.free);
    ASSERT_EQ(runs.size(), 1u);
    EXPECT_EQ(e.score.objectives[0], runs[0].terms.tracking);
    EXPECT_EQ(e.score.objectives[1], runs[0].terms.electrical);
    EXPECT_EQ(e.extremes.peak_current, runs[0].peak_current);
  }

  // front.csv: a header and one row per point; front.json the same points with every gain.
  std::istringstream csv(r.front_csv);
  std::string header, line;
  std::getline(csv, header);
  EXPECT_TRUE(header.starts_with("point,kp_x,kd_x,kp_z,kd_z,tracking,electrical,violation,feasible,"));
  std::size_t rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, front.size());
  ASSERT_EQ(r.front["points"].size(), front.size());
  EXPECT_EQ(r.front["objectives"], nlohmann::json({"tracking", "electrical"}));
  EXPECT_EQ(r.front["electrical"], "above_hover");

  // best.json is the knee's gain set, and only the knee carries the validation.
  ASSERT_TRUE(r.result.knee);
  const nlohmann::json best = nlohmann::json::parse(read_file(dir / "run" / "best.json"));
  EXPECT_EQ(best["pareto"]["point"], *r.result.knee);
  EXPECT_EQ(best["gains"], r.front["points"][*r.result.knee]["gains"]["gains"]);
  EXPECT_TRUE(best.contains("validation"));
  const GainSet knee = front_point_gains(dir / "run", "knee");
  const GainSet same = front_point_gains(dir / "run", std::to_string(*r.result.knee));
  EXPECT_EQ(knee.values, same.values);
  EXPECT_THROW((void)front_point_gains(dir / "run", std::to_string(front.size())), std::runtime_error);
  EXPECT_THROW((void)front_point_gains(dir / "run", "first"), std::runtime_error);

  // history.csv: one row per generation, 48 / 8 = 6; the archive's hypervolume never falls.
  const auto h = read_pareto_history(dir / "run" / "history.csv");
  ASSERT_EQ(h.size(), 6u);
  for (std::size_t g = 1; g < h.size(); ++g) EXPECT_GE(h[g].record.hypervolume, h[g - 1].record.hypervolume);
  EXPECT_EQ(h.back().reference, r.result.optimizer.reference);
  EXPECT_TRUE(std::filesystem::exists(dir / "run" / "front.svg"));
}

TEST(ParetoRun, TheSameFrontAtAnyThreadCountAndAfterAResume) {
  const TempDir dir("pareto-run");
  const std::string text = job_text(kPareto, "[optimizer]\npopulation = 8");
  const ParetoRunFiles one = tune(dir, "one", text, 1);
  const ParetoRunFiles two = tune(dir, "two", text, 2);
  EXPECT_EQ(one.front_csv, two.front_csv);
  EXPECT_EQ(one.front["points"], two.front["points"]);

  // Interrupted after its third generation, then resumed: the front of the run that never stopped.
  int generations = 0;
  const ParetoRunFiles cut = tune(dir, "cut", text, 2, false, [&] { return ++generations >= 3; });
  EXPECT_TRUE(cut.result.interrupted);
  EXPECT_FALSE(std::filesystem::exists(dir / "cut" / "front.csv"));
  const ParetoRunFiles resumed = tune(dir, "cut", text, 2, true);
  ASSERT_TRUE(resumed.result.finished);
  EXPECT_GT(resumed.result.replayed_batches, 0);
  EXPECT_EQ(resumed.front_csv, one.front_csv);
  EXPECT_EQ(resumed.front["points"], one.front["points"]);
}

TEST(WarmStart, APreviousFrontSeedsTheInitialPopulationAndItsKneeStartsASingleObjectiveRun) {
  const TempDir dir("pareto-warm");
  const ParetoRunFiles a = tune(dir, "a", job_text(kPareto, "[optimizer]\npopulation = 8"), 2);
  ASSERT_TRUE(a.result.finished);
  ASSERT_LT(a.result.front.size(), 39u);

  // One generation of 40 evaluates the base gains and every point of a's front: nothing a found
  // is lost. A warm point is a's gains mapped back into the unit cube (on a log scale that round
  // trip can move a gain by an ulp), so "not lost" means dominated, or equal to 1e-9.
  const std::string warm = "[optimizer]\npopulation = 40\nwarm_start = \"" + (dir / "a").string() + "\"";
  const ParetoRunFiles b = tune(dir, "b", job_text(kPareto, warm, "max_evaluations = 40"), 2);
  ASSERT_TRUE(b.result.finished);
  for (const FrontEntry& old : a.result.front) {
    bool covered = false;
    for (const FrontEntry& e : b.result.front)
      covered = covered || constrained_dominates(e.score, old.score) ||
                (std::abs(e.score.objectives[0] - old.score.objectives[0]) <= 1e-9 * std::abs(old.score.objectives[0]) &&
                 std::abs(e.score.objectives[1] - old.score.objectives[1]) <= 1e-9 * std::abs(old.score.objectives[1]));
    EXPECT_TRUE(covered) << "front point of evaluation " << old.evaluation;
  }

  // A single-objective run starts at a's best.json, its knee: one evaluation costs exactly that.
  const std::string single = "[optimizer]\nalgorithm = \"LN_SBPLX\"\nwarm_start = \"" + (dir / "a").string() + "\"";
  const std::string text = job_text("", single, "max_evaluations = 1");
  const JobSpec job = parse_job_text(text, (dir / "job.toml").string(), dir.path());
  TuneOptions o;
  o.threads = 2;
  o.out = dir / "single";
  o.log_to_file = false;
  const TuneResult r = run_tuning_job(job, text, o);
  EXPECT_EQ(r.optimizer.best_cost, a.result.knee_cost);
}

TEST(WarmStart, ARunOfAnotherControllerOrSearchSpaceIsRefusedBeforeAnythingIsWritten) {
  const TempDir dir("pareto-warm-refused");
  ASSERT_TRUE(tune(dir, "a", job_text(kPareto, "[optimizer]\npopulation = 8", "max_evaluations = 8"), 2).result.finished);
  auto refused = [&](std::string text, const std::string& name) {
    const JobSpec job = parse_job_text(text, (dir / "job.toml").string(), dir.path());
    TuneOptions o;
    o.out = dir / name;
    o.log_to_file = false;
    try {
      (void)run_pareto_job(job, text, o);
    } catch (const TuneRefused& e) {
      EXPECT_FALSE(std::filesystem::exists(dir / name));
      return std::string(e.what());
    }
    return std::string("(ran)");
  };
  const std::string warm = "[optimizer]\npopulation = 8\nwarm_start = \"" + (dir / "a").string() + "\"";
  std::string other_space = job_text(kPareto, warm);
  other_space.replace(other_space.find("\"kd_z\"]"), 7, "\"ki_z\"]");
  EXPECT_NE(refused(other_space, "space").find("this job's [kp_x, kd_x, kp_z, ki_z]; warm-start from a run of the same search space"),
            std::string::npos);
  std::string other_controller = job_text(kPareto, warm);
  other_controller.replace(other_controller.find("kind = \"pc\""), 11, "kind = \"sc\"");
  other_controller.replace(other_controller.find("free = ["), other_controller.find("]\n[task]") + 2 - other_controller.find("free = ["), "");
  EXPECT_NE(refused(other_controller, "controller").find("that run tuned the pc controller, this job the sc one"),
            std::string::npos);
  EXPECT_NE(refused(job_text(kPareto, "[optimizer]\nwarm_start = \"no-such-run\""), "missing").find("best.json is missing"),
            std::string::npos);
}

}  // namespace
}  // namespace quadtune
