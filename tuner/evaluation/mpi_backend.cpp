#include "tuner/evaluation/mpi_backend.hpp"

#include "core/px4/px4_gains.hpp"

#include <algorithm>
#include <exception>
#include <chrono>
#include <cstring>
#include <ctime>
#include <deque>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <nlohmann/json.hpp>

#include "core/gain_set.hpp"
#include "tuner/evaluation/case_set.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/thread_pool.hpp"

namespace quadtune {

namespace {

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

/// This thread's CPU time [s].
double cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Messages are byte strings of one binary (every rank runs the same executable, so the
// layout of a double or a RunOutcome is the same everywhere): values copied bit for bit, which
// is what keeps a remote outcome identical to a local one.
class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(T));
  }
  void put_string(const std::string& s) {
    put<std::uint64_t>(s.size());
    buf_.insert(buf_.end(), s.begin(), s.end());
  }
  template <class T>
  void put_array(const T* v, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(n);
    const auto* p = reinterpret_cast<const char*>(v);
    buf_.insert(buf_.end(), p, p + n * sizeof(T));
  }
  std::vector<char>& bytes() { return buf_; }

 private:
  std::vector<char> buf_;
};

class Reader {
 public:
  explicit Reader(const std::vector<char>& b) : b_(b) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(b_.data() + at_, n);
    at_ += n;
    return s;
  }
  template <class T>
  std::vector<T> get_array() {
    const auto n = get<std::uint64_t>();
    need(n * sizeof(T));
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), b_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return v;
  }

 private:
  void need(std::size_t n) const {
    if (at_ + n > b_.size()) throw std::runtime_error("MPI message shorter than its contents");
  }
  const std::vector<char>& b_;
  std::size_t at_ = 0;
};

/// Receives the message a probe found.
std::vector<char> receive(MPI_Comm comm, const MPI_Status& probed) {
  int count = 0;
  MPI_Get_count(&probed, MPI_BYTE, &count);
  std::vector<char> buf(static_cast<std::size_t>(count));
  MPI_Recv(buf.data(), count, MPI_BYTE, probed.MPI_SOURCE, probed.MPI_TAG, comm, MPI_STATUS_IGNORE);
  return buf;
}

void send(MPI_Comm comm, int to, int tag, const std::vector<char>& buf) {
  MPI_Send(buf.data(), static_cast<int>(buf.size()), MPI_BYTE, to, tag, comm);
}

void put_candidate(Writer& w, const Candidate& c) {
  const bool fixed = c.fixed_cost.has_value();
  // A candidate ruled out before simulation needs no controller anywhere (run_pair).
  const bool controller = !fixed && c.controller.has_value();
  const bool px4 = !fixed && c.px4 != nullptr;
  w.put<std::uint8_t>(fixed);
  w.put<double>(fixed ? *c.fixed_cost : 0.0);
  // 0: nothing to run, 1: a paper controller, 2: a px4 cascade (its parameters).
  w.put<std::uint8_t>(controller ? 1 : (px4 ? 2 : 0));
  if (px4) w.put_array(c.px4_values.data(), static_cast<std::size_t>(c.px4_values.size()));
  if (controller) {
    w.put<int>(static_cast<int>(kind_of(*c.controller)));
    const Eigen::VectorXd v = std::visit([](const auto& ctl) { return ctl.gains().to_vector(); }, *c.controller);
    w.put_array(v.data(), static_cast<std::size_t>(v.size()));
  }
}

Candidate get_candidate(Reader& r, const ControllerContext& context, const JobSpec& job) {
  Candidate c;
  const bool fixed = r.get<std::uint8_t>() != 0;
  const double fixed_cost = r.get<double>();
  if (fixed) c.fixed_cost = fixed_cost;
  const auto what = r.get<std::uint8_t>();
  if (what == 2) {
    const std::vector<double> v = r.get_array<double>();
    c.px4_values = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
    GainSet g = job.base_gains;
    g.values = c.px4_values;
    try {
      c.px4 = std::make_shared<const px4::CascadeSettings>(
          px4::cascade_settings(px4::params_of(g), job.px4->scenarios.front().run.step_us));
    } catch (const std::exception& e) {
      c.error = e.what();  // cannot happen for parameters rank 0 built a cascade from
    }
  } else if (what == 1) {
    const auto kind = static_cast<ControllerKind>(r.get<int>());
    const std::vector<double> v = r.get_array<double>();
    try {
      c.controller.emplace(make_controller(kind, Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())), context));
    } catch (const std::exception& e) {
      c.error = e.what();  // cannot happen for gains rank 0 built a controller from
    }
  } else if (!fixed) {
    c.error = "no controller";
  }
  return c;
}

