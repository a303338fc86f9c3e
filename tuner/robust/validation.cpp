#include "tuner/robust/validation.hpp"

#include "core/px4/px4_gains.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <mutex>
#include <numeric>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "core/controllers/any_controller.hpp"
#include "core/simd/lane_batch.hpp"
#include "core/version.hpp"
#include "report/markdown_table.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/evaluation/checkpoint.hpp"
#include "tuner/evaluation/lane_groups.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/benchmark/optimizer_benchmark.hpp"  // quantile (type 7)
#include "tuner/evaluation/thread_pool.hpp"

namespace quadtune {

namespace {

/// Keeps ||e_pos|| of every `stride`-th grid sample: one allocation per run (reserved at
/// begin), nothing per step.
class PositionErrorSink final : public SampleSink {
 public:
  PositionErrorSink(long stride, std::vector<double>& out) : stride_(stride), out_(out) {}
  void begin(long samples) override {
    out_.clear();
    out_.reserve(static_cast<std::size_t>(samples / stride_ + 1));
  }
  void record(const Sample& s) override {
    if (k_ % stride_ == 0) out_.push_back(s.e_pos.norm());
    ++k_;
  }

 private:
  long stride_;
  long k_ = 0;
  std::vector<double>& out_;
};

bool shell_safe(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.' ||
           c == '/' || c == '=' || c == ':' || c == '+' || c == ',';
  });
}

std::string shell_quote(const std::string& s) {
  if (shell_safe(s)) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string mass_text(double m) { return report::format_significant(m, 6) + " kg"; }

nlohmann::json run_json(const ValidationResult& r, std::size_t i, bool with_command) {
  const ValidationRun& v = r.run[i];
  nlohmann::json j;
  j["run"] = v.run;
  j["label"] = v.label;
  j["scenario"] = v.scenario;
  j["status"] = v.error.empty() ? std::string(run_status_name(v.status)) : std::string("error");
  j["completed"] = v.completed;
  j["failed"] = v.failed;
  nlohmann::json reasons = nlohmann::json::array();
  for (const ValidationFailureReason& f : v.reasons) reasons.push_back({{"kind", f.kind}, {"text", f.text}});
  j["reasons"] = reasons;
  j["sentence"] = v.sentence;
  if (!v.error.empty()) j["error"] = v.error;
  j["mass"] = v.mass;
  j["L"] = v.L;
  j["L_rms"] = v.L_rms;
  j["objective"] = v.objective;
  j["peak_current"] = v.peak_current;
  j["infeasible_fraction"] = v.infeasible_fraction;
  j["t_end"] = v.t_end;
  if (with_command) j["reproduce"] = reproduce_command(r, v.run);
  return j;
}

/// The reasons run `v` fails for under `limits` (`pc`: the set's gains when Theorem 1 is
/// checked). A run can fail for several; a diverged one is also held to the limits, so that
/// its list says everything that went wrong before it stopped.
std::vector<ValidationFailureReason> failure_reasons(const ValidationRun& v, const ValidationLimits& limits,
                                                     const std::optional<PcGains>& pc, bool px4 = false) {
  std::vector<ValidationFailureReason> out;
  if (!v.error.empty()) out.push_back({"error", "threw: " + v.error});
  else if (v.status == RunStatus::SolverFailed) out.push_back({"solver_failed", "solver failed: " + v.sentence});
  else if (!v.completed) out.push_back({"diverged", "diverged: " + v.sentence});
  if (v.infeasible_fraction > limits.max_infeasible_fraction)
    // A px4 run's fraction is its allocator's saturated allocations (docs/px4.md#metrics).
    out.push_back({"infeasible_current", (px4 ? "allocator saturated in " : "infeasible current ") +
                                             report::format_percent(v.infeasible_fraction) +
                                             (px4 ? " of the allocations > limit " : " of the flight > limit ") +
                                             report::format_percent(limits.max_infeasible_fraction)});
  if (pc && v.mass > 0.0) {
    std::vector<std::string> unmet, sides;
    for (const Theorem1Condition& c : check_theorem1(*pc, v.mass, limits.theorem1_options)) {
      if (c.met) continue;
      unmet.push_back("(" + c.id + ")");
      sides.push_back("(" + c.id + ") " + report::format_significant(c.lhs, 5) + " <= " +
                      report::format_significant(c.rhs, 5));
    }
    if (!unmet.empty()) {
      std::string ids, detail;
      for (std::size_t k = 0; k < unmet.size(); ++k) {
        ids += (k == 0 ? "" : k + 1 == unmet.size() ? " and " : ", ") + unmet[k];
        detail += (k == 0 ? "" : "; ") + sides[k];
      }
      out.push_back({"theorem1", std::string("Theorem 1 condition") + (unmet.size() > 1 ? "s " : " ") + ids +
                                     " violated at mass m = " + mass_text(v.mass) + ": " + detail});
    }
  }
  return out;
}

bool same_values(const GainSet& a, const GainSet& b) {
  return a.controller == b.controller && a.names == b.names && a.values.size() == b.values.size() &&
         (a.values.array() == b.values.array()).all();
}

}  // namespace

