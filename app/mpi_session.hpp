#pragma once
// One MPI job of a command (docs/distributed.md): every rank calls run_mpi_session with the same
// flags (mpirun gives every rank the same command line). Rank 0 alone reads the job file
// (`load`) and sends its text, and the text of every file it refers to, to the other ranks,
// which parse the job from that, so no rank depends on a file it might not see. A job that
// does not load stops every rank before any evaluates: rank 0 throws the usual error (exit 2),
// the others end with 2 silently. Then rank 0 runs `rank0` on an MpiBackend over all the ranks
// while the others serve it (serve_mpi_worker), until rank 0 returns; every rank ends with
// rank 0's exit code. Compiled only in a build with MPI.
#include <functional>

#include "app/mpi_flags.hpp"
#include "tuner/job.hpp"
#include "tuner/mpi_backend.hpp"

namespace quadtune::app {

/// `threads`: each rank's --threads (0: all its cores).
int run_mpi_session(const MpiFlags& flags, int threads, const std::function<JobFile()>& load,
                    const std::function<int(const JobFile&, MpiBackend&)>& rank0);

}  // namespace quadtune::app
