// The schemas, enum tables and optimizer registry: one number format, one case rule, messages
// that name the file, line and key path the user wrote, and docs/jobs.md generated from them.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/controller.hpp"
#include "core/cost.hpp"
#include "core/enums.hpp"
#include "core/format.hpp"
#include "core/params.hpp"
#include "core/schema.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_docs.hpp"
#include "tuner/optimizers/optimizer_registry.hpp"
#include "tuner/optimizers/search_space.hpp"

namespace quadtune {
namespace {

std::string job_error(const std::string& text) {
  try {
    (void)parse_job_text(text, "j.toml", ".");
  } catch (const JobError& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string kTail = "[budget]\nmax_evaluations = 100\n";

TEST(FormatNumber, ShortestRoundTrip) {
  EXPECT_EQ(format_number(0.10000001), "0.10000001");
  EXPECT_EQ(format_number(-1.0), "-1");
  EXPECT_EQ(format_number(1e-6), "1e-06");
  EXPECT_EQ(std::stod(format_number(0.1 + 0.2)), 0.1 + 0.2);
}

TEST(EnumTable, OneCaseRuleAliasesAndExpectedText) {
  EXPECT_EQ(traj_mode_table().parse("nt"), TrajMode::NT);
  EXPECT_EQ(plant_case_table().parse("Perturbed"), PlantCase::Perturbed);
  EXPECT_EQ(objective_table().parse("l_RMS"), Objective::L_rms);
  EXPECT_EQ(integrator_table().parse("DOPRI5"), IntegratorMethod::DP45);
  EXPECT_FALSE(task_kind_table().parse("p2p "));
  EXPECT_EQ(integrator_table().name(IntegratorMethod::DP45), "dp45");
  EXPECT_EQ(task_kind_table().expected(), "\"p2p\" or \"helix\"");
  EXPECT_EQ(integrator_table().expected(), "\"bs3\", \"rk4\" or \"dp45\"");
  EXPECT_EQ(controller_kind_table().names(), "pc | wc | mc | sc | px4");
  EXPECT_EQ(scale_table().parse("LOG"), Scale::Log);
  EXPECT_EQ(electrical_term_table().parse("Above_Hover"), ElectricalTerm::AboveHover);
  // The name functions answer from the same tables.
  EXPECT_EQ(std::string(objective_name(Objective::L_rms)), "L_rms");
}

TEST(Schema, ValidateNamesTheJobFileKeyInOneNumberFormat) {
  QuadParams p;
  p.m = -1.0;
  EXPECT_EQ(p.validate(), "vehicle.m = -1: must be finite and > 0");
  ControllerOptions o;
  o.tilt_max = 2.0;
  EXPECT_EQ(o.validate(), "controller.options.tilt_max = 2: must be in (0, pi/2)");
  CostOptions c;
  c.w_mechanical = 0.10000001 - 1.0;
  EXPECT_EQ(c.validate(), "cost.w_mechanical = " + format_number(0.10000001 - 1.0) + ": must be finite and >= 0");
  CuckooOptions k;
  k.nests = -3;
  EXPECT_EQ(k.validate(), "optimizer.nests = -3: must be at least 5");
  StopCriteria b;
  b.max_evaluations = 10;
  b.target_cost = std::nan("");
  EXPECT_EQ(b.validate(), "budget.target_cost = nan: must be a number");
}

TEST(JobFile, MessagesNameFileLineAndKeyPath) {
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[vehicle]\nm = -1\n" + kTail),
            "j.toml:4:5: vehicle.m = -1: must be finite and > 0");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[controller.options]\ntilt_max = 2\n" + kTail),
            "j.toml:4:12: controller.options.tilt_max = 2: must be in (0, pi/2)");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[optimizer]\nalgorithm = \"csa\"\nnests = -3\n" + kTail),
            "j.toml:5:9: optimizer.nests = -3: must be at least 5");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[cost]\nw_tracking = 0\nw_mechanical = 0\n"
                      "w_electrical = 0\n" + kTail),
            "j.toml:3:1: cost: all three weights are zero: at least one must be positive");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[budget]\nmax_evaluations = -1\n"),
            "j.toml:4:19: budget.max_evaluations = -1: must be at least 0 (0 = no limit)");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[cost]\ncolour = 1\n" + kTail),
            "j.toml:4:10: cost.colour: unknown key; expected one of w_tracking, w_mechanical, "
            "w_electrical, electrical, objective");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[cost]\nobjective = \"rms\"\n" + kTail),
            "j.toml:4:13: cost.objective: \"rms\" is not valid; expected \"L\" or \"L_rms\"");
}