std::uint64_t validation_seed(const JobSpec& job) {
  return job.validation.seed ? *job.validation.seed : job.uncertainty.seed + 1;
}

ValidationHistogram histogram_of(const std::vector<double>& values) {
  ValidationHistogram h;
  if (values.empty()) return h;
  const auto [mn, mx] = std::minmax_element(values.begin(), values.end());
  const double lo = *mn, hi = *mx;
  const std::size_t bins =
      hi > lo ? std::clamp<std::size_t>(
                    static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(values.size())))),
                    1, 30)
              : 1;
  const double width = hi > lo ? (hi - lo) / static_cast<double>(bins) : 1.0;
  for (std::size_t b = 0; b <= bins; ++b)
    h.edges.push_back(b == bins ? (hi > lo ? hi : lo + width) : lo + width * static_cast<double>(b));
  h.counts.assign(bins, 0);
  for (double v : values) {
    auto b = static_cast<std::size_t>(std::floor((v - lo) / width));
    h.counts[std::min(b, bins - 1)]++;
  }
  return h;
}

std::string reproduce_command(const std::string& job_file, const std::string& gains_file,
                              std::size_t run, std::size_t runs, std::uint64_t seed) {
  return "quadtune simulate --job " + shell_quote(job_file) + " --gains " +
         shell_quote(gains_file.empty() ? std::string("GAINS") : gains_file) +
         " --validation-run " + std::to_string(run) + " --validation-runs " + std::to_string(runs) +
         " --validation-seed " + std::to_string(seed);
}

ValidationLimits validation_limits(const JobSpec& job) {
  ValidationLimits l;
  l.max_infeasible_fraction = job.validation.max_infeasible_fraction;
  l.theorem1 = job.validation.theorem1_for(job.controller);
  l.theorem1_options = job.constraints.theorem1_options;
  return l;
}

std::string reproduce_command(const ValidationResult& r, std::size_t run) {
  std::string c = reproduce_command(r.job_file, r.gains_file, run, r.runs, r.seed);
  if (r.paper_gains) {
    // simulate --job without --gains flies the paper's gains: the command names no file.
    const std::string flag = " --gains " + shell_quote(r.gains_file.empty() ? std::string("GAINS") : r.gains_file);
    c.erase(c.find(flag), flag.size());
  }
  return c;
}

struct ValidationPlan::State {
  std::vector<ValidationResult> heads;  // per set: everything but the runs' results
  std::vector<GainSet> gains;           // per set
  std::size_t runs = 0;                 // per set
  bool record_envelope = true;
  double envelope_dt = 0.1;
  CaseSet cs;
  // Per set, one controller per job scenario, each built on its setup's nominal model.
  std::vector<std::vector<AnyController>> controllers;
  /// A px4 job's: each gain set's cascade (instead of `controllers`).
  std::vector<std::shared_ptr<const px4::CascadeSettings>> px4;
  std::vector<long> strides;
  std::vector<std::vector<std::size_t>> batches;
};

