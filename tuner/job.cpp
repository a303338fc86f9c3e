#include "tuner/job.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "core/join.hpp"

namespace quadtune {

namespace {

/// Reads one TOML table, remembering its dotted path and the keys it was asked for, so that
/// any other key is reported as unknown.
class TableReader {
 public:
  TableReader(const toml::table& t, std::string path, const std::string& origin)
      : t_(t), path_(std::move(path)), origin_(origin) {}

  std::string where(const toml::node* n) const {
    std::ostringstream os;
    os << origin_;
    const auto& src = n ? n->source() : t_.source();
    if (src.begin.line > 0) os << ":" << src.begin.line << ":" << src.begin.column;
    return os.str();
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }

  [[noreturn]] void fail(const toml::node* n, const std::string& k, const std::string& msg) const {
    throw JobError(where(n) + ": " + key(k) + ": " + msg);
  }

  const toml::node* get(const std::string& k) {
    asked_.insert(k);
    return t_.get(k);
  }

  bool has(const std::string& k) {
    asked_.insert(k);
    return t_.contains(k);
  }

  std::optional<double> number(const std::string& k) {
    const toml::node* n = get(k);
    if (!n) return std::nullopt;
    if (!n->is_number()) fail(n, k, "expected a number, got " + type_name(*n));
    const double v = n->value<double>().value();
    if (!std::isfinite(v)) fail(n, k, "expected a finite number");
    return v;
  }
  double number(const std::string& k, double def) { return number(k).value_or(def); }

  std::optional<std::int64_t> integer(const std::string& k) {
    const toml::node* n = get(k);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(n, k, "expected an integer, got " + type_name(*n));
    return n->value<std::int64_t>().value();
  }

  std::optional<std::string> string(const std::string& k) {
    const toml::node* n = get(k);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(n, k, "expected a string, got " + type_name(*n));
    return n->value<std::string>().value();
  }

  std::optional<bool> boolean(const std::string& k) {
    const toml::node* n = get(k);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) fail(n, k, "expected true or false, got " + type_name(*n));
    return n->value<bool>().value();
  }

  const toml::table* table(const std::string& k) {
    const toml::node* n = get(k);
    if (!n) return nullptr;
    if (!n->is_table()) fail(n, k, "expected a table, got " + type_name(*n));
    return n->as_table();
  }

  const toml::array* array(const std::string& k) {
    const toml::node* n = get(k);
    if (!n) return nullptr;
    if (!n->is_array()) fail(n, k, "expected an array, got " + type_name(*n));
    return n->as_array();
  }

  /// Throws on the first key nobody asked for.
  void reject_unknown(const std::string& expected) const {
    for (auto&& [k, v] : t_) {
      const std::string name(k.str());
      if (!asked_.count(name))
        fail(&v, name, "unknown key; expected one of " + expected);
    }
  }

  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string: return "a string";
      case toml::node_type::integer: return "an integer";
      case toml::node_type::floating_point: return "a number";
      case toml::node_type::boolean: return "a boolean";
      case toml::node_type::array: return "an array";
      case toml::node_type::table: return "a table";
      default: return "a date or time";
    }
  }

  const toml::table& raw() const { return t_; }
  const std::string& origin() const { return origin_; }
  const std::string& path() const { return path_; }

 private:
  const toml::table& t_;
  std::string path_;
  const std::string& origin_;
  std::set<std::string> asked_;
};

template <class Parse>
auto parse_enum(TableReader& r, const std::string& k, Parse parse, const std::string& expected)
    -> decltype(parse(std::string_view{})) {
  const auto s = r.string(k);
  if (!s) return std::nullopt;
  auto v = parse(*s);
  if (!v) r.fail(r.get(k), k, "\"" + *s + "\" is not valid; expected " + expected);
  return v;
}

