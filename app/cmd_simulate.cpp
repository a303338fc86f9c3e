// quadtune simulate: one closed-loop run, scored by the paper's cost.
#include <filesystem>
#include <iostream>

#include "app/command_registry.hpp"
#include "app/scenario_flags.hpp"
#include "core/controllers/controller_kind.hpp"
#include "core/gain_set.hpp"
#include "core/run_summary.hpp"
#include "core/simulation.hpp"
#include "core/time_series.hpp"

namespace quadtune::app {
namespace {

struct SimulateFlags {
  std::string controller = "pc";
  std::string gains_file;
  std::string csv_file;
  bool json = false;
  ScenarioFlags scenario;
};

int run_simulate(const SimulateFlags& f) {
  const auto kind = parse_controller_kind(f.controller);
  if (!kind) throw UsageError("--controller = " + f.controller + ": expected pc, wc, mc or sc");
  Scenario s = f.scenario.resolve();
  GainSet gains;
  if (f.gains_file.empty()) {
    gains = paper_gains(*kind);
  } else {
    try {
      gains = read_gain_set(f.gains_file);
    } catch (const GainSetError& e) {
      throw UsageError(e.what());
    }
    if (gains.controller != *kind)
      throw UsageError(f.gains_file + ": gains are for controller " +
                       std::string(controller_kind_name(gains.controller)) + ", but --controller = " +
                       f.controller);
  }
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

CommandRegistrar reg(20, [](CLI::App& root, int& exit_code) {
  auto flags = std::make_shared<SimulateFlags>();
  CLI::App* cmd = root.add_subcommand(
      "simulate", "Run one closed-loop simulation and print its cost and errors");
  cmd->add_option("--controller", flags->controller, "pc | wc | mc | sc")->capture_default_str();
  cmd->add_option("--gains", flags->gains_file,
                  "gain-set JSON (data/gains/...; default: the paper's published gains)");
  flags->scenario.add_to(cmd);
  cmd->add_option("--csv", flags->csv_file, "write the full time series to this CSV file");
  cmd->add_flag("--json", flags->json, "print exactly one JSON object on stdout");
  cmd->callback([flags, &exit_code] { exit_code = run_simulate(*flags); });
});

}  // namespace
}  // namespace quadtune::app
