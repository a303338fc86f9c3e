// `quadtune bench-optimizers`: every algorithm at equal evaluation budget over K seeds on one
// problem (tuner/optimizer_benchmark.hpp); writes DIR/optimizers.md (the table),
// DIR/ecdf.svg (fraction of (run, target) pairs reached against evaluations) and
// DIR/optimizers.json (every run's trace, for scripts and the test).
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command_registry.hpp"
#include "report/markdown_table.hpp"
#include "report/svg_plot.hpp"
#include "tuner/optimizer_benchmark.hpp"
#include "tuner/test_functions.hpp"

namespace quadtune::app {
namespace {

namespace fs = std::filesystem;

struct BenchOptimizersArgs {
  OptimizerBenchmarkOptions options;
  std::string algorithms;  ///< comma-separated; empty: the default list
  std::string gains;       ///< pc-p2p base gains; empty: the shipped untuned PC set, else paper
  std::string out = "bench-optimizers";
};

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

std::string target_label(const OptimizerBenchmarkResult& r, std::size_t j) {
  const double tol = r.tolerances[j];
  if (r.relative_targets) return "within " + report::format_significant(100.0 * tol) + " %";
  return "f <= " + report::format_significant(tol);
}

std::string markdown(const OptimizerBenchmarkResult& r, const std::string& command) {
  const OptimizerBenchmarkOptions& o = r.options;
  std::ostringstream md;
  md << "# Optimizer benchmark: " << o.problem << "\n\n"
     << "- problem: " << r.problem_description << "\n"
     << "- budget: " << o.budget << " evaluations per run; " << o.seeds << " seeds (1.." << o.seeds
     << ") per algorithm\n"
     << "- best value of any run: f_best = " << report::format_significant(r.f_best, 10) << "\n"
     << "- targets: "
     << (r.relative_targets ? "f <= f_best + tol |f_best|, tol = 10 %, 1 %, 0.1 %, 0.01 %"
                            : "absolute, f <= 10, 1, 0.1, 0.01, 0.001, 1e-4 (f* = 0)")
     << "; a cell reads `runs that reached it / K, median evaluations they needed`\n"
     << "- wall time: median per run (each run evaluates serially; --threads runs go side by side)"
     << "; whole benchmark " << report::format_significant(r.wall_s, 3) << " s\n"
     << "- command: `" << command << "`\n\n";
  report::Table t;
  t.header = {"algorithm", "median best", "IQR (q25 .. q75)"};
  for (std::size_t j = 0; j < r.targets.size(); ++j) t.header.push_back(target_label(r, j));
  t.header.push_back("wall [s]");
  t.header.push_back("failed");
  for (const AlgorithmSummary& s : r.summaries) {
    std::vector<std::string> row{s.algorithm, report::format_significant(s.median_best, 6),
                                 report::format_significant(s.q25_best, 6) + " .. " +
                                     report::format_significant(s.q75_best, 6)};
    for (std::size_t j = 0; j < r.targets.size(); ++j) {
      std::string cell = std::to_string(s.reached[j]) + "/" + std::to_string(o.seeds);
      if (s.median_evaluations[j]) cell += ", " + report::format_significant(*s.median_evaluations[j], 6);
      row.push_back(cell);
    }
    row.push_back(report::format_significant(s.median_wall_s, 3));
    row.push_back(std::to_string(s.failed));
    t.rows.push_back(std::move(row));
  }
  md << report::to_markdown(t) << "\n";
  return md.str();
}

std::string ecdf_svg(const OptimizerBenchmarkResult& r) {
  report::PlotOptions p;
  p.title = "ECDF over runs and targets: " + r.options.problem;
  p.x = report::Axis{"evaluations", true, 1.0, static_cast<double>(r.options.budget)};
  p.y = report::Axis{"fraction of (run, target) pairs reached", false, 0.0, 1.0};
  p.width = 960;
  p.height = 480;
  p.legend_position = report::LegendPosition::outside_right;
  std::vector<report::Series> series;
  const std::size_t colours = report::palette().size();
  for (std::size_t a = 0; a < r.options.algorithms.size(); ++a) {
    report::Series s;
    s.label = r.options.algorithms[a];
    s.dashed = a >= colours;  // the palette wraps: the second round is dashed
    // Drawn as a step function: the fraction holds until the next hit.
    const std::vector<EcdfPoint> pts = r.ecdf(r.options.algorithms[a]);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (i > 0) {
        s.x.push_back(static_cast<double>(pts[i].evaluations));
        s.y.push_back(pts[i - 1].fraction);
      }
      s.x.push_back(static_cast<double>(pts[i].evaluations));
      s.y.push_back(pts[i].fraction);
    }
    series.push_back(std::move(s));
  }
  return report::render_svg(p, series);
}

double json_number(double v) { return std::isfinite(v) ? v : (v > 0 ? 1e308 : -1e308); }

nlohmann::json to_json(const OptimizerBenchmarkResult& r) {
  nlohmann::json j;
  j["problem"] = r.options.problem;
  j["description"] = r.problem_description;
  j["dim"] = r.dim;
  j["budget"] = r.options.budget;
  j["seeds"] = r.options.seeds;
  j["algorithms"] = r.options.algorithms;
  j["relative_targets"] = r.relative_targets;
  j["tolerances"] = r.tolerances;
  j["f_best"] = json_number(r.f_best);
  std::vector<double> targets;
  for (double t : r.targets) targets.push_back(json_number(t));
  j["targets"] = targets;
  j["wall_s"] = r.wall_s;
  for (const AlgorithmSummary& s : r.summaries) {
    nlohmann::json js;
    js["algorithm"] = s.algorithm;
    js["median_best"] = json_number(s.median_best);
    js["q25_best"] = json_number(s.q25_best);
    js["q75_best"] = json_number(s.q75_best);
    js["reached"] = s.reached;
    nlohmann::json evals = nlohmann::json::array();
    for (const auto& e : s.median_evaluations) evals.push_back(e ? nlohmann::json(*e) : nlohmann::json());
    js["median_evaluations"] = evals;
    js["median_wall_s"] = s.median_wall_s;
    js["failed"] = s.failed;
    nlohmann::json ecdf = nlohmann::json::array();
    for (const EcdfPoint& p : r.ecdf(s.algorithm)) ecdf.push_back({p.evaluations, p.fraction});
    js["ecdf"] = ecdf;
    j["summaries"].push_back(js);
  }
  for (const BenchmarkRun& run : r.runs) {
    nlohmann::json jr;
    jr["algorithm"] = run.algorithm;
    jr["seed"] = run.seed;
    jr["best"] = json_number(run.best);
    jr["evaluations"] = run.evaluations;
    jr["stop_reason"] = run.stop_reason;
    jr["message"] = run.message;
    jr["wall_s"] = run.wall_s;
    nlohmann::json trace = nlohmann::json::array();
    for (const TracePoint& p : run.trace) trace.push_back({p.evaluations, p.best});
    jr["trace"] = trace;
    j["runs"].push_back(jr);
  }
  return j;
}

void write_file(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

std::string default_gains() {
#ifdef QUADTUNE_DATA_DIR
  const fs::path untuned = fs::path(QUADTUNE_DATA_DIR) / "gains" / "untuned" / "pc.json";
  if (fs::exists(untuned)) return untuned.string();
#endif
  return "paper";
}

int run_bench_optimizers(BenchOptimizersArgs& a, const std::string& command) {
  a.options.algorithms = split_commas(a.algorithms);
  a.options.base_gains = a.gains.empty() ? default_gains() : a.gains;
  if (auto err = a.options.validate()) throw UsageError("--" + *err);
  if (!a.gains.empty() && a.options.problem != "pc-p2p")
    throw UsageError("--gains = " + a.gains + ": only the pc-p2p problem has gains");
  const OptimizerBenchmarkResult r = run_optimizer_benchmark(a.options);
  const fs::path dir(a.out);
  fs::create_directories(dir);
  const std::string md = markdown(r, command);
  write_file(dir / "optimizers.md", md);
  write_file(dir / "ecdf.svg", ecdf_svg(r));
  write_file(dir / "optimizers.json", to_json(r).dump(1) + "\n");
  std::cout << md << "wrote " << (dir / "optimizers.md").string() << ", " << (dir / "ecdf.svg").string()
            << ", " << (dir / "optimizers.json").string() << "\n";
  return 0;
}

const CommandRegistrar reg(85, [](CLI::App& root, int& exit_code) {
  auto args = std::make_shared<BenchOptimizersArgs>();
  CLI::App* sub = root.add_subcommand(
      "bench-optimizers",
      "Compare cuckoo search and the NLopt algorithms at equal evaluation budget over several "
      "seeds; writes a Markdown table and an ECDF plot");
  OptimizerBenchmarkOptions& o = args->options;
  std::string problems = "pc-p2p";
  for (const auto& f : test_function_names()) problems += " | " + f;
  sub->add_option("--problem", o.problem, problems)->capture_default_str();
  sub->add_option("--dim", o.dim, "dimension (test functions)")->capture_default_str();
  sub->add_option("--shift", o.shift,
                  "test functions: move the minimiser by this fraction of the half-width")
      ->capture_default_str();
  sub->add_option("--budget", o.budget, "evaluations per run")->capture_default_str();
  sub->add_option("--seeds", o.seeds, "runs per algorithm (seeds 1..K)")->capture_default_str();
  sub->add_option("--algorithms", args->algorithms,
                  "comma-separated (default: csa and every NLopt algorithm but LN_NEWUOA_BOUND, "
                  "which can hang in NLopt)");
  sub->add_option("--gains", args->gains,
                  "pc-p2p base gain set g0 (default: data/gains/untuned/pc.json, else paper)");
  sub->add_option("--threads", o.threads, "runs side by side (0 = all cores)")->capture_default_str();
  sub->add_option("--out", args->out, "output directory")->capture_default_str();
  sub->callback([args, sub, &exit_code] {
    std::string command = "quadtune bench-optimizers";
    for (const CLI::Option* opt : sub->get_options())
      if (opt->count() > 0 && opt->get_name() != "--help")
        for (const std::string& v : opt->results()) command += " " + opt->get_name() + " " + v;
    exit_code = run_bench_optimizers(*args, command);
  });
});

}  // namespace
}  // namespace quadtune::app