void read_vehicle(TableReader r, QuadParams& p) {
  struct F { const char* name; double* field; };
  const F fields[] = {{"m", &p.m},       {"g", &p.g},       {"Ixx", &p.Ixx},   {"Iyy", &p.Iyy},
                      {"Izz", &p.Izz},   {"I_r", &p.I_r},   {"b", &p.b},       {"d", &p.d},
                      {"L", &p.L},       {"k_m", &p.k_m},   {"c_v", &p.c_v},   {"R_a", &p.R_a},
                      {"w_max", &p.w_max}, {"k1e", &p.k1e}, {"k2e", &p.k2e},   {"k3e", &p.k3e},
                      {"k4e", &p.k4e}};
  for (const F& f : fields)
    if (auto v = r.number(f.name)) *f.field = *v;
  r.reject_unknown("m, g, Ixx, Iyy, Izz, I_r, b, d, L, k_m, c_v, R_a, w_max, k1e, k2e, k3e, k4e");
  if (auto e = p.validate()) r.fail(nullptr, "", *e);
}

void read_controller_options(TableReader r, ControllerOptions& o) {
  o.filter_wn = r.number("filter_wn", o.filter_wn);
  if (auto b = r.boolean("thrust_floor")) o.thrust_floor = *b;
  o.thrust_floor_factor = r.number("thrust_floor_factor", o.thrust_floor_factor);
  if (auto b = r.boolean("tilt_limit")) o.tilt_limit = *b;
  o.tilt_max = r.number("tilt_max", o.tilt_max);
  o.sign_boundary = r.number("sign_boundary", o.sign_boundary);
  r.reject_unknown(
      "filter_wn, thrust_floor, thrust_floor_factor, tilt_limit, tilt_max, sign_boundary");
  if (auto e = o.validate()) r.fail(nullptr, "", *e);
}

/// [task], [cost], [simulation] fill a template scenario that each [[scenarios]] entry copies.
void read_task(TableReader r, Scenario& s) {
  if (auto k = parse_enum(r, "kind", parse_task_kind, "\"p2p\" or \"helix\"")) s.task.kind = *k;
  if (auto t = parse_enum(r, "traj", parse_traj_mode, "\"NT\" or \"T\"")) s.task.traj = *t;
  auto profile = parse_enum(r, "profile", parse_profile, "\"default\" or \"paper\"");
  apply_profile(s, profile.value_or(Profile::Default));
  if (auto y = parse_enum(r, "yaw", parse_yaw_mode, "\"shaped\" or \"steps\"")) s.task.yaw = *y;
  if (auto f = parse_enum(r, "feedforward", parse_feedforward, "\"full\" or \"none\""))
    s.feedforward = *f;
  if (auto b = r.boolean("velocity_continuous_join")) s.task.velocity_continuous_join = *b;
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
  r.reject_unknown("kind, traj, profile, yaw, feedforward, velocity_continuous_join, waypoints");
}

void read_cost(TableReader r, CostOptions& c) {
  c.w_tracking = r.number("w_tracking", c.w_tracking);
  c.w_mechanical = r.number("w_mechanical", c.w_mechanical);
  c.w_electrical = r.number("w_electrical", c.w_electrical);
  if (auto e = parse_enum(r, "electrical", parse_electrical_term,
                          "\"absolute\" or \"above_hover\""))
    c.electrical = *e;
  if (auto o = parse_enum(r, "objective", parse_objective, "\"L\" or \"L_rms\"")) c.objective = *o;
  r.reject_unknown("w_tracking, w_mechanical, w_electrical, electrical, objective");
  if (auto e = c.validate()) r.fail(nullptr, "", *e);
}

void read_simulation(TableReader r, Scenario& s) {
  if (auto m = parse_enum(r, "integrator", parse_integrator, "\"bs3\", \"rk4\" or \"dp45\""))
    s.method = *m;
  s.step = r.number("step", s.step);
  s.dp45_rtol = r.number("dp45_rtol", s.dp45_rtol);
  s.dp45_atol = r.number("dp45_atol", s.dp45_atol);
  s.divergence.max_tilt = r.number("max_tilt", s.divergence.max_tilt);
  s.divergence.max_position_error = r.number("max_position_error", s.divergence.max_position_error);
  s.divergence.penalty = r.number("divergence_penalty", s.divergence.penalty);
  r.reject_unknown(
      "integrator, step, dp45_rtol, dp45_atol, max_tilt, max_position_error, divergence_penalty");
}

