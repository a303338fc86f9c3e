#include "tuner/jobs/job.hpp"
#include "tuner/jobs/distribution_table.hpp"
#include "tuner/jobs/px4_job.hpp"
#include "core/px4/px4_gains.hpp"
#include "core/px4/cascade_settings.hpp"
#include "core/px4/params_file.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "core/enums.hpp"
#include "core/format.hpp"
#include "core/join.hpp"
#include "core/scenario_schema.hpp"
#include "core/schema.hpp"
#include "tuner/jobs/job_schema.hpp"
#include "tuner/jobs/table_reader.hpp"

namespace quadtune {

namespace {

/// An enum key read through its table: names ignore case; a bad name lists the valid ones.
template <class E>
std::optional<E> parse_enum(TableReader& r, const std::string& k, const EnumTable<E>& table) {
  const auto s = r.string(k);
  if (!s) return std::nullopt;
  auto v = table.parse(*s);
  if (!v) r.fail(r.get(k), k, "\"" + *s + "\" is not valid; expected " + table.expected());
  return v;
}

/// [task], [cost], [simulation] fill a template scenario that each [[scenarios]] entry copies.
void read_task(TableReader r, Scenario& s) {
  const auto& sc = task_schema();
  read_field(r, sc, "kind", s);
  read_field(r, sc, "traj", s);
  // The profile sets yaw and feed-forward for the kind; explicit keys then override it.
  auto profile = parse_enum(r, "profile", profile_table());
  apply_profile(s, profile.value_or(Profile::Default));
  read_field(r, sc, "yaw", s);
  read_field(r, sc, "feedforward", s);
  read_field(r, sc, "velocity_continuous_join", s);
  if (const toml::array* wps = r.array("waypoints")) {
    PlanSpec plan;
    for (size_t i = 0; i < wps->size(); ++i) {
      const toml::node& n = (*wps)[i];
      const std::string key = "waypoints[" + std::to_string(i) + "]";
      if (!n.is_table()) r.fail(&n, key, "expected a table { t = ..., pos = [x, y, z, psi] }");
      TableReader w(*n.as_table(), r.key(key), r.origin());
      Waypoint wp;
      const auto t = w.number("t");
      if (!t) w.fail(&n, "t", "missing; expected the time of the waypoint [s]");
      wp.t = *t;
      auto vec4 = [&](const char* k, Eigen::Vector4d& out, bool required) {
        const toml::array* a = w.array(k);
        if (!a) {
          if (required) w.fail(&n, k, "missing; expected [x, y, z, psi]");
          return;
        }
        bool ok = a->size() == 4;
        for (size_t j = 0; ok && j < 4; ++j) ok = (*a)[j].is_number();
        if (!ok) w.fail(w.get(k), k, "expected four numbers [x, y, z, psi]");
        for (int j = 0; j < 4; ++j) out[j] = (*a)[static_cast<size_t>(j)].value<double>().value();
      };
      vec4("pos", wp.pos, true);
      vec4("vel", wp.vel, false);
      vec4("acc", wp.acc, false);
      w.reject_unknown("t, pos, vel, acc");
      plan.waypoints.push_back(wp);
    }
    if (auto e = plan.validate()) r.fail(r.get("waypoints"), "waypoints", *e);
    if (plan.waypoints.front().t != 0.0)
      r.fail(r.get("waypoints"), "waypoints", "the first waypoint must be at t = 0");
    s.waypoints = plan;
  }
  r.reject_unknown(schema_keys(sc));
}

void read_simulation(TableReader r, Scenario& s) { read_table(r, simulation_schema(), s); }

/// One [[scenarios]] entry (the reader's path is `scenarios[i]`); a `seeds` array expands it
/// into one scenario per seed.
void read_scenario_entry(TableReader r, const Scenario& base, std::vector<JobScenario>& out) {
  const auto& sc = scenario_entry_schema();
  Scenario s = base;
  // Every key with a type of its own, then the keys that would change nothing here (refused,
  // not dropped: docs/jobs.md#scenarios), then the ranges and the rules across keys.
  read_fields(r, sc, s);
  // The weight is the JobScenario's, not the Scenario's: a Custom field, checked in the one format.
  const double weight = r.number("weight", 1.0);
  if (!(weight > 0.0))
    r.fail_at(r.get("weight"), schema::Violation{"weight", "", format_number(weight),
                                                 "must be finite and > 0"}.named(r.key("weight")));
  std::string label = r.string("label").value_or(std::string(plant_case_name(s.plant)));

  std::vector<std::uint64_t> seeds;
  if (r.has("seed")) seeds.push_back(s.seed);
  if (const toml::array* a = r.array("seeds")) {
    if (a->empty()) r.fail(r.get("seeds"), "seeds", "expected a non-empty array of integers");
    for (const toml::node& n : *a) {
      if (!n.is_integer() || n.value<std::int64_t>().value() < 0)
        r.fail(&n, "seeds", "expected integers >= 0");
      seeds.push_back(static_cast<std::uint64_t>(n.value<std::int64_t>().value()));
    }
  }
  r.reject_unknown(schema_keys(sc));
  if (seeds.empty()) seeds.push_back(s.seed);
  for (std::uint64_t seed : seeds) {
    Scenario si = s;
    si.seed = seed;
    if (auto e = scenario_violation(si)) {
      // A key of this entry is named as the entry writes it; one of another table by its table.
      const schema::Violation& v = e->violation;
      if (e->section == sc.section) r.fail_at(r.peek(v.key), v.named(r.key(v.key)));
      r.fail_at(nullptr, v.message);
    }
    const std::string l = seeds.size() > 1 ? label + " seed " + std::to_string(seed) : label;
    out.push_back({l, si, weight});
  }
}

// A px4 job tunes float parameters; K scales P, I and D of its axis, so it stays fixed while
// any of them is free (the two would trade against each other without changing the loop).
void check_px4_free(TableReader& r, const std::vector<std::string>& free) {
  for (const std::string& name : free) {
    const px4::ParamInfo* info = px4::find_parameter(name);
    if (info->type != px4::ParamType::Real32)
      r.fail(r.get("free"), "free", name + " is an integer parameter (a setting, not a gain): it cannot be tuned");
  }
  for (const char* axis : {"ROLL", "PITCH", "YAW"}) {
    const std::string base = std::string("MC_") + axis + "RATE_";
    if (std::find(free.begin(), free.end(), base + "K") == free.end()) continue;
    for (const char* g : {"P", "I", "D"})
      if (std::find(free.begin(), free.end(), base + g) != free.end())
        r.fail(r.get("free"), "free",
               base + "K scales " + base + "P, I and D: keep it fixed while " + base + g + " is free");
  }
}

// PX4's own ranges (docs/px4.md#tuned-parameters); a parameter without a maximum gets the
// base value times bounds_factor. Log scale where the range is positive.
SearchSpace px4_search_space(const GainSet& base, const std::vector<std::string>& free, double factor,
                             Scale scale) {
  SearchSpace space;
  space.names = free;
  const auto n = static_cast<Eigen::Index>(free.size());
  space.lower.resize(n);
  space.upper.resize(n);
  space.scales.assign(free.size(), scale);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string& name = free[static_cast<std::size_t>(i)];
    const auto it = std::find(base.names.begin(), base.names.end(), name);
    const double g0 = base.values[static_cast<Eigen::Index>(it - base.names.begin())];
    const px4::GainRange r = px4::default_range(*px4::find_parameter(name), g0, factor);
    space.lower[i] = r.lower;
    space.upper[i] = r.upper;
    if (r.lower <= 0.0) space.scales[static_cast<std::size_t>(i)] = Scale::Linear;
  }
  return space;
}

void read_controller(TableReader r, const std::filesystem::path& base_dir, JobSpec& job,
                     ControllerOptions& options, const ReferencedFiles* referenced) {
  const auto& sc = controller_table_schema();
  ControllerTable table;
  read_fields(r, sc, table);
  job.controller = table.kind;

  const std::string& base = table.base_gains;
  const bool px4 = job.controller == ControllerKind::PX4;
  if (base == "paper" || (px4 && base == "x500")) {
    job.base_gains = paper_gains(job.controller);
    job.base_gains_source = "paper";
  } else {
    std::filesystem::path p(base);
    if (p.is_relative()) p = base_dir / p;
    try {
      if (referenced) {
        const auto it = referenced->find(p.lexically_normal().string());
        if (it == referenced->end())
          throw std::runtime_error(p.string() + ": not among the files rank 0 sent");
        if (p.extension() == ".params") {
          px4::ParamSet params = px4::x500_params();
          params.merge(px4::read_params_text(it->second, p.string()).params);
          job.base_gains = px4::gain_set_of(params, p.stem().string(), p.string());
        } else {
          job.base_gains = parse_gain_set(nlohmann::json::parse(it->second), p.string());
        }
      } else {
        job.base_gains = read_gain_set(p);
      }
    } catch (const std::exception& e) {
      r.fail(r.get("base_gains"), "base_gains", e.what());
    }
    if (job.base_gains.controller != job.controller)
      r.fail(r.get("base_gains"), "base_gains",
             p.string() + " holds gains for " +
                 std::string(controller_kind_name(job.base_gains.controller)) + ", not " +
                 std::string(controller_kind_name(job.controller)));
    job.base_gains_source = p.lexically_normal().string();
  }

  const std::vector<std::string> all = job.base_gains.names;
  std::vector<std::string> free = px4 ? px4::default_free_gains() : all;
  if (const toml::array* a = r.array("free")) {
    free.clear();
    for (const toml::node& n : *a) {
      if (!n.is_string()) r.fail(&n, "free", "expected an array of gain names");
      const std::string name = n.value<std::string>().value();
      if (std::find(all.begin(), all.end(), name) == all.end()) {
        r.fail(&n, "free", "\"" + name + "\" is not a gain of " +
                               std::string(controller_kind_name(job.controller)) + "; expected one of " + join(all));
      }
      if (std::find(free.begin(), free.end(), name) != free.end())
        r.fail(&n, "free", "\"" + name + "\" is listed twice");
      free.push_back(name);
    }
    if (free.empty()) r.fail(r.get("free"), "free", "expected at least one gain name");
  }
  if (px4) check_px4_free(r, free);

  job.space = px4 ? px4_search_space(job.base_gains, free, table.bounds_factor, table.scale)
                  : default_search_space(job.base_gains, free, table.bounds_factor, table.scale);
  if (const toml::table* bt = r.table("bounds")) {
    TableReader b(*bt, r.key("bounds"), r.origin());
    for (size_t i = 0; i < free.size(); ++i) {
      const toml::array* a = b.array(free[i]);
      if (!a) continue;
      if (a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
        b.fail(b.get(free[i]), free[i], "expected [lower, upper], two numbers");
      const double l = (*a)[0].value<double>().value(), u = (*a)[1].value<double>().value();
      if (!(l < u))
        b.fail(b.get(free[i]), free[i],
               "lower bound " + format_number(l) + " is not below upper bound " + format_number(u));
      if (px4) {
        if (auto e = px4::check_bounds(*px4::find_parameter(free[i]), l, u)) b.fail(b.get(free[i]), free[i], *e);
      } else if (l < 0.0) {
        b.fail(b.get(free[i]), free[i], "gains are >= 0: expected lower >= 0");
      }
      set_gain_bounds(job.space, i, l, u);
    }
    b.reject_unknown("the free gains' names, each = [lower, upper]");
  }
  if (auto e = job.space.validate()) r.fail(nullptr, "bounds", *e);

  if (const toml::table* ot = r.table("options")) {
    if (px4)
      r.fail(r.get("options"), "options",
             "belongs to the paper's controllers; px4 reads every setting from its parameters (base_gains)");
    read_table(TableReader(*ot, r.key("options"), r.origin()), controller_options_schema(), options);
  }
  r.reject_unknown(schema_keys(sc));
}

}  // namespace

/// One [uncertainty] entry: `m = { dist = "uniform", rel = 0.2 }` and the like.
UncertainParameter read_distribution(TableReader& parent, const std::string& key,
                                     const UncertainTarget& target, double nominal) {
  const toml::table* t = parent.table(key);
  TableReader r(*t, parent.key(key), parent.origin());
  DistributionOptions o;
  o.key = parent.key(key);
  o.nominal = nominal;
  o.positive = target.positive;
  const auto kind = parse_enum(r, "dist", distribution_kind_table());
  if (!kind) r.fail(r.get("dist"), "dist", "missing; expected " + distribution_kind_table().expected());
  o.kind = *kind;
  const bool no_nominal = nominal == 0.0;  // wind: a relative spread of 0 is no spread
  auto relative_or_absolute = [&](const char* rel_key, const char* abs_key) {
    const bool rel = r.has(rel_key), abs = r.has(abs_key);
    if (rel == abs)
      r.fail(t, rel ? rel_key : abs_key, std::string("give exactly one of ") + rel_key + " (relative to the [vehicle] value) or " + abs_key + " (absolute)");
    if (rel && no_nominal)
      r.fail(r.get(rel_key), rel_key, std::string("the nominal value of ") + target.key + " is 0: give " + abs_key + " (absolute) instead");
    return rel;
  };
  auto number_list = [&](const char* k) {
    const toml::array* a = r.array(k);
    std::vector<double> v;
    for (const toml::node& n : *a) {
      if (!n.is_number()) r.fail(&n, k, "expected an array of numbers");
      v.push_back(n.value<double>().value());
    }
    return v;
  };
  switch (o.kind) {
    case DistributionKind::Uniform:
      o.relative = relative_or_absolute("rel", "range");
      if (o.relative) {
        o.fraction = *r.number("rel");
      } else {
        const auto v = number_list("range");
        if (v.size() != 2) r.fail(r.get("range"), "range", "expected [lower, upper]");
        o.lo = v[0];
        o.hi = v[1];
      }
      break;
    case DistributionKind::Normal:
      o.relative = relative_or_absolute("rel_sd", "sd");
      o.sd = *r.number(o.relative ? "rel_sd" : "sd");
      o.truncation = r.number("truncation", o.truncation);
      // An absolute normal may name its mean (the keys whose nominal is 0 need one).
      if (r.has("mean") && o.relative)
        r.fail(r.get("mean"), "mean", "goes with sd (absolute); rel_sd is relative to the [vehicle] value");
      o.nominal = r.number("mean", o.nominal);
      break;
    case DistributionKind::List:
      o.relative = relative_or_absolute("rel_values", "values");
      o.values = number_list(o.relative ? "rel_values" : "values");
      break;
  }
  r.reject_unknown(distribution_key_list(o.kind));
  if (auto e = o.validate()) throw JobError(r.where(t) + ": " + *e);
  UncertainParameter p;
  p.target = &target;
  p.distribution = Distribution(o);
  return p;
}

namespace {

void read_uncertainty(TableReader r, const Scenario& base, UncertaintySet& u) {
  const auto& sc = uncertainty_schema();
  read_fields(r, sc, u);
  for (const UncertainTarget& t : uncertain_targets()) {
    if (!r.has(t.key)) continue;
    u.parameters.push_back(read_distribution(r, t.key, t, uncertainty_nominal(t, base)));
  }
  r.reject_unknown(schema_keys(sc));
}

void read_constraints(TableReader r, ControllerKind controller, ConstraintOptions& c) {
  read_table(r, constraint_options_schema(), c);
  if (c.theorem1 && controller != ControllerKind::PC)
    r.fail(r.get("theorem1"), "theorem1",
           "Theorem 1 gives conditions for the PC controller only; this job tunes " +
               std::string(controller_kind_name(controller)));
}

void read_validation(TableReader r, ControllerKind controller, ValidationOptions& v) {
  read_table(r, validation_options_schema(), v);
  // Either value would change nothing for another controller: refused, as everywhere.
  if (v.theorem1 && controller != ControllerKind::PC)
    r.fail(r.get("theorem1"), "theorem1",
           "Theorem 1 gives conditions for the PC controller only; this job tunes " +
               std::string(controller_kind_name(controller)) + " (leave the key out)");
}

}  // namespace

SearchSpace default_search_space(const GainSet& base, const std::vector<std::string>& free,
                                 double bounds_factor, Scale scale) {
  SearchSpace space;
  space.names = free;
  const auto n = static_cast<Eigen::Index>(free.size());
  space.lower.resize(n);
  space.upper.resize(n);
  space.scales.assign(free.size(), scale);
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string& name = free[static_cast<std::size_t>(i)];
    const auto it = std::find(base.names.begin(), base.names.end(), name);
    if (it == base.names.end())
      throw std::invalid_argument("\"" + name + "\" is not a gain of " +
                                  std::string(controller_kind_name(base.controller)));
    const double g0 = base.values[static_cast<Eigen::Index>(it - base.names.begin())];
    space.lower[i] = g0 / bounds_factor;
    space.upper[i] = g0 * bounds_factor;
    // A zero base gain has no log neighbourhood: it gets a linear range [0, 1] unless given.
    if (g0 <= 0.0) {
      space.lower[i] = 0.0;
      space.upper[i] = 1.0;
      space.scales[static_cast<std::size_t>(i)] = Scale::Linear;
    }
  }
  return space;
}

