// `quadtune bench-optimizers`: every algorithm at equal evaluation budget over K seeds on one
// problem (tuner/benchmark/optimizer_benchmark.hpp); writes DIR/optimizers.md (the table),
// DIR/ecdf.svg (fraction of (run, target) pairs reached against evaluations) and
// DIR/optimizers.json (every run's trace, for scripts and the test).
#include <chrono>
#include <cmath>
#include <limits>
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
#include "app/mpi_flags.hpp"
#if QUADTUNE_MPI
#include "app/mpi_session.hpp"
#endif
#include "core/join.hpp"
#include "report/markdown_table.hpp"
#include "report/svg_plot.hpp"
#include "tuner/benchmark/optimizer_benchmark.hpp"
#include "tuner/benchmark/optimizer_suite.hpp"
#include "tuner/benchmark/test_functions.hpp"

namespace quadtune::app {
namespace {

namespace fs = std::filesystem;

struct BenchOptimizersArgs {
  MpiFlags mpi;
  OptimizerBenchmarkOptions options;
  std::string algorithms;  ///< comma-separated; empty: the default list
  std::string gains;       ///< base gains of a tuning problem; empty: the shipped untuned set, else paper
  std::string out = "bench-optimizers";
  std::string suite;       ///< "paper": the plan of paper_suite_plan()
  std::string problems;    ///< comma-separated: a suite of these problems ...
  std::string budgets;     ///< ... at these budgets (--seeds each)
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
     << "- wall time: median per run (each run evaluates on one thread, population methods in SIMD lanes; "
        "--threads runs go side by side)"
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

/// An ECDF drawn as a step function: the fraction holds until the next hit. `dashed` for the
/// second round of the palette, which wraps.
report::Series ecdf_series(const std::string& label, const std::vector<EcdfPoint>& pts, bool dashed) {
  report::Series s;
  s.label = label;
  s.dashed = dashed;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i > 0) {
      s.x.push_back(static_cast<double>(pts[i].evaluations));
      s.y.push_back(pts[i - 1].fraction);
    }
    s.x.push_back(static_cast<double>(pts[i].evaluations));
    s.y.push_back(pts[i].fraction);
  }
  return s;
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
  for (std::size_t a = 0; a < r.options.algorithms.size(); ++a)
    series.push_back(ecdf_series(r.options.algorithms[a], r.ecdf(r.options.algorithms[a]), a >= colours));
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

std::string gains_dir() {
#ifdef QUADTUNE_DATA_DIR
  return (fs::path(QUADTUNE_DATA_DIR) / "gains" / "untuned").string();
#else
  return "";
#endif
}

std::string fmt(double v, int digits = 3) { return report::format_significant(v, digits); }

std::string gap_cell(const std::optional<GapSummary>& g) {
  if (!g) return "";
  return fmt(g->median) + " [" + fmt(g->q25) + " .. " + fmt(g->q75) + "]";
}

/// The suite's targets (docs/optimizers.md#the-benchmark-across-problems), each a verdict line.
std::vector<std::string> suite_verdicts(const SuiteResult& s) {
  std::vector<std::string> out;
  const bool has_auto = std::find(s.algorithms.begin(), s.algorithms.end(), "auto") != s.algorithms.end();
  if (!has_auto) return out;
  for (long b : s.budgets) {
    std::string best_alg;
    double best = std::numeric_limits<double>::infinity();
    for (const auto& a : s.algorithms)
      if (a != "auto" && s.median_gap(b, a) < best) best = s.median_gap(b, a), best_alg = a;
    const double mine = s.median_gap(b, "auto");
    std::vector<std::string> outside;
    for (const std::string& p : s.problems_at(b)) {
      // The best single algorithm on this problem by median gap, and its seed-to-seed spread.
      std::optional<GapSummary> top;
      for (const auto& a : s.algorithms) {
        if (a == "auto") continue;
        const auto g = s.gap(p, b, a);
        if (g && (!top || g->median < top->median)) top = g;
      }
      const auto g = s.gap(p, b, "auto");
      if (top && g && g->median > top->q75) outside.push_back(p);
    }
    const bool ok = mine <= best || outside.empty();
    out.push_back(std::string(ok ? "MET" : "NOT MET") + " at " + std::to_string(b) +
                  " evaluations: auto's median gap over the problems " + fmt(mine) + " W, the best other (" +
                  best_alg + ") " + fmt(best) + " W; auto outside the best single algorithm's spread (its q75) on " +
                  (outside.empty() ? std::string("no problem") : join(outside)));
    // Issue 28: by the clock, auto is to be no worse than CMA-ES, the method that fills the lanes.
    const double cma_t = s.median_gap(b, "cmaes", true), mine_t = s.median_gap(b, "auto", true);
    if (std::isfinite(cma_t))
      out.push_back(std::string(mine_t <= cma_t ? "MET" : "NOT MET") + " at " + std::to_string(b) +
                    " evaluations' equal wall time: auto's median gap over the problems " + fmt(mine_t) +
                    " W against CMA-ES's " + fmt(cma_t) + " W (target: at most CMA-ES's)");
    if (b == 300 || b == 1500) {
      const double csa = s.median_gap(b, "csa");
      if (std::isfinite(csa))
        out.push_back(std::string(mine <= 0.1 * csa ? "MET" : "NOT MET") + " at " + std::to_string(b) +
                      " evaluations: auto's median gap " + fmt(mine) + " W against cuckoo search's " + fmt(csa) +
                      " W (target: at most a tenth)");
    }
  }
  return out;
}

std::string suite_markdown(const SuiteResult& s, const std::string& command, double wall_s) {
  std::ostringstream md;
  md << "# Optimizer benchmark across the paper's problems\n\n"
     << "- command: `" << command << "` (rerun it to resume: finished runs are read back)\n"
     << "- problems: ";
  std::vector<std::string> descr;
  for (const auto& b : s.blocks)
    if (b.options.budget == s.budgets.front()) descr.push_back("`" + b.options.problem + "` (" + b.problem_description + ")");
  md << join(descr, "; ") << "\n"
     << "- plan: ";
  std::vector<std::string> plan;
  for (long b : s.budgets) {
    const auto ps = s.problems_at(b);
    plan.push_back(std::to_string(b) + " evaluations on " + std::to_string(ps.size()) + " problems, " +
                   std::to_string(s.block(ps.front(), b)->options.seeds) + " seeds");
  }
  md << join(plan, "; ") << "; deterministic methods (" << join(deterministic_algorithms())
     << ") run once per problem and budget\n"
     << "- gap: a run's best L minus f*, the best L any run found on that problem at any budget [W]\n"
     << "- equal wall time: per problem and budget, T = the smallest median wall time of a whole run "
        "over the algorithms; the gap of each run's best after T seconds (runs evaluate on one "
        "thread each, population methods in SIMD lanes, two runs side by side)\n"
     << "- this run: " << fmt(wall_s, 3) << " s (runs read back from the cache cost nothing)\n\n";

  md << "## Targets\n\n";
  for (const auto& v : suite_verdicts(s)) md << "- " << v << "\n";
  md << "\n## Median gap over the problems [W]\n\n";
  for (bool equal : {false, true}) {
    report::Table t;
    t.header = {"algorithm"};
    for (long b : s.budgets) t.header.push_back(std::to_string(b) + (equal ? " (equal time)" : " evaluations"));
    for (const auto& a : s.algorithms) {
      std::vector<std::string> row{a};
      for (long b : s.budgets) row.push_back(fmt(s.median_gap(b, a, equal)));
      t.rows.push_back(std::move(row));
    }
    md << (equal ? "At equal wall time:\n\n" : "At equal evaluations:\n\n") << report::to_markdown(t) << "\n";
  }
  for (long b : s.budgets) {
    md << "## " << b << " evaluations: gap per problem, median [q25 .. q75] over the seeds [W]\n\n";
    report::Table t;
    t.header = {"algorithm"};
    const auto ps = s.problems_at(b);
    for (const auto& p : ps) t.header.push_back(p);
    for (const auto& a : s.algorithms) {
      std::vector<std::string> row{a};
      for (const auto& p : ps) row.push_back(gap_cell(s.gap(p, b, a)));
      t.rows.push_back(std::move(row));
    }
    std::vector<std::string> frow{"f* [W]"}, trow{"T [s]"};
    for (const auto& p : ps) {
      frow.push_back(fmt(s.f_star.at(p), 8));
      trow.push_back(fmt(*s.equal_time(p, b)));
    }
    t.rows.push_back(frow);
    t.rows.push_back(trow);
    md << report::to_markdown(t) << "\n![ECDF at " << b << " evaluations](ecdf-b" << b << ".svg)\n\n";
  }
  return md.str();
}

std::string suite_csv(const SuiteResult& s) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "problem,budget,algorithm,seed,best,gap,evaluations,wall_s,stop_reason\n";
  for (const auto& b : s.blocks)
    for (const BenchmarkRun& r : b.runs)
      csv << b.options.problem << "," << b.options.budget << "," << r.algorithm << "," << r.seed << "," << r.best << ","
          << r.best - s.f_star.at(b.options.problem) << "," << r.evaluations << "," << r.wall_s << ","
          << r.stop_reason << "\n";
  return csv.str();
}

std::string suite_ecdf_svg(const SuiteResult& s, long budget) {
  report::PlotOptions p;
  p.title = "ECDF over (run, problem, target): " + std::to_string(budget) + " evaluations, " +
            std::to_string(s.problems_at(budget).size()) + " problems";
  p.x = report::Axis{"evaluations", true, 1.0, static_cast<double>(budget)};
  p.y = report::Axis{"fraction of (run, problem, target) reached", false, 0.0, 1.0};
  p.width = 960;
  p.height = 480;
  p.legend_position = report::LegendPosition::outside_right;
  std::vector<report::Series> series;
  const std::size_t colours = report::palette().size();
  for (std::size_t a = 0; a < s.algorithms.size(); ++a)
    series.push_back(ecdf_series(s.algorithms[a], s.ecdf(budget, s.algorithms[a]), a >= colours));
  return report::render_svg(p, series);
}

std::vector<long> parse_budgets(const std::string& text) {
  std::vector<long> out;
  for (const std::string& item : split_commas(text)) {
    try {
      std::size_t used = 0;
      const long b = std::stol(item, &used);
      if (used != item.size() || b < 1) throw std::invalid_argument(item);
      out.push_back(b);
    } catch (const std::exception&) {
      throw UsageError("--budgets: " + item + ": expected a positive whole number of evaluations");
    }
  }
  return out;
}

void write_block(const fs::path& dir, const OptimizerBenchmarkResult& r, const std::string& command);

int run_suite(BenchOptimizersArgs& a, const std::string& command) {
  std::vector<SuiteBlock> plan;
  if (!a.suite.empty()) {
    if (a.suite != "paper") throw UsageError("--suite = " + a.suite + ": expected paper");
    if (!a.problems.empty() || !a.budgets.empty())
      throw UsageError("--suite paper sets the problems and budgets: drop --problems and --budgets");
    plan = paper_suite_plan();
  } else {
    if (a.problems.empty() || a.budgets.empty())
      throw UsageError("--problems and --budgets go together (or --suite paper)");
    SuiteBlock b;
    b.problems = split_commas(a.problems);
    b.seeds = a.options.seeds;
    for (long budget : parse_budgets(a.budgets)) {
      b.budget = budget;
      plan.push_back(b);
    }
  }
  const std::vector<std::string> algorithms =
      a.algorithms.empty() ? suite_algorithms() : split_commas(a.algorithms);
  // Every block is checked before any runs.
  std::vector<OptimizerBenchmarkOptions> blocks;
  for (const SuiteBlock& b : plan)
    for (const std::string& p : b.problems) {
      OptimizerBenchmarkOptions o = a.options;
      o.problem = p;
      o.budget = b.budget;
      o.seeds = b.seeds;
      o.algorithms = algorithms;
      o.base_gains = a.gains;
      o.gains_dir = gains_dir();
      o.cache_dir = (fs::path(a.out) / "runs" / (p + "-b" + std::to_string(b.budget))).string();
      if (!tuning_problem(p)) throw UsageError("--problems: " + p + ": expected one of " + join(tuning_problem_names()));
      if (auto err = o.validate()) throw UsageError("--" + *err);
      blocks.push_back(std::move(o));
    }
  long total = 0, done = 0;
  for (const auto& o : blocks) total += static_cast<long>(o.algorithms.size()) * o.seeds;
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<OptimizerBenchmarkResult> results;
  for (auto& o : blocks) {
    const std::string where = o.problem + " at " + std::to_string(o.budget);
    o.on_run = [&, where](const BenchmarkRun& r) {
      ++done;
      std::cerr << "bench-optimizers: [" << done << "/" << total << "] " << where << ": " << r.algorithm << " seed "
                << r.seed << ": best " << fmt(r.best, 8)
                << (r.from_cache ? " (read back)" : " in " + fmt(r.wall_s) + " s") << std::endl;
    };
    OptimizerBenchmarkResult r = run_optimizer_benchmark(o);
    // Deterministic methods' copies (seeds 2..K) never pass on_run.
    done = 0;
    for (const auto& x : results) done += static_cast<long>(x.runs.size());
    done += static_cast<long>(r.runs.size());
    write_block(fs::path(a.out) / (o.problem + "-b" + std::to_string(o.budget)), r, command);
    results.push_back(std::move(r));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const SuiteResult s = combine_suite(std::move(results));
  const fs::path dir(a.out);
  write_file(dir / "suite.md", suite_markdown(s, command, wall));
  write_file(dir / "suite.csv", suite_csv(s));
  for (long b : s.budgets) write_file(dir / ("ecdf-b" + std::to_string(b) + ".svg"), suite_ecdf_svg(s, b));
  std::cout << "wrote " << (dir / "suite.md").string() << ", suite.csv and ecdf-b*.svg\n";
  for (const auto& v : suite_verdicts(s)) std::cout << "  " << v << "\n";
  return 0;
}

void write_block(const fs::path& dir, const OptimizerBenchmarkResult& r, const std::string& command) {
  fs::create_directories(dir);
  write_file(dir / "optimizers.md", markdown(r, command));
  write_file(dir / "ecdf.svg", ecdf_svg(r));
  write_file(dir / "optimizers.json", to_json(r).dump(1) + "\n");
}

int run_bench_optimizers(BenchOptimizersArgs& a, const std::string& command) {
  if (!a.suite.empty() || !a.problems.empty() || !a.budgets.empty()) return run_suite(a, command);
  a.options.algorithms = split_commas(a.algorithms);
  a.options.base_gains = a.gains;
  a.options.gains_dir = gains_dir();
  if (auto err = a.options.validate()) throw UsageError("--" + *err);
  if (!a.gains.empty() && !tuning_problem(a.options.problem))
    throw UsageError("--gains = " + a.gains + ": only the tuning problems have gains");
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

const CommandRegistrar register_bench_optimizers(85, [](Command& root, int& exit_code) {
  auto args = std::make_shared<BenchOptimizersArgs>();
  Command* sub = root.add_subcommand(
      "bench-optimizers",
      "Compare the optimizers at equal evaluation budget over several seeds, on one problem or a "
      "suite of the paper's problems (--suite paper, resumable); writes Markdown, CSV and ECDF plots");
  OptimizerBenchmarkOptions& o = args->options;
  std::string problems = join(tuning_problem_names(), " | ");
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
                  "which can hang in NLopt); an algorithm may carry [optimizer] keys, "
                  "name/key=value/...: auto/batch=1, cmaes/sigma0=0.05/restarts=none");
  sub->add_option("--gains", args->gains,
                  "base gain set g0 of a tuning problem (default: data/gains/untuned/<controller>.json, else paper)");
  sub->add_option("--suite", args->suite,
                  "paper: every tuning problem at 300 and 1500 evaluations (5 seeds) and PC, SC on both tasks at "
                  "6000 (3 seeds), the suite's algorithms; writes DIR/suite.md, suite.csv, ecdf-b*.svg; "
                  "finished runs are kept in DIR/runs, so running the same command again resumes");
  sub->add_option("--problems", args->problems, "a suite of these tuning problems (comma-separated) ...");
  sub->add_option("--budgets", args->budgets, "... at these budgets (comma-separated), --seeds each");
  sub->add_option("--threads", o.threads, "runs side by side (0 = all cores)")->capture_default_str();
  sub->add_option("--out", args->out, "output directory")->capture_default_str();
  // A chunk is one run per thread of a rank, and a run may take many minutes: no timeout
  // unless one is asked for.
  args->mpi.timeout_s = 0;
  add_mpi_flags(sub, &args->mpi);
  sub->remove_option("--mpi-chunk");
  sub->callback([args, sub, &exit_code] {
    std::string command = "quadtune bench-optimizers";
    for (const GivenOption& opt : sub->given_options())
      if (opt.name != "--help")
        for (const std::string& v : opt.results) command += " " + opt.name + " " + v;
    if (!args->mpi.on) {
      exit_code = run_bench_optimizers(*args, command);
      return;
    }
    check_mpi_usable("bench-optimizers", args->mpi);
#if QUADTUNE_MPI
    // Whole runs are the tasks: rank 0 reads back the finished ones, hands out the rest,
    // writes every output; the others run what they are handed (run_benchmark_task).
    exit_code = run_mpi_ranks(
        args->mpi, args->options.threads,
        [&](MpiBackend& b) {
          args->options.spread = [&b](const std::string& setup, std::size_t n, const auto& done) {
            b.run_tasks(setup, n, run_benchmark_task, [&](std::size_t i, const std::string& text) { done(i, text); });
          };
          return run_bench_optimizers(*args, command);
        },
        run_benchmark_task);
#endif
  });
});

}  // namespace
}  // namespace quadtune::app
