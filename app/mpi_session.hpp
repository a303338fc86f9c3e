#pragma once
// One MPI job of a command (docs/distributed.md): every rank calls run_mpi_session (one
// quadtune job: tune, validate) or run_mpi_ranks (many: worker, reproduce) with the same
// flags (mpirun gives every rank the same command line). Rank 0 runs the command on an
// MpiBackend over all the ranks while the others serve it (serve_mpi_worker), until rank 0
// returns; every rank ends with rank 0's exit code. Rank 0 alone reads job files: it sends
// each job's text, and the gains it refers to, with MpiBackend::begin_job, so no rank depends
// on a file it might not see. Compiled only in a build with MPI.
#include <functional>

#include "app/mpi_flags.hpp"
#include "tuner/jobs/job.hpp"
#include "tuner/evaluation/mpi_backend.hpp"

namespace quadtune::app {

/// `threads`: each rank's --threads (0: all its cores). Rank 0 reads the job (`load`); a job
/// that does not load stops every rank before any evaluates: rank 0 prints the usual message
/// and every rank ends with its code (2). Then `rank0` runs with the job already sent. An
/// error on rank 0 is printed there, as main prints it, before any rank exits (so that mpirun
/// does not kill rank 0 unheard), and its code returned.
int run_mpi_session(const MpiFlags& flags, int threads, const std::function<JobFile()>& load,
                    const std::function<int(const JobFile&, MpiBackend&)>& rank0);

/// For a command of many jobs: `rank0` calls begin_job before each job's batches (as
/// run_tuning_job does with TuneOptions::backend). `tasks`: how the other ranks compute what
/// rank 0 hands out with MpiBackend::run_tasks (bench-optimizers' runs).
int run_mpi_ranks(const MpiFlags& flags, int threads, const std::function<int(MpiBackend&)>& rank0,
                  const MpiTaskHandler& tasks = {});

}  // namespace quadtune::app