void put_record(Writer& w, const ValidationRunRecord& rec) {
  const ValidationRun& v = rec.run;
  w.put<std::uint64_t>(v.run);
  w.put_string(v.label);
  w.put<std::uint64_t>(v.scenario);
  w.put<RunStatus>(v.status);
  w.put<std::uint8_t>(v.completed);
  w.put_string(v.error);
  w.put_string(v.sentence);
  for (double x : {v.L, v.L_rms, v.objective, v.peak_current, v.infeasible_fraction, v.t_end}) w.put(x);
  w.put_array(rec.trace.data(), rec.trace.size());
  w.put<long>(rec.samples);
  w.put<long>(rec.infeasible);
}

ValidationRunRecord get_record(Reader& r) {
  ValidationRunRecord rec;
  ValidationRun& v = rec.run;
  v.run = r.get<std::uint64_t>();
  v.label = r.get_string();
  v.scenario = r.get<std::uint64_t>();
  v.status = r.get<RunStatus>();
  v.completed = r.get<std::uint8_t>() != 0;
  v.error = r.get_string();
  v.sentence = r.get_string();
  for (double* x : {&v.L, &v.L_rms, &v.objective, &v.peak_current, &v.infeasible_fraction, &v.t_end})
    *x = r.get<double>();
  rec.trace = r.get_array<double>();
  rec.samples = r.get<long>();
  rec.infeasible = r.get<long>();
  return rec;
}

void put_gains(Writer& w, const GainSet& g) {
  w.put<int>(static_cast<int>(g.controller));
  w.put<std::uint64_t>(g.names.size());
  for (const std::string& n : g.names) w.put_string(n);
  w.put_array(g.values.data(), static_cast<std::size_t>(g.values.size()));
  w.put_string(g.name);
}

GainSet get_gains(Reader& r) {
  GainSet g;
  g.controller = static_cast<ControllerKind>(r.get<int>());
  const auto n = r.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) g.names.push_back(r.get_string());
  const std::vector<double> v = r.get_array<double>();
  g.values = Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  g.name = r.get_string();
  return g;
}

/// Waits without spinning a core: a worker on the same node may need it. The sleep grows
/// from 10 us to `cap` while nothing arrives, and restarts at 10 us after a message.
class Backoff {
 public:
  explicit Backoff(double cap_s) : cap_s_(cap_s) {}
  void reset() { s_ = 10e-6; }
  void wait() {
    std::this_thread::sleep_for(std::chrono::duration<double>(s_));
    s_ = std::min(cap_s_, 2 * s_);
  }

 private:
  double cap_s_;
  double s_ = 10e-6;
};

/// Tasks [b, e) of one setup on up to `threads` threads, each result at its index. A failed
/// task does not stop the others; the first failure is rethrown once all have ended.
std::vector<std::string> run_tasks_here(const MpiTaskHandler& handler, const std::string& setup, std::size_t b,
                                        std::size_t e, int threads) {
  std::vector<std::string> out(e - b);
  ThreadPool(std::max(1, threads)).for_each_all(e - b, [&](std::size_t i) { out[i] = handler(setup, b + i); });
  return out;
}

}  // namespace

// --- rank 0 ------------------------------------------------------------------------------

struct MpiBackend::Chunk {
  std::size_t begin = 0, end = 0;
  double since = 0.0;  ///< when the worker could start it: sent, or its previous chunk came back
};

MpiBackend::MpiBackend(MPI_Comm comm, std::vector<MpiRankInfo> ranks, int threads,
                       MpiBackendOptions options)
    : comm_(comm), ranks_(std::move(ranks)), local_(threads), options_(options) {}

MpiBackend::~MpiBackend() {
  if (!finished_) finish(0);
}