ValidationExecutor::~ValidationExecutor() = default;

ValidationPlan::ValidationPlan(const JobSpec& job, const GainSet& gains,
                               const ValidationRunOptions& o, bool with_base)
    : st_(std::make_unique<State>()) {
  if (gains.controller != job.controller)
    throw std::invalid_argument("gains are for controller " +
                                std::string(controller_kind_name(gains.controller)) +
                                ", but the job tunes " +
                                std::string(controller_kind_name(job.controller)));
  const long runs_wanted = o.runs ? static_cast<long>(*o.runs) : job.validation.runs;
  if (runs_wanted < 1)
    throw std::invalid_argument("validation runs = " + std::to_string(runs_wanted) +
                                ": expected at least 1");
  if (!(o.envelope_dt > 0.0) || !std::isfinite(o.envelope_dt))
    throw std::invalid_argument("envelope_dt must be a number > 0 [s]");
  const auto runs = static_cast<std::size_t>(runs_wanted);

  ValidationResult r;
  r.job = job.name;
  r.job_file = job.file.string();
  r.gains_file = o.gains_file;
  r.controller = controller_kind_name(job.controller);
  r.runs = runs;
  r.seed = o.seed ? *o.seed : validation_seed(job);
  r.uncertainty = !job.uncertainty.empty();
  r.limits = o.limits ? *o.limits : validation_limits(job);
  st_->heads.push_back(r);
  st_->gains.push_back(gains);
  if (with_base) {
    r.gains_file = job.base_gains_source;
    r.paper_gains = job.base_gains_source == "paper";
    st_->heads.push_back(r);
    st_->gains.push_back(job.base_gains);
  }
  st_->runs = runs;
  st_->record_envelope = o.record_envelope;
  st_->envelope_dt = o.envelope_dt;

  st_->cs = CaseSet::for_validation(job, runs, r.seed);
  const CaseSet& cs = st_->cs;
  // Throws std::invalid_argument for gains that cannot build one: bad input, nothing run.
  st_->controllers.resize(st_->gains.size());
  if (job.px4) {
    for (const GainSet& g : st_->gains) {
      try {
        st_->px4.push_back(std::make_shared<const px4::CascadeSettings>(
            px4::cascade_settings(px4::params_of(g), job.px4->scenarios.front().run.step_us)));
      } catch (const px4::SettingsError& e) {
        throw std::invalid_argument(e.what());
      }
    }
  }
  for (std::size_t s = 0; s < cs.scenarios().size() && !job.px4; ++s) {
    const SimSetup& setup = cs.setup(s);
    for (std::size_t g = 0; g < st_->gains.size(); ++g)
      st_->controllers[g].push_back(
          make_controller(st_->gains[g], ControllerContext{setup.nominal, setup.controller}));
    st_->strides.push_back(std::max(1L, std::lround(o.envelope_dt / setup.step)));
  }
  // Runs of one scenario share a setup: eight at a time go through the lanes (bit-identical
  // to one at a time, docs/model.md#simulations-in-lanes; the rules of
  // tuner/evaluation/lane_groups.hpp), the base's runs after the gains' in the same batches
  // (both sets are of the job's controller). A run alone is a batch of its own; the batches
  // are in the order of their first record.
  const bool lanes = lanes_enabled();
  std::vector<LaneKey> keys(records());
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const SimSetup* setup = cs.cases()[k % runs].setup;
    keys[k] = {setup, st_->gains[k / runs].controller, lanes && (job.px4 || !lanes_unsupported(*setup))};
  }
  LaneGroups groups = group_for_lanes(keys);
  std::vector<std::vector<std::size_t>>& batches = st_->batches;
  std::size_t next_alone = 0;
  for (std::vector<std::size_t>& task : groups.tasks) {
    for (; next_alone < groups.alone.size() && groups.alone[next_alone] < task.front(); ++next_alone)
      batches.push_back({groups.alone[next_alone]});
    batches.push_back(std::move(task));
  }
  for (; next_alone < groups.alone.size(); ++next_alone) batches.push_back({groups.alone[next_alone]});
}

