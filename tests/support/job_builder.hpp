#pragma once
// Jobs for tests and benchmarks, built in code instead of written as TOML:
//
//   JobBuilder().name("quick").controller("pc").task("p2p").profile("paper")
//       .algorithm("csa").nests(5).max_generations(1)
//       .scenario("nominal").label("light")
//       .scenario("perturbed", [](Scenario& s) { s.perturbation_factor = 5; }).label("heavy")
//       .toml()      // the job file (tuner/jobs/job_writer.hpp)
//       .spec()      // that file as parse_job_text reads it
//       .write(dir / "job.toml")
//
// Each call sets what the job-file key of the same name sets, with the reader's meaning
// (docs/jobs.md): the profile applies to the task's kind, a scenario entry starts from the
// tables the scenarios share, relative distributions are relative to the [vehicle] value.
// spec() goes through the text, so a builder never makes a JobSpec that no file could.
// A test of a bad key keeps its literal TOML: bad input cannot be built from valid calls.
//
// Header-only and free of the other test helpers, so that bench/ includes it too
// ("tests/support/job_builder.hpp" from the source root).
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/enums.hpp"
#include "core/gain_set.hpp"
#include "core/scenario.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/jobs/job_schema.hpp"
#include "tuner/jobs/job_writer.hpp"

namespace quadtune::testing {

class JobBuilder {
 public:
  // ---- the top level ----
  JobBuilder& name(std::string n) { name_ = std::move(n); return *this; }
  JobBuilder& seed(std::uint64_t s) { seed_ = s; return *this; }
  JobBuilder& output(std::filesystem::path p) { output_ = std::move(p); return *this; }
  JobBuilder& checkpoint_every(long n) { checkpoint_every_ = n; return *this; }
  /// 0: after every batch, what a test that waits for N checkpointed batches needs.
  JobBuilder& checkpoint_seconds(double s) { checkpoint_seconds_ = s; return *this; }

  // ---- [controller] ----
  JobBuilder& controller(std::string_view kind) { kind_ = parse_name(controller_kind_table(), kind, "controller.kind"); return *this; }
  /// base_gains = a gain-set file (read when the job is built); the job file names it
  /// relative to the folder it is written to.
  JobBuilder& base_gains_file(std::filesystem::path file) { gains_file_ = std::move(file); return *this; }
  JobBuilder& free(std::vector<std::string> gains) { free_ = std::move(gains); return *this; }
  JobBuilder& bounds_factor(double f) { bounds_factor_ = f; return *this; }
  JobBuilder& scale(std::string_view s) { scale_ = parse_name(scale_table(), s, "controller.scale"); return *this; }
  /// [controller.bounds]: `gain = [lower, upper]`.
  JobBuilder& bounds(std::string gain, double lower, double upper) {
    bounds_.push_back({std::move(gain), {lower, upper}});
    return *this;
  }
  /// [controller.options]
  JobBuilder& controller_options(std::function<void(ControllerOptions&)> edit) {
    return shared([edit = std::move(edit)](Scenario& s) { edit(s.controller); });
  }

  // ---- [task] and the tables every scenario shares ----
  JobBuilder& task(std::string_view kind) { task_ = parse_name(task_kind_table(), kind, "task.kind"); return *this; }
  JobBuilder& traj(std::string_view mode) { traj_ = parse_name(traj_mode_table(), mode, "task.traj"); return *this; }
  JobBuilder& profile(std::string_view p) { profile_ = parse_name(profile_table(), p, "task.profile"); return *this; }
  /// [vehicle]
  JobBuilder& vehicle(std::function<void(QuadParams&)> edit) {
    return shared([edit = std::move(edit)](Scenario& s) { edit(s.vehicle); });
  }
  /// [cost]
  JobBuilder& cost(std::function<void(CostOptions&)> edit) {
    return shared([edit = std::move(edit)](Scenario& s) { edit(s.cost); });
  }
  /// Any key of [task], [simulation], [vehicle], [cost] or [controller.options], on the
  /// scenario every entry starts from (after the profile).
  JobBuilder& shared(std::function<void(Scenario&)> edit) { shared_.push_back(std::move(edit)); return *this; }

  // ---- [[scenarios]] (none: the reader's one nominal scenario) ----
  /// An entry on `plant`; `edit` sets its other [[scenarios]] keys on the scenario it starts
  /// from (seed, rotor_time_constant, wind, ...). The integrator, the step and the other keys
  /// of the shared tables are the job's, set with shared(): a file cannot give them per
  /// scenario, so the writer refuses scenarios that differ in them.
  JobBuilder& scenario(std::string_view plant = "nominal", std::function<void(Scenario&)> edit = {}) {
    entries_.push_back({parse_name(plant_case_table(), plant, "scenarios.plant"), {}, 1.0, std::move(edit)});
    return *this;
  }
  /// The last entry's label (without one: the plant's name, as the reader says).
  JobBuilder& label(std::string l) { last_entry("label").label = std::move(l); return *this; }
  /// The last entry's weight in the mean.
  JobBuilder& weight(double w) { last_entry("weight").weight = w; return *this; }

