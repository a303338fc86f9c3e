#include "app/mpi_session.hpp"

#include "tuner/mpi_c.hpp"

#include <cstdint>
#include <cstring>
#include <exception>
#include <fstream>
#include <iostream>
#include <sstream>

#include "app/exit_codes.hpp"
#include "tuner/thread_pool.hpp"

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
    MPI_Comm_free(&comm);
    MPI_Finalize();
  }
  MpiRuntime(const MpiRuntime&) = delete;
  MpiRuntime& operator=(const MpiRuntime&) = delete;
  MPI_Comm comm = MPI_COMM_NULL;
  int rank = 0;
  int size = 1;
};

void bcast_string(MPI_Comm comm, std::string& s) {
  std::uint64_t n = s.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, comm);
  s.resize(n);
  // MPI counts are int: a job text over 2 GB is not a job text.
  MPI_Bcast(s.data(), static_cast<int>(n), MPI_CHAR, 0, comm);
}

std::string read_text(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw JobError(file + ": cannot read the file the job refers to");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

int run_mpi_session(const MpiFlags& flags, int threads, const std::function<JobFile()>& load,
                    const std::function<int(const JobFile&, MpiBackend&)>& rank0) {
  MpiRuntime mpi;
  const MPI_Comm comm = mpi.comm;

  // 1. Rank 0 loads the job; the verdict goes to every rank before anything else.
  JobFile jf;
  std::exception_ptr load_error;
  int status = 0;
  ReferencedFiles referenced;
  if (mpi.rank == 0) {
    try {
      jf = load();
      if (jf.spec.base_gains_source != "paper")
        referenced[jf.spec.base_gains_source] = read_text(jf.spec.base_gains_source);
    } catch (const std::exception& e) {
      load_error = std::current_exception();
      status = exit_code_for(e);
    }
  }
  MPI_Bcast(&status, 1, MPI_INT, 0, comm);
  if (status != 0) {
    if (mpi.rank == 0) std::rethrow_exception(load_error);  // main prints it, as without MPI
    return status;
  }

  // 2. The job's text and the files it refers to, from rank 0 to all.
  std::string text = jf.text, origin = jf.spec.file.string();
  bcast_string(comm, text);
  bcast_string(comm, origin);
  std::uint64_t files = referenced.size();
  MPI_Bcast(&files, 1, MPI_UINT64_T, 0, comm);
  auto it = referenced.begin();
  for (std::uint64_t i = 0; i < files; ++i) {
    std::string path = mpi.rank == 0 ? it->first : std::string();
    std::string contents = mpi.rank == 0 ? it->second : std::string();
    bcast_string(comm, path);
    bcast_string(comm, contents);
    if (mpi.rank == 0) ++it;
    else referenced[path] = contents;
  }
  if (mpi.rank != 0) {
    try {
      jf.text = text;
      jf.spec = parse_job_text(text, origin, std::filesystem::path(origin).parent_path(), &referenced);
    } catch (const std::exception& e) {
      // Rank 0 parsed the same text: only a different binary on this node can get here.
      std::cerr << "quadtune: MPI rank " << mpi.rank << ": the job rank 0 sent does not parse here: "
                << e.what() << "\n";
      MPI_Abort(comm, 1);
    }
  }

  // 3. Every rank's threads and host, for chunk sizes and messages.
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
      return serve_mpi_worker(comm, jf.spec, my_threads);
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
    code = rank0(jf, backend);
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

}  // namespace quadtune::app
