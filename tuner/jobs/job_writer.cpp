#include "tuner/jobs/job_writer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "core/enums.hpp"
#include "core/format.hpp"
#include "core/scenario_schema.hpp"
#include "core/schema.hpp"
#include "tuner/jobs/job_schema.hpp"

namespace quadtune {

// A named namespace, not an anonymous one: tuner/ is compiled in unity batches.
namespace job_toml_detail {

namespace fs = std::filesystem;
using schema::EnumRef;
using schema::Field;
using schema::Ref;
using schema::Schema;
using schema::Type;

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw std::invalid_argument("job_toml: " + path + ": " + why);
}

/// A basic TOML string: quotes, backslashes and control characters escaped.
std::string toml_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (u < 0x20 || u == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", u);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

/// A key as TOML reads it: bare when it can be, else quoted.
std::string toml_key(std::string_view k) {
  const bool bare = !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
  return bare ? std::string(k) : toml_string(k);
}

/// The one number format (core/format.hpp), which reads back to the same double. The reader
/// takes an integer for a number; one too long for a TOML integer gets a fraction.
std::string toml_number(double v, const std::string& path) {
  if (!std::isfinite(v)) refuse(path, format_number(v) + " is not finite; a job file holds finite numbers");
  std::string s = format_number(v);
  if (s.find_first_of(".en") == std::string::npos && s.size() > 15) s += ".0";
  return s;
}

std::string toml_integer(std::uint64_t v, const std::string& path) {
  if (v > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
    refuse(path, std::to_string(v) + " does not fit a TOML integer (at most 2^63 - 1)");
  return std::to_string(v);
}

template <class V>
std::string toml_array(const V& values, const std::string& path) {
  std::string out = "[";
  for (std::size_t i = 0; i < static_cast<std::size_t>(values.size()); ++i)
    out += (i ? ", " : "") + toml_number(values[static_cast<Eigen::Index>(i)], path);
  return out + "]";
}
std::string toml_array(const std::vector<double>& values, const std::string& path) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + toml_number(values[i], path);
  return out + "]";
}

/// One table of the file: its header ("" for the top level) and its `key = value` lines.
struct Table {
  std::string header;
  std::vector<std::string> lines;
  bool always = false;  ///< written even without lines ([controller], [optimizer], [budget])

  void add(std::string_view key, const std::string& value) { lines.push_back(toml_key(key) + " = " + value); }
};

/// A field's value as TOML; nullopt for an unset optional (and a Custom field).
template <class S>
std::optional<std::string> field_value(const Field<S>& f, const S& s, const std::string& path) {
  S& m = const_cast<S&>(s);
  return std::visit(
      [&](const auto& r) -> std::optional<std::string> {
        using R = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<R, std::monostate>) {
          return std::nullopt;
        } else if constexpr (std::is_same_v<R, EnumRef<S>>) {
          return toml_string(r.name_of(s));
        } else {
          const auto& v = r(m);
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, double>) return toml_number(v, path);
          else if constexpr (std::is_same_v<V, bool>) return std::string(v ? "true" : "false");
          else if constexpr (std::is_same_v<V, int> || std::is_same_v<V, long>) return std::to_string(v);
          else if constexpr (std::is_same_v<V, std::uint64_t>) return toml_integer(v, path);
          else if constexpr (std::is_same_v<V, std::string>) return toml_string(v);
          else if constexpr (std::is_same_v<V, Vec3>) return toml_array(v, path);
          else if constexpr (std::is_same_v<V, std::optional<double>>) {
            if (!v) return std::nullopt;
            return toml_number(*v, path);
          } else if constexpr (std::is_same_v<V, std::optional<bool>>) {
            if (!v) return std::nullopt;
            return std::string(*v ? "true" : "false");
          } else if constexpr (std::is_same_v<V, std::optional<std::uint64_t>>) {
            if (!v) return std::nullopt;
            return toml_integer(*v, path);
          } else {
            static_assert(sizeof(V) == 0, "a field type the writer does not know");
          }
        }
      },
      f.access);
}

