#include "tuner/jobs/px4_job.hpp"

#include <cmath>
#include <string>

#include <toml++/toml.h>

#include "core/format.hpp"
#include "core/join.hpp"
#include "core/px4/tasks.hpp"
#include "tuner/jobs/airframe_table.hpp"
#include "tuner/jobs/distribution_table.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/table_reader.hpp"

namespace quadtune {

namespace {

Px4Scenario read_px4_scenario(TableReader r) {
  Px4Scenario s;
  const auto task_name = r.string("task");
  if (!task_name) r.fail(r.peek("task"), "task", "missing; expected px4-hover, px4-step, px4-p2p or px4-helix");
  const auto task = px4::parse_task(*task_name);
  if (!task)
    r.fail(r.get("task"), "task",
           "\"" + *task_name + "\" is not a px4 task; expected px4-hover, px4-step, px4-p2p or px4-helix");
  s.run.task = *task;
  s.label = r.string("label").value_or(std::string(px4::task_name(*task)));
  s.weight = r.number("weight", 1.0);
  if (!(s.weight > 0.0) || !std::isfinite(s.weight))
    r.fail(r.get("weight"), "weight", format_number(s.weight) + ": must be finite and > 0");
  s.run.duration = r.number("duration", 0.0);
  if (r.has("duration") && !(s.run.duration > 0.0 && std::isfinite(s.run.duration)))
    r.fail(r.get("duration"), "duration", format_number(s.run.duration) + ": must be finite and > 0 [s]");
  const double step = r.number("step", 0.0005);
  const double step_us = step * 1e6;
  if (!(step > 0.0) || std::fabs(step_us - std::round(step_us)) > 1e-6)
    r.fail(r.get("step"), "step", format_number(step) + ": must be a positive whole number of microseconds [s]");
  s.run.step_us = static_cast<int>(std::lround(step_us));
  if (const toml::array* w = r.array("wind")) {
    if (w->size() != 3) r.fail(r.get("wind"), "wind", "expected [north, east, down], three numbers [m/s]");
    for (std::size_t i = 0; i < 3; ++i) {
      if (!(*w)[i].is_number()) r.fail(&(*w)[i], "wind", "expected numbers [m/s]");
      s.run.wind_ned[static_cast<Eigen::Index>(i)] = (*w)[i].value<double>().value();
    }
  }
  s.run.delay = r.number("measurement_delay", 0.0);
  const double n = s.run.delay / (s.run.step_us * 1e-6);
  if (!(s.run.delay >= 0.0) || std::fabs(n - std::round(n)) > 1e-6)
    r.fail(r.get("measurement_delay"), "measurement_delay",
           format_number(s.run.delay) + ": must be >= 0 and a whole number of plant steps of " +
               format_number(s.run.step_us * 1e-6) + " s");
  s.run.turbulence_w20 = r.number("turbulence", 0.0);
  if (!(s.run.turbulence_w20 >= 0.0) || !std::isfinite(s.run.turbulence_w20))
    r.fail(r.get("turbulence"), "turbulence",
           format_number(s.run.turbulence_w20) + ": must be finite and >= 0 (Dryden W20 [m/s]; 0: no gusts)");
  if (const auto seed = r.integer("turbulence_seed")) {
    if (*seed < 0) r.fail(r.get("turbulence_seed"), "turbulence_seed", std::to_string(*seed) + ": must be >= 0");
    if (!(s.run.turbulence_w20 > 0.0))
      r.fail(r.get("turbulence_seed"), "turbulence_seed", "seeds the gusts; set turbulence = W20 > 0 with it");
    s.run.turbulence_seed = static_cast<std::uint64_t>(*seed);
  }
  s.run.rotor_drag = r.boolean("rotor_drag").value_or(true);
  if (!s.run.rotor_drag && s.run.wind_ned.norm() > 0.0)
    r.fail(r.get("wind"), "wind", "the wind acts only through rotor drag, which this scenario turns off");
  if (!s.run.rotor_drag && s.run.turbulence_w20 > 0.0)
    r.fail(r.get("turbulence"), "turbulence", "the gusts act only through rotor drag, which this scenario turns off");
  s.run.quantize_esc = r.boolean("quantize_esc").value_or(false);
  if (const auto h = r.string("hover_thrust")) {
    if (*h == "auto") s.run.hover = px4::HoverThrust::automatic;
    else if (*h == "trim") s.run.hover = px4::HoverThrust::trim;
    else if (*h == "param") s.run.hover = px4::HoverThrust::param;
    else r.fail(r.get("hover_thrust"), "hover_thrust", "\"" + *h + "\": expected \"auto\", \"trim\" or \"param\"");
  }
  r.reject_unknown();
  return s;
}

double px4_nominal(const UncertainTarget& t, const Px4Job& job) {
  if (t.airframe) return job.airframe.*t.airframe;
  if (t.field == SampleField::RotorPosition) {
    const auto [rotor, axis] = rotor_position_of(t);
    return job.airframe.rotors[static_cast<std::size_t>(rotor)].position[axis];
  }
  return 0.0;  // wind, turbulence and delay: absolute spreads only
}

void read_px4_uncertainty(TableReader r, const Px4Job& px4, UncertaintySet& u) {
  read_fields(r, uncertainty_schema(), u);
  std::vector<std::string> keys;
  for (const UncertainTarget& t : px4_uncertain_targets()) {
    keys.push_back(t.key);
    if (!r.has(t.key)) continue;
    u.parameters.push_back(read_distribution(r, t.key, t, px4_nominal(t, px4)));
  }
  for (const UncertainParameter& p : u.parameters) {
    const std::string k = p.target->key;
    if (k.rfind("wind_", 0) == 0 || k == "turbulence")
      for (const Px4Scenario& s : px4.scenarios)
        if (!s.run.rotor_drag)
          throw JobError(r.where(r.peek(k)) + ": uncertainty." + k + ": the wind acts only through rotor drag, which scenario '" +
                         s.label + "' turns off");
    if (k == "turbulence" && p.distribution.lower() < 0.0)
      throw JobError(r.where(r.peek(k)) + ": uncertainty." + k + ": reaches " + format_number(p.distribution.lower()) +
                     " m/s; a W20 is >= 0");
    if (k == "measurement_delay" && p.distribution.lower() < 0.0)
      throw JobError(r.where(r.peek(k)) + ": uncertainty." + k + ": reaches " + format_number(p.distribution.lower()) +
                     " s; a delay is >= 0");
  }
  r.reject_unknown("samples, seed, sampling and the keys of a px4 job: " + join(keys));
}

}  // namespace

void read_px4_job_tables(TableReader& root, JobSpec& job) {
  const std::string& origin = root.origin();
  for (const char* paper : {"vehicle", "task", "cost", "simulation"})
    if (root.has(paper))
      root.fail(root.get(paper), paper,
                std::string("belongs to the paper's vehicle and controllers; a px4 job describes its vehicle in ") +
                    "[airframe] and its runs in [[scenarios]] (docs/px4.md#tuning-jobs)");
  Px4Job px4;
  if (const toml::table* t = root.table("airframe")) {
    TableReader a(*t, "airframe", origin);
    px4.airframe = read_airframe_table(a);
  } else {
    px4.airframe = *px4::airframe_preset("x500");
  }
  if (const toml::array* a = root.array("scenarios")) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& n = (*a)[i];
      if (!n.is_table()) root.fail(&n, "scenarios", "expected [[scenarios]] tables");
      px4.scenarios.push_back(read_px4_scenario(TableReader(*n.as_table(), "scenarios[" + std::to_string(i) + "]", origin)));
    }
  } else {
    for (px4::Task t : px4::all_tasks()) {
      Px4Scenario s;
      s.label = std::string(px4::task_name(t));
      s.run.task = t;
      px4.scenarios.push_back(s);
    }
  }
  for (const Px4Scenario& s : px4.scenarios)
    if (s.run.step_us != px4.scenarios.front().run.step_us)
      throw JobError(origin + ": scenarios: every px4 scenario of a job flies the same plant step (scenario '" +
                     s.label + "' differs from '" + px4.scenarios.front().label + "')");
  // Each px4 scenario has a carrier entry (same label and weight) for the job's other readers.
  job.scenarios.clear();
  for (const Px4Scenario& s : px4.scenarios) job.scenarios.push_back({s.label, Scenario{}, s.weight});
  if (const toml::table* t = root.table("uncertainty"))
    read_px4_uncertainty(TableReader(*t, "uncertainty", origin), px4, job.uncertainty);
  job.px4 = std::move(px4);
}

}  // namespace quadtune
