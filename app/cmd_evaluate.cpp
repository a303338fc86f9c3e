// `quadtune evaluate`: the job's objective for gain vectors someone else's optimizer chose.
// Reads JSON lines (stdin or --input), writes one JSON line per vector, in input order, the
// vectors of a chunk evaluated in parallel on the job's cases exactly as a tuning run
// evaluates its candidates. docs/optimizers.md#quadtune-as-an-objective.
//
// Input, one vector per non-blank line:
//   {"gains": {"kp_x": 1.2, ...}, "id": anything}   every free gain of the job by name
//   [1.2, 0.8, ...]                                  the free gains in the job's order
// (`quadtune evaluate --job J --space` prints that order with the bounds). Values are in the
// gains' units and must lie within the job's bounds. Input is read --chunk lines at a time (a
// pipe: answers come as soon as a chunk is complete or the input ends); every line of a chunk
// is checked before any of it is evaluated: a bad one is "<input>:<line>: ...", exit 2, and
// nothing of its chunk is written (the answers to earlier chunks stand).
// Output, per vector: {"line", "id" (when given), "cost", "gains" (as simulated: mapped to the
// job's unit cube and back, as a tuning run does), "cases": per scenario case its label,
// scenario, cost, diverged, failed, simulated, infeasible_fraction, peak_current, peak_tilt};
// for a Pareto job (objective.mode = "pareto") also, after "cost", "objectives" {term: value}
// in the job's order, "violation" and "feasible": TuningObjective::score of the same outcomes,
// so an external multi-objective optimizer sees exactly what quadtune's NSGA-II ranks.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command_registry.hpp"
#include "app/job_loading.hpp"
#include "app/simd_flag.hpp"
#include "core/format.hpp"
#include "core/join.hpp"
#include "tuner/evaluation/thread_backend.hpp"
#include "tuner/evaluation/tuning_objective.hpp"
#include "tuner/pareto/objective_terms.hpp"

namespace quadtune::app {
namespace {

struct EvaluateFlags {
  std::string job_file;
  std::string input;
  int threads = 0;
  int chunk = 256;
  bool space = false;
  std::string simd;
};

/// A ThreadBackend that keeps the outcomes of its last batch (the per-case summary).
class KeepingBackend final : public SimulationBackend {
 public:
  explicit KeepingBackend(int threads) : inner_(threads) {}
  void run(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
           std::span<RunOutcome> out) override {
    inner_.run(candidates, scenarios, out);
    last_.assign(out.begin(), out.end());
  }
  [[nodiscard]] int threads() const override { return inner_.threads(); }
  [[nodiscard]] const char* name() const override { return inner_.name(); }
  [[nodiscard]] const std::vector<RunOutcome>& last() const { return last_; }