void set_gain_bounds(SearchSpace& space, std::size_t i, double lower, double upper) {
  space.lower[static_cast<Eigen::Index>(i)] = lower;
  space.upper[static_cast<Eigen::Index>(i)] = upper;
  if (space.scales[i] == Scale::Log && lower <= 0.0) space.scales[i] = Scale::Linear;
}

double uncertainty_nominal(const UncertainTarget& target, const Scenario& base) {
  if (target.param) return base.vehicle.*target.param;
  if (target.field == SampleField::NoiseVariance) return base.noise.variance;
  return 0.0;
}

UncertainParameter uncertain_parameter(std::string_view key, DistributionOptions options,
                                       const Scenario& base, std::optional<double> mean) {
  const UncertainTarget* target = nullptr;
  for (const UncertainTarget& t : uncertain_targets())
    if (key == t.key) target = &t;
  if (!target) throw std::invalid_argument("uncertainty." + std::string(key) + ": not a key of [uncertainty]");
  options.key = "uncertainty." + std::string(key);
  options.positive = target->positive;
  const bool absolute_normal = options.kind == DistributionKind::Normal && !options.relative;
  options.nominal = absolute_normal && mean ? *mean : uncertainty_nominal(*target, base);
  UncertainParameter p;
  p.target = target;
  p.distribution = Distribution(options);
  return p;
}

