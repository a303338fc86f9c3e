#include "app/simulate_px4.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "app/command_registry.hpp"
#include "core/gain_set.hpp"
#include "core/px4/airframe.hpp"
#include "core/px4/px4_gains.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/parameters.hpp"
#include "core/px4/params_file.hpp"
#include "core/px4/px4_report.hpp"
#include "core/px4/px4_run.hpp"
#include "tuner/jobs/airframe_table.hpp"
#include "tuner/jobs/job_error.hpp"

namespace quadtune::app {
namespace {

px4::Airframe airframe_from_flag(const std::string& value) {
  if (const auto preset = px4::airframe_preset(value)) return *preset;
  if (!std::filesystem::exists(value))
    throw UsageError("--airframe = " + value + ": expected a preset (" + px4::airframe_preset_names() +
                     ") or a TOML file with an [airframe] table");
  toml::table t;
  try {
    t = toml::parse_file(value);
  } catch (const toml::parse_error& e) {
    throw UsageError(value + ": not TOML: " + std::string(e.description()));
  }
  const toml::table* a = t["airframe"].as_table();
  if (!a) throw UsageError(value + ": no [airframe] table in it");
  try {
    return read_airframe_table(*a, "airframe", value);
  } catch (const JobError& e) {
    throw UsageError(e.what());
  }
}

}  // namespace

int run_px4_simulate(const Px4SimulateFlags& f) {
  for (const std::string& flag : f.foreign_flags)
    throw UsageError(flag + " does not apply to --controller px4: its tasks are px4-hover, px4-step, px4-p2p "
                            "and px4-helix, with references of their own (docs/px4.md#tasks)");
  const std::optional<px4::Task> task = px4::parse_task(f.task);
  if (!task) throw UsageError("--task = " + f.task + ": expected px4-hover, px4-step, px4-p2p or px4-helix with --controller px4");
  const px4::Airframe airframe = airframe_from_flag(f.airframe);

  // PX4's defaults, the x500's boot values, then the file: a vehicle's own file sets them all.
  px4::ParamSet params = px4::x500_params();
  int params_set = 0;
  std::size_t unknown = 0;
  if (!f.gains_file.empty() && std::filesystem::path(f.gains_file).extension() != ".params") {
    // A px4 gain set: a tuning run's best.json or an exported JSON.
    GainSet g;
    try {
      g = read_gain_set(f.gains_file);
    } catch (const GainSetError& e) {
      throw UsageError(e.what());
    }
    if (g.controller != ControllerKind::PX4)
      throw UsageError(f.gains_file + ": gains are for controller " + std::string(controller_kind_name(g.controller)) +
                       ", but --controller = px4");
    params = px4::params_of(g);
    params_set = static_cast<int>(g.names.size());
  } else if (!f.gains_file.empty()) {
    px4::ParamsFile file;
    try {
      file = px4::read_params_file(f.gains_file);
    } catch (const std::exception& e) {
      throw UsageError(e.what());
    }
    for (const std::string& w : file.warnings) std::cerr << "quadtune simulate: warning: " << w << "\n";
    if (!file.unknown.empty()) {
      std::cerr << "quadtune simulate: " << f.gains_file << ": " << file.unknown.size()
                << " parameters the px4 controller does not read were ignored"
                << (f.verbose ? ":" : " (--verbose lists them)") << "\n";
      if (f.verbose)
        for (const std::string& n : file.unknown) std::cerr << "  " << n << "\n";
    }
    params.merge(file.params);
    params_set = file.params_set;
    unknown = file.unknown.size();
  }

  px4::RunOptions o;
  o.task = *task;
  o.duration = f.duration;
  if (f.duration < 0.0 || !std::isfinite(f.duration))
    throw UsageError("--duration = " + std::to_string(f.duration) + ": must be > 0 (0: the task's default)");
  const double step_us = f.step * 1e6;
  if (!(f.step > 0.0) || std::fabs(step_us - std::round(step_us)) > 1e-6)
    throw UsageError("--step = " + std::to_string(f.step) + ": must be a positive whole number of microseconds");
  o.step_us = static_cast<int>(std::lround(step_us));
  if (!f.wind.empty()) {
    if (f.wind.size() != 3) throw UsageError("--wind: expected three numbers vx vy vz [m/s], NED");
    o.wind_ned = Eigen::Vector3d(f.wind[0], f.wind[1], f.wind[2]);
  }
  if (!(f.turbulence >= 0.0) || !std::isfinite(f.turbulence))
    throw UsageError("--turbulence = " + std::to_string(f.turbulence) + ": must be finite and >= 0 (Dryden W20 [m/s])");
  if (f.turbulence_seed_given && !(f.turbulence > 0.0))
    throw UsageError("--turbulence-seed = " + std::to_string(f.turbulence_seed) + ": expected --turbulence W20 > 0 with it");
  if (f.turbulence > 0.0 && f.drag == "off")
    throw UsageError("--turbulence = " + std::to_string(f.turbulence) +
                     ": the gusts act only through rotor drag; drop --drag off or the turbulence");
  o.turbulence_w20 = f.turbulence;
  o.turbulence_seed = f.turbulence_seed;
  if (f.delay < 0.0) throw UsageError("--delay = " + std::to_string(f.delay) + ": must be >= 0");
  o.delay = f.delay;
  if (f.drag != "on" && f.drag != "off") throw UsageError("--drag = " + f.drag + ": expected on or off");
  o.rotor_drag = f.drag == "on";
  if (f.hover == "auto") o.hover = px4::HoverThrust::automatic;
  else if (f.hover == "trim") o.hover = px4::HoverThrust::trim;
  else if (f.hover == "param") o.hover = px4::HoverThrust::param;
  else throw UsageError("--hover-thrust = " + f.hover + ": expected auto, trim or param");
  o.quantize_esc = f.quantize_esc;

  px4::CascadeSettings settings;
  std::vector<px4::Px4Sample> rows;
  px4::Px4Metrics m;
  try {
    settings = px4::cascade_settings(params, o.step_us);
    m = px4::simulate_px4(airframe, settings, o,
                          f.csv_file.empty() ? std::function<void(const px4::Px4Sample&)>{}
                                             : [&](const px4::Px4Sample& s) { rows.push_back(s); },
                          std::max(1, static_cast<int>(std::lround(0.01 / f.step))));
  } catch (const px4::SettingsError& e) {
    throw UsageError((f.gains_file.empty() ? std::string("parameters") : f.gains_file) + ": " + e.what());
  }
  if (!f.csv_file.empty()) px4::write_px4_csv(f.csv_file, rows);
  const double T = f.duration > 0.0 ? f.duration : px4::default_duration(*task);
  if (f.json) {
    nlohmann::json j;
    j["controller"] = "px4";
    j["params_file"] = f.gains_file.empty() ? nlohmann::json(nullptr) : nlohmann::json(f.gains_file);
    j["params_set"] = params_set;
    j["params_unknown"] = unknown;
    j["airframe"] = f.airframe;
    j["task"] = px4::task_name(*task);
    j["T"] = T;
    j["h"] = o.step_us * 1e-6;
    j["rotor_drag"] = o.rotor_drag;
    j["quantize_esc"] = o.quantize_esc;
    j["wind_ned"] = {o.wind_ned.x(), o.wind_ned.y(), o.wind_ned.z()};
    j["delay"] = o.delay;
    j["turbulence"] = o.turbulence_w20;
    if (o.turbulence_w20 > 0.0) j["turbulence_seed"] = o.turbulence_seed;
    const double gyro = settings.gyro_hz;
    j["rates_hz"] = {{"gyro", gyro},
                     {"rate", gyro / settings.rate_divider},
                     {"attitude", gyro / settings.attitude_divider},
                     {"position", 1e6 / settings.position_period_us}};
    const bool trim = o.hover == px4::HoverThrust::trim ||
                      (o.hover == px4::HoverThrust::automatic && settings.use_hover_estimate);
    j["hover_mode"] = trim ? "trim" : "param";
    j.update(px4::metrics_to_json(m));
    std::cout << j.dump(2) << "\n";
  } else {
    std::cout << "quadtune simulate: px4 on " << px4::task_name(*task) << " (" << f.airframe << ", "
              << (f.gains_file.empty() ? std::string("x500 default parameters") : f.gains_file) << ", T " << T
              << " s, h " << o.step_us << " us)\n"
              << px4::metrics_to_text(m);
    if (!f.csv_file.empty()) std::cout << "time series   " << f.csv_file << "\n";
  }
  return 0;
}

}  // namespace quadtune::app
