// The MPI back-end's overhead on one batch (bench/results/mpi.md). Run under mpirun:
//
//   mpirun -np 1 build/bench_mpi_batch     # one rank, one thread
//   mpirun -np 2 build/bench_mpi_batch     # two ranks, one thread each
//
// One batch of 64 candidates of the PC p2p-T job (one nominal scenario, the candidates of
// bench_population: near the centre of the cube, so every run completes and the load is
// even) goes through MpiBackend::run `repeats` times after one warm-up. Rank 0 prints, per
// batch, the wall time, the time its chunks and the other ranks' chunks simulated, the time
// rank 0 spent inside MPI calls, and the latency per remote chunk (round trip minus the
// worker's compute). It then times each chunk of the batch alone at 1, 2, 4 and 8 pairs per
// chunk; with those and the measured latency it projects the efficiency at 16 and 64 ranks by replaying the back-end's
// schedule (bench/results/mpi.md, "Model"). Flag: --repeats N (default 5).
#include "tuner/evaluation/mpi_c.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <queue>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "bench/bench_common.hpp"
#include "bench/bench_jobs.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/mpi_backend.hpp"
#include "tuner/evaluation/thread_backend.hpp"
#include "tuner/evaluation/tuning_objective.hpp"

namespace {

using namespace quadtune;

std::string mpi_job_text() { return bench::pc_p2p_t_job().name("bench-mpi").algorithm("csa").max_evaluations(64).toml(); }

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}