void MpiBackend::begin_job(const JobSpec& job, const std::string& job_text) {
  // A tuning and its closing validation announce the same job: once is enough.
  if (job_sent_ && job_text == job_text_ && job.file == job_file_) return;
  Writer w;
  w.put_string(job_text);
  w.put_string(job.file.string());
  w.put_string(job.base_dir.string());
  // The one file a job refers to, as the gains this rank parsed from it (not read again: the
  // file may have changed since), under the name parse_job_text looks it up by.
  if (job.base_gains_source == "paper") {
    w.put<std::uint64_t>(0);
  } else {
    std::filesystem::path p(job.base_gains_source);
    if (p.is_relative()) p = job.base_dir / p;
    w.put<std::uint64_t>(1);
    w.put_string(p.lexically_normal().string());
    w.put_string(to_json(job.base_gains).dump());
  }
  for (int r = 1; r < ranks(); ++r) send(comm_, r, kMpiTagJob, w.bytes());
  job_sent_ = true;
  job_text_ = job_text;
  job_file_ = job.file;
}

void MpiBackend::finish(int exit_code) {
  if (finished_) return;
  finished_ = true;
  Writer w;
  w.put<int>(exit_code);
  for (int r = 1; r < ranks(); ++r) send(comm_, r, kMpiTagStop, w.bytes());
}

/// Hands `units` (pairs or validation batches) out in chunks: two in flight per worker (one
/// near the end of the batch), rank 0 taking a chunk itself whenever no result is waiting. `d` sends nothing itself: it says
/// how to run a chunk here (local), how to take a worker's result (take) and what a chunk is
/// called in a message (what).
template <class Dispatch>
void MpiBackend::drive(std::size_t units, const std::vector<long>& chunk_of_rank, Dispatch& d) {
  const int n = ranks();
  std::size_t next = 0, done = 0;
  std::vector<std::deque<Chunk>> flight(static_cast<std::size_t>(n));
  auto timed_mpi = [&](auto&& call) {
    const double t0 = now_s(), c0 = cpu_s();
    call();
    stats_.rank0_mpi_s += now_s() - t0;
    stats_.rank0_mpi_cpu_s += cpu_s() - c0;
  };
  // Every rank's chunk, summed: when no more than that is left, a rank that still has a chunk
  // gets no second one, so that the batch's last chunks spread over all the ranks (rank 0
  // included) instead of queueing behind one.
  std::size_t round = 0;
  for (long c : chunk_of_rank) round += static_cast<std::size_t>(c);
  auto give = [&](int w) {
    if (next >= units) return;
    if (!flight[static_cast<std::size_t>(w)].empty() && units - next <= round) return;
    const std::size_t b = next, e = std::min(units, next + static_cast<std::size_t>(chunk_of_rank[static_cast<std::size_t>(w)]));
    next = e;
    Writer m;
    m.put<std::uint64_t>(task_);
    m.put<std::uint64_t>(b);
    m.put<std::uint64_t>(e);
    // A few dozen bytes: sent eagerly, the call returns at once.
    timed_mpi([&] { send(comm_, w, kMpiTagChunk, m.bytes()); });
    auto& q = flight[static_cast<std::size_t>(w)];
    q.push_back({b, e, q.empty() ? now_s() : 0.0});
    ++stats_.chunks;
    ++stats_.remote_chunks;
  };
  for (int depth = 0; depth < 2; ++depth)
    for (int w = 1; w < n; ++w) give(w);

  Backoff backoff(100e-6);
  while (done < units) {
    bool progressed = false;
    for (;;) {
      int flag = 0;
      MPI_Status st;
      timed_mpi([&] { MPI_Iprobe(MPI_ANY_SOURCE, kMpiTagResult, comm_, &flag, &st); });
      if (!flag) break;
      std::vector<char> buf;
      timed_mpi([&] { buf = receive(comm_, st); });
      const double t = now_s();
      Reader r(buf);
      const auto task = r.get<std::uint64_t>();
      const auto b = r.get<std::uint64_t>(), e = r.get<std::uint64_t>();
      const double compute_s = r.get<double>();
      auto& q = flight[static_cast<std::size_t>(st.MPI_SOURCE)];
      if (task != task_ || q.empty() || q.front().begin != b || q.front().end != e)
        throw std::logic_error("MPI: rank " + std::to_string(st.MPI_SOURCE) + " answered a chunk it was not given");
      d.take(r, b, e);
      stats_.remote_sim_s += compute_s;
      stats_.chunk_latency_s += std::max(0.0, (t - q.front().since) - compute_s);
      q.pop_front();
      if (!q.empty()) q.front().since = t;
      done += e - b;
      give(st.MPI_SOURCE);
      progressed = true;
    }
    if (options_.chunk_timeout_s > 0) {
      const double t = now_s();
      for (int w = 1; w < n; ++w) {
        const auto& q = flight[static_cast<std::size_t>(w)];
        if (q.empty() || t - q.front().since <= options_.chunk_timeout_s) continue;
        std::ostringstream os;
        os << "quadtune: error: MPI rank " << w << " (host " << ranks_[static_cast<std::size_t>(w)].host
           << ") has not returned " << d.what() << " [" << q.front().begin << ", " << q.front().end
           << ") within " << options_.chunk_timeout_s
           << " s (--mpi-timeout): it hangs, or a chunk takes far longer than it should. "
              "Stopping the whole MPI job; the checkpoint of the last finished batch is on disk: "
              "continue with the same command and --resume (any number of ranks, or without --mpi).\n";
        std::cerr << os.str() << std::flush;
        MPI_Abort(comm_, 1);
      }
    }
    if (next < units) {
      const std::size_t b = next, e = std::min(units, next + static_cast<std::size_t>(chunk_of_rank[0]));
      next = e;
      const double t0 = now_s();
      d.local(b, e);
      stats_.local_sim_s += now_s() - t0;
      ++stats_.chunks;
      done += e - b;
      continue;
    }
    if (progressed) {
      backoff.reset();
    } else if (done < units) {
      const double t0 = now_s();
      backoff.wait();
      stats_.rank0_wait_s += now_s() - t0;
    }
  }
}

