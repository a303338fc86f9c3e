// One meaning per exit code (app/exit_codes.hpp, README.md#exit-codes): 0 done; 1 ran, and a
// check or the run failed; 2 bad input, nothing run and nothing written; 75 store busy (the
// locked-store case is ServiceTest.LockedStoreIsAClearErrorAndNoJobIsLost).
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "job_builder.hpp"
#include "test_support.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::run_quadtune;
using testing::TempDir;
using testing::write_file;

const std::string kJobHead = "[controller]\nkind = \"pc\"\nbase_gains = \"paper\"\n";

TEST(ExitCodes, EveryCommandsHelpEndsWithTheExitCodes) {
  for (const char* cmd : {"", "simulate", "reference", "tune", "check-gains", "export", "reproduce",
                          "optimize-test", "bench-optimizers", "submit", "status", "cancel", "worker",
                          "results"}) {
    const auto r = run_quadtune(std::string(cmd) + " --help");
    EXPECT_EQ(r.exit_code, 0) << cmd;
    EXPECT_THAT(r.out, HasSubstr("Exit codes: 0 done; 1 ran, and a check or the run failed; 2 bad input"))
        << cmd;
    EXPECT_THAT(r.out, HasSubstr("75 the job store is busy")) << cmd;
  }
}

TEST(ExitCodes, ABadJobFileIs2AndNothingIsWritten) {
  TempDir d("exit-bad-job");
  write_file(d / "bad.toml", kJobHead + "[budget]\nmax_generations = 1\n[task]\nkind = \"loop\"\n");
  const auto r = run_quadtune("tune " + (d / "bad.toml").string() + " --out " + (d / "out").string() +
                              " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("task.kind"));
  EXPECT_FALSE(fs::exists(d / "out"));

  const auto s = run_quadtune("submit " + (d / "bad.toml").string() + " --state " + (d / "state").string());
  EXPECT_EQ(s.exit_code, 2) << s.err;
  EXPECT_FALSE(fs::exists(d / "state"));  // no store created
}

TEST(ExitCodes, ARefusedOutputDirectoryIs2AndLeftAsItWas) {
  TempDir d("exit-refused");
  write_file(d / "job.toml", kJobHead + "[budget]\nmax_generations = 1\n");
  fs::create_directories(d / "out");
  write_file(d / "out" / "mine.txt", "keep");
  const auto r = run_quadtune("tune " + (d / "job.toml").string() + " --out " + (d / "out").string() +
                              " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_THAT(r.err, HasSubstr("already exists"));
  EXPECT_EQ(testing::read_file(d / "out" / "mine.txt"), "keep");
  EXPECT_EQ(std::distance(fs::directory_iterator(d / "out"), fs::directory_iterator()), 1);
}

TEST(ExitCodes, AnOutputDirectoryThatCannotBeMadeIs1) {
  TempDir d("exit-io");
  write_file(d / "job.toml", kJobHead + "[budget]\nmax_generations = 1\n");
  write_file(d / "a-file", "");
  const auto r = run_quadtune("tune " + (d / "job.toml").string() + " --out " + (d / "a-file" / "out").string() +
                              " --quiet");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("cannot create the output directory"));
}

TEST(ExitCodes, ARunWhoseOptimizerFailsIs1) {
  // NEWUOA needs at least two variables: NLopt refuses the set-up once the run has started.
  // (Should the job reader learn to refuse this up front, it becomes bad input, 2: then pick
  // another run-time failure here.)
  TempDir d("exit-failed");
  testing::JobBuilder().free({"k_phi"}).algorithm("LN_NEWUOA_BOUND").max_evaluations(5).write(d / "job.toml");
  const auto r = run_quadtune("tune " + (d / "job.toml").string() + " --out " + (d / "out").string() +
                              " --quiet --threads 1");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("tuning failed"));
  EXPECT_TRUE(fs::exists(d / "out" / "summary.json"));  // it ran
  EXPECT_FALSE(fs::exists(d / "out" / "best.json"));
}

TEST(ExitCodes, ACheckThatIsNotMetIs1AndOneThatIsMetIs0) {
  EXPECT_EQ(run_quadtune("check-gains").exit_code, 0);
  TempDir d("exit-check");
  nlohmann::json g = nlohmann::json::parse(testing::read_file(testing::source_path("data/gains/paper/pc.json")));
  g["gains"]["k_phi"] = 1e-4;  // breaks condition (43)
  write_file(d / "weak.json", g.dump());
  EXPECT_EQ(run_quadtune("check-gains --gains " + (d / "weak.json").string()).exit_code, 1);
}

TEST(ExitCodes, BadFlagsAndMissingFilesAre2) {
  EXPECT_EQ(run_quadtune("simulate --no-such-flag").exit_code, 2);
  EXPECT_EQ(run_quadtune("no-such-command").exit_code, 2);
  EXPECT_EQ(run_quadtune("tune /nonexistent/job.toml").exit_code, 2);
  EXPECT_EQ(run_quadtune("export /nonexistent/best.json --format json").exit_code, 2);
}

TEST(ExitCodes, ABenchParetoSurvivalThatIsNotOneIs2AndWritesNothing) {
  const TempDir dir("bench-pareto-survival");
  const fs::path out = dir / "out";
  const auto r = run_quadtune("bench-pareto --problems zdt1 --budgets 144 --seeds 1 --survivals crowding,sms --out " +
                                   out.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--survivals: \"sms\" is not a survival; expected crowding or hypervolume"), std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace quadtune