/// The batch time at `ranks` ranks of the back-end's schedule (MpiBackend::drive): chunks
/// handed out in order, two in flight per worker while more than one chunk per rank is left
/// (one after that), rank 0 taking a chunk itself when no result is waiting; each remote
/// chunk costs `latency` on top of its compute and `c0` of rank 0's time, and a batch starts
/// with `bcast` per worker. A discrete-event replay rather than a formula, so that the tail
/// (the last chunks) and rank 0's own share come out as they would.
double schedule(const std::vector<double>& chunk_s, int ranks, double latency, double c0, double bcast) {
  const std::size_t n = chunk_s.size();
  double rank0 = bcast * (ranks - 1);  // rank 0's clock
  std::vector<double> free_at(static_cast<std::size_t>(ranks), rank0);
  std::vector<int> in_flight(static_cast<std::size_t>(ranks), 0);
  using Ev = std::pair<double, int>;  // a result arrives at rank 0, from worker
  std::priority_queue<Ev, std::vector<Ev>, std::greater<>> arrivals;
  std::size_t next = 0;
  auto give = [&](int w) {
    if (next >= n) return;
    if (in_flight[static_cast<std::size_t>(w)] > 0 && n - next <= static_cast<std::size_t>(ranks)) return;
    const double start = std::max(rank0 + latency / 2, free_at[static_cast<std::size_t>(w)]);
    free_at[static_cast<std::size_t>(w)] = start + chunk_s[next++];
    arrivals.push({free_at[static_cast<std::size_t>(w)] + latency / 2, w});
    ++in_flight[static_cast<std::size_t>(w)];
    rank0 += c0;
  };
  for (int depth = 0; depth < 2; ++depth)
    for (int w = 1; w < ranks; ++w) give(w);
  double end = rank0;
  while (!arrivals.empty() || next < n) {
    while (!arrivals.empty() && arrivals.top().first <= rank0) {
      const auto [t, w] = arrivals.top();
      arrivals.pop();
      --in_flight[static_cast<std::size_t>(w)];
      end = std::max(end, t);
      give(w);
    }
    if (next < n) rank0 += chunk_s[next++];
    else if (!arrivals.empty()) rank0 = std::max(rank0, arrivals.top().first);
  }
  return std::max(end, rank0);
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm comm;
  MPI_Comm_dup(MPI_COMM_WORLD, &comm);
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int repeats = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
  }
  const std::string job_text = mpi_job_text();
  const JobSpec job = parse_job_text(job_text, "bench_mpi_batch.toml", ".");
  // A ping-pong of one chunk's two messages (the request, 24 bytes; the result of 8 pairs,
  // 8 outcomes of 40 bytes + 32) between ranks 0 and 1, before the back-end starts: the message
  // part of a chunk's latency. The minimum is the machine's; the median shows the load.
  std::vector<double> round_trips;
  if (size > 1 && rank < 2) {
    std::vector<char> request(24), result(8 * sizeof(RunOutcome) + 32);
    for (int i = 0; i < 2000; ++i) {
      const double t0 = now_s();
      if (rank == 0) {
        MPI_Send(request.data(), static_cast<int>(request.size()), MPI_BYTE, 1, 99, comm);
        MPI_Recv(result.data(), static_cast<int>(result.size()), MPI_BYTE, 1, 99, comm, MPI_STATUS_IGNORE);
        round_trips.push_back(now_s() - t0);
      } else {
        MPI_Recv(request.data(), static_cast<int>(request.size()), MPI_BYTE, 0, 99, comm, MPI_STATUS_IGNORE);
        MPI_Send(result.data(), static_cast<int>(result.size()), MPI_BYTE, 0, 99, comm);
      }
    }
    std::sort(round_trips.begin(), round_trips.end());
  }
  if (rank != 0) {
    const int code = serve_mpi_worker(comm, 1);
    MPI_Comm_free(&comm);
    MPI_Finalize();
    return code;
  }

  TuningObjective objective(job, 1);
  const auto unit = bench::centre_candidates(64, job.space.dim());
  std::vector<Candidate> candidates;
  for (const auto& u : unit) candidates.push_back(objective.candidate_at(job.space.to_params(u)));
  const auto& cases = objective.cases();
  const std::size_t P = candidates.size() * cases.size();
  std::vector<RunOutcome> out(P), reference(P);

  std::vector<MpiRankInfo> ranks(static_cast<std::size_t>(size), MpiRankInfo{1, "local"});
  MpiBackend backend(comm, ranks, 1, MpiBackendOptions{});
  backend.begin_job(job, job_text);
  backend.run(candidates, cases, reference);  // warm-up (first-touch, lane dispatch)
  backend.reset_stats();
  std::vector<double> batch_s;
  for (int r = 0; r < repeats; ++r) {
    const double t0 = now_s();
    backend.run(candidates, cases, out);
    batch_s.push_back(now_s() - t0);
    for (std::size_t k = 0; k < P; ++k)
      if (std::memcmp(&out[k], &reference[k], sizeof(RunOutcome)) != 0) {
        std::fprintf(stderr, "bench_mpi_batch: pair %zu differs between batches\n", k);
        MPI_Abort(comm, 1);
      }
  }
  const MpiBatchStats st = backend.stats();
  std::sort(batch_s.begin(), batch_s.end());
  const double median_batch = batch_s[batch_s.size() / 2];
  const double n = static_cast<double>(repeats);
  const double sim_s = (st.local_sim_s + st.remote_sim_s) / n;  // per batch, all ranks
  const double mpi_s = st.rank0_mpi_s / n;
  const double wait_s = st.rank0_wait_s / n;
  const double latency = st.remote_chunks > 0 ? st.chunk_latency_s / static_cast<double>(st.remote_chunks) : 0.0;
  const double c0 = st.chunks > 0 ? st.rank0_mpi_cpu_s / static_cast<double>(st.chunks) : 0.0;
  const double rt_min = round_trips.empty() ? 0.0 : round_trips.front();
  const double rt_median = round_trips.empty() ? 0.0 : round_trips[round_trips.size() / 2];
  // Overhead: the batch's wall time beyond its simulation time spread evenly over the ranks
  // (means over the same batches: on a shared machine the batches' times scatter).
  const double mean_batch = st.wall_s / n;
  const double overhead = mean_batch - sim_s / size;

  // Each chunk of the batch alone, at g pairs per chunk, on this rank and one thread.
  ThreadBackend local(1);
  struct ChunkSet {
    long g;
    std::vector<double> s;
  };
  std::vector<ChunkSet> sets;
  for (long g : {1L, 2L, 4L, 8L}) {
    ChunkSet cs{g, {}};
    for (std::size_t b = 0; b < P; b += static_cast<std::size_t>(g)) {
      const std::size_t e = std::min(P, b + static_cast<std::size_t>(g));
      std::vector<RunOutcome> o(e - b);
      const double t0 = now_s();
      local.run_range(candidates, cases, b, e, o);
      cs.s.push_back(now_s() - t0);
    }
    sets.push_back(cs);
  }
  const double serial = std::accumulate(sets.back().s.begin(), sets.back().s.end(), 0.0);  // g = 8
  // The model's latency is the message round trip (the minimum ping-pong): the rest of the
  // measured chunk latency is rank 0 finishing a chunk of its own before it polls, which the
  // replay models itself.
  const double lat = size > 1 ? rt_min : 20e-6;
  const double bcast = lat / 2;
  const double c0m = size > 1 ? c0 : 2e-6;

  std::printf("bench_mpi_batch: %d rank(s), 1 thread each, %zu pairs per batch, %d batches\n", size, P, repeats);
  std::printf("  batch wall time                mean %.4f s, median %.4f s (min %.4f, max %.4f)\n", mean_batch,
              median_batch, batch_s.front(), batch_s.back());
  std::printf("  simulation time, all ranks     %.4f s per batch (rank 0 %.4f, others %.4f)\n", sim_s,
              st.local_sim_s / n, st.remote_sim_s / n);
  std::printf("  rank 0 inside MPI calls        %.6f s per batch = %.3f %% of the batch (wall time)\n", mpi_s,
              100.0 * mpi_s / mean_batch);
  std::printf("                                 %.6f s per batch = %.3f %% of the batch (CPU time)\n",
              st.rank0_mpi_cpu_s / n, 100.0 * st.rank0_mpi_cpu_s / n / mean_batch);
  std::printf("  rank 0 waiting, nothing to do  %.6f s per batch\n", wait_s);
  std::printf("  overhead (wall - sim / ranks)  %.6f s per batch = %.3f %% of the batch\n", overhead, 100.0 * overhead / mean_batch);
  std::printf("  chunks per batch               %.1f (%.1f to other ranks)\n", static_cast<double>(st.chunks) / n,
              static_cast<double>(st.remote_chunks) / n);
  std::printf("  latency per remote chunk       %.1f us (result received minus when the rank could start, minus\n"
              "                                 its compute: includes rank 0 finishing a chunk of its own)\n", latency * 1e6);
  std::printf("  rank 0 MPI CPU time per chunk  %.1f us\n", c0 * 1e6);
  std::printf("  ping-pong of a chunk's messages  min %.1f us, median %.1f us (2000 round trips)\n", rt_min * 1e6,
              rt_median * 1e6);
  std::printf("  one rank, one thread, g = 8    %.4f s (sum of the chunks timed alone)\n", serial);
  for (const ChunkSet& cs : sets)
    std::printf("  chunk of g = %ld alone          %.2f ms per pair (mean)\n", cs.g,
                1e3 * std::accumulate(cs.s.begin(), cs.s.end(), 0.0) / static_cast<double>(P));
  std::printf("  projection (latency %.1f us, rank-0 cost %.1f us per chunk; and at 50 us latency):\n", lat * 1e6, c0m * 1e6);
  for (int N : {2, 16, 64}) {
    for (const ChunkSet& cs : sets) {
      if (static_cast<long>(P) / cs.g < N && cs.g > 1) continue;  // too few chunks to feed N ranks
      const double t = schedule(cs.s, N, lat, c0m, bcast);
      const double t50 = schedule(cs.s, N, 50e-6, c0m, 25e-6);
      std::printf("    N = %2d, g = %ld: batch %.5f s, efficiency %.1f %% (vs g = 8 on one rank); at 50 us %.1f %%\n", N,
                  cs.g, t, 100.0 * serial / (N * t), 100.0 * serial / (N * t50));
    }
  }
  // A robust batch: 64 candidates x 64 scenarios, each scenario costing what the nominal one
  // costs (the measured g = 8 chunks, 64 times over).
  std::vector<double> robust;
  for (int s = 0; s < 64; ++s) robust.insert(robust.end(), sets.back().s.begin(), sets.back().s.end());
  const double robust_serial = std::accumulate(robust.begin(), robust.end(), 0.0);
  for (int N : {16, 64}) {
    const double t = schedule(robust, N, lat, c0m, bcast), t50 = schedule(robust, N, 50e-6, c0m, 25e-6);
    std::printf("    robust batch (4096 pairs, g = 8), N = %2d: efficiency %.1f %%; at 50 us %.1f %%\n", N,
                100.0 * robust_serial / (N * t), 100.0 * robust_serial / (N * t50));
  }
  backend.finish(0);
  MPI_Comm_free(&comm);
  MPI_Finalize();
  return 0;
}