void MpiBackend::run(std::span<const Candidate> candidates, std::span<const ScenarioCase> scenarios,
                     std::span<RunOutcome> out) {
  const std::size_t S = scenarios.size(), P = candidates.size() * S;
  if (out.size() != P) throw std::invalid_argument("MpiBackend::run: out has the wrong size");
  const double t_start = now_s();
  ++task_;
  ++stats_.batches;
  // The batch's candidates to every worker, at once (non-blocking: a large message waits for
  // the worker to take it, and the workers should not wait for each other).
  Writer w;
  w.put<std::uint64_t>(task_);
  w.put<std::uint64_t>(candidates.size());
  w.put<std::uint64_t>(S);
  for (const Candidate& c : candidates) put_candidate(w, c);
  std::vector<MPI_Request> sends(static_cast<std::size_t>(std::max(0, ranks() - 1)));
  {
    const double t0 = now_s(), c0 = cpu_s();
    for (int r = 1; r < ranks(); ++r)
      MPI_Isend(w.bytes().data(), static_cast<int>(w.bytes().size()), MPI_BYTE, r, kMpiTagBatch, comm_,
                &sends[static_cast<std::size_t>(r - 1)]);
    stats_.rank0_mpi_s += now_s() - t0;
    stats_.rank0_mpi_cpu_s += cpu_s() - c0;
  }
  std::vector<long> chunk(static_cast<std::size_t>(ranks()));
  for (int r = 0; r < ranks(); ++r)
    chunk[static_cast<std::size_t>(r)] =
        options_.chunk_pairs > 0 ? options_.chunk_pairs : 8L * std::max(1, ranks_[static_cast<std::size_t>(r)].threads);
  struct Pairs {
    MpiBackend& self;
    std::span<const Candidate> candidates;
    std::span<const ScenarioCase> scenarios;
    std::span<RunOutcome> out;
    const char* what() const { return "pairs"; }
    void local(std::size_t b, std::size_t e) {
      self.local_.run_range(candidates, scenarios, b, e, out.subspan(b, e - b));
    }
    void take(Reader& r, std::size_t b, std::size_t e) {
      const std::vector<RunOutcome> o = r.get_array<RunOutcome>();
      if (o.size() != e - b) throw std::logic_error("MPI: a chunk's result has the wrong size");
      std::copy(o.begin(), o.end(), out.begin() + static_cast<std::ptrdiff_t>(b));
    }
  } d{*this, candidates, scenarios, out};
  drive(P, chunk, d);
  const double t0 = now_s(), c0 = cpu_s();
  MPI_Waitall(static_cast<int>(sends.size()), sends.data(), MPI_STATUSES_IGNORE);
  stats_.rank0_mpi_s += now_s() - t0;
  stats_.rank0_mpi_cpu_s += cpu_s() - c0;
  stats_.wall_s += now_s() - t_start;
}

