#include "tuner/validation.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <mutex>
#include <numeric>
#include <stdexcept>

#include "core/controllers/any_controller.hpp"
#include "core/simd/lane_batch.hpp"
#include "core/version.hpp"
#include "tuner/case_set.hpp"
#include "tuner/checkpoint.hpp"
#include "tuner/job.hpp"
#include "tuner/optimizer_benchmark.hpp"  // quantile (type 7)
#include "tuner/thread_pool.hpp"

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

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json run_json(const ValidationResult& r, std::size_t i, bool with_command) {
  const ValidationRun& v = r.run[i];
  nlohmann::json j;
  j["run"] = v.run;
  j["label"] = v.label;
  j["scenario"] = v.scenario;
  j["status"] = v.error.empty() ? std::string(run_status_name(v.status)) : std::string("error");
  j["failed"] = v.failed;
  j["sentence"] = v.sentence;
  if (!v.error.empty()) j["error"] = v.error;
  j["L"] = v.L;
  j["L_rms"] = v.L_rms;
  j["objective"] = v.objective;
  j["peak_current"] = v.peak_current;
  j["infeasible_fraction"] = v.infeasible_fraction;
  j["t_end"] = v.t_end;
  if (with_command)
    j["reproduce"] = reproduce_command(r.job_file, r.gains_file, v.run, r.runs, r.seed);
  return j;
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

struct ValidationPlan::State {
  ValidationResult head;  // everything but the runs' results
  GainSet gains;
  bool record_envelope = true;
  double envelope_dt = 0.1;
  CaseSet cs;
  // One controller per job scenario, each built on its setup's nominal model.
  std::vector<AnyController> controllers;
  std::vector<long> strides;
  std::vector<std::vector<std::size_t>> batches;
};

ValidationExecutor::~ValidationExecutor() = default;

ValidationPlan::ValidationPlan(const JobSpec& job, const GainSet& gains,
                               const ValidationRunOptions& o)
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

  ValidationResult& r = st_->head;
  r.job = job.name;
  r.job_file = job.file.string();
  r.gains_file = o.gains_file;
  r.controller = controller_kind_name(job.controller);
  r.runs = runs;
  r.seed = o.seed ? *o.seed : validation_seed(job);
  r.uncertainty = !job.uncertainty.empty();
  st_->gains = gains;
  st_->record_envelope = o.record_envelope;
  st_->envelope_dt = o.envelope_dt;

  st_->cs = CaseSet::for_validation(job, runs, r.seed);
  const CaseSet& cs = st_->cs;
  // Throws std::invalid_argument for gains that cannot build one: bad input, nothing run.
  for (std::size_t s = 0; s < cs.scenarios().size(); ++s) {
    const SimSetup& setup = cs.setup(s);
    st_->controllers.push_back(make_controller(gains, ControllerContext{setup.nominal, setup.controller}));
    st_->strides.push_back(std::max(1L, std::lround(o.envelope_dt / setup.step)));
  }
  // Runs of one scenario share a setup: eight at a time go through the lanes (bit-identical
  // to one at a time, docs/model.md#simulations-in-lanes), in index order.
  std::vector<std::vector<std::size_t>>& batches = st_->batches;
  std::vector<std::pair<const SimSetup*, std::size_t>> open;  // setup, its batch not yet full
  for (std::size_t i = 0; i < runs; ++i) {
    const SimSetup* setup = cs.cases()[i].setup;
    if (!lanes_enabled() || lanes_unsupported(*setup)) {
      batches.push_back({i});
      continue;
    }
    auto it = std::find_if(open.begin(), open.end(), [&](const auto& p) { return p.first == setup; });
    if (it == open.end()) {
      open.emplace_back(setup, batches.size());
      batches.push_back({i});
      continue;
    }
    batches[it->second].push_back(i);
    if (batches[it->second].size() == static_cast<std::size_t>(kLaneWidth)) open.erase(it);
  }
}

ValidationPlan::~ValidationPlan() = default;