TEST(JobFile, ScenarioTablesComeFromTheirSchemas) {
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[simulation]\nstep = 0.10000001\n" + kTail),
            "j.toml:4:8: simulation.step = 0.10000001: must be in (0, 0.1]");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[simulation]\nmax_tilt = 2\n" + kTail),
            "j.toml:4:12: simulation.max_tilt = 2: must be in (0, pi/2)");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[task]\nkind = \"loop\"\n" + kTail),
            "j.toml:4:8: task.kind: \"loop\" is not valid; expected \"p2p\" or \"helix\"");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[task]\ncolour = 1\n" + kTail),
            "j.toml:4:10: task.colour: unknown key; expected one of kind, traj, profile, yaw, "
            "feedforward, velocity_continuous_join, waypoints");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[[scenarios]]\nplant = \"perturbed\"\n"
                      "noise_variance = -1\n" + kTail),
            "j.toml:5:18: scenarios[0].noise_variance = -1: must be finite and >= 0");
  const JobSpec j = parse_job_text("[controller]\nkind = \"pc\"\n[task]\ntraj = \"nt\"\n[[scenarios]]\n"
                                   "plant = \"Perturbed\"\ndrag = false\n" + kTail,
                                   "j.toml", ".");
  EXPECT_EQ(j.scenarios.at(0).scenario.task.traj, TrajMode::NT);
  EXPECT_TRUE(j.scenarios.at(0).scenario.perturbed());
  EXPECT_EQ(j.scenarios.at(0).scenario.drag, false);
}

