// pagmo2's NSGA-II on ZDT1-3 and DTLZ2, pagmo's own problem classes: the reference that
// quadtune's NSGA-II is held against on the test functions (issue 28 item 4,
// bench/results/pareto/pareto.md). Outside quadtune's executable and libraries: built only
// where CMake finds pagmo (scripts/setup --bench), linking pagmo and nlohmann_json only.
//
//   pagmo_reference [--out DIR] [--problems zdt1,zdt2,zdt3,dtlz2] [--budgets 1000,5000,20000] [--seeds 5]
//
// Per (problem, budget, seed k) it writes DIR/runs/<problem>-b<budget>/pagmo-nsga2-seed<k>.json
// in quadtune-pareto-run/1 (tuner/benchmark/pareto_benchmark.hpp), atomically, and skips a run
// whose file is already whole (resumable). The run is the one quadtune's gets:
//   - population N = 4 ceil((10 + 2 n) / 4), at most 4 floor(budget / 100) and at least 8
//     (nsga2_default_population: 72 for ZDT's n = 30 and 36 for DTLZ2's n = 12, at 1,000
//     evaluations 40 and 36; pagmo wants a multiple of 4 of at least 5), generations =
//     budget / N - 1, so N floor(budget / N) evaluations with the initial population;
//   - Deb's settings, as quadtune's defaults: crossover probability 0.9, eta_c 15, mutation
//     probability 1 / n, eta_m 20 (pagmo's own defaults are 0.95, 10, 0.01, 50);
//   - the front is the non-dominated set of every point evaluated (an archive, as quadtune's
//     NSGA-II reports), collected by a wrapper around pagmo's problem that only records;
//   - pagmo's seed = k.
// Before running, each problem's fitness is checked against the formulas of
// tuner/benchmark/mo_test_functions.hpp at fixed points (ZDT n = 30; DTLZ2 m = 3, n = 12), so
// that "the same problem" is a checked fact, not an assumption.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <pagmo/problems/dtlz.hpp>
#include <pagmo/problems/zdt.hpp>

namespace fs = std::filesystem;
using pagmo::vector_double;

namespace {

/// pagmo's problem, every fitness it computes appended to a log that its copies share (pagmo
/// copies a problem into the population).
struct RecordedProblem {
  pagmo::problem inner;
  std::shared_ptr<std::vector<vector_double>> log = std::make_shared<std::vector<vector_double>>();