std::size_t ValidationPlan::runs() const { return st_->head.runs; }
std::uint64_t ValidationPlan::seed() const { return st_->head.seed; }
bool ValidationPlan::record_envelope() const { return st_->record_envelope; }
double ValidationPlan::envelope_dt() const { return st_->envelope_dt; }
const GainSet& ValidationPlan::gains() const { return st_->gains; }
std::size_t ValidationPlan::batches() const { return st_->batches.size(); }
const std::vector<std::size_t>& ValidationPlan::batch(std::size_t b) const { return st_->batches[b]; }

void ValidationPlan::run_batch(std::size_t b, std::span<ValidationRunRecord> records) const {
  const State& st = *st_;
  const CaseSet& cs = st.cs;
  auto record = [&](std::size_t i, const RunSummary& s) {
    ValidationRun& v = records[i].run;
    v.status = s.status;
    v.failed = s.diverged || !std::isfinite(s.objective);
    v.sentence = s.sentence;
    v.L = s.terms.L;
    v.L_rms = s.L_rms;
    v.objective = s.objective;
    v.peak_current = s.peak_current;
    v.t_end = s.t_end;
    records[i].samples = s.samples;
    records[i].infeasible = s.infeasible_samples;
    v.infeasible_fraction =
        s.samples > 0 ? static_cast<double>(s.infeasible_samples) / static_cast<double>(s.samples) : 0.0;
  };
  auto run_one = [&](std::size_t i) {
    const ScenarioCase& c = cs.cases()[i];
    ValidationRun& v = records[i].run;
    try {
      std::optional<PositionErrorSink> sink;
      if (st.record_envelope) sink.emplace(st.strides[v.scenario], records[i].trace);
      record(i, simulate(*c.setup, c.sample, st.controllers[v.scenario], sink ? &*sink : nullptr));
    } catch (const std::exception& e) {
      v.failed = true;
      v.error = e.what();
      v.sentence = std::string("the run threw: ") + e.what();
      v.L = v.L_rms = v.objective = failure_penalty(c.setup->divergence);
    }
  };
  const std::vector<std::size_t>& batch = st.batches[b];
  for (std::size_t i : batch) {
    records[i] = ValidationRunRecord{};
    ValidationRun& v = records[i].run;
    v.run = i + 1;
    v.label = cs.labels()[i];
    v.scenario = cs.scenario_of(i);
  }
  bool done_in_lanes = false;
  if (batch.size() > 1) {
    std::vector<std::optional<PositionErrorSink>> sinks(batch.size());
    std::vector<LaneRun> lane_runs;
    for (std::size_t j = 0; j < batch.size(); ++j) {
      const std::size_t i = batch[j];
      if (st.record_envelope) sinks[j].emplace(st.strides[records[i].run.scenario], records[i].trace);
      lane_runs.push_back({&st.controllers[records[i].run.scenario], &cs.cases()[i].sample,
                           sinks[j] ? &*sinks[j] : nullptr});
    }
    std::vector<RunSummary> out(batch.size());
    try {
      simulate_lanes(*cs.cases()[batch[0]].setup, lane_runs, out);
      for (std::size_t j = 0; j < batch.size(); ++j) record(batch[j], out[j]);
      done_in_lanes = true;
    } catch (const std::exception&) {
      // One at a time instead: each run then reports its own error.
    }
  }
  if (!done_in_lanes)
    for (std::size_t i : batch) run_one(i);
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

ValidationResult ValidationPlan::assemble(std::vector<ValidationRunRecord> records) const {
  ValidationResult r = st_->head;
  const std::size_t runs = r.runs;
  if (records.size() != runs) throw std::invalid_argument("ValidationPlan::assemble: wrong number of records");
  r.run.resize(runs);
  std::vector<std::vector<double>> traces(st_->record_envelope ? runs : 0);
  std::vector<long> samples(runs, 0), infeasible(runs, 0);
  for (std::size_t i = 0; i < runs; ++i) {
    r.run[i] = std::move(records[i].run);
    if (st_->record_envelope) traces[i] = std::move(records[i].trace);
    samples[i] = records[i].samples;
    infeasible[i] = records[i].infeasible;
  }
  const double envelope_dt = st_->envelope_dt;

  // Everything below runs in index order: the same at any thread count.
  std::vector<double> completed_L;
  long all_samples = 0, all_infeasible = 0;
  for (std::size_t i = 0; i < runs; ++i) {
    if (r.run[i].failed) r.failures.push_back(i);
    else completed_L.push_back(r.run[i].L);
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
  return r;
}

ValidationResult validate_gains(const JobSpec& job, const GainSet& gains,
                                const ValidationRunOptions& o) {
  const ValidationPlan plan(job, gains, o);
  const std::size_t runs = plan.runs();
  std::vector<ValidationRunRecord> records(runs);
  std::size_t done = 0;
  if (o.on_progress) o.on_progress(0, runs);  // the start: a printer's clock and first line
  auto on_batch = [&](std::size_t b) {
    if (!o.on_progress) return;
    for (std::size_t j = 0; j < plan.batch(b).size(); ++j) o.on_progress(++done, runs);
  };
  if (o.executor) o.executor->run(plan, records, on_batch);
  else plan.run_batches(0, plan.batches(), o.threads, records, on_batch);
  return plan.assemble(std::move(records));
}

nlohmann::json validation_summary_json(const ValidationResult& r) {
  nlohmann::json j;
  j["runs"] = r.runs;
  j["failures"] = r.failures.size();
  j["failure_upper_95"] = r.bound.upper;
  j["median_L"] = optional_number(r.median_L);
  j["worst_L"] = optional_number(r.worst_L);
  j["infeasible_fraction"] = r.infeasible_fraction;
  j["seed"] = r.seed;
  return j;
}

nlohmann::json validation_json(const ValidationResult& r) {
  nlohmann::json j;
  j["software"] = std::string("quadtune ") + version();
  j["job"] = r.job;
  j["job_file"] = r.job_file;
  j["gains_file"] = r.gains_file;
  j["controller"] = r.controller;
  j["draws"] = r.uncertainty ? "uncertainty set (held-out Latin hypercube from the seed)"
                             : "the job's scenarios under the paper's perturbation, fresh noise seeds";
  j.update(validation_summary_json(r));
  j["completed"] = r.completed;
  j["failure_probability"] = {{"estimate", r.bound.estimate},
                              {"upper", r.bound.upper},
                              {"confidence", r.bound.confidence},
                              {"method", "one-sided Clopper-Pearson"}};
  j["definitions"] = {
      {"failure", "a run that diverged (non-finite state, tilt or position limit), whose solver "
                  "failed, or that threw"},
      {"failure_upper_95", "one-sided 95 % Clopper-Pearson upper bound of the failure probability"},
      {"median_L", "median of L over the completed runs"},
      {"worst_L", "largest L over the completed runs"},
      {"infeasible_fraction", "share of all scored samples with a rotor speed outside [0, w_max]"},
      {"envelope", "per time bin, median, 95th percentile and maximum of ||e_pos|| over the runs "
                   "still flying"}};
  nlohmann::json failures = nlohmann::json::array();
  for (std::size_t i : r.failures) failures.push_back(run_json(r, i, true));
  j["failed_runs"] = failures;
  nlohmann::json worst = nlohmann::json::array();
  for (std::size_t i : r.worst) worst.push_back(run_json(r, i, true));
  j["worst_runs"] = worst;
  j["histogram_L"] = {{"edges", r.histogram.edges}, {"counts", r.histogram.counts}};
  j["envelope"] = {{"dt", r.envelope.dt},       {"t", r.envelope.t},
                   {"median", r.envelope.median}, {"p95", r.envelope.p95},
                   {"max", r.envelope.max},     {"runs", r.envelope.runs}};
  nlohmann::json all = nlohmann::json::array();
  for (std::size_t i = 0; i < r.run.size(); ++i) all.push_back(run_json(r, i, false));
  j["run_list"] = all;
  return j;
}

void write_validation(const std::filesystem::path& dir, const ValidationResult& r) {
  write_file_atomically(dir / "validation.json", validation_json(r).dump(2) + "\n");
  write_file_atomically(dir / "validation.html", validation_html(r));
}

}  // namespace quadtune
