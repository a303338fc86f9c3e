#include "app/mpi_session.hpp"

#include "tuner/evaluation/mpi_c.hpp"

#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/exit_codes.hpp"
#include "tuner/evaluation/thread_pool.hpp"

namespace quadtune::app {

namespace {

/// MPI_Finalize on every way out, an exception included.
struct MpiRuntime {
  MpiRuntime() {
    int provided = 0;
    // Only the main thread calls MPI; the TBB threads only simulate.
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_dup(MPI_COMM_WORLD, &comm);
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
  }
  ~MpiRuntime() {
    // No rank leaves before rank 0 has said why it stops (print_rank0_error): a rank that
    // ends with a non-zero code makes mpirun kill the others at once.
    MPI_Barrier(comm);
    MPI_Comm_free(&comm);
    MPI_Finalize();
  }
  MpiRuntime(const MpiRuntime&) = delete;
  MpiRuntime& operator=(const MpiRuntime&) = delete;
  MPI_Comm comm = MPI_COMM_NULL;
  int rank = 0;
  int size = 1;
};

}  // namespace

namespace {

/// Every rank: its threads and host to rank 0; then the workers serve until rank 0's `body`
/// returns on an MpiBackend over all ranks. Every rank ends with rank 0's exit code.
int serve_or_drive(const MpiRuntime& mpi, const MpiFlags& flags, int threads,
                   const std::function<int(MpiBackend&)>& body, const MpiTaskHandler& tasks = {}) {
  const MPI_Comm comm = mpi.comm;
  const int my_threads = ThreadPool(threads).threads();
  std::vector<int> all_threads(static_cast<std::size_t>(mpi.size));
  MPI_Gather(&my_threads, 1, MPI_INT, all_threads.data(), 1, MPI_INT, 0, comm);
  char host[MPI_MAX_PROCESSOR_NAME] = {};
  int len = 0;
  MPI_Get_processor_name(host, &len);
  std::vector<char> hosts(static_cast<std::size_t>(mpi.size) * MPI_MAX_PROCESSOR_NAME);
  MPI_Gather(host, MPI_MAX_PROCESSOR_NAME, MPI_CHAR, hosts.data(), MPI_MAX_PROCESSOR_NAME, MPI_CHAR, 0, comm);

  if (mpi.rank != 0) {
    try {
      return serve_mpi_worker(comm, my_threads, tasks);
    } catch (const std::exception& e) {
      std::cerr << "quadtune: MPI rank " << mpi.rank << " (host " << host << "): " << e.what() << "\n";
      MPI_Abort(comm, 1);
      return 1;
    }
  }

  std::vector<MpiRankInfo> ranks;
  for (int r = 0; r < mpi.size; ++r)
    ranks.push_back({all_threads[static_cast<std::size_t>(r)],
                     std::string(hosts.data() + static_cast<std::size_t>(r) * MPI_MAX_PROCESSOR_NAME)});
  MpiBackendOptions bo;
  bo.chunk_timeout_s = flags.timeout_s;
  bo.chunk_pairs = flags.chunk;
  MpiBackend backend(comm, std::move(ranks), my_threads, bo);
  int code = 0;
  try {
    code = body(backend);
  } catch (const std::exception& e) {
    backend.finish(exit_code_for(e));
    throw;
  } catch (...) {
    backend.finish(exit_code(ExitCode::Failed));
    throw;
  }
  backend.finish(code);
  return code;
}

int run_loaded(const MpiRuntime& mpi, const MpiFlags& flags, int threads, const std::function<JobFile()>& load,
               const std::function<int(const JobFile&, MpiBackend&)>& rank0) {
  // Rank 0 loads the job; the verdict goes to every rank before anything else, so that a bad
  // job stops them all before any evaluates.
  JobFile jf;
  std::exception_ptr load_error;
  int status = 0;
  if (mpi.rank == 0) {
    try {
      jf = load();
    } catch (const std::exception& e) {
      load_error = std::current_exception();
      status = exit_code_for(e);
    }
  }
  MPI_Bcast(&status, 1, MPI_INT, 0, mpi.comm);
  if (status != 0) {
    if (mpi.rank == 0) std::rethrow_exception(load_error);  // printed once, by print_rank0_error
    return status;
  }
  return serve_or_drive(mpi, flags, threads, [&](MpiBackend& backend) {
    backend.begin_job(jf.spec, jf.text);
    return rank0(jf, backend);
  });
}


/// Rank 0's error, printed as main prints it but while MPI still runs (see ~MpiRuntime).
int print_rank0_error(const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    std::cerr << "quadtune: error: " << e.what() << "\n" << std::flush;
    return exit_code_for(e);
  }
}

}  // namespace

int run_mpi_session(const MpiFlags& flags, int threads, const std::function<JobFile()>& load,
                    const std::function<int(const JobFile&, MpiBackend&)>& rank0) {
  MpiRuntime mpi;
  return print_rank0_error([&] { return run_loaded(mpi, flags, threads, load, rank0); });
}


int run_mpi_ranks(const MpiFlags& flags, int threads, const std::function<int(MpiBackend&)>& rank0,
                  const MpiTaskHandler& tasks) {
  MpiRuntime mpi;
  return print_rank0_error([&] { return serve_or_drive(mpi, flags, threads, rank0, tasks); });
}

}  // namespace quadtune::app