/// Copies a field's value from one struct to another (the base a scenario entry starts from).
template <class S>
void copy_field(const Field<S>& f, const S& from, S& to) {
  std::visit(
      [&](const auto& r) {
        using R = std::decay_t<decltype(r)>;
        if constexpr (std::is_same_v<R, std::monostate>) {
        } else if constexpr (std::is_same_v<R, EnumRef<S>>) {
          r.set(to, r.name_of(from));
        } else {
          r(to) = r(const_cast<S&>(from));
        }
      },
      f.access);
}

template <class S>
void copy_fields(const Schema<S>& sc, const S& from, S& to) {
  for (const Field<S>& f : sc.fields)
    if (f.in_file && f.type != Type::Custom) copy_field(f, from, to);
}

/// The writer of a Custom key: it adds the key's lines (or none) to the table.
using Customs = std::map<std::string_view, std::function<void(Table&)>>;

/// The fields of `sc` that `wanted` admits (null: all), in the schema's order: each whose
/// value differs from `defaults` (every one with `all`, and the required ones); a key that
/// does not apply is left out, and refused if its value differs from what the reader would
/// leave there. Custom keys go to `customs`, which must know them.
template <class S>
void write_fields(Table& t, const Schema<S>& sc, const S& s, const S& defaults, bool all,
                  const Customs& customs = {}, const std::function<bool(std::string_view)>& wanted = {}) {
  for (const Field<S>& f : sc.fields) {
    if (!f.in_file || (wanted && !wanted(f.key))) continue;
    const std::string path = sc.path(f.key);
    if (f.type == Type::Custom) {
      const auto it = customs.find(f.key);
      if (it == customs.end())
        throw std::logic_error("job_toml: " + path + " is read by hand and the writer does not know it; "
                               "write it in tuner/jobs/job_writer.cpp");
      it->second(t);
      continue;
    }
    const auto value = field_value(f, s, path);
    const auto fallback = field_value(f, defaults, path);
    if (!f.applies_to(s)) {
      if (value != fallback)
        refuse(path, "is " + value.value_or("unset") + ", which a job file cannot say: " + std::string(f.applies_text));
      continue;
    }
    if (!value) {
      if (fallback) refuse(path, "is unset, which a job file cannot say (leaving the key out means " + *fallback + ")");
      continue;
    }
    if (!all && !f.required && value == fallback) continue;
    t.add(f.key, *value);
  }
}

// ---- [controller] ----------------------------------------------------------------------

/// The [controller] keys that give a search space: the table's scalars and the explicit
/// [controller.bounds], the fewest of them that reproduce the space through the reader's
/// rules (default_search_space, set_gain_bounds).
struct ControllerKeys {
  ControllerTable table;
  std::vector<std::pair<std::string, std::pair<double, double>>> bounds;
};

