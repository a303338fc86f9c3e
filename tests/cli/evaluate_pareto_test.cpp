// `quadtune evaluate` on a Pareto job: each answer also carries the point's objectives, its
// violation and whether it is feasible, exactly TuningObjective's score of the same runs
// (docs/optimizers.md#quadtune-as-an-objective), so an external multi-objective optimizer sees
// what quadtune's NSGA-II ranks.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/jobs/job.hpp"

namespace quadtune {
namespace {

using testing::read_file;
using testing::run_quadtune;
using testing::source_path;
using testing::TempDir;
using testing::write_file;

std::vector<nlohmann::json> lines_of(const std::string& out) {
  std::vector<nlohmann::json> v;
  std::size_t a = 0;
  for (std::size_t b; (b = out.find('\n', a)) != std::string::npos; a = b + 1) v.push_back(nlohmann::json::parse(out.substr(a, b - a)));
  return v;
}

/// Two vectors inside the job's bounds (the geometric middle and a third of the way) as input lines.
std::string two_vectors(const std::string& job) {
  const auto space = run_quadtune("evaluate --job " + job + " --space");
  EXPECT_EQ(space.exit_code, 0) << space.err;
  nlohmann::json mid = nlohmann::json::array(), third = nlohmann::json::array();
  for (const auto& g : nlohmann::json::parse(space.out)) {
    const double lo = g["lower"], hi = g["upper"];
    mid.push_back(std::sqrt(lo * hi));
    third.push_back(lo + (hi - lo) / 3.0);
  }
  return mid.dump() + "\n" + third.dump() + "\n";
}

/// The in-process score of an answer's gains (as simulated), for comparison bit for bit.
PointScore score_in_process(const JobSpec& job, const nlohmann::json& answer) {
  TuningObjective objective(job, 1);
  Eigen::VectorXd params(job.space.dim());
  for (int i = 0; i < job.space.dim(); ++i) params[i] = answer["gains"][job.space.names[static_cast<std::size_t>(i)]];
  std::vector<PointScore> scores;
  objective.evaluate_scores({job.space.to_unit(params).cwiseMax(0.0).cwiseMin(1.0)}, scores);
  return scores.at(0);
}

TEST(EvaluatePareto, AnswersCarryTheObjectivesViolationAndFeasibilityOfTheJobsScore) {
  const std::string job = source_path("data/jobs/bench/pareto-pc-p2p.toml");
  const TempDir dir("evaluate-pareto");
  write_file(dir / "in.jsonl", two_vectors(job));
  const auto r = run_quadtune("evaluate --job " + job + " --input " + (dir / "in.jsonl").string() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto answers = lines_of(r.out);
  ASSERT_EQ(answers.size(), 2u);
  const JobSpec spec = parse_job_file(job);
  for (const auto& a : answers) {
    ASSERT_TRUE(a.contains("objectives") && a.contains("violation") && a.contains("feasible")) << a.dump();
    EXPECT_EQ(a["objectives"].size(), 2u);
    EXPECT_TRUE(a["objectives"].contains("tracking") && a["objectives"].contains("electrical"));
    const PointScore s = score_in_process(spec, a);
    EXPECT_EQ(a["objectives"]["tracking"].get<double>(), s.objectives[0]);
    EXPECT_EQ(a["objectives"]["electrical"].get<double>(), s.objectives[1]);
    EXPECT_EQ(a["violation"].get<double>(), s.violation);
    EXPECT_EQ(a["feasible"].get<bool>(), s.feasible());
  }
  // Keys in the documented order (a parsed object sorts them, so read the text): objectives
  // (in the job's order), violation and feasible after cost.
  const std::string first = r.out.substr(0, r.out.find('\n'));
  const auto at = [&](const std::string& k) { return first.find("\"" + k + "\":"); };
  EXPECT_LT(at("cost"), at("objectives"));
  EXPECT_LT(at("objectives"), at("tracking"));
  EXPECT_LT(at("tracking"), at("electrical"));
  EXPECT_LT(at("electrical"), at("violation"));
  EXPECT_LT(at("violation"), at("feasible"));
  EXPECT_LT(at("feasible"), at("gains"));
}

TEST(EvaluatePareto, ACandidateThatBreaksARunLimitIsInfeasibleByItsPenalty) {
  // The bench job with a current limit no flight meets: every answer is infeasible, its
  // violation the run-limit penalty a single-objective job would charge, which is also its cost.
  const TempDir dir("evaluate-pareto");
  std::string text = read_file(source_path("data/jobs/bench/pareto-pc-p2p.toml"));
  const std::string gains = "base_gains = \"../../gains/untuned/pc.json\"";
  text.replace(text.find(gains), gains.size(), "base_gains = \"" + source_path("data/gains/untuned/pc.json") + "\"");
  text += "\n[constraints]\nmax_peak_current = 0.001\n";
  write_file(dir / "job.toml", text);
  const std::string job = (dir / "job.toml").string();
  write_file(dir / "in.jsonl", two_vectors(job));
  const auto r = run_quadtune("evaluate --job " + job + " --input " + (dir / "in.jsonl").string() + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto answers = lines_of(r.out);
  ASSERT_EQ(answers.size(), 2u);
  for (const auto& a : answers) {
    EXPECT_FALSE(a["feasible"].get<bool>()) << a.dump();
    EXPECT_GT(a["violation"].get<double>(), 0.0);
    EXPECT_EQ(a["violation"].get<double>(), a["cost"].get<double>());
    EXPECT_EQ(a["objectives"]["tracking"].get<double>(), a["violation"].get<double>());
  }
}

TEST(EvaluatePareto, ASingleObjectiveJobsAnswersHaveNoObjectives) {
  const std::string job = source_path("data/jobs/paper-pc-p2p.toml");
  const TempDir dir("evaluate-pareto");
  write_file(dir / "in.jsonl", two_vectors(job));
  const auto r = run_quadtune("evaluate --job " + job + " --input " + (dir / "in.jsonl").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& a : lines_of(r.out)) {
    EXPECT_FALSE(a.contains("objectives"));
    EXPECT_FALSE(a.contains("violation"));
    EXPECT_FALSE(a.contains("feasible"));
  }
}

}  // namespace
}  // namespace quadtune