TEST(JobFile, TheRemainingTablesComeFromTheirSchemas) {
  const std::string head = "[controller]\nkind = \"pc\"\n" + kTail;  // lines 1-4
  // Top level and [controller]: the unknown-key message lists the schema's keys.
  EXPECT_EQ(job_error("colour = 1\n" + head),
            "j.toml:1:10: colour: unknown key; expected one of name, seed, output, checkpoint_seconds, "
            "checkpoint_every, "
            "vehicle, controller, task, cost, simulation, scenarios, uncertainty, objective, "
            "constraints, validation, optimizer, budget");
  EXPECT_EQ(job_error("seed = -1\n" + head), "j.toml:1:8: seed = -1: must be at least 0");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\ncolour = 1\n" + kTail),
            "j.toml:3:10: controller.colour: unknown key; expected one of kind, base_gains, free, "
            "bounds_factor, scale, bounds, options");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\nbounds_factor = 0.5\n" + kTail),
            "j.toml:3:17: controller.bounds_factor = 0.5: must be finite and > 1");
  EXPECT_EQ(job_error("[controller]\nscale = \"log\"\n" + kTail),
            "j.toml:1:1: controller.kind: missing; expected \"pc\", \"wc\", \"mc\", \"sc\" or \"px4\"");
  // [uncertainty]'s scalar keys; its distributions' keys come from one table.
  EXPECT_EQ(job_error(head + "[uncertainty]\nseed = 3\n"),
            "j.toml:5:1: uncertainty.samples: missing; expected an integer, at least 1 (N, the number of draws)");
  EXPECT_EQ(job_error(head + "[uncertainty]\nsamples = 0\n"), "j.toml:6:11: uncertainty.samples = 0: must be at least 1");
  EXPECT_EQ(job_error(head + "[uncertainty]\nsamples = 4\nsampling = \"sobol\"\n"),
            "j.toml:7:12: uncertainty.sampling: \"sobol\" is not valid; expected \"lhs\"");
  EXPECT_NE(job_error(head + "[uncertainty]\nsamples = 4\nmass = 1\n")
                .find("uncertainty.mass: unknown key; expected one of samples, seed, sampling, m, Ixx"),
            std::string::npos);
  EXPECT_EQ(job_error(head + "[uncertainty]\nsamples = 4\nm = { dist = \"normal\", rel_sd = 0.1, rel = 1 }\n"),
            "j.toml:7:44: uncertainty.m.rel: unknown key; expected one of dist, rel_sd, sd, mean, truncation");
  // [objective], [constraints], [validation].
  EXPECT_EQ(job_error(head + "[objective]\naggregate = \"cvar\"\ncvar_level = 1.5\n"),
            "j.toml:7:14: objective.cvar_level = 1.5: must be in (0, 1)");
  EXPECT_EQ(job_error(head + "[objective]\nkappa = 2\n"),
            "j.toml:6:9: objective.kappa: applies to aggregate = \"mean_plus_std\" only");
  EXPECT_EQ(job_error(head + "[constraints]\nmax_tilt = 2\n"),
            "j.toml:6:12: constraints.max_tilt = 2: must be in (0, pi/2)");
  EXPECT_EQ(job_error(head + "[constraints]\nepsilon2 = 0\n"),
            "j.toml:6:12: constraints.epsilon2 = 0: must be finite and > 0");
  EXPECT_EQ(job_error(head + "[validation]\nruns = -1\n"),
            "j.toml:6:8: validation.runs = -1: must be at least 0 (0 = none)");
  EXPECT_EQ(job_error(head + "[validation]\nseed = -1\n"), "j.toml:6:8: validation.seed = -1: must be at least 0");
  const JobSpec j = parse_job_text(head + "[validation]\nruns = 0\nseed = 9\n[objective]\naggregate = \"WORST\"\n"
                                          "[uncertainty]\nsamples = 3\nsampling = \"LHS\"\n",
                                   "j.toml", ".");
  EXPECT_EQ(j.validation.runs, 0);
  EXPECT_EQ(j.validation.seed, 9u);
  EXPECT_EQ(j.aggregate.kind, AggregateKind::Worst);
  EXPECT_EQ(j.uncertainty.samples, 3u);
}

TEST(JobFile, AScenarioEntryIsNamedByItsIndex) {
  const std::string head = "[controller]\nkind = \"pc\"\n" + kTail;  // lines 1-4
  const std::string two = "[[scenarios]]\nlabel = \"a\"\n[[scenarios]]\nlabel = \"b\"\n";  // lines 5-8
  EXPECT_EQ(job_error(head + two + "[[scenarios]]\nplant = \"perturbed\"\nnoise_variance = -1\n"),
            "j.toml:11:18: scenarios[2].noise_variance = -1: must be finite and >= 0");
  EXPECT_EQ(job_error(head + two + "[[scenarios]]\ncolour = 1\n").rfind("j.toml:10:10: scenarios[2].colour: unknown key", 0),
            0u);
  // A rule across keys, found on a per-seed scenario, names the entry's key.
  EXPECT_EQ(job_error(head + "[[scenarios]]\nrotor_time_constant = 0.0001\nseeds = [1, 2]\n")
                .rfind("j.toml:6:23: scenarios[0].rotor_time_constant = 1e-04: must be 0 (instant rotors) or "
                       ">= the step 0.001",
                       0),
            0u);
  EXPECT_EQ(job_error(head + "[[scenarios]]\nnoise_variance = 1e-4\n"),
            "j.toml:6:18: scenarios[0].noise_variance: sets the measurement noise, which is off in this "
            "scenario (set noise = true)");
}

TEST(JobFile, EnumNamesIgnoreCase) {
  const JobSpec j = parse_job_text("[controller]\nkind = \"PC\"\nscale = \"Linear\"\n[cost]\nobjective = "
                                   "\"l_rms\"\n" + kTail,
                                   "j.toml", ".");
  EXPECT_EQ(j.controller, ControllerKind::PC);
  EXPECT_EQ(j.space.scales.front(), Scale::Linear);
}