/// One [[scenarios]] entry; a `seeds` array expands it into one scenario per seed.
void read_scenario_entry(TableReader r, const Scenario& base, std::vector<JobScenario>& out) {
  Scenario s = base;
  if (auto p = parse_enum(r, "plant", parse_plant_case, "\"nominal\" or \"perturbed\""))
    s.plant = *p;
  if (auto a = parse_enum(r, "actuator", parse_actuator, "\"ideal\" or \"clipped\"")) s.actuator = *a;
  s.perturbation_factor = r.number("perturbation_factor", s.perturbation_factor);
  if (auto b = r.boolean("drag")) s.drag = *b;
  if (auto b = r.boolean("gyroscopic")) s.gyroscopic = *b;
  if (auto b = r.boolean("noise")) s.noise.enabled = *b;
  s.noise.variance = r.number("noise_variance", s.noise.variance);
  s.noise.sensor_period = r.number("sensor_period", s.noise.sensor_period);
  if (const toml::array* w = r.array("wind")) {
    bool ok = w->size() == 3;
    for (size_t i = 0; ok && i < w->size(); ++i) ok = (*w)[i].is_number();
    if (!ok) r.fail(r.get("wind"), "wind", "expected an array of three numbers [m/s]");
    for (int i = 0; i < 3; ++i) s.wind_I[i] = (*w)[static_cast<size_t>(i)].value<double>().value();
  }
  // Effects the paper's plant lacks (docs/model.md), each off at its default 0.
  s.rotor_time_constant = r.number("rotor_time_constant", s.rotor_time_constant);
  s.measurement_delay = r.number("measurement_delay", s.measurement_delay);
  s.turbulence_w20 = r.number("turbulence", s.turbulence_w20);
  if (auto ts = r.integer("turbulence_seed")) {
    if (*ts < 0) r.fail(r.get("turbulence_seed"), "turbulence_seed", "expected an integer >= 0");
    s.turbulence_seed = static_cast<std::uint64_t>(*ts);
  }
  for (auto [k, field] : {std::pair<const char*, Vec3*>{"initial_position_offset",
                                                        &s.initial_position_offset},
                          {"initial_attitude_offset", &s.initial_attitude_offset}}) {
    const toml::array* a = r.array(k);
    if (!a) continue;
    bool ok = a->size() == 3;
    for (size_t i = 0; ok && i < a->size(); ++i) ok = (*a)[i].is_number();
    if (!ok) r.fail(r.get(k), k, "expected an array of three numbers");
    for (int i = 0; i < 3; ++i) (*field)[i] = (*a)[static_cast<size_t>(i)].value<double>().value();
  }
  // A key that would change nothing is refused, not dropped (docs/jobs.md#scenarios).
  if (!s.perturbed() && r.has("perturbation_factor"))
    r.fail(r.get("perturbation_factor"), "perturbation_factor",
           "scales the true mass and inertia of the perturbed plant only; this scenario's plant "
           "is \"nominal\" (set plant = \"perturbed\")");
  if (!s.noise.enabled.value_or(s.perturbed()))
    for (const char* k : {"noise_variance", "sensor_period"})
      if (r.has(k))
        r.fail(r.get(k), k, "sets the measurement noise, which is off in this scenario (set "
                            "noise = true)");
  if (r.has("wind") && !s.drag.value_or(s.perturbed()))
    r.fail(r.get("wind"), "wind", "acts through the drag model, which is off in this scenario "
                                  "(set drag = true)");
  if (r.has("turbulence") && s.turbulence_w20 > 0.0 && !s.drag.value_or(s.perturbed()))
    r.fail(r.get("turbulence"), "turbulence",
           "the gusts act through the drag model, which is off in this scenario (set drag = true)");
  if (r.has("turbulence_seed") && !(s.turbulence_w20 > 0.0))
    r.fail(r.get("turbulence_seed"), "turbulence_seed",
           "seeds the turbulence, which is off in this scenario (set turbulence = W20 > 0)");
  const double weight = r.number("weight", 1.0);
  if (!(weight > 0.0)) r.fail(r.get("weight"), "weight", "expected a number > 0");
  std::string label = r.string("label").value_or(std::string(plant_case_name(s.plant)));

  std::vector<std::uint64_t> seeds;
  if (auto one = r.integer("seed")) {
    if (*one < 0) r.fail(r.get("seed"), "seed", "expected an integer >= 0");
    seeds.push_back(static_cast<std::uint64_t>(*one));
  }
  if (const toml::array* a = r.array("seeds")) {
    if (a->empty()) r.fail(r.get("seeds"), "seeds", "expected a non-empty array of integers");
    for (const toml::node& n : *a) {
      if (!n.is_integer() || n.value<std::int64_t>().value() < 0)
        r.fail(&n, "seeds", "expected integers >= 0");
      seeds.push_back(static_cast<std::uint64_t>(n.value<std::int64_t>().value()));
    }
  }
  r.reject_unknown(
      "label, plant, actuator, perturbation_factor, drag, gyroscopic, noise, noise_variance, "
      "sensor_period, wind, rotor_time_constant, measurement_delay, turbulence, "
      "turbulence_seed, initial_position_offset, initial_attitude_offset, weight, seed, seeds");
  if (seeds.empty()) seeds.push_back(s.seed);
  for (std::uint64_t seed : seeds) {
    Scenario si = s;
    si.seed = seed;
    if (auto e = si.validate()) r.fail(nullptr, "", *e);
    const std::string l = seeds.size() > 1 ? label + " seed " + std::to_string(seed) : label;
    out.push_back({l, si, weight});
  }
}