ControllerKeys controller_keys(const JobSpec& job, const std::string& base_gains) {
  const SearchSpace& space = job.space;
  if (space.dim() == 0) refuse("controller.free", "no free gains; a job tunes at least one");
  if (static_cast<std::size_t>(space.lower.size()) != space.names.size() ||
      static_cast<std::size_t>(space.upper.size()) != space.names.size() || space.scales.size() != space.names.size())
    refuse("controller.bounds", "the search space's names, bounds and scales differ in size");
  // bounds_factor: the default, and the factors the first positive base gain's bounds imply.
  std::vector<double> factors = {ControllerTable{}.bounds_factor};
  for (std::size_t i = 0; i < space.names.size(); ++i) {
    const auto it = std::find(job.base_gains.names.begin(), job.base_gains.names.end(), space.names[i]);
    if (it == job.base_gains.names.end())
      refuse("controller.free", "\"" + space.names[i] + "\" is not a gain of the base gain set");
    const double g0 = job.base_gains.values[static_cast<Eigen::Index>(it - job.base_gains.names.begin())];
    if (g0 <= 0.0) continue;
    for (double f : {space.upper[static_cast<Eigen::Index>(i)] / g0, g0 / space.lower[static_cast<Eigen::Index>(i)]})
      if (std::isfinite(f) && f > 1.0 && std::find(factors.begin(), factors.end(), f) == factors.end())
        factors.push_back(f);
    break;
  }
  std::optional<ControllerKeys> best;
  for (const Scale scale : {ControllerTable{}.scale, ControllerTable{}.scale == Scale::Log ? Scale::Linear : Scale::Log}) {
    for (const double factor : factors) {
      ControllerKeys k;
      k.table.kind = job.controller;
      k.table.base_gains = base_gains;
      k.table.bounds_factor = factor;
      k.table.scale = scale;
      SearchSpace d = default_search_space(job.base_gains, space.names, factor, scale);
      for (std::size_t i = 0; i < space.names.size(); ++i) {
        const auto e = static_cast<Eigen::Index>(i);
        if (d.lower[e] == space.lower[e] && d.upper[e] == space.upper[e]) continue;
        set_gain_bounds(d, i, space.lower[e], space.upper[e]);
        k.bounds.push_back({space.names[i], {space.lower[e], space.upper[e]}});
      }
      if (d.scales != space.scales) continue;
      if (!best || k.bounds.size() < best->bounds.size()) best = std::move(k);
    }
  }
  if (!best)
    refuse("controller.scale", "the free gains' scales cannot come from one `scale` and [controller.bounds] "
                               "(a gain is log-scaled unless its base value or lower bound is 0)");
  return *best;
}

/// base_gains as the file says it: "paper", or the gain file relative to the file's folder.
std::string base_gains_text(const JobSpec& job, const fs::path& dir) {
  const GainSet& g = job.base_gains;
  if (g.controller != job.controller)
    refuse("controller.base_gains", "holds gains for " + std::string(controller_kind_name(g.controller)) +
                                        ", not " + std::string(controller_kind_name(job.controller)));
  if (job.base_gains_source.empty() || job.base_gains_source == "paper") {
    const GainSet paper = paper_gains(job.controller);
    if (g.names != paper.names || g.values != paper.values)
      refuse("controller.base_gains", job.base_gains_source.empty()
                                          ? "the base gains come from no file and are not the paper's; "
                                            "set base_gains_source to the gain-set file that holds them"
                                          : "\"paper\", but the base gains are not the paper's");
    return "paper";
  }
  fs::path src = fs::path(job.base_gains_source).lexically_normal();
  const fs::path folder = dir.lexically_normal();
  if (!folder.empty() && src.is_absolute() == folder.is_absolute()) {
    const fs::path rel = src.lexically_relative(folder);
    if (!rel.empty()) src = rel;
  }
  return src.generic_string();
}

// ---- scenarios -------------------------------------------------------------------------

/// The profile that gives a task's yaw and feed-forward: Default when it does, Paper when it
/// does and Default does not (so the file says `profile = "paper"` rather than both keys).
Profile profile_of(const Scenario& s) {
  Scenario d = s;
  apply_profile(d, Profile::Default);
  if (d.task.yaw == s.task.yaw && d.feedforward == s.feedforward) return Profile::Default;
  apply_profile(d, Profile::Paper);
  if (d.task.yaw == s.task.yaw && d.feedforward == s.feedforward) return Profile::Paper;
  return Profile::Default;
}

std::string vec4_text(const Eigen::Vector4d& v, const std::string& path) {
  return "[" + toml_number(v[0], path) + ", " + toml_number(v[1], path) + ", " + toml_number(v[2], path) + ", " +
         toml_number(v[3], path) + "]";
}