GainSet JobSpec::gains_at(const Eigen::VectorXd& free_params) const {
  GainSet g = base_gains;
  for (int i = 0; i < space.dim(); ++i) {
    const std::string& name = space.names[static_cast<size_t>(i)];
    const auto it = std::find(g.names.begin(), g.names.end(), name);
    // A px4 parameter is what the vehicle stores: a float32 (the value the runs flew).
    const double v = controller == ControllerKind::PX4 ? px4::rounded_value(*px4::find_parameter(name), free_params[i])
                                                       : free_params[i];
    g.values[static_cast<Eigen::Index>(it - g.names.begin())] = v;
  }
  return g;
}

namespace {
void read_common_tables(TableReader& r, JobSpec& job, const std::string& origin);
}  // namespace

JobSpec parse_job_text(const std::string& text, const std::string& origin,
                       const std::filesystem::path& base_dir, const ReferencedFiles* referenced) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << origin << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": TOML syntax error: " << e.description();
    throw JobError(os.str());
  }
  JobSpec job;
  job.file = origin;
  job.base_dir = base_dir;
  TableReader r(root, "", origin);
  job.name = std::filesystem::path(origin).stem().string();
  read_fields(r, job_schema(), job);
  if (auto o = r.string("output")) {
    std::filesystem::path p(*o);
    job.output = p;  // relative to the working directory, like --out
  } else {
    job.output = std::filesystem::path("runs") / job.name;
  }

  Scenario base;
  if (const toml::table* t = r.table("vehicle"))
    read_table(TableReader(*t, "vehicle", origin), quad_params_schema(), base.vehicle);
  const toml::table* ct = r.table("controller");
  if (!ct) throw JobError(origin + ": controller: missing table [controller]; expected at least kind = \"pc\"|\"wc\"|\"mc\"|\"sc\"");
  read_controller(TableReader(*ct, "controller", origin), base_dir, job, base.controller, referenced);
  if (job.controller == ControllerKind::PX4) {
    read_px4_job_tables(r, job);
    // The base must make a cascade PX4 can fly here (no refused feature, whole loop periods, an
    // allocator geometry it can invert): otherwise every candidate would fail alike.
    try {
      (void)px4::cascade_settings(px4::params_of(job.base_gains), job.px4->scenarios.front().run.step_us);
    } catch (const std::exception& e) {
      throw JobError(TableReader(*ct, "controller", origin).where(ct->get("base_gains")) +
                     ": controller.base_gains: " + e.what());
    }
    read_common_tables(r, job, origin);
    return job;
  }
  if (const toml::table* t = r.table("task")) read_task(TableReader(*t, "task", origin), base);
  else apply_profile(base, Profile::Default);
  if (const toml::table* t = r.table("cost"))
    read_table(TableReader(*t, "cost", origin), cost_options_schema(), base.cost);
  if (const toml::table* t = r.table("simulation")) read_simulation(TableReader(*t, "simulation", origin), base);

  if (const toml::array* a = r.array("scenarios")) {
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& n = (*a)[i];
      if (!n.is_table()) r.fail(&n, "scenarios", "expected [[scenarios]] tables");
      read_scenario_entry(TableReader(*n.as_table(), "scenarios[" + std::to_string(i) + "]", origin), base,
                          job.scenarios);
    }
  }
  if (job.scenarios.empty()) {
    if (auto e = base.validate()) throw JobError(origin + ": " + *e);
    job.scenarios.push_back({"nominal", base, 1.0});
  }
  if (const toml::table* t = r.table("uncertainty")) {
    read_uncertainty(TableReader(*t, "uncertainty", origin), base, job.uncertainty);
    for (const JobScenario& js : job.scenarios) {
      const DisturbanceTerms terms = js.scenario.terms();
      for (const UncertainParameter& p : job.uncertainty.parameters) {
        const std::string k = p.target->key;
        if (k.rfind("wind_", 0) == 0 && !terms.drag)
          throw JobError(origin + ": uncertainty." + k + ": wind acts through the drag model, which is off in scenario '" + js.label + "' (set drag = true there)");
        if (k == "noise_variance" && !terms.noise)
          throw JobError(origin + ": uncertainty." + k + ": measurement noise is off in scenario '" + js.label + "' (set noise = true there)");
        if (k == "rotor_time_constant_down" && terms.rotor_lag_state != RotorLagState::Speed)
          throw JobError(origin + ": uncertainty." + k + ": belongs to the speed lag, which scenario '" + js.label + "' does not have (set rotor_lag = \"speed\" there)");
        if (k == "turbulence" && !terms.drag)
          throw JobError(origin + ": uncertainty." + k + ": the gusts act through the drag model, which is off in scenario '" + js.label + "' (set drag = true there)");
      }
      // Every value the set can draw must run in this scenario (nothing is written before a
      // bad draw is found). The check needs only the setup's step and switches.
      SimSetup check;
      check.step = js.scenario.step;
      check.terms = job.uncertainty.terms_for(terms);
      if (auto e = job.uncertainty.check_support(check, terms, js.scenario.sample()))
        throw JobError(origin + ": " + *e + " (scenario '" + js.label + "')");
    }
  }
  read_common_tables(r, job, origin);
  return job;
}

