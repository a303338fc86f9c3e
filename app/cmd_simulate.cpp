// quadtune simulate: one closed-loop run, scored by the paper's cost.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "app/command_registry.hpp"
#include "app/job_loading.hpp"
#include "app/flag_errors.hpp"
#include "app/scenario_flags.hpp"
#include "app/simulate_px4.hpp"
#include "core/px4/px4_gains.hpp"
#include "core/px4/px4_report.hpp"
#include "core/controllers/controller_kind.hpp"
#include "core/enums.hpp"
#include "core/format.hpp"
#include "core/gain_set.hpp"
#include "core/run_summary.hpp"
#include "core/simulation.hpp"
#include "core/time_series.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/robust/validation.hpp"

namespace quadtune::app {
namespace {

struct SimulateFlags {
  std::string controller = "pc";
  std::string gains_file;
  std::string csv_file;
  bool json = false;
  ScenarioFlags scenario;
  // One run of a job's validation set (docs/jobs.md#validation): the scenario and the sample
  // come from the job, not from the scenario flags.
  std::string job_file;
  long validation_run = 0;
  long validation_runs = 0;
  std::uint64_t validation_seed = 0;
  bool run_given = false, runs_given = false, seed_given = false, controller_given = false;
  std::vector<std::string> scenario_flags_given;
  // --controller px4 (app/simulate_px4.hpp): the flags only it reads.
  Px4SimulateFlags px4;
  bool px4_flags_given = false;
};

/// The px4 run from the shared flags: --task, --wind, --delay, --drag, --step, --turbulence and
/// --turbulence-seed mean the same there; the paper model's other scenario flags are refused.
int run_px4(const SimulateFlags& f) {
  Px4SimulateFlags p = f.px4;
  p.gains_file = f.gains_file;
  p.json = f.json;
  p.csv_file = f.csv_file;
  for (const std::string& flag : f.scenario_flags_given) {
    if (flag == "--task") p.task = f.scenario.task;
    else if (flag == "--wind") p.wind = f.scenario.wind;
    else if (flag == "--delay") p.delay = f.scenario.delay;
    else if (flag == "--drag") p.drag = f.scenario.drag;
    else if (flag == "--step") p.step = f.scenario.step;
    else if (flag == "--turbulence") p.turbulence = f.scenario.turbulence;
    else if (flag == "--turbulence-seed") {
      p.turbulence_seed = f.scenario.turbulence_seed;
      p.turbulence_seed_given = true;
    }
    else if (flag == "--airframe" || flag == "--duration" || flag == "--hover-thrust" || flag == "--quantize-esc" ||
             flag == "--verbose")
      continue;
    else p.foreign_flags.push_back(flag);
  }
  return run_px4_simulate(p);
}

GainSet read_gains_or_usage_error(const std::string& file, ControllerKind kind,
                                  const std::string& expected_from) {
  GainSet gains;
  try {
    gains = read_gain_set(file);
  } catch (const GainSetError& e) {
    throw UsageError(e.what());
  }
  if (gains.controller != kind)
    throw UsageError(file + ": gains are for controller " +
                     std::string(controller_kind_name(gains.controller)) + ", but " + expected_from);
  return gains;
}

/// Run I of a px4 job's validation set: its drawn airframe, wind and delay, with the gains.
int run_px4_validation_case(const SimulateFlags& f, const JobSpec& job, const GainSet& gains, const CaseSet& cs,
                            std::size_t i, long runs) {
  const Px4Case& c = *cs.cases()[i].px4;
  px4::CascadeSettings settings;
  try {
    settings = px4::cascade_settings(px4::params_of(gains), c.run.step_us);
  } catch (const std::exception& e) {
    throw UsageError((f.gains_file.empty() ? std::string("x500 defaults") : f.gains_file) + ": " + e.what());
  }
  std::vector<px4::Px4Sample> rows;
  const px4::Px4Metrics m = px4::simulate_px4(
      c.airframe, settings, c.run,
      f.csv_file.empty() ? std::function<void(const px4::Px4Sample&)>{} : [&](const px4::Px4Sample& s) { rows.push_back(s); },
      std::max(1, 10000 / c.run.step_us));
  if (!f.csv_file.empty()) px4::write_px4_csv(f.csv_file, rows);
  nlohmann::json drawn = nlohmann::json::object();
  for (const UncertainParameter& p : job.uncertainty.parameters) {
    const UncertainTarget& t = *p.target;
    if (t.airframe) drawn[t.key] = c.airframe.*t.airframe;
    else if (t.field == SampleField::WindX) drawn[t.key] = c.run.wind_ned.x();
    else if (t.field == SampleField::WindY) drawn[t.key] = c.run.wind_ned.y();
    else if (t.field == SampleField::WindZ) drawn[t.key] = c.run.wind_ned.z();
    else if (t.field == SampleField::MeasurementDelay) drawn[t.key] = c.run.delay;
    else if (t.field == SampleField::Turbulence) drawn[t.key] = c.run.turbulence_w20;
    else if (t.field == SampleField::RotorPosition) {
      const auto [rotor, axis] = rotor_position_of(t);
      drawn[t.key] = c.airframe.rotors[static_cast<std::size_t>(rotor)].position[axis];
    }
  }
  if (job.uncertainty.draws(SampleField::Turbulence)) drawn["turbulence_seed"] = c.run.turbulence_seed;
  if (f.json) {
    nlohmann::json j;
    j["controller"] = "px4";
    j["gains"] = f.gains_file.empty() ? std::string("x500 defaults") : f.gains_file;
    j["job"] = job.name;
    j["job_file"] = f.job_file;
    j["label"] = cs.labels()[i];
    j["task"] = px4::task_name(c.run.task);
    j["validation_run"] = f.validation_run;
    j["validation_runs"] = runs;
    j["drawn"] = drawn;
    j["wind_ned"] = {c.run.wind_ned.x(), c.run.wind_ned.y(), c.run.wind_ned.z()};
    j["delay"] = c.run.delay;
    j.update(px4::metrics_to_json(m));
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "quadtune simulate: validation run " << f.validation_run << " of " << runs << " of job " << job.name
              << " (" << cs.labels()[i] << ")\n  drawn " << drawn.dump() << "\n"
              << px4::metrics_to_text(m);
  }
  return 0;
}

/// Rebuilds run I of the job's validation set exactly (the same CaseSet as `validate`) and
/// simulates it.
int run_validation_case(const SimulateFlags& f) {
  if (!f.scenario_flags_given.empty())
    throw UsageError(f.scenario_flags_given.front() +
                     " cannot be combined with --job: the run's scenario comes from the job");
  if (!f.run_given)
    throw UsageError("--job needs --validation-run I: the run of the job's validation set to simulate");
  const JobFile jf = load_job_or_usage_error(f.job_file);
  const JobSpec& job = jf.spec;
  const std::string kind_name(controller_kind_name(job.controller));
  if (f.controller_given && controller_kind_table().parse(f.controller) != job.controller)
    throw UsageError("--controller = " + f.controller + ": job " + f.job_file + " tunes " + kind_name);
  const GainSet gains = f.gains_file.empty()
                            ? paper_gains(job.controller)
                            : read_gains_or_usage_error(f.gains_file, job.controller,
                                                        "job " + f.job_file + " tunes " + kind_name);
  const long runs = f.runs_given ? f.validation_runs : job.validation.runs;
  if (runs < 1)
    throw UsageError("--validation-runs = " + std::to_string(runs) + ": expected at least 1");
  if (f.validation_run < 1 || f.validation_run > runs)
    throw UsageError("--validation-run = " + std::to_string(f.validation_run) +
                     ": expected a run between 1 and " + std::to_string(runs));
  const std::uint64_t seed = f.seed_given ? f.validation_seed : validation_seed(job);

  const CaseSet cs = CaseSet::for_validation(job, static_cast<std::size_t>(runs), seed);
  const auto i = static_cast<std::size_t>(f.validation_run - 1);
  const ScenarioCase& c = cs.cases()[i];
  if (c.px4) return run_px4_validation_case(f, job, gains, cs, i, runs);
  const Scenario& s = cs.scenarios()[cs.scenario_of(i)];
  std::optional<AnyController> controller;
  try {
    controller = make_controller(gains, ControllerContext{c.setup->nominal, c.setup->controller});
  } catch (const std::invalid_argument& e) {
    throw UsageError((f.gains_file.empty() ? std::string("paper gains") : f.gains_file) + ": " + e.what());
  }
  TimeSeries series;
  const RunSummary r = simulate(*c.setup, c.sample, *controller, f.csv_file.empty() ? nullptr : &series);
  if (!f.csv_file.empty()) write_time_series_csv(f.csv_file, series.samples());
  if (f.json) {
    nlohmann::json j = scenario_to_json(s);
    j["controller"] = kind_name;
    j["gains"] = f.gains_file.empty() ? std::string("paper") : f.gains_file;
    j["job"] = job.name;
    j["job_file"] = f.job_file;
    j["label"] = cs.labels()[i];
    j["validation_run"] = f.validation_run;
    j["validation_runs"] = runs;
    j["validation_seed"] = seed;
    j["noise_seed"] = c.sample.noise_seed;
    // What this run drew from [uncertainty] (the scenario above is the one it was drawn on).
    if (!job.uncertainty.empty()) {
      nlohmann::json drawn = nlohmann::json::object();
      for (const UncertainParameter& p : job.uncertainty.parameters)
        drawn[p.target->key] = sample_field(c.sample, *p.target);
      if (job.uncertainty.draws(SampleField::Turbulence)) drawn["turbulence_seed"] = c.sample.turbulence_seed;
      j["drawn"] = drawn;
    }
    j.update(summary_to_json(r));
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "quadtune simulate: " << kind_name << ", validation run " << f.validation_run
              << " of " << runs << " (seed " << seed << ") of job " << job.name << ": "
              << cs.labels()[i] << "\n  " << task_kind_name(s.task.kind) << "-"
              << traj_mode_name(s.task.traj) << ", " << plant_case_name(s.plant) << " (yaw "
              << yaw_mode_name(s.task.yaw) << ", feed-forward " << feedforward_name(s.feedforward)
              << ", actuator " << actuator_name(s.actuator) << ", noise seed " << c.sample.noise_seed
              << ")\n";
    if (!job.uncertainty.empty()) {
      std::cout << "  drawn";
      const char* sep = " ";
      for (const UncertainParameter& p : job.uncertainty.parameters) {
        std::cout << sep << p.target->key << " = " << format_number(sample_field(c.sample, *p.target));
        sep = ", ";
      }
      if (job.uncertainty.draws(SampleField::Turbulence))
        std::cout << ", turbulence_seed = " << c.sample.turbulence_seed;
      std::cout << "\n";
    }
    std::cout << summary_to_text(r);
    if (!f.csv_file.empty()) std::cout << "time series   " << f.csv_file << "\n";
  }
  return 0;
}

int run_simulate(const SimulateFlags& f) {
  if (f.controller == "px4" && f.job_file.empty()) return run_px4(f);
  if (f.px4_flags_given)
    throw UsageError("--airframe, --duration, --hover-thrust, --quantize-esc and --verbose need --controller px4");
  if (!f.job_file.empty()) return run_validation_case(f);
  if (f.run_given || f.runs_given || f.seed_given)
    throw UsageError("--validation-run, --validation-runs and --validation-seed need --job JOB.toml");
  const std::optional<ControllerKind> kind = parse_flag("--controller", f.controller, controller_kind_table());
  Scenario s = f.scenario.resolve();
  const GainSet gains = f.gains_file.empty()
                            ? paper_gains(*kind)
                            : read_gains_or_usage_error(f.gains_file, *kind,
                                                        "--controller = " + f.controller);
  TimeSeries series;
  const RunSummary r = simulate(s, gains, f.csv_file.empty() ? nullptr : &series);
  if (!f.csv_file.empty()) write_time_series_csv(f.csv_file, series.samples());
  if (f.json) {
    nlohmann::json j = scenario_to_json(s);
    j["controller"] = controller_kind_name(*kind);
    j["gains"] = f.gains_file.empty() ? std::string("paper") : f.gains_file;
    j.update(summary_to_json(r));
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "quadtune simulate: " << controller_kind_name(*kind) << " on "
              << task_kind_name(s.task.kind) << "-" << traj_mode_name(s.task.traj) << ", "
              << plant_case_name(s.plant) << " (yaw " << yaw_mode_name(s.task.yaw)
              << ", feed-forward " << feedforward_name(s.feedforward) << ", actuator "
              << actuator_name(s.actuator) << ", seed " << s.seed << ")\n"
              << summary_to_text(r);
    if (!f.csv_file.empty()) std::cout << "time series   " << f.csv_file << "\n";
  }
  return 0;
}

CommandRegistrar register_simulate(20, [](Command& root, int& exit_code) {
  auto flags = std::make_shared<SimulateFlags>();
  Command* cmd = root.add_subcommand(
      "simulate", "Run one closed-loop simulation and print its cost and errors");
  cmd->add_option("--controller", flags->controller, "pc | wc | mc | sc | px4 (PX4 v1.16.2's cascade, docs/px4.md)")
      ->capture_default_str();
  cmd->add_option("--gains", flags->gains_file,
                  "gain-set JSON (data/gains/...; default: the paper's published gains); with --controller px4 a "
                  "QGroundControl .params file (default: the x500's PX4 parameters)");
  cmd->add_option("--airframe", flags->px4.airframe,
                  "px4: the airframe flown, a preset (quadtune airframes) or a TOML file with an [airframe] table")
      ->capture_default_str();
  cmd->add_option("--duration", flags->px4.duration, "px4: run length [s] (default: the task's)");
  cmd->add_option("--hover-thrust", flags->px4.hover,
                  "px4: auto (MPC_USE_HTE decides) | trim (the true vehicle's) | param (MPC_THR_HOVER)")
      ->capture_default_str();
  cmd->add_flag("--quantize-esc", flags->px4.quantize_esc, "px4: round speed commands to integers as gz's bridge does");
  cmd->add_flag("--verbose", flags->px4.verbose, "px4: list the parameters of --gains that are not read");
  flags->scenario.add_to(cmd);
  cmd->add_option("--csv", flags->csv_file, "write the full time series to this CSV file");
  cmd->add_flag("--json", flags->json, "print exactly one JSON object on stdout");
  cmd->add_option("--job", flags->job_file,
                  "with --validation-run: simulate one run of this job's validation set "
                  "(docs/jobs.md#validation; the scenario flags do not apply)");
  cmd->add_option("--validation-run", flags->validation_run,
                  "the run to rebuild, 1..N, as `validate` numbers and lists them");
  cmd->add_option("--validation-runs", flags->validation_runs,
                  "N, the size of the validation set (default: the job's [validation] runs)");
  cmd->add_option("--validation-seed", flags->validation_seed,
                  "its seed (default: [validation] seed, else the uncertainty seed + 1)");
  cmd->callback([flags, cmd, &exit_code] {
    flags->runs_given = cmd->count("--validation-runs") > 0;
    flags->seed_given = cmd->count("--validation-seed") > 0;
    flags->controller_given = cmd->count("--controller") > 0;
    flags->run_given = cmd->count("--validation-run") > 0;
    // Every other option given is a scenario flag, which --job replaces.
    flags->scenario_flags_given.clear();
    flags->px4_flags_given = false;
    for (const GivenOption& opt : cmd->given_options()) {
      const std::string& name = opt.name;
      if (name.starts_with("--validation") || name == "--controller" || name == "--gains" ||
          name == "--csv" || name == "--json" || name == "--job")
        continue;
      if (name == "--airframe" || name == "--duration" || name == "--hover-thrust" || name == "--quantize-esc" ||
          name == "--verbose") {
        flags->px4_flags_given = true;
        continue;
      }
      flags->scenario_flags_given.push_back(name);
    }
    exit_code = run_simulate(*flags);
  });
});

}  // namespace
}  // namespace quadtune::app