 private:
  ThreadBackend inner_;
  std::vector<RunOutcome> last_;
};

struct Request {
  long line = 0;
  nlohmann::json id;  ///< null when not given
  Eigen::VectorXd unit;
};

std::string bounds_text(const SearchSpace& s, int i) {
  return "[" + format_number(s.lower[i]) + ", " + format_number(s.upper[i]) + "]";
}

/// One input line to a unit-cube point; throws UsageError naming the line.
Request parse_line(const std::string& text, long line, const std::string& where, const SearchSpace& space) {
  auto fail = [&](const std::string& what) -> void {
    throw UsageError(where + ":" + std::to_string(line) + ": " + what);
  };
  Request r;
  r.line = line;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    fail(std::string("not JSON (") + e.what() + "); expected {\"gains\": {...}} or an array of " +
         std::to_string(space.dim()) + " numbers");
  }
  Eigen::VectorXd params(space.dim());
  const std::string order = join(space.names);
  if (j.is_array()) {
    if (static_cast<int>(j.size()) != space.dim())
      fail("an array of " + std::to_string(j.size()) + " values; the job has " + std::to_string(space.dim()) +
           " free gains: " + order);
    for (int i = 0; i < space.dim(); ++i) {
      if (!j[static_cast<size_t>(i)].is_number()) fail("value " + std::to_string(i + 1) + " is not a number");
      params[i] = j[static_cast<size_t>(i)].get<double>();
    }
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items())
      if (k != "gains" && k != "id") fail("unknown key \"" + k + "\"; expected \"gains\" and optionally \"id\"");
    if (!j.contains("gains") || !j["gains"].is_object()) fail("\"gains\" missing or not an object of name: value");
    const auto& g = j["gains"];
    for (const auto& [k, v] : g.items()) {
      if (std::find(space.names.begin(), space.names.end(), k) == space.names.end())
        fail("gain \"" + k + "\" is not a free gain of this job; expected " + order);
      if (!v.is_number()) fail("gain " + k + " is not a number");
    }
    for (int i = 0; i < space.dim(); ++i) {
      const std::string& n = space.names[static_cast<size_t>(i)];
      if (!g.contains(n)) fail("gain " + n + " missing; every free gain is needed: " + order);
      params[i] = g[n].get<double>();
    }
    if (j.contains("id")) r.id = j["id"];
  } else {
    fail("expected {\"gains\": {...}} or an array of " + std::to_string(space.dim()) + " numbers");
  }
  for (int i = 0; i < space.dim(); ++i) {
    const double v = params[i];
    if (!std::isfinite(v) || v < space.lower[i] || v > space.upper[i])
      fail("gain " + space.names[static_cast<size_t>(i)] + " = " + format_number(v) + ": outside the job's bounds " +
           bounds_text(space, i));
  }
  r.unit = space.to_unit(params).cwiseMax(0.0).cwiseMin(1.0);
  return r;
}

int run_evaluate(const EvaluateFlags& f) {
  apply_simd_flag(f.simd);
  const JobFile jf = load_job_or_usage_error(f.job_file);
  const JobSpec& job = jf.spec;
  const SearchSpace& space = job.space;
  if (f.space) {
    nlohmann::json s = nlohmann::json::array();
    for (int i = 0; i < space.dim(); ++i)
      s.push_back({{"name", space.names[static_cast<size_t>(i)]},
                   {"lower", space.lower[i]},
                   {"upper", space.upper[i]},
                   {"scale", scale_name(space.scales[static_cast<size_t>(i)])}});
    std::cout << s.dump() << std::endl;
    return 0;
  }
  if (f.chunk < 1) throw UsageError("--chunk = " + std::to_string(f.chunk) + ": must be at least 1");

  std::ifstream file;
  if (!f.input.empty()) {
    file.open(f.input, std::ios::binary);
    if (!file) throw UsageError("--input " + f.input + ": cannot read the file");
  }
  std::istream& in = f.input.empty() ? std::cin : file;
  const std::string where = f.input.empty() ? "<stdin>" : f.input;

  auto backend = std::make_unique<KeepingBackend>(f.threads);
  const KeepingBackend* keep = backend.get();
  TuningObjective objective(job, std::move(backend));
  const auto& cases = objective.case_set();
  const size_t S = cases.size();
  const bool pareto = job.aggregate.mode == ObjectiveMode::Pareto;
  const std::vector<ObjectiveTerm>& terms = job.aggregate.objectives;
  // A chunk at a time, so that `evaluate` works as a pipe: an optimizer that keeps one process
  // open writes a generation, reads its answers, then writes the next. Each chunk is checked
  // whole before any of it runs; a bad line ends the process (exit 2) with the answers to the
  // chunks before it already written (docs/optimizers.md#quadtune-as-an-objective).
  const size_t chunk = static_cast<size_t>(f.chunk);
  std::vector<Request> requests;
  std::vector<Eigen::VectorXd> points;
  std::vector<double> costs;
  std::string text;
  long line = 0;
  bool more = true;
  while (more) {
    requests.clear();
    while (requests.size() < chunk && (more = static_cast<bool>(std::getline(in, text)))) {
      ++line;
      if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
      requests.push_back(parse_line(text, line, where, space));
    }
    if (requests.empty()) break;
    const size_t n = requests.size();
    points.clear();
    for (const Request& r : requests) points.push_back(r.unit);
    costs.assign(n, 0.0);
    objective.evaluate(points, costs);
    const std::vector<RunOutcome>& outcomes = keep->last();
    if (outcomes.size() != n * S) throw std::logic_error("evaluate: the back-end returned no outcome per case");
    for (size_t i = 0; i < n; ++i) {
      const Request& r = requests[i];
      nlohmann::ordered_json o;  // keys in the documented order
      o["line"] = r.line;
      if (!r.id.is_null()) o["id"] = r.id;
      o["cost"] = costs[i];
      if (pareto) {
        const PointScore ps = objective.score(std::span<const RunOutcome>(outcomes.data() + i * S, S));
        nlohmann::ordered_json obj = nlohmann::ordered_json::object();
        for (size_t k = 0; k < terms.size(); ++k) obj[objective_term_name(terms[k])] = ps.objectives[k];
        o["objectives"] = obj;
        o["violation"] = ps.violation;
        o["feasible"] = ps.feasible();
      }
      const Eigen::VectorXd p = space.to_params(r.unit);
      nlohmann::ordered_json g = nlohmann::ordered_json::object();
      for (int k = 0; k < space.dim(); ++k) g[space.names[static_cast<size_t>(k)]] = p[k];
      o["gains"] = g;
      nlohmann::ordered_json cs = nlohmann::ordered_json::array();
      for (size_t c = 0; c < S; ++c) {
        const RunOutcome& ro = outcomes[i * S + c];
        cs.push_back({{"label", cases.labels()[c]},
                      {"scenario", job.scenarios[cases.scenario_of(c)].label},
                      {"cost", ro.cost},
                      {"diverged", ro.diverged},
                      {"failed", ro.failed},
                      {"simulated", ro.simulated},
                      {"infeasible_fraction", ro.infeasible_fraction},
                      {"peak_current", ro.peak_current},
                      {"peak_tilt", ro.peak_tilt}});
      }
      o["cases"] = cs;
      std::cout << o.dump() << "\n";
    }
    std::cout.flush();
  }
  return 0;
}