ValidationPlan::~ValidationPlan() = default;

std::size_t ValidationPlan::runs() const { return st_->runs; }
std::size_t ValidationPlan::sets() const { return st_->gains.size(); }
bool ValidationPlan::with_base() const { return st_->gains.size() > 1; }
std::size_t ValidationPlan::records() const { return st_->runs * st_->gains.size(); }
std::uint64_t ValidationPlan::seed() const { return st_->heads.front().seed; }
bool ValidationPlan::record_envelope() const { return st_->record_envelope; }
double ValidationPlan::envelope_dt() const { return st_->envelope_dt; }
const GainSet& ValidationPlan::gains() const { return st_->gains.front(); }
std::size_t ValidationPlan::batches() const { return st_->batches.size(); }
const std::vector<std::size_t>& ValidationPlan::batch(std::size_t b) const { return st_->batches[b]; }

void ValidationPlan::run_batch(std::size_t b, std::span<ValidationRunRecord> records) const {
  const State& st = *st_;
  const CaseSet& cs = st.cs;
  const std::size_t runs = st.runs;
  auto record = [&](std::size_t k, const RunSummary& s) {
    ValidationRun& v = records[k].run;
    v.status = s.status;
    v.completed = !s.diverged && std::isfinite(s.objective);
    v.sentence = s.sentence;
    v.L = s.terms.L;
    v.L_rms = s.L_rms;
    v.objective = s.objective;
    v.peak_current = s.peak_current;
    v.t_end = s.t_end;
    records[k].samples = s.samples;
    records[k].infeasible = s.infeasible_samples;
    v.infeasible_fraction =
        s.samples > 0 ? static_cast<double>(s.infeasible_samples) / static_cast<double>(s.samples) : 0.0;
  };
  auto controller_of = [&](std::size_t k) -> const AnyController& {
    return st.controllers[k / runs][records[k].run.scenario];
  };
  auto run_one = [&](std::size_t k) {
    const ScenarioCase& c = cs.cases()[k % runs];
    ValidationRun& v = records[k].run;
    try {
      std::optional<PositionErrorSink> sink;
      if (c.px4) {
        record(k, run_px4_case(*st.px4[k / runs], *c.px4, c.setup->divergence));
        return;
      }
      if (st.record_envelope) sink.emplace(st.strides[v.scenario], records[k].trace);
      record(k, simulate(*c.setup, c.sample, controller_of(k), sink ? &*sink : nullptr));
    } catch (const std::exception& e) {
      v.completed = false;
      v.error = e.what();
      v.sentence = std::string("the run threw: ") + e.what();
      v.L = v.L_rms = v.objective = failure_penalty(c.setup->divergence);
    }
  };
  const std::vector<std::size_t>& batch = st.batches[b];
  for (std::size_t k : batch) {
    const std::size_t i = k % runs;
    records[k] = ValidationRunRecord{};
    ValidationRun& v = records[k].run;
    v.run = i + 1;
    v.label = cs.labels()[i];
    v.scenario = cs.scenario_of(i);
  }
  bool done_in_lanes = false;
  if (batch.size() > 1 && cs.cases()[batch[0] % runs].px4) {
    // A px4 batch: one scenario's runs in the px4 lanes (bit-identical to one at a time).
    std::vector<px4::Px4LaneRun> lane_runs;
    for (std::size_t k : batch) {
      const Px4Case& c = *cs.cases()[k % runs].px4;
      lane_runs.push_back({&c.airframe, st.px4[k / runs].get(), c.run.wind_ned, c.run.delay, c.run.turbulence_w20,
                           c.run.turbulence_seed});
    }
    try {
      const ScenarioCase& first = cs.cases()[batch[0] % runs];
      const std::vector<px4::Px4Metrics> m = px4::simulate_px4_lanes(lane_runs, first.px4->run);
      for (std::size_t j = 0; j < batch.size(); ++j) {
        const ScenarioCase& c = cs.cases()[batch[j] % runs];
        record(batch[j], px4_run_summary(m[j], *c.px4, c.setup->divergence));
      }
      done_in_lanes = true;
    } catch (const std::exception&) {
      // One at a time instead: each run then reports its own error.
    }
  } else if (batch.size() > 1) {
    std::vector<std::optional<PositionErrorSink>> sinks(batch.size());
    std::vector<LaneRun> lane_runs;
    for (std::size_t j = 0; j < batch.size(); ++j) {
      const std::size_t k = batch[j];
      if (st.record_envelope) sinks[j].emplace(st.strides[records[k].run.scenario], records[k].trace);
      lane_runs.push_back({&controller_of(k), &cs.cases()[k % runs].sample, sinks[j] ? &*sinks[j] : nullptr});
    }
    std::vector<RunSummary> out(batch.size());
    try {
      simulate_lanes(*cs.cases()[batch[0] % runs].setup, lane_runs, out);
      for (std::size_t j = 0; j < batch.size(); ++j) record(batch[j], out[j]);
      done_in_lanes = true;
    } catch (const std::exception&) {
      // One at a time instead: each run then reports its own error.
    }
  }
  if (!done_in_lanes)
    for (std::size_t k : batch) run_one(k);
}