namespace {

/// [objective] objectives = ["tracking", "electrical"]: the Custom field of the table.
void read_objectives(TableReader& r, AggregateOptions& a) {
  const toml::array* arr = r.array("objectives");
  if (!arr) return;
  a.objectives.clear();
  for (const toml::node& n : *arr) {
    const auto name = n.value<std::string>();
    if (!name) r.fail(&n, "objectives", "expected an array of strings, each " + objective_term_table().expected());
    const auto term = objective_term_table().parse(*name);
    if (!term) r.fail(&n, "objectives", "\"" + *name + "\" is not a term; expected " + objective_term_table().expected());
    a.objectives.push_back(*term);
  }
}

// The tables every job has, the paper's controllers' and px4's alike.
void read_common_tables(TableReader& r, JobSpec& job, const std::string& origin) {
  const toml::table* objective_table = r.table("objective");
  if (objective_table) {
    TableReader o(*objective_table, "objective", origin);
    read_objectives(o, job.aggregate);
    read_table(o, aggregate_options_schema(), job.aggregate);
  }
  const bool pareto = job.aggregate.mode == ObjectiveMode::Pareto;
  if (const toml::table* t = r.table("constraints"))
    read_constraints(TableReader(*t, "constraints", origin), job.controller, job.constraints);
  if (const toml::table* t = r.table("validation"))
    read_validation(TableReader(*t, "validation", origin), job.controller, job.validation);
  // A Pareto job's default optimizer is the multi-objective one; a single-objective job's, auto.
  const char* default_algorithm = pareto ? "nsga2" : "auto";
  job.algorithm = default_algorithm;
  const toml::table* ot = r.table("optimizer");
  if (ot) {
    TableReader o(*ot, "optimizer", origin);
    job.algorithm = read_optimizer_table(o, job.optimizer, default_algorithm);
  }
  if (find_optimizer(job.algorithm)->pareto() != pareto) {
    const toml::node* at = ot ? ot->get("algorithm") : nullptr;
    const std::string where = at ? TableReader(*ot, "optimizer", origin).where(at) : origin;
    if (pareto)
      throw JobError(where + ": optimizer.algorithm = \"" + job.algorithm +
                     "\": a single-objective algorithm cannot make a front; objective.mode = \"pareto\" "
                     "takes a multi-objective one (" + join(pareto_optimizer_names()) + ")");
    throw JobError(where + ": optimizer.algorithm = \"" + job.algorithm +
                   "\": a multi-objective algorithm needs objective.mode = \"pareto\" and two or more "
                   "objective.objectives (docs/pareto.md)");
  }
  const toml::table* bt = r.table("budget");
  if (!bt) throw JobError(origin + ": budget: missing table [budget]; expected max_evaluations, max_generations or wall_seconds");
  read_table(TableReader(*bt, "budget", origin), stop_criteria_schema(), job.budget);
  if (pareto) {
    // Both rules compare one best cost; a front has none.
    TableReader b(*bt, "budget", origin);
    const char* single = job.budget.target_cost ? "target_cost"
                         : job.budget.stagnation_generations > 0 ? "stagnation_generations"
                                                                   : nullptr;
    if (single)
      b.fail(b.peek(single), single, "a single-objective rule; a Pareto job stops on max_evaluations, "
                                     "max_generations or wall_seconds");
  }
  r.reject_unknown(schema_keys(job_schema()));
  job.optimizer.seed = job.seed;
  job.optimizer.dim = job.space.dim();
  if (auto e = find_optimizer(job.algorithm)->check_budget)
    if (auto msg = e(job.optimizer, job.budget)) {
      const toml::node* at = bt->get("max_evaluations");
      throw JobError(TableReader(*bt, "budget", origin).where(at) + ": " + *msg);
    }
}

}  // namespace

JobFile load_job_file(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw JobError(file.string() + ": cannot read the job file (missing or unreadable)");
  std::stringstream ss;
  ss << in.rdbuf();
  JobFile jf;
  jf.text = ss.str();
  jf.spec = parse_job_text(jf.text, file.string(), file.parent_path());
  return jf;
}

JobSpec parse_job_file(const std::filesystem::path& file) { return load_job_file(file).spec; }

}  // namespace quadtune