/// The tables every scenario of a file shares: [vehicle], [controller.options], [task],
/// [cost], [simulation] (the reader's template scenario, job.cpp).
struct SharedTables {
  Table vehicle{"vehicle"}, options{"controller.options"}, task{"task"}, cost{"cost"}, simulation{"simulation"};
};

SharedTables shared_tables(const Scenario& s, bool all) {
  SharedTables t;
  write_fields(t.vehicle, quad_params_schema(), s.vehicle, QuadParams{}, all);
  write_fields(t.options, controller_options_schema(), s.controller, ControllerOptions{}, all);
  write_fields(t.cost, cost_options_schema(), s.cost, CostOptions{}, all);
  write_fields(t.simulation, simulation_schema(), s, Scenario{}, all);
  // [task]: yaw and feed-forward default to the profile's for the kind (the reader applies
  // the profile after `kind`); with every key, both are written and the profile is not.
  const Profile profile = all ? Profile::Default : profile_of(s);
  Scenario defaults;
  defaults.task.kind = s.task.kind;
  apply_profile(defaults, profile);
  defaults.task.kind = Scenario{}.task.kind;
  const Customs customs{
      {"profile",
       [&](Table& tt) {
         if (profile != Profile::Default) tt.add("profile", toml_string(profile_name(profile)));
       }},
      {"waypoints",
       [&](Table& tt) {
         if (!s.waypoints) return;
         std::string v = "[\n";
         for (std::size_t i = 0; i < s.waypoints->waypoints.size(); ++i) {
           const Waypoint& w = s.waypoints->waypoints[i];
           const std::string path = "task.waypoints[" + std::to_string(i) + "]";
           v += "  { t = " + toml_number(w.t, path + ".t") + ", pos = " + vec4_text(w.pos, path + ".pos");
           if (all || !w.vel.isZero(0.0)) v += ", vel = " + vec4_text(w.vel, path + ".vel");
           if (all || !w.acc.isZero(0.0)) v += ", acc = " + vec4_text(w.acc, path + ".acc");
           v += " },\n";
         }
         tt.add("waypoints", v + "]");
       }},
  };
  write_fields(t.task, task_schema(), s, defaults, all, customs);
  return t;
}

/// Every line of the shared tables ("task.kind = \"p2p\""), for comparing two scenarios.
std::vector<std::string> shared_lines(const Scenario& s) {
  const SharedTables t = shared_tables(s, true);
  std::vector<std::string> out;
  for (const Table* x : {&t.vehicle, &t.options, &t.task, &t.cost, &t.simulation})
    for (const std::string& l : x->lines) out.push_back(x->header + "." + l);
  return out;
}

/// The scenario each [[scenarios]] entry starts from: the shared tables of `s`, every other
/// key at its default.
Scenario entry_base(const Scenario& s) {
  Scenario base;
  copy_fields(quad_params_schema(), s.vehicle, base.vehicle);
  copy_fields(controller_options_schema(), s.controller, base.controller);
  copy_fields(cost_options_schema(), s.cost, base.cost);
  copy_fields(simulation_schema(), s, base);
  copy_fields(task_schema(), s, base);
  base.waypoints = s.waypoints;
  return base;
}

Table scenario_entry(const JobScenario& js, const Scenario& base, bool all) {
  Table t{"[scenarios]"};
  const Customs customs{
      {"label",
       [&](Table& tt) {
         if (all || js.label != plant_case_name(js.scenario.plant)) tt.add("label", toml_string(js.label));
       }},
      {"weight",
       [&](Table& tt) {
         if (all || js.weight != 1.0) tt.add("weight", toml_number(js.weight, "scenarios.weight"));
       }},
      // One entry per scenario, its seed in `seed`: `seeds` only abbreviates such entries.
      {"seeds", [](Table&) {}},
  };
  write_fields(t, scenario_entry_schema(), js.scenario, base, all, customs);
  return t;
}

// ---- [uncertainty] ---------------------------------------------------------------------

