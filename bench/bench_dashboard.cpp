// The dashboard's targets (issue 15, bench/results/dashboard.md): /api/jobs on a store of
// 10,000 jobs in under 50 ms, and the page of a job with 100,000 history rows (the page, its
// detail and its downsampled history: what the browser asks for) in under 1 s. Timed through
// Dashboard::handle, the whole request as `quadtune serve` runs it (opening the store read-only,
// the query, the JSON) except the loopback socket.
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <benchmark/benchmark.h>

#include "bench/bench_jobs.hpp"
#include "service/dashboard_routes.hpp"
#include "service/job_store.hpp"
#include "service/sqlite_db.hpp"

namespace {

namespace fs = std::filesystem;
using quadtune::Dashboard;
using quadtune::DashboardOptions;
using quadtune::HttpRequest;

constexpr long kJobs = 10'000;
constexpr long kHistoryRows = 100'000;
constexpr int kCostsPerBatch = 10;

std::string job_text(const std::string& name) {
  return quadtune::bench::pc_p2p_t_job().name(name).seed(3).algorithm("csa").nests(5).max_generations(10000).toml();
}

// A store of kJobs jobs of every status, made in one transaction (a submit per job would
// fsync 10,000 times), and one done job whose run has kHistoryRows batches.
struct BenchStore {
  fs::path dir;
  fs::path file;
  std::int64_t big_job = 0;

  BenchStore() {
    std::string tmpl = (fs::temp_directory_path() / "quadtune_bench_dashboard_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir = tmpl;
    file = dir / "jobs.sqlite3";
    (void)quadtune::JobStore::open(file);  // the schema
    auto db = quadtune::sqlite::Db::open(file, quadtune::sqlite::OpenMode::ReadWrite);
    const fs::path run = dir / "runs" / "big";
    {
      quadtune::sqlite::Transaction tx(db);
      auto ins = db.prepare(
          "INSERT INTO jobs (name, job_toml, status, priority, created_at, started_at, "
          "finished_at, attempts, progress_evaluations, best_cost, result_dir, error, worker_id, "
          "planned_evaluations) VALUES (?1, ?2, ?3, 0, ?4, ?5, ?6, 1, ?7, ?8, ?9, ?10, ?11, 1000)");
      const char* statuses[] = {"done", "done", "failed", "cancelled", "queued", "running"};
      for (long i = 1; i <= kJobs; ++i) {
        const std::string name = "job-" + std::to_string(i);
        const std::string status = i == 1 ? "done" : statuses[i % 6];
        ins.reset();
        ins.bind(1, std::string_view(name)).bind(2, std::string_view(job_text(name)));
        ins.bind(3, std::string_view(status)).bind(4, 1000.0 + static_cast<double>(i));
        ins.bind(5, 2000.0).bind(6, status == "done" ? 3000.0 : 0.0);
        ins.bind(7, std::int64_t{500}).bind(8, 42.0 + 0.001 * static_cast<double>(i));
        ins.bind(9, std::string_view(i == 1 ? run.string() : std::string()));
        ins.bind(10, std::string_view(status == "failed" ? "tuning failed: test" : ""));
        ins.bind(11, std::string_view("host:1:2"));
        ins.run();
      }
      tx.commit();
    }
    big_job = 1;
    fs::create_directories(run);
    std::ofstream h(run / "history.csv");
    std::ofstream e(run / "evaluations.log");
    h << "batch,generation,evaluations,best,median,elapsed_s\n";
    double best = 60.0;
    for (long b = 1; b <= kHistoryRows; ++b) {
      best = 40.0 + (best - 40.0) * 0.9999;
      const long evals = b * kCostsPerBatch;
      h << b << ',' << b / 2 << ',' << evals << ',' << best << ',' << best + 3.0 << ',' << 0.1 * b << '\n';
      e << "0123456789abcdef " << 0.1 * b << ' ' << kCostsPerBatch;
      for (int c = 0; c < kCostsPerBatch; ++c) e << ' ' << best + 0.5 * c + (c == 9 ? 1e6 : 0.0);
      e << '\n';
    }
  }
  ~BenchStore() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

BenchStore& bench_store() {
  static BenchStore s;
  return s;
}

Dashboard make_dashboard() {
  DashboardOptions o;
  o.store_file = bench_store().file;
  o.rate_per_s = 0;  // the limiter is not what is timed
  return Dashboard(o);
}

HttpRequest get(const std::string& path, std::map<std::string, std::string> params = {}) {
  HttpRequest r;
  r.method = "GET";
  r.path = path;
  r.params = std::move(params);
  r.remote_addr = "127.0.0.1";
  return r;
}

void check(benchmark::State& state, int status) {
  if (status != 200) state.SkipWithError("the request failed");
}

// The queue page's request: the newest 50 jobs and the counts per status.
void BM_ApiJobs10k(benchmark::State& state) {
  Dashboard d = make_dashboard();
  const HttpRequest r = get("/api/jobs", {{"limit", std::to_string(state.range(0))}});
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto out = d.handle(r);
    check(state, out.status);
    bytes = out.body.size();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_ApiJobs10k)->Arg(50)->Arg(1000)->Unit(benchmark::kMillisecond);

// A status filter and a page deep in the list.
void BM_ApiJobs10kFilteredDeepPage(benchmark::State& state) {
  Dashboard d = make_dashboard();
  const HttpRequest r = get("/api/jobs", {{"status", "done"}, {"offset", "3000"}, {"limit", "50"}});
  for (auto _ : state) check(state, d.handle(r).status);
}
BENCHMARK(BM_ApiJobs10kFilteredDeepPage)->Unit(benchmark::kMillisecond);

// Everything the job page asks for: the page, the job's detail, its downsampled history.
void BM_JobPage100kHistory(benchmark::State& state) {
  Dashboard d = make_dashboard();
  const std::string id = std::to_string(bench_store().big_job);
  std::size_t bytes = 0;
  for (auto _ : state) {
    bytes = 0;
    for (const std::string& path : {"/jobs/" + id, "/api/jobs/" + id, "/api/jobs/" + id + "/history"}) {
      const auto out = d.handle(get(path));
      check(state, out.status);
      bytes += out.body.size();
    }
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}
BENCHMARK(BM_JobPage100kHistory)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
