// `quadtune bench-pareto`: quadtune's NSGA-II on the multi-objective test functions and two
// Pareto jobs at several budgets and seeds, resumable (tuner/benchmark/pareto_benchmark.hpp);
// then every front file under DIR/runs (the references' too: bench/pareto/) is scored against
// one reference point per problem into DIR/pareto.md and DIR/pareto.json.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command_registry.hpp"
#include "core/join.hpp"
#include "core/version.hpp"
#include "tuner/benchmark/pareto_benchmark.hpp"

namespace quadtune::app {
namespace {

namespace fs = std::filesystem;

struct BenchParetoArgs {
  std::string problems = join(pareto_benchmark_problem_names(), ",");
  std::string budgets = "1000,5000,20000";
  int seeds = 5;
  std::string survivals = "hypervolume";
  int threads = 0;
  std::string out = "bench/results/pareto";
  std::string jobs;
  long sum_optimum_evaluations = 6000;
  bool score_only = false;
};

std::vector<std::string> split_pareto_list(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    if (b != std::string::npos) out.push_back(item.substr(b, e - b + 1));
  }
  return out;
}

std::vector<long> parse_pareto_budgets(const std::string& s) {
  std::vector<long> out;
  for (const std::string& item : split_pareto_list(s)) {
    std::size_t used = 0;
    long v = 0;
    try {
      v = std::stol(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || v <= 0)
      throw UsageError("--budgets: \"" + item + "\" is not a positive whole number; expected e.g. 1000,5000,20000");
    out.push_back(v);
  }
  return out;
}

std::string default_jobs_dir() {
#ifdef QUADTUNE_DATA_DIR
  return (fs::path(QUADTUNE_DATA_DIR) / "jobs" / "bench").string();
#else
  return "data/jobs/bench";
#endif
}

/// The CPU's model name, the core count, the compiler and quadtune's version: what a reader
/// needs to compare the wall times.
std::string machine_text() {
  std::string model = "unknown CPU";
  std::ifstream cpu("/proc/cpuinfo");
  for (std::string line; std::getline(cpu, line);)
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  std::ostringstream m;
  m << model << ", " << std::thread::hardware_concurrency() << " logical cores\n"
    << "quadtune " << version() << ", compiled by " << __VERSION__ << "\n";
  std::ifstream os("/etc/os-release");
  for (std::string line; std::getline(os, line);)
    if (line.rfind("PRETTY_NAME=", 0) == 0) m << line.substr(12) << "\n";
  return m.str();
}

/// DIR/commands.txt collects every command that wrote into DIR (this one and the references'),
/// once each, in the order first run, for the report.
std::string record_command(const fs::path& dir, const std::string& command) {
  fs::create_directories(dir);
  const fs::path file = dir / "commands.txt";
  std::string text;
  {
    std::ifstream in(file);
    std::ostringstream s;
    s << in.rdbuf();
    text = s.str();
  }
  bool present = false;
  std::istringstream lines(text);
  for (std::string l; std::getline(lines, l);) present |= l == command;
  if (!present) {
    std::ofstream out(file, std::ios::app);
    out << command << "\n";
    text += command + "\n";
  }
  return text;
}

void write_text_atomically(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, file);
}

int run_bench_pareto(const BenchParetoArgs& a, const std::string& command) {
  ParetoBenchmarkOptions o;
  o.problems = split_pareto_list(a.problems);
  o.budgets = parse_pareto_budgets(a.budgets);
  o.seeds = a.seeds;
  o.threads = a.threads;
  o.out = a.out;
  o.jobs_dir = a.jobs.empty() ? default_jobs_dir() : a.jobs;
  if (a.sum_optimum_evaluations < 0)
    throw UsageError("--sum-optimum-evaluations = " + std::to_string(a.sum_optimum_evaluations) +
                     ": must be at least 0 (0 = not run)");
  o.sum_optimum_evaluations = a.sum_optimum_evaluations;
  o.survivals.clear();
  for (const std::string& item : split_pareto_list(a.survivals)) {
    const auto v = nsga2_survival_table().parse(item);
    if (!v) throw UsageError("--survivals: \"" + item + "\" is not a survival; expected crowding or hypervolume (or both, comma-separated)");
    if (std::find(o.survivals.begin(), o.survivals.end(), *v) == o.survivals.end()) o.survivals.push_back(*v);
  }
  if (const auto e = o.validate()) throw UsageError(*e);
  const fs::path dir(a.out);
  const std::string commands = record_command(dir, command);

  if (!a.score_only) {
    const long total = static_cast<long>(o.problems.size() * o.budgets.size() * o.survivals.size()) * o.seeds;
    long done = 0;
    o.on_run = [&](const ParetoRunFile& r) {
      if (r.method == "sum-optimum") {
        std::cerr << "bench-pareto: " << r.problem << ": the single-objective optimum of the objectives' sum, "
                  << r.evaluations << " evaluations"
                  << (r.from_cache ? " (read back)" : " in " + std::to_string(r.wall_s) + " s") << std::endl;
        return;
      }
      ++done;
      std::cerr << "bench-pareto: [" << done << "/" << total << "] " << r.problem << " at " << r.budget << ": seed "
                << r.seed << ", " << r.front.size() << " front points"
                << (r.from_cache ? " (read back)" : " in " + std::to_string(r.wall_s) + " s") << std::endl;
    };
    try {
      (void)run_pareto_benchmark(o);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  std::vector<std::string> ignored;
  const ParetoScores scores = score_pareto_runs(dir, &ignored);
  for (const auto& f : ignored) std::cerr << "bench-pareto: ignored " << f << " (not a whole run file)\n";
  write_text_atomically(dir / "pareto.md", pareto_report_markdown(scores, machine_text(), commands));
  write_text_atomically(dir / "pareto.json", pareto_scores_to_json(scores).dump(1) + "\n");
  std::cout << "wrote " << (dir / "pareto.md").string() << " and " << (dir / "pareto.json").string() << "\n";
  return 0;
}

const CommandRegistrar register_bench_pareto(86, [](Command& root, int& exit_code) {
  auto args = std::make_shared<BenchParetoArgs>();
  Command* sub = root.add_subcommand(
      "bench-pareto",
      "quadtune's NSGA-II on ZDT1-3, DTLZ2 and two Pareto jobs at several budgets and seeds (resumable: "
      "DIR/runs holds one front per run); scores every front there, the references' too, by hypervolume "
      "into DIR/pareto.md (bench/results/pareto/pareto.md)");
  sub->add_option("--problems", args->problems, "comma-separated: " + join(pareto_benchmark_problem_names(), ", "))
      ->capture_default_str();
  sub->add_option("--budgets", args->budgets, "evaluation budgets (comma-separated)")->capture_default_str();
  sub->add_option("--seeds", args->seeds, "runs per problem and budget (seeds 1..K)")->capture_default_str();
  sub->add_option("--survivals", args->survivals,
                  "quadtune's NSGA-II variants by survival (comma-separated): hypervolume (method nsga2-hv, the "
                  "default), crowding (method nsga2)")
      ->capture_default_str();
  sub->add_option("--threads", args->threads,
                  "evaluation threads of the job problems (0 = all cores); results do not depend on it")
      ->capture_default_str();
  sub->add_option("--out", args->out, "output folder DIR (runs/ below it is the cache)")->capture_default_str();
  sub->add_option("--jobs", args->jobs, "folder of pareto-pc-p2p.toml and pareto-sc-helix.toml (default: data/jobs/bench)");
  sub->add_option("--sum-optimum-evaluations", args->sum_optimum_evaluations,
                  "evaluations of the single-objective optimum of each job problem's objectives' sum, checked "
                  "against the fronts (DIR/sum-optimum/; 0 = not run)")
      ->capture_default_str();
  sub->add_flag("--score-only", args->score_only, "run nothing: score the run files in DIR/runs and write the report");
  sub->callback([args, sub, &exit_code] {
    std::string command = "quadtune bench-pareto";
    for (const GivenOption& opt : sub->given_options())
      if (opt.name != "--help") {
        command += " " + opt.name;
        for (const std::string& v : opt.results)
          if (opt.name != "--score-only") command += " " + v;
      }
    exit_code = run_bench_pareto(*args, command);
  });
});

}  // namespace
}  // namespace quadtune::app