void MpiBackend::run(const ValidationPlan& plan, std::span<ValidationRunRecord> records,
                     const std::function<void(std::size_t)>& on_batch) {
  ++task_;
  Writer w;
  w.put<std::uint64_t>(task_);
  w.put<std::uint64_t>(plan.runs());
  w.put<std::uint64_t>(plan.seed());
  w.put<std::uint8_t>(plan.record_envelope());
  w.put<double>(plan.envelope_dt());
  w.put<std::uint8_t>(plan.with_base());  // the base gains are the job's: each rank has them
  put_gains(w, plan.gains());
  for (int r = 1; r < ranks(); ++r) send(comm_, r, kMpiTagValidation, w.bytes());
  std::vector<long> chunk(static_cast<std::size_t>(ranks()));
  for (int r = 0; r < ranks(); ++r)
    chunk[static_cast<std::size_t>(r)] =
        options_.chunk_batches > 0 ? options_.chunk_batches : std::max(1, ranks_[static_cast<std::size_t>(r)].threads);
  struct Batches {
    MpiBackend& self;
    const ValidationPlan& plan;
    std::span<ValidationRunRecord> records;
    const std::function<void(std::size_t)>& on_batch;
    const char* what() const { return "validation batches"; }
    void local(std::size_t b, std::size_t e) { plan.run_batches(b, e, self.local_.threads(), records, on_batch); }
    void take(Reader& r, std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k) {
        for (std::size_t i : plan.batch(k)) records[i] = get_record(r);
        if (on_batch) on_batch(k);
      }
    }
  } d{*this, plan, records, on_batch};
  drive(plan.batches(), chunk, d);
}

void MpiBackend::run_tasks(const std::string& setup, std::size_t n, const MpiTaskHandler& compute,
                           const std::function<void(std::size_t, std::string)>& take) {
  ++task_;
  Writer w;
  w.put<std::uint64_t>(task_);
  w.put_string(setup);
  for (int r = 1; r < ranks(); ++r) send(comm_, r, kMpiTagTasks, w.bytes());
  // One task per thread of the rank: a task (a whole optimizer run) is long.
  std::vector<long> chunk(static_cast<std::size_t>(ranks()));
  for (int r = 0; r < ranks(); ++r) chunk[static_cast<std::size_t>(r)] = std::max(1, ranks_[static_cast<std::size_t>(r)].threads);
  struct Tasks {
    MpiBackend& self;
    const std::string& setup;
    const MpiTaskHandler& compute;
    const std::function<void(std::size_t, std::string)>& take_one;
    const char* what() const { return "runs"; }
    void local(std::size_t b, std::size_t e) {
      std::vector<std::string> out = run_tasks_here(compute, setup, b, e, self.local_.threads());
      for (std::size_t i = b; i < e; ++i) take_one(i, std::move(out[i - b]));
    }
    void take(Reader& r, std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) take_one(i, r.get_string());
    }
  } d{*this, setup, compute, take};
  drive(n, chunk, d);
}

// --- the other ranks -----------------------------------------------------------------------

namespace {

/// A worker rank's current job, parsed from what rank 0 sent, with the cases its batches index.
struct WorkerJob {
  explicit WorkerJob(JobSpec j)
      : job(std::move(j)),
        cases(CaseSet::for_tuning(job)),
        context{cases.setup(0).nominal, cases.setup(0).controller} {}
  JobSpec job;
  CaseSet cases;
  ControllerContext context;
};

std::unique_ptr<WorkerJob> read_job(Reader& r) {
  const std::string text = r.get_string(), origin = r.get_string(), base_dir = r.get_string();
  ReferencedFiles files;
  const auto n = r.get<std::uint64_t>();
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string path = r.get_string();
    files[path] = r.get_string();
  }
  try {
    return std::make_unique<WorkerJob>(parse_job_text(text, origin, base_dir, &files));
  } catch (const std::exception& e) {
    // Rank 0 parsed the same text: only a different binary on this node can get here.
    throw std::runtime_error(std::string("the job rank 0 sent does not parse here: ") + e.what());
  }
}

}  // namespace