CommandRegistrar register_evaluate(35, [](Command& root, int& exit_code) {
  auto f = std::make_shared<EvaluateFlags>();
  Command* cmd = root.add_subcommand(
      "evaluate",
      "Evaluate gain vectors (JSON lines) with a job's objective, for an external optimizer; one JSON "
      "line out per vector, in input order (docs/optimizers.md#quadtune-as-an-objective)");
  cmd->add_option("--job", f->job_file, "job file whose scenarios, objective and bounds apply")->required();
  cmd->add_option("--input", f->input, "file of JSON lines (default: stdin)");
  cmd->add_option("--threads", f->threads, "worker threads (default: all cores); results do not depend on it");
  add_simd_flag(cmd, &f->simd);
  cmd->add_option("--chunk", f->chunk, "vectors read, evaluated (in parallel) and answered at a time: an optimizer that keeps "
                  "one process open sets it to its batch size")->capture_default_str();
  cmd->add_flag("--space", f->space, "print the job's free gains (order, bounds, scale) as JSON and exit");
  cmd->footer(
      "Input lines: {\"gains\": {\"kp_x\": 1.2, ...}, \"id\": ...} naming every free gain, or an array of "
      "the free gains in the job's order (see --space); values in the gains' units, within the job's bounds.\n"
      "Output lines: {\"line\", \"id\", \"cost\", \"gains\", \"cases\": [{\"label\", \"scenario\", \"cost\", "
      "\"diverged\", \"failed\", \"simulated\", \"infeasible_fraction\", \"peak_current\", \"peak_tilt\"}]}; "
      "a Pareto job's lines also carry \"objectives\" {term: value}, \"violation\" and \"feasible\" after \"cost\".\n"
      "Works as a pipe: every --chunk vectors (or at the end of input) are evaluated and answered before "
      "more input is read. A bad line: \"<input>:<line>: ...\", exit 2, nothing of its chunk written "
      "(answers to earlier chunks stand).");
  cmd->callback([f, &exit_code] { exit_code = run_evaluate(*f); });
});

}  // namespace
}  // namespace quadtune::app