void ValidationPlan::run_batches(std::size_t begin, std::size_t end, int threads,
                                 std::span<ValidationRunRecord> records,
                                 const std::function<void(std::size_t)>& on_batch) const {
  std::mutex m;
  ThreadPool pool(threads);
  pool.for_each(end - begin, [&](std::size_t j) {
    run_batch(begin + j, records);
    if (on_batch) {
      const std::lock_guard<std::mutex> lock(m);
      on_batch(begin + j);
    }
  });
}

std::vector<ValidationResult> ValidationPlan::assemble(std::vector<ValidationRunRecord> records) const {
  if (records.size() != this->records())
    throw std::invalid_argument("ValidationPlan::assemble: wrong number of records");
  std::vector<ValidationResult> results;
  const std::size_t runs = st_->runs;
  const double envelope_dt = st_->envelope_dt;
  for (std::size_t set = 0; set < sets(); ++set) {
    ValidationResult r = st_->heads[set];
    r.run.resize(runs);
    std::vector<std::vector<double>> traces(st_->record_envelope ? runs : 0);
    std::vector<long> samples(runs, 0), infeasible(runs, 0);
    for (std::size_t i = 0; i < runs; ++i) {
      ValidationRunRecord& rec = records[set * runs + i];
      r.run[i] = std::move(rec.run);
      if (st_->record_envelope) traces[i] = std::move(rec.trace);
      samples[i] = rec.samples;
      infeasible[i] = rec.infeasible;
    }

    // The limits are applied here, where the whole plan is known, so a record needs to carry
    // only what the simulation gave (the same from every rank).
    std::optional<PcGains> pc;
    if (r.limits.theorem1 && st_->gains[set].controller == ControllerKind::PC)
      pc = PcGains::from_vector(ordered_gain_values(st_->gains[set]));
    for (std::size_t i = 0; i < runs; ++i) {
      ValidationRun& v = r.run[i];
      const ScenarioCase& sc = st_->cs.cases()[i];
      v.mass = sc.px4 ? sc.px4->airframe.mass : sc.sample.truth.m;
      v.reasons = failure_reasons(v, r.limits, pc, st_->gains[set].controller == ControllerKind::PX4);
      v.failed = !v.reasons.empty();
    }

    // Everything below runs in index order: the same at any thread count.
    std::vector<double> completed_L;
    long all_samples = 0, all_infeasible = 0;
    for (std::size_t i = 0; i < runs; ++i) {
      if (r.run[i].failed) r.failures.push_back(i);
      if (r.run[i].completed) completed_L.push_back(r.run[i].L);
      all_samples += samples[i];
      all_infeasible += infeasible[i];
    }
    r.bound = failure_bound(r.failures.size(), runs);
    r.completed = completed_L.size();
    if (!completed_L.empty()) {
      r.median_L = quantile(completed_L, 0.5);
      r.worst_L = *std::max_element(completed_L.begin(), completed_L.end());
    }
    r.infeasible_fraction =
        all_samples > 0 ? static_cast<double>(all_infeasible) / static_cast<double>(all_samples) : 0.0;
    r.histogram = histogram_of(completed_L);

    // The worst: runs that did not fly to the end first (their objective is the penalty),
    // then by objective.
    std::vector<std::size_t> order(runs);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return r.run[a].objective > r.run[b].objective;
    });
    order.resize(std::min<std::size_t>(5, runs));
    r.worst = order;

    if (st_->record_envelope) {
      r.envelope.dt = envelope_dt;
      std::size_t bins = 0;
      for (const auto& t : traces) bins = std::max(bins, t.size());
      std::vector<double> column;
      for (std::size_t b = 0; b < bins; ++b) {
        column.clear();
        for (const auto& t : traces)
          if (b < t.size() && std::isfinite(t[b])) column.push_back(t[b]);
        if (column.empty()) continue;
        r.envelope.t.push_back(static_cast<double>(b) * envelope_dt);
        r.envelope.median.push_back(quantile(column, 0.5));
        r.envelope.p95.push_back(quantile(column, 0.95));
        r.envelope.max.push_back(*std::max_element(column.begin(), column.end()));
        r.envelope.runs.push_back(column.size());
      }
    }
    results.push_back(std::move(r));
  }
  return results;
}