int serve_mpi_worker(MPI_Comm comm, int threads, const MpiTaskHandler& tasks) {
  ThreadBackend backend(threads);
  std::string task_setup;
  std::unique_ptr<WorkerJob> current;
  auto job = [&]() -> WorkerJob& {
    if (!current) throw std::logic_error("MPI: work before any job");
    return *current;
  };

  enum class Task { None, Tuning, Validation, Tasks } kind = Task::None;
  std::uint64_t task = 0;
  std::vector<Candidate> candidates;
  std::unique_ptr<ValidationPlan> plan;
  std::vector<ValidationRunRecord> records;
  std::deque<std::pair<std::uint64_t, std::uint64_t>> pending;
  // Results go out without blocking (rank 0 may be busy with a chunk of its own); a buffer
  // lives until its send completed.
  std::deque<std::pair<MPI_Request, std::vector<char>>> sending;
  auto reap = [&](bool all) {
    while (!sending.empty()) {
      int flag = 0;
      if (all) MPI_Wait(&sending.front().first, MPI_STATUS_IGNORE), flag = 1;
      else MPI_Test(&sending.front().first, &flag, MPI_STATUS_IGNORE);
      if (!flag) return;
      sending.pop_front();
    }
  };
  Backoff backoff(200e-6);
  for (;;) {
    bool got = false;
    for (;;) {
      int flag = 0;
      MPI_Status st;
      MPI_Iprobe(0, MPI_ANY_TAG, comm, &flag, &st);
      if (!flag) break;
      got = true;
      const std::vector<char> buf = receive(comm, st);
      Reader r(buf);
      switch (st.MPI_TAG) {
        case kMpiTagStop:
          reap(true);
          return r.get<int>();
        case kMpiTagJob:
          plan.reset();  // both may refer to the job being replaced
          candidates.clear();
          current = read_job(r);
          kind = Task::None;
          break;
        case kMpiTagBatch: {
          task = r.get<std::uint64_t>();
          const auto n = r.get<std::uint64_t>(), S = r.get<std::uint64_t>();
          if (S != job().cases.size())
            throw std::logic_error("MPI: rank 0 has " + std::to_string(S) + " cases per candidate, this rank " +
                                   std::to_string(job().cases.size()) + ": not the same job");
          candidates.clear();
          for (std::uint64_t c = 0; c < n; ++c) candidates.push_back(get_candidate(r, job().context, job().job));
          kind = Task::Tuning;
          break;
        }
        case kMpiTagValidation: {
          task = r.get<std::uint64_t>();
          ValidationRunOptions o;
          o.runs = r.get<std::uint64_t>();
          o.seed = r.get<std::uint64_t>();
          o.record_envelope = r.get<std::uint8_t>() != 0;
          o.envelope_dt = r.get<double>();
          const bool with_base = r.get<std::uint8_t>() != 0;
          const GainSet gains = get_gains(r);
          plan = std::make_unique<ValidationPlan>(job().job, gains, o, with_base);
          records.assign(plan->records(), ValidationRunRecord{});
          kind = Task::Validation;
          break;
        }
        case kMpiTagTasks:
          if (!tasks) throw std::logic_error("MPI: runs sent to a command that has none");
          task = r.get<std::uint64_t>();
          task_setup = r.get_string();
          kind = Task::Tasks;
          break;
        case kMpiTagChunk: {
          if (r.get<std::uint64_t>() != task) throw std::logic_error("MPI: a chunk of another batch");
          const auto b = r.get<std::uint64_t>(), e = r.get<std::uint64_t>();
          pending.emplace_back(b, e);
          break;
        }
        default:
          throw std::logic_error("MPI: unknown message tag " + std::to_string(st.MPI_TAG));
      }
    }
    reap(false);
    if (pending.empty()) {
      if (got) backoff.reset();
      else backoff.wait();
      continue;
    }
    const auto [b, e] = pending.front();
    pending.pop_front();
    Writer w;
    w.put<std::uint64_t>(task);
    w.put<std::uint64_t>(b);
    w.put<std::uint64_t>(e);
    const double t0 = now_s();
    if (kind == Task::Tuning) {
      std::vector<RunOutcome> out(e - b);
      backend.run_range(candidates, job().cases.cases(), b, e, out);
      w.put<double>(now_s() - t0);
      w.put_array(out.data(), out.size());
    } else if (kind == Task::Tasks) {
      const std::vector<std::string> results = run_tasks_here(tasks, task_setup, b, e, threads);
      w.put<double>(now_s() - t0);
      for (const std::string& x : results) w.put_string(x);
    } else {
      plan->run_batches(b, e, threads, records);
      w.put<double>(now_s() - t0);
      for (std::size_t k = b; k < e; ++k)
        for (std::size_t i : plan->batch(k)) put_record(w, records[i]);
    }
    sending.emplace_back(MPI_REQUEST_NULL, std::move(w.bytes()));
    auto& [req, bytes] = sending.back();
    MPI_Isend(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, 0, kMpiTagResult, comm, &req);
    backoff.reset();
  }
}

}  // namespace quadtune