  // ---- [uncertainty] ----
  JobBuilder& uncertainty(std::size_t samples, std::uint64_t seed = 1) {
    samples_ = samples;
    uncertainty_seed_ = seed;
    return *this;
  }
  /// `key = { dist = "uniform", rel = fraction }`
  JobBuilder& uniform(std::string key, double fraction) {
    DistributionOptions o;
    o.kind = DistributionKind::Uniform;
    o.fraction = fraction;
    return distribution(std::move(key), o);
  }
  /// `key = { dist = "uniform", range = [lo, hi] }`
  JobBuilder& uniform_range(std::string key, double lo, double hi) {
    DistributionOptions o;
    o.kind = DistributionKind::Uniform;
    o.relative = false;
    o.lo = lo;
    o.hi = hi;
    return distribution(std::move(key), o);
  }
  /// `key = { dist = "normal", rel_sd = sd }`
  JobBuilder& normal(std::string key, double relative_sd) {
    DistributionOptions o;
    o.kind = DistributionKind::Normal;
    o.sd = relative_sd;
    return distribution(std::move(key), o);
  }
  /// `key = { dist = "normal", sd = sd }`, and `mean` when given.
  JobBuilder& normal_absolute(std::string key, double sd, std::optional<double> mean = {}) {
    DistributionOptions o;
    o.kind = DistributionKind::Normal;
    o.relative = false;
    o.sd = sd;
    return distribution(std::move(key), o, mean);
  }
  /// `key = { dist = "list", values = [...] }` (or rel_values when relative).
  JobBuilder& list(std::string key, std::vector<double> values, bool relative = false) {
    DistributionOptions o;
    o.kind = DistributionKind::List;
    o.relative = relative;
    o.values = std::move(values);
    return distribution(std::move(key), o);
  }
  /// Any distribution; key path, positivity and nominal are filled in as the reader does.
  JobBuilder& distribution(std::string key, DistributionOptions o, std::optional<double> mean = {}) {
    distributions_.push_back({std::move(key), std::move(o), mean});
    return *this;
  }

  // ---- [objective], [constraints], [validation] ----
  JobBuilder& objective(std::function<void(AggregateOptions&)> edit) { return edit_spec([e = std::move(edit)](JobSpec& j) { e(j.aggregate); }); }
  /// aggregate = "cvar", cvar_level = level
  JobBuilder& cvar(double level) {
    return objective([level](AggregateOptions& a) {
      a.kind = AggregateKind::CVaR;
      a.alpha = level;
    });
  }
  JobBuilder& constraints(std::function<void(ConstraintOptions&)> edit) { return edit_spec([e = std::move(edit)](JobSpec& j) { e(j.constraints); }); }
  JobBuilder& validation(std::function<void(ValidationOptions&)> edit) { return edit_spec([e = std::move(edit)](JobSpec& j) { e(j.validation); }); }
  JobBuilder& validation_runs(long runs) { return validation([runs](ValidationOptions& v) { v.runs = runs; }); }

  // ---- [optimizer] ----
  JobBuilder& algorithm(std::string name) { algorithm_ = std::move(name); return *this; }
  JobBuilder& optimizer(std::function<void(OptimizerOptions&)> edit) { return edit_spec([e = std::move(edit)](JobSpec& j) { e(j.optimizer); }); }
  JobBuilder& nests(int n) { return optimizer([n](OptimizerOptions& o) { o.cuckoo.nests = n; }); }
  JobBuilder& pa(double p) { return optimizer([p](OptimizerOptions& o) { o.cuckoo.pa = p; }); }

  // ---- [budget] ----
  JobBuilder& budget(std::function<void(StopCriteria&)> edit) { return edit_spec([e = std::move(edit)](JobSpec& j) { e(j.budget); }); }
  JobBuilder& max_evaluations(long n) { return budget([n](StopCriteria& b) { b.max_evaluations = n; }); }
  JobBuilder& max_generations(long n) { return budget([n](StopCriteria& b) { b.max_generations = n; }); }
  JobBuilder& wall_seconds(double s) { return budget([s](StopCriteria& b) { b.wall_seconds = s; }); }

  // ---- results ----
  /// The job file (only the keys that differ from their defaults, unless options say so).
  [[nodiscard]] std::string toml(const JobTomlOptions& options = {}) const { return job_toml(draft(), options); }
  /// The job file as the reader reads it from `origin` (which names it in messages and, when
  /// the job has no name, gives the name) with relative paths against `base_dir`.
  [[nodiscard]] JobSpec spec(const std::string& origin = "job.toml", const std::filesystem::path& base_dir = ".") const {
    JobTomlOptions o;
    o.base_dir = base_dir;
    return parse_job_text(toml(o), origin, base_dir);
  }
  /// Writes the job file to `file` (its folder created) and returns the path.
  std::filesystem::path write(const std::filesystem::path& file, std::string comment = {}) const {
    JobTomlOptions o;
    o.comment = std::move(comment);
    o.base_dir = file.parent_path();
    const std::string text = toml(o);
    if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path());
    std::ofstream out(file, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error(file.string() + ": cannot write the job file");
    return file;
  }

