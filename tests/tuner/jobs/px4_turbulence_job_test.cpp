// Dryden gusts in a px4 job (docs/px4.md#tuning-jobs): a scenario's `turbulence` and
// `turbulence_seed`, and the [uncertainty] key `turbulence`, which gives each draw its own gust
// seed from the draws' seed, as the paper model's draws have.
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "core/px4/px4_run.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/evaluation/px4_case.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_error.hpp"

namespace quadtune {
namespace {

JobSpec parse(const std::string& body) {
  return parse_job_text("[controller]\nkind = \"px4\"\n" + body + "\n[budget]\nmax_evaluations = 10\n", "px4.toml", ".");
}

std::string error_of(const std::string& body) {
  try {
    (void)parse(body);
  } catch (const JobError& e) {
    return e.what();
  }
  return "";
}

TEST(Px4TurbulenceJob, TheScenarioKeysReadW20AndSeed) {
  const JobSpec job = parse(
      "[[scenarios]]\ntask = \"px4-hover\"\nwind = [2.0, 1.0, 0.0]\nturbulence = 6.5\nturbulence_seed = 42\n"
      "[[scenarios]]\ntask = \"px4-step\"\n");
  EXPECT_DOUBLE_EQ(job.px4->scenarios[0].run.turbulence_w20, 6.5);
  EXPECT_EQ(job.px4->scenarios[0].run.turbulence_seed, 42u);
  EXPECT_EQ(job.px4->scenarios[1].run.turbulence_w20, 0.0);
  EXPECT_EQ(job.px4->scenarios[1].run.turbulence_seed, 1u);

  const std::string negative = error_of("[[scenarios]]\ntask = \"px4-hover\"\nturbulence = -1.0\n");
  EXPECT_NE(negative.find("turbulence"), std::string::npos) << negative;
  EXPECT_NE(negative.find(">= 0"), std::string::npos) << negative;
  const std::string seed_alone = error_of("[[scenarios]]\ntask = \"px4-hover\"\nturbulence_seed = 3\n");
  EXPECT_NE(seed_alone.find("turbulence_seed"), std::string::npos) << seed_alone;
  const std::string no_drag = error_of("[[scenarios]]\ntask = \"px4-hover\"\nturbulence = 5.0\nrotor_drag = false\n");
  EXPECT_NE(no_drag.find("rotor drag"), std::string::npos) << no_drag;
}

TEST(Px4TurbulenceJob, TheUncertaintyKeyDrawsW20AndAGustSeedPerDraw) {
  const std::string body =
      "[[scenarios]]\ntask = \"px4-hover\"\nwind = [1.0, 0.0, 0.0]\n"
      "[uncertainty]\nsamples = 6\nturbulence = { dist = \"uniform\", range = [2.0, 8.0] }\n";
  const JobSpec job = parse(body);
  ASSERT_EQ(job.uncertainty.parameters.size(), 1u);
  EXPECT_EQ(job.uncertainty.parameters[0].target->key, std::string("turbulence"));
  const CaseSet cs = CaseSet::for_tuning(job);
  ASSERT_EQ(cs.cases().size(), 6u);
  std::set<std::uint64_t> seeds;
  std::set<double> w20s;
  for (const ScenarioCase& c : cs.cases()) {
    ASSERT_NE(c.px4, nullptr);
    EXPECT_GE(c.px4->run.turbulence_w20, 2.0);
    EXPECT_LE(c.px4->run.turbulence_w20, 8.0);
    seeds.insert(c.px4->run.turbulence_seed);
    w20s.insert(c.px4->run.turbulence_w20);
  }
  EXPECT_EQ(seeds.size(), 6u);
  EXPECT_EQ(w20s.size(), 6u);
  // The same job draws the same cases; validation's own seed draws other gusts.
  const CaseSet again = CaseSet::for_tuning(parse(body));
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(again.cases()[i].px4->run.turbulence_seed, cs.cases()[i].px4->run.turbulence_seed);
    EXPECT_EQ(again.cases()[i].px4->run.turbulence_w20, cs.cases()[i].px4->run.turbulence_w20);
  }
  const CaseSet validation = CaseSet::for_validation(job, 6, job.uncertainty.seed + 1);
  for (std::size_t i = 0; i < 6; ++i)
    EXPECT_NE(validation.cases()[i].px4->run.turbulence_seed, cs.cases()[i].px4->run.turbulence_seed) << i;

  // A set without the key leaves the scenario's seed as it is.
  const JobSpec calm = parse(
      "[[scenarios]]\ntask = \"px4-hover\"\nturbulence = 3.0\nturbulence_seed = 9\n"
      "[uncertainty]\nsamples = 2\nmass = { dist = \"uniform\", rel = 0.1 }\n");
  for (const ScenarioCase& c : CaseSet::for_tuning(calm).cases()) EXPECT_EQ(c.px4->run.turbulence_seed, 9u);

  const std::string below = error_of(
      "[[scenarios]]\ntask = \"px4-hover\"\n[uncertainty]\nsamples = 2\n"
      "turbulence = { dist = \"uniform\", range = [-1.0, 2.0] }\n");
  EXPECT_NE(below.find("uncertainty.turbulence"), std::string::npos) << below;
  const std::string no_drag = error_of(
      "[[scenarios]]\ntask = \"px4-hover\"\nrotor_drag = false\n[uncertainty]\nsamples = 2\n"
      "turbulence = { dist = \"uniform\", range = [1.0, 2.0] }\n");
  EXPECT_NE(no_drag.find("rotor drag"), std::string::npos) << no_drag;
}

}  // namespace
}  // namespace quadtune