void read_controller(TableReader r, const std::filesystem::path& base_dir, JobSpec& job,
                     ControllerOptions& options) {
  const auto kind = parse_enum(r, "kind", parse_controller_kind,
                               "\"pc\", \"wc\", \"mc\" or \"sc\"");
  if (!kind) r.fail(nullptr, "kind", "missing; expected \"pc\", \"wc\", \"mc\" or \"sc\"");
  job.controller = *kind;

  const std::string base = r.string("base_gains").value_or("paper");
  if (base == "paper") {
    job.base_gains = paper_gains(job.controller);
    job.base_gains_source = "paper";
  } else {
    std::filesystem::path p(base);
    if (p.is_relative()) p = base_dir / p;
    try {
      job.base_gains = read_gain_set(p);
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
  std::vector<std::string> free = all;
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

  const double factor = r.number("bounds_factor", 10.0);
  if (!(factor > 1.0)) r.fail(r.get("bounds_factor"), "bounds_factor", "expected a number > 1");
  Scale scale = Scale::Log;
  if (auto s = r.string("scale")) {
    if (*s == "log") scale = Scale::Log;
    else if (*s == "linear") scale = Scale::Linear;
    else r.fail(r.get("scale"), "scale", "\"" + *s + "\" is not valid; expected \"log\" or \"linear\"");
  }

  Eigen::VectorXd base_values(static_cast<Eigen::Index>(free.size()));
  for (size_t i = 0; i < free.size(); ++i) {
    const auto it = std::find(all.begin(), all.end(), free[i]);
    base_values[static_cast<Eigen::Index>(i)] =
        job.base_gains.values[static_cast<Eigen::Index>(it - all.begin())];
  }
  Eigen::VectorXd lo = base_values / factor, hi = base_values * factor;
  std::vector<Scale> scales(free.size(), scale);
  for (size_t i = 0; i < free.size(); ++i) {
    // A zero base gain has no log neighbourhood: it gets a linear range [0, 1] unless given.
    if (base_values[static_cast<Eigen::Index>(i)] <= 0.0) {
      lo[static_cast<Eigen::Index>(i)] = 0.0;
      hi[static_cast<Eigen::Index>(i)] = 1.0;
      scales[i] = Scale::Linear;
    }
  }
  if (const toml::table* bt = r.table("bounds")) {
    TableReader b(*bt, r.key("bounds"), r.origin());
    for (size_t i = 0; i < free.size(); ++i) {
      const toml::array* a = b.array(free[i]);
      if (!a) continue;
      if (a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
        b.fail(b.get(free[i]), free[i], "expected [lower, upper], two numbers");
      const double l = (*a)[0].value<double>().value(), u = (*a)[1].value<double>().value();
      if (!(l < u)) {
        std::ostringstream os;
        os << "lower bound " << l << " is not below upper bound " << u;
        b.fail(b.get(free[i]), free[i], os.str());
      }
      if (l < 0.0) b.fail(b.get(free[i]), free[i], "gains are >= 0: expected lower >= 0");
      lo[static_cast<Eigen::Index>(i)] = l;
      hi[static_cast<Eigen::Index>(i)] = u;
      if (scales[i] == Scale::Log && l <= 0.0) scales[i] = Scale::Linear;
    }
    b.reject_unknown("the free gains' names, each = [lower, upper]");
  }
  job.space.names = free;
  job.space.lower = lo;
  job.space.upper = hi;
  job.space.scales = scales;
  if (auto e = job.space.validate()) r.fail(nullptr, "bounds", *e);

  if (const toml::table* ot = r.table("options"))
    read_controller_options(TableReader(*ot, r.key("options"), r.origin()), options);
  r.reject_unknown("kind, base_gains, free, bounds_factor, scale, bounds, options");
}

void read_optimizer(TableReader r, JobSpec& job) {
  job.algorithm = r.string("algorithm").value_or("csa");
  std::string lower = job.algorithm;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  const bool csa = lower == "csa" || lower == "cuckoo";
  if (!csa) {
    bool known = false;
    std::string list = "csa";
    for (const auto& a : nlopt_algorithm_names()) {
      list += ", " + a;
      std::string al = a;
      std::transform(al.begin(), al.end(), al.begin(), ::tolower);
      if (al == lower) {
        known = true;
        job.algorithm = a;
      }
    }
    if (!known) r.fail(r.get("algorithm"), "algorithm", "\"" + job.algorithm +
                                                         "\" is not offered; expected one of " + list);
  } else {
    job.algorithm = "csa";
  }
  if (auto v = r.integer("nests")) job.cuckoo.nests = static_cast<int>(*v);
  job.cuckoo.pa = r.number("pa", job.cuckoo.pa);
  job.cuckoo.beta = r.number("beta", job.cuckoo.beta);
  job.cuckoo.alpha = r.number("alpha", job.cuckoo.alpha);
  if (auto s = r.string("local_algorithm")) job.nlopt.local_algorithm = *s;
  if (auto v = r.integer("population")) job.nlopt.population = static_cast<int>(*v);
  job.nlopt.xtol_rel = r.number("xtol_rel", job.nlopt.xtol_rel);
  job.nlopt.ftol_rel = r.number("ftol_rel", job.nlopt.ftol_rel);
  r.reject_unknown(
      "algorithm, nests, pa, beta, alpha, local_algorithm, population, xtol_rel, ftol_rel");
  if (auto e = csa ? job.cuckoo.validate() : job.nlopt.validate()) r.fail(nullptr, "", *e);
}

void read_budget(TableReader r, StopCriteria& b) {
  if (auto v = r.integer("max_evaluations")) b.max_evaluations = *v;
  if (auto v = r.integer("max_generations")) b.max_generations = *v;
  if (auto v = r.number("target_cost")) b.target_cost = *v;
  b.wall_seconds = r.number("wall_seconds", b.wall_seconds);
  if (auto v = r.integer("stagnation_generations")) b.stagnation_generations = *v;
  b.stagnation_tolerance = r.number("stagnation_tolerance", b.stagnation_tolerance);
  r.reject_unknown(
      "max_evaluations, max_generations, target_cost, wall_seconds, stagnation_generations, "
      "stagnation_tolerance");
  if (auto e = b.validate()) r.fail(nullptr, "", *e);
}

/// One [uncertainty] entry: `m = { dist = "uniform", rel = 0.2 }` and the like.
UncertainParameter read_distribution(TableReader& parent, const std::string& key,
                                     const UncertainTarget& target, double nominal) {
  const toml::table* t = parent.table(key);
  TableReader r(*t, parent.key(key), parent.origin());
  DistributionOptions o;
  o.key = parent.key(key);
  o.nominal = nominal;
  o.positive = target.positive;
  const auto kind = parse_enum(r, "dist", parse_distribution_kind, "\"uniform\", \"normal\" or \"list\"");
  if (!kind) r.fail(r.get("dist"), "dist", "missing; expected \"uniform\", \"normal\" or \"list\"");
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
      break;
    case DistributionKind::List:
      o.relative = relative_or_absolute("rel_values", "values");
      o.values = number_list(o.relative ? "rel_values" : "values");
      break;
  }
  r.reject_unknown(o.kind == DistributionKind::Uniform ? "dist, rel, range"
                   : o.kind == DistributionKind::Normal ? "dist, rel_sd, sd, truncation"
                                                        : "dist, rel_values, values");
  if (auto e = o.validate()) throw JobError(r.where(t) + ": " + *e);
  UncertainParameter p;
  p.target = &target;
  p.distribution = Distribution(o);
  return p;
}

void read_uncertainty(TableReader r, const Scenario& base, UncertaintySet& u) {
  const auto n = r.integer("samples");
  if (!n) r.fail(nullptr, "samples", "missing; expected the number of scenarios to draw, an integer >= 1");
  if (*n < 1) r.fail(r.get("samples"), "samples", "= " + std::to_string(*n) + ": expected an integer >= 1");
  u.samples = static_cast<std::size_t>(*n);
  if (auto s = r.integer("seed")) {
    if (*s < 0) r.fail(r.get("seed"), "seed", "expected an integer >= 0");
    u.seed = static_cast<std::uint64_t>(*s);
  }
  if (auto m = r.string("sampling"); m && *m != "lhs")
    r.fail(r.get("sampling"), "sampling", "\"" + *m + "\" is not offered; expected \"lhs\" (Latin hypercube)");
  std::string known = "samples, seed, sampling";
  for (const UncertainTarget& t : uncertain_targets()) {
    known += std::string(", ") + t.key;
    if (!r.has(t.key)) continue;
    double nominal = 0.0;
    if (t.param) nominal = base.vehicle.*t.param;
    else if (t.sample_field == 0) nominal = base.noise.variance;
    u.parameters.push_back(read_distribution(r, t.key, t, nominal));
  }
  r.reject_unknown(known);
}

void read_objective(TableReader r, AggregateOptions& a) {
  if (auto k = parse_enum(r, "aggregate", parse_aggregate_kind,
                          "\"mean\", \"worst\", \"cvar\" or \"mean_plus_std\""))
    a.kind = *k;
  if (r.has("cvar_level") && a.kind != AggregateKind::CVaR)
    r.fail(r.get("cvar_level"), "cvar_level", "applies to aggregate = \"cvar\" only");
  if (r.has("kappa") && a.kind != AggregateKind::MeanPlusStd)
    r.fail(r.get("kappa"), "kappa", "applies to aggregate = \"mean_plus_std\" only");
  a.alpha = r.number("cvar_level", a.alpha);
  a.kappa = r.number("kappa", a.kappa);
  r.reject_unknown("aggregate, cvar_level, kappa");
  a.key = "objective";
  if (auto e = a.validate()) throw JobError(r.where(nullptr) + ": " + *e);
}

void read_constraints(TableReader r, ControllerKind controller, ConstraintOptions& c) {
  if (auto b = r.boolean("theorem1")) {
    if (*b && controller != ControllerKind::PC)
      r.fail(r.get("theorem1"), "theorem1",
             "Theorem 1 gives conditions for the PC controller only; this job tunes " +
                 std::string(controller_kind_name(controller)));
    c.theorem1 = *b;
  }
  c.theorem1_options.epsilon1 = r.number("epsilon1", c.theorem1_options.epsilon1);
  c.theorem1_options.epsilon2 = r.number("epsilon2", c.theorem1_options.epsilon2);
  c.theorem1_options.epsilon3 = r.number("epsilon3", c.theorem1_options.epsilon3);
  if (auto v = r.number("max_infeasible_fraction")) c.max_infeasible_fraction = *v;
  if (auto v = r.number("max_peak_current")) c.max_peak_current = *v;
  if (auto v = r.number("max_tilt")) c.max_tilt = *v;
  r.reject_unknown("theorem1, epsilon1, epsilon2, epsilon3, max_infeasible_fraction, max_peak_current, max_tilt");
  if (auto e = c.validate()) throw JobError(r.where(nullptr) + ": " + *e);
}

void read_validation(TableReader r, ValidationOptions& v) {
  if (auto n = r.integer("runs")) v.runs = *n;
  if (auto s = r.integer("seed")) {
    if (*s < 0) r.fail(r.get("seed"), "seed", "expected an integer >= 0");
    v.seed = static_cast<std::uint64_t>(*s);
  }
  r.reject_unknown("runs, seed");
  if (auto e = v.validate()) throw JobError(r.where(nullptr) + ": " + *e);
}

}  // namespace

GainSet JobSpec::gains_at(const Eigen::VectorXd& free_params) const {
  GainSet g = base_gains;
  for (int i = 0; i < space.dim(); ++i) {
    const auto it = std::find(g.names.begin(), g.names.end(), space.names[static_cast<size_t>(i)]);
    g.values[static_cast<Eigen::Index>(it - g.names.begin())] = free_params[i];
  }
  return g;
}

JobSpec parse_job_text(const std::string& text, const std::string& origin,
                       const std::filesystem::path& base_dir) {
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
  TableReader r(root, "", origin);
  job.name = r.string("name").value_or(std::filesystem::path(origin).stem().string());
  if (auto s = r.integer("seed")) {
    if (*s < 0) r.fail(r.get("seed"), "seed", "expected an integer >= 0");
    job.seed = static_cast<std::uint64_t>(*s);
  }
  if (auto o = r.string("output")) {
    std::filesystem::path p(*o);
    job.output = p;  // relative to the working directory, like --out
  } else {
    job.output = std::filesystem::path("runs") / job.name;
  }
  if (auto c = r.integer("checkpoint_every")) {
    if (*c < 1) r.fail(r.get("checkpoint_every"), "checkpoint_every", "expected an integer >= 1");
    job.checkpoint_every = *c;
  }

  Scenario base;
  if (const toml::table* t = r.table("vehicle")) read_vehicle(TableReader(*t, "vehicle", origin), base.vehicle);
  const toml::table* ct = r.table("controller");
  if (!ct) throw JobError(origin + ": controller: missing table [controller]; expected at least kind = \"pc\"|\"wc\"|\"mc\"|\"sc\"");
  read_controller(TableReader(*ct, "controller", origin), base_dir, job, base.controller);
  if (const toml::table* t = r.table("task")) read_task(TableReader(*t, "task", origin), base);
  else apply_profile(base, Profile::Default);
  if (const toml::table* t = r.table("cost")) read_cost(TableReader(*t, "cost", origin), base.cost);
  if (const toml::table* t = r.table("simulation")) read_simulation(TableReader(*t, "simulation", origin), base);

  if (const toml::array* a = r.array("scenarios")) {
    for (const toml::node& n : *a) {
      if (!n.is_table()) r.fail(&n, "scenarios", "expected [[scenarios]] tables");
      read_scenario_entry(TableReader(*n.as_table(), "scenarios", origin), base, job.scenarios);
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
      }
    }
  }
  if (const toml::table* t = r.table("objective")) read_objective(TableReader(*t, "objective", origin), job.aggregate);
  if (const toml::table* t = r.table("constraints"))
    read_constraints(TableReader(*t, "constraints", origin), job.controller, job.constraints);
  if (const toml::table* t = r.table("validation")) read_validation(TableReader(*t, "validation", origin), job.validation);
  if (const toml::table* t = r.table("optimizer")) read_optimizer(TableReader(*t, "optimizer", origin), job);
  const toml::table* bt = r.table("budget");
  if (!bt) throw JobError(origin + ": budget: missing table [budget]; expected max_evaluations, max_generations or wall_seconds");
  read_budget(TableReader(*bt, "budget", origin), job.budget);
  r.reject_unknown(
      "name, seed, output, checkpoint_every, vehicle, controller, task, cost, simulation, "
      "scenarios, uncertainty, objective, constraints, validation, optimizer, budget");
  if (job.algorithm == "csa" && job.budget.max_evaluations > 0 &&
      job.budget.max_evaluations < job.cuckoo.nests)
    throw JobError(origin + ": budget.max_evaluations = " + std::to_string(job.budget.max_evaluations) +
                   ": below one population of " + std::to_string(job.cuckoo.nests) + " nests");
  return job;
}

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