namespace {

std::vector<ValidationResult> run_plan(const ValidationPlan& plan, const ValidationRunOptions& o) {
  const std::size_t total = plan.records();
  std::vector<ValidationRunRecord> records(total);
  std::size_t done = 0;
  if (o.on_progress) o.on_progress(0, total);  // the start: a printer's clock and first line
  auto on_batch = [&](std::size_t b) {
    if (!o.on_progress) return;
    for (std::size_t j = 0; j < plan.batch(b).size(); ++j) o.on_progress(++done, total);
  };
  if (o.executor) o.executor->run(plan, records, on_batch);
  else plan.run_batches(0, plan.batches(), o.threads, records, on_batch);
  return plan.assemble(std::move(records));
}

}  // namespace

ValidationResult validate_gains(const JobSpec& job, const GainSet& gains,
                                const ValidationRunOptions& o) {
  const ValidationPlan plan(job, gains, o);
  return std::move(run_plan(plan, o).front());
}

ValidationComparison validate_against_base(const JobSpec& job, const GainSet& gains,
                                           const ValidationRunOptions& o, std::string subject) {
  ValidationComparison c;
  c.subject = std::move(subject);
  c.same_as_base = same_values(gains, job.base_gains);
  const ValidationPlan plan(job, gains, o, !c.same_as_base);
  std::vector<ValidationResult> results = run_plan(plan, o);
  c.gains = std::move(results.front());
  if (results.size() > 1) c.base = std::move(results[1]);
  return c;
}

ValidationFigures figures_of(const ValidationResult& r) {
  ValidationFigures f;
  f.runs = r.runs;
  f.failures = r.failures.size();
  f.completed = r.completed;
  f.failure_upper_95 = r.bound.upper;
  f.median_L = r.median_L;
  f.worst_L = r.worst_L;
  f.infeasible_fraction = r.infeasible_fraction;
  for (const std::string& kind : validation_failure_kinds()) {
    std::size_t n = 0;
    for (std::size_t i : r.failures) {
      const auto& reasons = r.run[i].reasons;
      n += std::any_of(reasons.begin(), reasons.end(), [&](const auto& x) { return x.kind == kind; }) ? 1 : 0;
    }
    f.reasons.emplace_back(kind, n);
  }
  return f;
}

ValidationVerdict verdict_of(const ValidationComparison& c) {
  std::optional<ValidationFigures> base;
  if (c.base) base = figures_of(*c.base);
  return validation_verdict(figures_of(c.gains), std::move(base), c.same_as_base, c.gains.uncertainty,
                            c.subject);
}

namespace {

ValidationComparison alone(const ValidationResult& r) {
  ValidationComparison c;
  c.gains = r;
  return c;
}

}  // namespace

