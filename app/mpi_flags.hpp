#pragma once
// `--mpi` and its options, on the commands that can spread their runs over the ranks of an MPI
// job (tune, validate, reproduce, worker, bench-optimizers; docs/distributed.md). They exist in every build, so that a build
// without MPI can say so instead of "unknown option".
#include <string>

#include "app/cli.hpp"

namespace quadtune::app {

struct MpiFlags {
  bool on = false;
  double timeout_s = 600.0;  ///< --mpi-timeout: [s] per chunk, 0 = none
  long chunk = 0;            ///< --mpi-chunk: pairs per chunk, 0 = 8 x the rank's threads
};

/// Adds --mpi, --mpi-timeout and --mpi-chunk to `cmd`.
void add_mpi_flags(Command* cmd, MpiFlags* flags);

/// Whether this build has the MPI back-end.
[[nodiscard]] bool mpi_built_in();

/// The rule for `--mpi` (docs/distributed.md#when-mpi-is-refused), checked before MPI is
/// started: UsageError (exit 2) when the build has no MPI, or when no MPI launcher started the
/// process (none of OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_RANK, PMI_SIZE is set: mpirun,
/// mpiexec and srun set one). Also refuses flag values out of range.
void check_mpi_usable(const std::string& command, const MpiFlags& flags);

}  // namespace quadtune::app