/// `m = { dist = "uniform", rel = 0.25 }`: the keys the reader reads for the kind
/// (distribution_keys()); DistributionOptions has no schema, so they are written by hand.
std::string distribution_text(const UncertainParameter& p, const Scenario& base, bool all) {
  const UncertainTarget& t = *p.target;
  const DistributionOptions& o = p.distribution.options();
  const DistributionOptions d;
  const std::string path = "uncertainty." + std::string(t.key);
  // What the reader derives rather than reads must be what it would derive.
  const double nominal = uncertainty_nominal(t, base);
  const bool has_mean = o.kind == DistributionKind::Normal && !o.relative;
  if (!has_mean && o.nominal != nominal)
    refuse(path, "its nominal value " + format_number(o.nominal) + " is not " + format_number(nominal) +
                     ", the value the reader makes it relative to");
  if (o.key != path) refuse(path, "its options name the key \"" + o.key + "\"");
  if (o.positive != t.positive) refuse(path, "its options' `positive` differs from the key's");
  std::string s = "{ dist = " + toml_string(distribution_kind_name(o.kind));
  auto add = [&](const char* k, const std::string& v) { s += std::string(", ") + k + " = " + v; };
  switch (o.kind) {
    case DistributionKind::Uniform:
      if (o.relative) add("rel", toml_number(o.fraction, path + ".rel"));
      else add("range", "[" + toml_number(o.lo, path + ".range") + ", " + toml_number(o.hi, path + ".range") + "]");
      break;
    case DistributionKind::Normal:
      if (o.relative) {
        add("rel_sd", toml_number(o.sd, path + ".rel_sd"));
      } else {
        if (all || o.nominal != nominal) add("mean", toml_number(o.nominal, path + ".mean"));
        add("sd", toml_number(o.sd, path + ".sd"));
      }
      if (all || o.truncation != d.truncation) add("truncation", toml_number(o.truncation, path + ".truncation"));
      break;
    case DistributionKind::List:
      add(o.relative ? "rel_values" : "values", toml_array(o.values, path + (o.relative ? ".rel_values" : ".values")));
      break;
  }
  return s + " }";
}

Table uncertainty_table(const UncertaintySet& u, const Scenario& base, bool all) {
  Table t{"uncertainty"};
  // The reader lists the parameters in uncertain_targets() order, one per key.
  std::size_t next = 0;
  const auto targets = uncertain_targets();
  for (const UncertainParameter& p : u.parameters) {
    if (!p.target) refuse("uncertainty", "a parameter without a target");
    std::size_t i = next;
    while (i < targets.size() && std::string_view(targets[i].key) != p.target->key) ++i;
    if (i == targets.size())
      refuse("uncertainty." + std::string(p.target->key),
             "listed out of the order of uncertain_targets() or twice; the reader lists each key once, in that order");
    next = i + 1;
  }
  Customs customs;
  for (const UncertainTarget& target : targets) {
    customs[target.key] = [&u, &base, &target, all](Table& tt) {
      for (const UncertainParameter& p : u.parameters)
        if (std::string_view(p.target->key) == target.key) tt.add(target.key, distribution_text(p, base, all));
    };
  }
  write_fields(t, uncertainty_schema(), u, UncertaintySet{}, all, customs);
  return t;
}

// ---- [optimizer] -----------------------------------------------------------------------

/// The keys of one options struct that `entry` reads; one that it does not read must be at
/// its default (the reader would refuse the key).
template <class O>
void optimizer_fields(Table& t, const OptimizerEntry& entry, const Schema<O>& sc, const O& o, bool all) {
  write_fields(t, sc, o, O{}, all, {}, [&](std::string_view k) { return entry.reads(k); });
  Table unread{"optimizer"};
  write_fields(unread, sc, o, O{}, false, {}, [&](std::string_view k) { return !entry.reads(k); });
  if (!unread.lines.empty())
    refuse("optimizer", unread.lines.front() + " is not read by " + entry.name +
                            "; a job file cannot set it for this algorithm");
}