TEST(OptimizerRegistry, KeysOfAnotherAlgorithmAreRefused) {
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[optimizer]\nalgorithm = \"LN_SBPLX\"\npa = 7\n" + kTail),
            "j.toml:5:6: optimizer.pa: belongs to csa (cuckoo search), not LN_SBPLX; remove it or "
            "choose an algorithm that reads it");
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[optimizer]\nxtol_rel = 1e-3\n" + kTail),
            "j.toml:4:12: optimizer.xtol_rel: belongs to the NLopt algorithms, not auto; remove it or "
            "choose an algorithm that reads it");
  EXPECT_NE(job_error("[controller]\nkind = \"pc\"\n[optimizer]\nalgorithm = \"GN_DIRECT\"\npopulation = 9\n" +
                      kTail)
                .find("optimizer.population: belongs to nsga2, GN_CRS2_LM, GN_ISRES, GN_ESCH, GN_MLSL_LDS, not GN_DIRECT"),
            std::string::npos);
  EXPECT_NE(job_error("[controller]\nkind = \"pc\"\n[optimizer]\ncolour = 1\n" + kTail).find("unknown key"),
            std::string::npos);
  EXPECT_EQ(job_error("[controller]\nkind = \"pc\"\n[optimizer]\nalgorithm = \"csa\"\nnests = 12\n[budget]\nmax_evaluations = 10\n"),
            "j.toml:7:19: budget.max_evaluations = 10: below one population of 12 nests");
  const JobSpec j = parse_job_text(
      "[controller]\nkind = \"pc\"\n[optimizer]\nalgorithm = \"gn_mlsl_lds\"\npopulation = 9\n"
      "local_algorithm = \"LN_BOBYQA\"\n" + kTail, "j.toml", ".");
  EXPECT_EQ(j.algorithm, "GN_MLSL_LDS");
  EXPECT_EQ(j.optimizer.nlopt.population, 9);
  EXPECT_EQ(j.optimizer.nlopt.local_algorithm, "LN_BOBYQA");
}

TEST(OptimizerRegistry, NamesFactoryAndPlannedEvaluations) {
  ASSERT_NE(find_optimizer("Cuckoo"), nullptr);
  EXPECT_EQ(find_optimizer("Cuckoo")->name, "csa");
  EXPECT_EQ(find_optimizer("ln_bobyqa")->name, "LN_BOBYQA");
  EXPECT_EQ(find_optimizer("GN_AGS"), nullptr);
  for (const OptimizerEntry& e : optimizer_registry()) {
    EXPECT_FALSE(e.doc.empty()) << e.name;
    if (e.pareto()) {
      EXPECT_EQ(make_pareto_optimizer(e.name, OptimizerOptions{})->name(), e.name);
      EXPECT_THROW((void)make_optimizer(e.name, OptimizerOptions{}), std::invalid_argument);
    } else {
      EXPECT_EQ(make_optimizer(e.name, OptimizerOptions{})->name(), e.name);
      EXPECT_THROW((void)make_pareto_optimizer(e.name, OptimizerOptions{}), std::invalid_argument);
    }
  }
  OptimizerOptions o;
  o.cuckoo.nests = 10;
  StopCriteria b;
  b.max_generations = 5;
  EXPECT_EQ(planned_evaluations("csa", o, b), 110);
  b.max_evaluations = 50;
  EXPECT_EQ(planned_evaluations("csa", o, b), 50);
  EXPECT_EQ(planned_evaluations("LN_SBPLX", o, b), 50);
  b.max_evaluations = 0;
  EXPECT_EQ(planned_evaluations("LN_SBPLX", o, b), 0);
}

TEST(JobDocs, DocsJobsMdTablesAreTheGeneratedOnes) {
  const std::filesystem::path doc = std::filesystem::path(QUADTUNE_SOURCE_DIR) / "docs" / "jobs.md";
  std::ifstream in(doc, std::ios::binary);
  ASSERT_TRUE(in) << doc;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  EXPECT_EQ(update_job_doc_tables(text), text)
      << "docs/jobs.md differs from the schemas: run `build/quadtune schema --update docs/jobs.md`";
}

}  // namespace
}  // namespace quadtune