  /// The JobSpec the calls describe, before the round trip through the text (what the
  /// writer writes).
  [[nodiscard]] JobSpec draft() const {
    JobSpec j;
    j.name = name_;
    j.seed = seed_;
    j.output = output_;
    j.checkpoint_every = checkpoint_every_;
    j.checkpoint_seconds = checkpoint_seconds_;
    j.base_dir = ".";
    j.controller = kind_;
    if (gains_file_) {
      j.base_gains = read_gain_set(*gains_file_);
      j.base_gains_source = gains_file_->lexically_normal().string();
    } else {
      j.base_gains = paper_gains(kind_);
      j.base_gains_source = "paper";
    }
    j.space = default_search_space(j.base_gains, free_.empty() ? j.base_gains.names : free_, bounds_factor_, scale_);
    for (const auto& [gain, b] : bounds_) {
      const auto it = std::find(j.space.names.begin(), j.space.names.end(), gain);
      if (it == j.space.names.end()) throw std::invalid_argument("JobBuilder: bounds for " + gain + ", which is not free");
      set_gain_bounds(j.space, static_cast<std::size_t>(it - j.space.names.begin()), b.first, b.second);
    }

    Scenario base;
    base.task.kind = task_;
    base.task.traj = traj_;
    apply_profile(base, profile_);
    for (const auto& e : shared_) e(base);
    for (const Entry& e : entries_) {
      Scenario s = base;
      s.plant = e.plant;
      if (e.edit) e.edit(s);
      j.scenarios.push_back({e.label.empty() ? std::string(plant_case_name(s.plant)) : e.label, s, e.weight});
    }
    if (j.scenarios.empty()) j.scenarios.push_back({"nominal", base, 1.0});

    j.uncertainty.samples = samples_;
    j.uncertainty.seed = uncertainty_seed_;
    // The reader lists the parameters in uncertain_targets() order.
    const auto targets = uncertain_targets();
    for (const UncertainTarget& t : targets)
      for (const auto& d : distributions_)
        if (d.key == t.key) j.uncertainty.parameters.push_back(uncertain_parameter(d.key, d.options, base, d.mean));
    for (const auto& d : distributions_)
      if (std::none_of(targets.begin(), targets.end(), [&](const UncertainTarget& t) { return d.key == t.key; }))
        throw std::invalid_argument("JobBuilder: uncertainty." + d.key + " is not a key of [uncertainty]");

    const OptimizerEntry* entry = find_optimizer(algorithm_);
    j.algorithm = entry ? entry->name : algorithm_;
    for (const auto& e : spec_edits_) e(j);
    j.optimizer.seed = j.seed;
    j.optimizer.dim = j.space.dim();
    return j;
  }

 private:
  template <class E>
  static E parse_name(const EnumTable<E>& table, std::string_view name, const char* key) {
    const auto v = table.parse(name);
    if (!v) throw std::invalid_argument(std::string("JobBuilder: ") + key + " = \"" + std::string(name) +
                                        "\": expected " + table.expected());
    return *v;
  }
  struct Entry {
    PlantCase plant;
    std::string label;  ///< empty: the plant's name
    double weight;
    std::function<void(Scenario&)> edit;
  };
  Entry& last_entry(const char* what) {
    if (entries_.empty()) throw std::logic_error(std::string("JobBuilder: ") + what + " before any scenario()");
    return entries_.back();
  }
  JobBuilder& edit_spec(std::function<void(JobSpec&)> e) {
    spec_edits_.push_back(std::move(e));
    return *this;
  }

  struct UncertainKey {
    std::string key;
    DistributionOptions options;
    std::optional<double> mean;
  };

  std::string name_;
  std::uint64_t seed_ = JobSpec{}.seed;
  std::filesystem::path output_;
  long checkpoint_every_ = JobSpec{}.checkpoint_every;
  double checkpoint_seconds_ = JobSpec{}.checkpoint_seconds;
  ControllerKind kind_ = ControllerKind::PC;
  std::optional<std::filesystem::path> gains_file_;
  std::vector<std::string> free_;
  double bounds_factor_ = ControllerTable{}.bounds_factor;
  Scale scale_ = ControllerTable{}.scale;
  std::vector<std::pair<std::string, std::pair<double, double>>> bounds_;
  TaskKind task_ = Scenario{}.task.kind;
  TrajMode traj_ = Scenario{}.task.traj;
  Profile profile_ = Profile::Default;
  std::vector<std::function<void(Scenario&)>> shared_;
  std::vector<Entry> entries_;
  std::size_t samples_ = 0;
  std::uint64_t uncertainty_seed_ = UncertaintySet{}.seed;
  std::vector<UncertainKey> distributions_;
  std::string algorithm_ = JobSpec{}.algorithm;
  std::vector<std::function<void(JobSpec&)>> spec_edits_;
};

}  // namespace quadtune::testing
