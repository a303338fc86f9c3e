// `quadtune tune --dry-run` for every kind of optimizer: the batches and phases it prints come
// from the optimizer registry's plan (OptimizerEntry::phases), the same for a population, a
// one-point-at-a-time method and the `auto` portfolio.
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace quadtune {
namespace {

using testing::run_quadtune;
using testing::TempDir;
using testing::write_file;

/// A PC job (15 free gains) with the given [optimizer] and [budget] lines.
std::string job_text(const std::string& optimizer, const std::string& budget) {
  return "name = \"dry\"\n[controller]\nkind = \"pc\"\nbase_gains = \"paper\"\n"
         "[task]\nkind = \"p2p\"\ntraj = \"T\"\nprofile = \"paper\"\n[optimizer]\n" +
         optimizer + "\n[budget]\n" + budget + "\n[validation]\nruns = 0\n";
}

struct DryRun {
  std::string name;
  std::string optimizer, budget;
  std::string algorithm_line;  ///< after "  algorithm    "
  std::string phases_line;     ///< after "  phases       "; empty: no such line
};

TEST(TuneDryRun, PrintsEachAlgorithmsBatchesAndAutosPhasesFromTheRegistry) {
  TempDir dir("dry-run");
  const std::vector<DryRun> runs = {
      {"csa", "algorithm = \"csa\"\nnests = 6", "max_evaluations = 60",
       "csa, seed 1, 15 free gains, batches of 6", ""},
      {"cmaes", "algorithm = \"cmaes\"\nlambda = 10", "max_evaluations = 100",
       "cmaes, seed 1, 15 free gains, batches of 10", ""},
      {"sbplx", "algorithm = \"LN_SBPLX\"", "max_evaluations = 50",
       "LN_SBPLX, seed 1, 15 free gains, batches of 1", ""},
      {"isres", "algorithm = \"GN_ISRES\"\npopulation = 30", "max_evaluations = 90",
       "GN_ISRES, seed 1, 15 free gains, batches of 1", ""},
      // 15 gains: the local floor is 20 x 16 = 320 evaluations, CMA-ES's lambda 12.
      // auto's local phase asks for a stencil of 2 x 4 points (a block of 4 gains) at a time, or (batch = 1) one;
      // its polish 8.
      {"auto", "algorithm = \"auto\"", "max_evaluations = 400",
       "auto, seed 1, 15 free gains, batches of 8",
       "implicit-filtering for 320 evaluations (batches of 8), then cmaes for 80 evaluations "
       "(batches of 8), then cmaes for what the phase before leaves if it ends early (batches of 12)"},
      {"auto-clock", "algorithm = \"auto\"", "wall_seconds = 60",
       "auto, seed 1, 15 free gains, batches of 8",
       "implicit-filtering for 320 evaluations (batches of 8), then cmaes until it ends (batches of 8), "
       "then cmaes until it ends (batches of 12)"},
      {"auto-chunks", "algorithm = \"auto\"\nbatch = 6", "max_evaluations = 400",
       "auto, seed 1, 15 free gains, batches of 6",
       "implicit-filtering for 320 evaluations (batches of 6), then cmaes for 80 evaluations "
       "(batches of 8), then cmaes for what the phase before leaves if it ends early (batches of 12)"},
      {"auto-serial", "algorithm = \"auto\"\nbatch = 1", "max_evaluations = 400",
       "auto, seed 1, 15 free gains, batches of 1",
       "LN_SBPLX for 400 evaluations (batches of 1), then cmaes for what the phase before leaves "
       "if it ends early (batches of 12)"},
  };
  for (const DryRun& r : runs) {
    SCOPED_TRACE(r.name);
    const auto job = dir / (r.name + ".toml");
    write_file(job, job_text(r.optimizer, r.budget));
    const auto out = run_quadtune("tune " + job.string() + " --dry-run --threads 2 --out " + (dir / "out").string());
    ASSERT_EQ(out.exit_code, 0) << out.err;
    EXPECT_NE(out.out.find("\n  algorithm    " + r.algorithm_line + "\n"), std::string::npos) << out.out;
    if (r.phases_line.empty()) {
      EXPECT_EQ(out.out.find("  phases "), std::string::npos) << out.out;
    } else {
      EXPECT_NE(out.out.find("\n  phases       " + r.phases_line + "\n"), std::string::npos) << out.out;
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  }
}

TEST(TuneDryRun, AutosDefaultLocalPhaseIsSubplexWhenAnEvaluationHasEightCases) {
  // 8 draws of an uncertainty set: each point fills a batch of lanes by itself.
  TempDir dir("dry-run-robust");
  const auto job = dir / "robust.toml";
  write_file(job, job_text("algorithm = \"auto\"", "max_evaluations = 400") +
                      "[uncertainty]\nsamples = 8\nm = { dist = \"uniform\", rel = 0.1 }\n");
  const auto out = run_quadtune("tune " + job.string() + " --dry-run --threads 2 --out " + (dir / "out").string());
  ASSERT_EQ(out.exit_code, 0) << out.err;
  EXPECT_NE(out.out.find("\n  algorithm    auto, seed 1, 15 free gains, batches of 1\n"), std::string::npos) << out.out;
  EXPECT_NE(out.out.find("\n  phases       LN_SBPLX for 400 evaluations (batches of 1)"), std::string::npos) << out.out;
  // The job can still ask for stencils.
  write_file(job, job_text("algorithm = \"auto\"\nbatch = 0", "max_evaluations = 400") +
                      "[uncertainty]\nsamples = 8\nm = { dist = \"uniform\", rel = 0.1 }\n");
  const auto stencils = run_quadtune("tune " + job.string() + " --dry-run --threads 2 --out " + (dir / "out").string());
  ASSERT_EQ(stencils.exit_code, 0) << stencils.err;
  EXPECT_NE(stencils.out.find("\n  phases       implicit-filtering for 320 evaluations (batches of 8)"), std::string::npos)
      << stencils.out;
}

}  // namespace
}  // namespace quadtune