ValidationSummary validation_summary(const ValidationComparison& c) {
  ValidationSummary s;
  s.verdict = verdict_of(c);
  s.seed = c.gains.seed;
  s.limits = c.gains.limits;
  if (c.base) s.base_gains_file = c.base->paper_gains ? std::string("paper") : c.base->gains_file;
  return s;
}

ValidationSummary validation_summary(const ValidationResult& r) { return validation_summary(alone(r)); }

nlohmann::json validation_json(const ValidationComparison& c) {
  const ValidationResult& r = c.gains;
  nlohmann::json j;
  j["software"] = std::string("quadtune ") + version();
  j["job"] = r.job;
  j["job_file"] = r.job_file;
  j["gains_file"] = r.gains_file;
  j["controller"] = r.controller;
  j["draws"] = r.uncertainty ? "uncertainty set (held-out Latin hypercube from the seed)"
                             : "the job's scenarios under the paper's perturbation, fresh noise seeds";
  j.update(to_json(validation_summary(c)));
  j["failure_probability"] = {{"estimate", r.bound.estimate},
                              {"upper", r.bound.upper},
                              {"confidence", r.bound.confidence},
                              {"method", "one-sided Clopper-Pearson"}};
  j["definitions"] = {
      {"failure", "a run that diverged (non-finite state, tilt or position limit), whose solver "
                  "failed or that threw; or that broke a limit of [validation]: more than "
                  "max_infeasible_fraction of its samples with a rotor speed outside [0, w_max] "
                  "(a motor current above i(w_max) or reverse thrust), or for PC Theorem 1's "
                  "conditions (41)-(43) not met at its drawn true mass"},
      {"failure_upper_95", "one-sided 95 % Clopper-Pearson upper bound of the failure probability"},
      {"completed", "runs that flew to the end (a limit may still fail them)"},
      {"median_L", "median of L over the completed runs"},
      {"worst_L", "largest L over the completed runs"},
      {"infeasible_fraction", "share of all scored samples with a rotor speed outside [0, w_max]"},
      {"base", "the job's base gains on the same held-out draws"},
      {"comparison", "worse than base: a higher median L or more failures than the base gains; "
                     "refused (do not fly): worse than base or any failure"},
      {"envelope", "per time bin, median, 95th percentile and maximum of ||e_pos|| over the runs "
                   "still flying"}};
  auto runs_of = [](const ValidationResult& x, const std::vector<std::size_t>& which) {
    nlohmann::json a = nlohmann::json::array();
    for (std::size_t i : which) a.push_back(run_json(x, i, true));
    return a;
  };
  j["failed_runs"] = runs_of(r, r.failures);
  j["worst_runs"] = runs_of(r, r.worst);
  if (c.base) {
    j["base"]["failed_runs"] = runs_of(*c.base, c.base->failures);
    j["base"]["worst_runs"] = runs_of(*c.base, c.base->worst);
  }
  j["histogram_L"] = {{"edges", r.histogram.edges}, {"counts", r.histogram.counts}};
  j["envelope"] = {{"dt", r.envelope.dt},       {"t", r.envelope.t},
                   {"median", r.envelope.median}, {"p95", r.envelope.p95},
                   {"max", r.envelope.max},     {"runs", r.envelope.runs}};
  nlohmann::json all = nlohmann::json::array();
  for (std::size_t i = 0; i < r.run.size(); ++i) all.push_back(run_json(r, i, false));
  j["run_list"] = all;
  return j;
}

nlohmann::json validation_json(const ValidationResult& r) { return validation_json(alone(r)); }

std::string validation_html(const ValidationResult& r) { return validation_html(alone(r)); }

std::string validation_text(const ValidationResult& r) { return validation_text(alone(r)); }

void write_validation(const std::filesystem::path& dir, const ValidationComparison& c) {
  write_file_atomically(dir / "validation.json", validation_json(c).dump(2) + "\n");
  write_file_atomically(dir / "validation.html", validation_html(c));
}

void write_validation(const std::filesystem::path& dir, const ValidationResult& r) {
  write_validation(dir, alone(r));
}

}  // namespace quadtune