Table optimizer_table(const JobSpec& job, bool all) {
  Table t{"optimizer"};
  t.always = true;
  const OptimizerEntry* entry = find_optimizer(job.algorithm);
  if (!entry) refuse("optimizer.algorithm", "\"" + job.algorithm + "\" is not an optimizer");
  // Always written: the one key every reader of a job looks for.
  t.add("algorithm", toml_string(entry->name));
  // One line per options struct of OptimizerOptions that has [optimizer] keys.
  optimizer_fields(t, *entry, cuckoo_options_schema(), job.optimizer.cuckoo, all);
  optimizer_fields(t, *entry, cmaes_options_schema(), job.optimizer.cmaes, all);
  // `population` is a key of NLopt's population methods and of NSGA-II: each writes its own.
  if (!entry->pareto()) optimizer_fields(t, *entry, nlopt_options_schema(), job.optimizer.nlopt, all);
  if (entry->pareto()) optimizer_fields(t, *entry, nsga2_options_schema(), job.optimizer.nsga2, all);
  optimizer_fields(t, *entry, auto_options_schema(), job.optimizer.portfolio, all);
  if (!job.optimizer.warm_start.empty()) t.add("warm_start", toml_string(job.optimizer.warm_start));
  return t;
}

// ---- the file --------------------------------------------------------------------------

std::string assemble(const std::string& comment, const std::vector<Table>& tables) {
  std::string out;
  if (!comment.empty()) {
    std::istringstream in(comment);
    for (std::string line; std::getline(in, line);) out += line.empty() ? "#\n" : "# " + line + "\n";
  }
  for (const Table& t : tables) {
    if (t.lines.empty() && !t.always) continue;
    // The top-level keys follow the comment; each table follows a blank line.
    if (!t.header.empty()) out += (out.empty() ? "[" : "\n[") + t.header + "]\n";
    for (const std::string& l : t.lines) out += l + "\n";
  }
  return out;
}

}  // namespace job_toml_detail