  vector_double fitness(const vector_double& x) const {
    vector_double f = inner.fitness(x);
    log->push_back(f);
    return f;
  }
  std::pair<vector_double, vector_double> get_bounds() const { return inner.get_bounds(); }
  vector_double::size_type get_nobj() const { return inner.get_nobj(); }
  std::string get_name() const { return inner.get_name() + " (recorded)"; }
};

pagmo::problem make_problem(const std::string& name) {
  if (name == "zdt1") return pagmo::problem(pagmo::zdt(1u, 30u));
  if (name == "zdt2") return pagmo::problem(pagmo::zdt(2u, 30u));
  if (name == "zdt3") return pagmo::problem(pagmo::zdt(3u, 30u));
  if (name == "dtlz2") return pagmo::problem(pagmo::dtlz(2u, 12u, 3u));
  throw std::invalid_argument("--problems: \"" + name + "\" is not a test function; expected zdt1, zdt2, zdt3, dtlz2");
}

/// The formulas of mo_test_functions.hpp, written here from the papers again.
vector_double textbook(const std::string& name, const vector_double& x) {
  const std::size_t n = x.size();
  if (name.rfind("zdt", 0) == 0) {
    double s = 0.0;
    for (std::size_t i = 1; i < n; ++i) s += x[i];
    const double g = 1.0 + 9.0 * s / static_cast<double>(n - 1), f1 = x[0], r = f1 / g;
    double h = 0.0;
    if (name == "zdt1") h = 1.0 - std::sqrt(r);
    if (name == "zdt2") h = 1.0 - r * r;
    if (name == "zdt3") h = 1.0 - std::sqrt(r) - r * std::sin(10.0 * std::numbers::pi * f1);
    return {f1, g * h};
  }
  const std::size_t m = 3;
  double g = 0.0;
  for (std::size_t i = m - 1; i < n; ++i) g += (x[i] - 0.5) * (x[i] - 0.5);
  const double t1 = x[0] * std::numbers::pi / 2, t2 = x[1] * std::numbers::pi / 2;
  return {(1 + g) * std::cos(t1) * std::cos(t2), (1 + g) * std::cos(t1) * std::sin(t2), (1 + g) * std::sin(t1)};
}

void check_problem(const std::string& name, const pagmo::problem& p) {
  const auto dim = p.get_nx();
  const std::size_t want_dim = name == "dtlz2" ? 12 : 30, want_m = name == "dtlz2" ? 3 : 2;
  if (dim != want_dim || p.get_nobj() != want_m)
    throw std::runtime_error(name + ": pagmo's problem has n = " + std::to_string(dim) + ", m = " +
                             std::to_string(p.get_nobj()) + "; quadtune's has n = " + std::to_string(want_dim) +
                             ", m = " + std::to_string(want_m));
  const auto [lo, hi] = p.get_bounds();
  for (std::size_t i = 0; i < dim; ++i)
    if (lo[i] != 0.0 || hi[i] != 1.0) throw std::runtime_error(name + ": pagmo's bounds are not the unit cube");
  for (int k = 0; k < 5; ++k) {
    vector_double x(dim);
    for (std::size_t i = 0; i < dim; ++i) x[i] = std::fmod(0.137 * (k + 1) + 0.291 * static_cast<double>(i), 1.0);
    const vector_double a = p.fitness(x), b = textbook(name, x);
    for (std::size_t j = 0; j < b.size(); ++j)
      if (std::abs(a[j] - b[j]) > 1e-12 * std::max(1.0, std::abs(b[j])))
        throw std::runtime_error(name + ": pagmo's f" + std::to_string(j + 1) + " = " + std::to_string(a[j]) +
                                 " differs from the formula's " + std::to_string(b[j]));
  }
}

/// The non-dominated points of `pts` (minimisation), duplicates once, sorted lexicographically.
std::vector<vector_double> nondominated(std::vector<vector_double> pts) {
  std::sort(pts.begin(), pts.end());
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  // Sorted lexicographically, no point is dominated by a later one: compare with the kept ones.
  std::vector<vector_double> keep;
  for (const auto& p : pts) {
    bool dominated = false;
    for (const auto& q : keep) {
      bool no_worse = true, better = false;
      for (std::size_t j = 0; j < p.size(); ++j) {
        no_worse &= q[j] <= p[j];
        better |= q[j] < p[j];
      }
      if (no_worse && better) {
        dominated = true;
        break;
      }
    }
    if (!dominated) keep.push_back(p);
  }
  return keep;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

bool whole_run_file(const fs::path& f, const std::string& problem, long budget, unsigned seed, unsigned population) {
  std::ifstream in(f);
  if (!in) return false;
  try {
    const auto j = nlohmann::json::parse(in);
    return j.at("schema") == "quadtune-pareto-run/1" && j.at("problem") == problem && j.at("budget") == budget &&
           j.at("seed") == seed && j.at("population") == population && j.at("method") == "pagmo-nsga2" &&
           j.at("front").is_array();
  } catch (const std::exception&) {
    return false;
  }
}

void write_atomically(const fs::path& f, const std::string& text) {
  fs::create_directories(f.parent_path());
  const fs::path tmp = f.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, f);
}

void record_command(const fs::path& dir, const std::string& command) {
  fs::create_directories(dir);
  std::ifstream in(dir / "commands.txt");
  for (std::string l; std::getline(in, l);)
    if (l == command) return;
  std::ofstream(dir / "commands.txt", std::ios::app) << command << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "bench/results/pareto", problems = "zdt1,zdt2,zdt3,dtlz2", budgets = "1000,5000,20000";
  unsigned seeds = 5;
  std::string command = "pagmo_reference";
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "-h" || a == "--help") {
        std::cout << "pagmo_reference [--out DIR] [--problems zdt1,zdt2,zdt3,dtlz2] [--budgets 1000,5000,20000] "
                     "[--seeds 5]\n";
        return 0;
      }
      if (i + 1 >= argc) throw std::invalid_argument(a + ": needs a value");
      const std::string v = argv[++i];
      command += " " + a + " " + v;
      if (a == "--out") out = v;
      else if (a == "--problems") problems = v;
      else if (a == "--budgets") budgets = v;
      else if (a == "--seeds") seeds = static_cast<unsigned>(std::stoul(v));
      else throw std::invalid_argument(a + ": unknown option; expected --out, --problems, --budgets or --seeds");
    }
    record_command(out, command);
    for (const std::string& name : split(problems)) {
      const pagmo::problem base = make_problem(name);
      check_problem(name, base);
      const unsigned n = static_cast<unsigned>(base.get_nx());
      for (const std::string& bs : split(budgets)) {
        const long budget = std::stol(bs);
        // quadtune's rule (nsga2_default_population): by the dimension, but room for 25 generations.
        const unsigned population = static_cast<unsigned>(
            std::max(8L, std::min(4L * ((10 + 2 * n + 3) / 4), 4 * (budget / 100))));
        if (budget < 2L * population)
          throw std::invalid_argument("--budgets: " + bs + " is below two generations of " + std::to_string(population));
        for (unsigned seed = 1; seed <= seeds; ++seed) {
          const fs::path file = fs::path(out) / "runs" / (name + "-b" + bs) / ("pagmo-nsga2-seed" + std::to_string(seed) + ".json");
          if (whole_run_file(file, name, budget, seed, population)) {
            std::cerr << "pagmo_reference: " << name << " at " << budget << ", seed " << seed << ": read back\n";
            continue;
          }
          RecordedProblem rp{base};
          auto log = rp.log;
          const auto t0 = std::chrono::steady_clock::now();
          pagmo::population pop(pagmo::problem(rp), population, seed);
          const unsigned generations = static_cast<unsigned>(budget / population) - 1;
          pagmo::algorithm algo(pagmo::nsga2(generations, 0.9, 15.0, 1.0 / n, 20.0, seed));
          pop = algo.evolve(pop);
          const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          const std::vector<vector_double> front = nondominated(*log);
          nlohmann::json j = {{"schema", "quadtune-pareto-run/1"},
                              {"problem", name},
                              {"method", "pagmo-nsga2"},
                              {"budget", budget},
                              {"seed", seed},
                              {"population", population},
                              {"evaluations", static_cast<long>(log->size())},
                              {"objectives", base.get_nobj() == 2 ? std::vector<std::string>{"f1", "f2"}
                                                                  : std::vector<std::string>{"f1", "f2", "f3"}},
                              {"front", front},
                              {"wall_s", wall}};
          write_atomically(file, j.dump() + "\n");
          std::cerr << "pagmo_reference: " << name << " at " << budget << ", seed " << seed << ": " << log->size()
                    << " evaluations, " << front.size() << " front points in " << wall << " s\n";
        }
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "pagmo_reference: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
