// The job writer (tuner/jobs/job_writer.hpp): a job read, written and read again is the same
// job, and writing is a fixed point (write(read(write(j))) == write(j)), with only the keys
// that differ from their defaults and with every key, for every committed job and for jobs
// that exercise each table. JobSpec has no operator==: the comparison is describe_job
// (tests/support/job_description.hpp), which does not lean on the writer.
#include "tuner/jobs/job_writer.hpp"

#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/format.hpp"
#include "core/scenario_schema.hpp"
#include "core/schema.hpp"
#include "job_description.hpp"
#include "test_support.hpp"
#include "tuner/jobs/job_schema.hpp"

namespace quadtune {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

/// Read, write, read: the same job, and the second writing equals the first; both forms.
void expect_round_trip(const std::string& text, const fs::path& base_dir = ".",
                       const std::string& origin = "job.toml") {
  const JobSpec a = parse_job_text(text, origin, base_dir);
  for (const bool all : {false, true}) {
    SCOPED_TRACE(all ? "every key" : "the keys that differ from their defaults");
    JobTomlOptions o;
    o.all_keys = all;
    const std::string written = job_toml(a, o);
    JobSpec b;
    ASSERT_NO_THROW(b = parse_job_text(written, origin, base_dir)) << written;
    EXPECT_EQ(testing::describe_job(b), testing::describe_job(a)) << written;
    EXPECT_EQ(job_toml(b, o), written);
  }
}

/// The writer's refusal, or "" when it writes.
std::string refusal(const JobSpec& j) {
  try {
    (void)job_toml(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

const std::string kBudget = "[budget]\nmax_evaluations = 200\n";

TEST(JobWriter, EveryCommittedJobReadsBackAsTheSameJob) {
  int jobs = 0;
  for (const auto& e : fs::directory_iterator(testing::source_path("data/jobs"))) {
    if (e.path().extension() != ".toml") continue;
    // The writer writes the paper's controllers' jobs only (job_toml refuses a px4 job).
    if (parse_job_file(e.path()).px4) continue;
    SCOPED_TRACE(e.path().string());
    expect_round_trip(testing::read_file(e.path()), e.path().parent_path(), e.path().string());
    ++jobs;
  }
  EXPECT_GE(jobs, 7);
}

TEST(JobWriter, WritesOnlyWhatDiffersFromTheDefaultsInTheReadersOrder) {
  const fs::path dir = testing::source_path("data/jobs");
  const JobSpec quick = parse_job_file(dir / "quick-pc-p2p.toml");
  JobTomlOptions o;
  o.comment = "Quick job.\n\nEvery key is documented in docs/jobs.md.";
  EXPECT_EQ(job_toml(quick, o),
            "# Quick job.\n"
            "#\n"
            "# Every key is documented in docs/jobs.md.\n"
            "name = \"quick-pc-p2p\"\n"
            "\n"
            "[controller]\n"
            "kind = \"pc\"\n"
            "base_gains = \"../gains/untuned/pc.json\"\n"
            "\n"
            "[task]\n"
            "profile = \"paper\"\n"
            "\n"
            "[optimizer]\n"
            "algorithm = \"csa\"\n"
            "nests = 10\n"
            "\n"
            "[budget]\n"
            "max_generations = 5\n");
  // The same file read from elsewhere names the gain file from there.
  o.comment.clear();
  o.base_dir = dir.parent_path();
  EXPECT_THAT(job_toml(quick, o), HasSubstr("base_gains = \"gains/untuned/pc.json\"\n"));
}

TEST(JobWriter, ScenariosKeepEveryEntryKeyAndTheTablesTheyShare) {
  expect_round_trip(R"(name = "scenarios"
seed = 9
output = "elsewhere/out"
checkpoint_every = 3
[vehicle]
m = 0.31
k1e = 0.02
[controller]
kind = "sc"
[controller.options]
filter_wn = 40
tilt_limit = false
sign_boundary = 0.05
[task]
kind = "helix"
traj = "NT"
yaw = "steps"
velocity_continuous_join = true
[cost]
electrical = "above_hover"
w_mechanical = 0.5
[simulation]
integrator = "dp45"
step = 0.002
dp45_rtol = 1e-7
max_tilt = 1.2
divergence_penalty = 2e6
[[scenarios]]
label = "calm"
[[scenarios]]
plant = "perturbed"
perturbation_factor = 1.3
gyroscopic = false
noise_variance = 4e-6
sensor_period = 0.002
wind = [1.5, -0.5, 0]
turbulence = 2
turbulence_seed = 17
seeds = [4, 5]
weight = 2.5
[[scenarios]]
label = "odd"
plant = "nominal"
drag = true
noise = true
actuator = "clipped"
rotor_time_constant = 0.004
measurement_delay = 0.01
initial_position_offset = [0.1, 0, -0.2]
initial_attitude_offset = [0.05, -0.05, 0.3]
seed = 8
)" + kBudget);
}

TEST(JobWriter, WaypointsAndTheProfileAndItsOverrides) {
  expect_round_trip(R"([controller]
kind = "wc"
[task]
traj = "T"
profile = "paper"
feedforward = "full"
waypoints = [ { t = 0.0, pos = [0, 0, 0, 0] },
              { t = 4.0, pos = [1, 0, 1, 0], acc = [0, 0.1, 0, 0] },
              { t = 8.5, pos = [1, 1, 1, 0.5], vel = [0, 0, 0.25, 0] } ]
)" + kBudget);
  for (const char* task : {"kind = \"helix\"\nprofile = \"paper\"", "kind = \"p2p\"\nyaw = \"steps\"",
                           "kind = \"p2p\"\nfeedforward = \"none\"", "kind = \"helix\"\nprofile = \"paper\"\nyaw = \"shaped\""}) {
    SCOPED_TRACE(task);
    expect_round_trip("[controller]\nkind = \"pc\"\n[task]\n" + std::string(task) + "\n" + kBudget);
  }
}

TEST(JobWriter, UncertaintySetsOfEveryDistributionKind) {
  expect_round_trip(R"([controller]
kind = "pc"
[vehicle]
m = 0.3
[[scenarios]]
plant = "perturbed"
[uncertainty]
samples = 5
seed = 12
m = { dist = "uniform", rel = 0.25 }
Ixx = { dist = "normal", rel_sd = 0.05, truncation = 2 }
b = { dist = "list", rel_values = [0.9, 1, 1.1] }
noise_variance = { dist = "uniform", rel = 0.5 }
wind_x = { dist = "uniform", range = [-1.5, 1.5] }
wind_z = { dist = "normal", mean = 0.5, sd = 0.2 }
rotor_time_constant = { dist = "uniform", range = [0.002, 0.004] }
measurement_delay = { dist = "list", values = [0.001, 0.002] }
turbulence = { dist = "uniform", range = [1, 3] }
initial_x = { dist = "uniform", range = [-0.05, 0.05] }
initial_phi = { dist = "normal", sd = 0.01 }
initial_psi = { dist = "list", values = [-0.1, 0.1] }
[objective]
aggregate = "cvar"
cvar_level = 0.8
)" + kBudget);
  for (const char* objective : {"aggregate = \"worst\"", "aggregate = \"mean_plus_std\"\nkappa = 1.5", ""}) {
    SCOPED_TRACE(objective);
    expect_round_trip("[controller]\nkind = \"pc\"\n[uncertainty]\nsamples = 3\nk1e = { dist = \"uniform\", rel = 0.5 }\n"
                      "[objective]\n" + std::string(objective) + "\n" + kBudget);
  }
}

TEST(JobWriter, ConstraintsAndValidation) {
  expect_round_trip(R"([controller]
kind = "pc"
[constraints]
theorem1 = true
theorem1_mass_range = false
epsilon1 = 0.2
epsilon3 = 0.05
max_infeasible_fraction = 0.01
max_peak_current = 12
max_tilt = 0.6
[validation]
runs = 40
seed = 99
max_infeasible_fraction = 0.05
theorem1 = false
)" + kBudget);
  expect_round_trip("[controller]\nkind = \"mc\"\n[validation]\nruns = 0\n" + kBudget);
}

TEST(JobWriter, EveryOptimizerWithEachOfItsKeys) {
  // A value other than the default for every [optimizer] key; a key missing here fails below.
  const std::map<std::string, std::string> value = {
      {"nests", "7"},         {"pa", "0.3"},         {"beta", "1.2"},          {"alpha", "0.02"},
      {"sigma0", "0.3"},      {"lambda", "8"},       {"restarts", "\"ipop\""}, {"max_restarts", "3"},
      {"tol_fun", "1e-10"},   {"tol_x", "1e-9"},     {"xtol_rel", "1e-5"},     {"ftol_rel", "1e-6"},
      {"population", "20"},   {"local_algorithm", "\"LN_BOBYQA\""}, {"crossover_probability", "0.8"},
      {"crossover_eta", "10"}, {"swap_probability", "0.25"}, {"mutation_probability", "0.1"},
      {"mutation_eta", "25"},     {"offspring", "12"},
      {"batch", "6"},         {"local_scale", "0.05"}, {"local_block", "3"}, {"survival", "\"crowding\""},
      {"global_start", "\"base\""},
  };
  for (const OptimizerEntry& e : optimizer_registry()) {
    SCOPED_TRACE(e.name);
    std::string table = "[optimizer]\nalgorithm = \"" + e.name + "\"\n";
    for (const std::string& k : e.keys) {
      ASSERT_TRUE(value.count(k)) << k;
      table += k + " = " + value.at(k) + "\n";
    }
    if (e.pareto()) {
      // A multi-objective algorithm runs in a Pareto job, which stops on counts and time only.
      const std::string pareto = "[objective]\nmode = \"pareto\"\nobjectives = [\"tracking\", \"electrical\"]\n";
      expect_round_trip("[controller]\nkind = \"pc\"\n" + pareto + table +
                        "[budget]\nmax_evaluations = 400\nwall_seconds = 30\n");
      expect_round_trip("[controller]\nkind = \"pc\"\n" + pareto + "[optimizer]\nalgorithm = \"" + e.name + "\"\n" +
                        kBudget);
      continue;
    }
    expect_round_trip("[controller]\nkind = \"pc\"\n" + table + "[budget]\nmax_evaluations = 400\nwall_seconds = 30\n"
                      "target_cost = -1.5\nstagnation_generations = 4\nstagnation_tolerance = 1e-6\n");
    // The bare algorithm, its keys at their defaults.
    expect_round_trip("[controller]\nkind = \"pc\"\n[optimizer]\nalgorithm = \"" + e.name + "\"\n" + kBudget);
  }
}

TEST(JobWriter, TheSearchSpaceFromFreeGainsFactorScaleAndBounds) {
  const fs::path gains = testing::source_path("data/gains/untuned");
  expect_round_trip(R"([controller]
kind = "wc"
base_gains = "wc.json"
free = ["kp_phi", "kpx", "kdx", "kp_psi"]
bounds_factor = 4
scale = "linear"
[controller.bounds]
kpx = [0, 3]
)" + kBudget, gains);
  expect_round_trip(R"([controller]
kind = "pc"
free = ["kd_z", "kp_x"]
bounds_factor = 3
[controller.bounds]
kp_x = [0, 3.5]
kd_z = [0.5, 9]
)" + kBudget);
  expect_round_trip("[controller]\nkind = \"mc\"\nbounds_factor = 1.5\n" + kBudget);
}

TEST(JobWriter, RefusesWhatNoJobFileCanSay) {
  const JobSpec ok = parse_job_text("[controller]\nkind = \"pc\"\n[[scenarios]]\n[[scenarios]]\nplant = \"perturbed\"\n" + kBudget,
                                    "job.toml", ".");
  JobSpec j = ok;
  j.scenarios[1].scenario.vehicle.m = 0.5;
  EXPECT_THAT(refusal(j), HasSubstr("job_toml: scenarios: scenario 'perturbed' has vehicle.m = 0.5, scenario "
                                    "'nominal' vehicle.m = 0.285; the scenarios of a job file share [vehicle]"));
  j = ok;
  j.aggregate.alpha = 0.5;  // aggregate = "mean"
  EXPECT_THAT(refusal(j), HasSubstr("objective.cvar_level: is 0.5, which a job file cannot say: applies to aggregate = \"cvar\" only"));
  j = ok;
  j.scenarios[0].scenario.noise.variance = 1e-4;  // noise is off on the nominal plant
  EXPECT_THAT(refusal(j), HasSubstr("scenarios.noise_variance: is 1e-04, which a job file cannot say"));
  j = ok;
  j.base_gains.values[0] *= 2.0;
  EXPECT_THAT(refusal(j), HasSubstr("controller.base_gains: \"paper\", but the base gains are not the paper's"));
  j = ok;
  j.optimizer.cuckoo.nests = 7;  // algorithm = "auto"
  EXPECT_THAT(refusal(j), HasSubstr("optimizer: nests = 7 is not read by auto"));
  j = ok;
  j.space.scales[0] = Scale::Linear;
  EXPECT_THAT(refusal(j), HasSubstr("controller.scale: the free gains' scales cannot come from one `scale`"));
  j = ok;
  j.budget.wall_seconds = std::numeric_limits<double>::infinity();
  EXPECT_THAT(refusal(j), HasSubstr("budget.wall_seconds: inf is not finite"));
  j = ok;
  std::swap(j.scenarios[0], j.scenarios[1]);
  EXPECT_EQ(refusal(j), "") << "the order of the scenarios is the file's";
}

}  // namespace
}  // namespace quadtune