std::string job_toml(const JobSpec& job, const JobTomlOptions& options) {
  using namespace job_toml_detail;
  const bool all = options.all_keys;
  if (job.px4) refuse("controller.kind", "px4: the writer writes jobs of the paper's controllers; write a px4 job by hand (docs/px4.md#tuning-jobs)");
  if (job.scenarios.empty()) refuse("scenarios", "none; a job has at least one");
  const Scenario& first = job.scenarios.front().scenario;
  const std::vector<std::string> shared = shared_lines(first);
  for (const JobScenario& js : job.scenarios) {
    const std::vector<std::string> own = shared_lines(js.scenario);
    const auto [a, b] = std::mismatch(own.begin(), own.end(), shared.begin(), shared.end());
    if (a != own.end() || b != shared.end())
      refuse("scenarios", "scenario '" + js.label + "' has " + (a != own.end() ? *a : std::string("fewer keys")) +
                              ", scenario '" + job.scenarios.front().label + "' " +
                              (b != shared.end() ? *b : std::string("fewer keys")) +
                              "; the scenarios of a job file share [vehicle], [controller.options], [task], "
                              "[cost] and [simulation]");
  }
  const Scenario base = entry_base(first);

  std::vector<Table> tables;
  Table top{""};
  const Customs top_customs{
      {"output",
       [&](Table& t) {
         if (!job.output.empty() && (all || job.output != fs::path("runs") / job.name))
           t.add("output", toml_string(job.output.generic_string()));
       }},
  };
  Customs tables_of_top = top_customs;
  for (const char* k : {"vehicle", "controller", "task", "cost", "simulation", "scenarios", "uncertainty", "objective",
                        "constraints", "validation", "optimizer", "budget"})
    tables_of_top[k] = [](Table&) {};  // the tables below
  // An empty name means the file's stem (the reader's default): never written as "".
  write_fields(top, job_schema(), job, JobSpec{}, all, tables_of_top,
               [&](std::string_view k) { return !(k == "name" && job.name.empty()); });
  tables.push_back(top);

  SharedTables st = shared_tables(first, all);
  tables.push_back(st.vehicle);

  // [controller], [controller.bounds], [controller.options]
  const fs::path dir = options.base_dir.value_or(job.base_dir);
  const ControllerKeys ck = controller_keys(job, base_gains_text(job, dir));
  Table controller{"controller"};
  controller.always = true;
  Table bounds{"controller.bounds"};
  for (const auto& [name, b] : ck.bounds)
    bounds.add(name, "[" + toml_number(b.first, "controller.bounds." + name) + ", " +
                         toml_number(b.second, "controller.bounds." + name) + "]");
  const Customs controller_customs{
      {"free",
       [&](Table& t) {
         if (!all && job.space.names == job.base_gains.names) return;
         std::string v = "[";
         for (std::size_t i = 0; i < job.space.names.size(); ++i) v += (i ? ", " : "") + toml_string(job.space.names[i]);
         t.add("free", v + "]");
       }},
      {"bounds", [](Table&) {}},   // its own table, below
      {"options", [](Table&) {}},  // its own table, below
  };
  write_fields(controller, controller_table_schema(), ck.table, ControllerTable{}, all, controller_customs);
  tables.push_back(controller);
  tables.push_back(bounds);
  tables.push_back(st.options);
  tables.push_back(st.task);
  tables.push_back(st.cost);
  tables.push_back(st.simulation);

  // [[scenarios]]: one entry per scenario, unless the one scenario is the reader's own
  // (none listed: "nominal", weight 1, every entry key at its default).
  std::vector<Table> entries;
  for (const JobScenario& js : job.scenarios) entries.push_back(scenario_entry(js, base, all));
  const bool implicit = !all && job.scenarios.size() == 1 && entries.front().lines.empty() &&
                        job.scenarios.front().label == "nominal" && job.scenarios.front().weight == 1.0;
  if (!implicit)
    for (Table& e : entries) {
      e.always = true;
      tables.push_back(e);
    }

  if (!job.uncertainty.empty()) tables.push_back(uncertainty_table(job.uncertainty, base, all));
  else if (!job.uncertainty.parameters.empty())
    refuse("uncertainty.samples", "0 (no uncertainty set), but the set lists parameters");

  Table objective{"objective"}, constraints{"constraints"}, validation{"validation"}, budget{"budget"};
  const Customs objective_customs{{"objectives", [&](Table& t) {
                                      if (job.aggregate.mode != ObjectiveMode::Pareto) {
                                        if (!job.aggregate.objectives.empty())
                                          refuse("objective.objectives", "lists terms, which a job file cannot say "
                                                                         "without mode = \"pareto\"");
                                        return;
                                      }
                                      std::string v = "[";
                                      for (ObjectiveTerm term : job.aggregate.objectives)
                                        v += (v.size() > 1 ? ", \"" : "\"") + objective_term_name(term) + "\"";
                                      t.add("objectives", v + "]");
                                    }}};
  write_fields(objective, aggregate_options_schema(), job.aggregate, AggregateOptions{}, all, objective_customs);
  write_fields(constraints, constraint_options_schema(), job.constraints, ConstraintOptions{}, all);
  write_fields(validation, validation_options_schema(), job.validation, ValidationOptions{}, all);
  write_fields(budget, stop_criteria_schema(), job.budget, StopCriteria{}, all);
  budget.always = true;
  tables.push_back(objective);
  tables.push_back(constraints);
  tables.push_back(validation);
  tables.push_back(optimizer_table(job, all));
  tables.push_back(budget);
  return assemble(options.comment, tables);
}

}  // namespace quadtune
