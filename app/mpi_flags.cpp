#include "app/mpi_flags.hpp"

#include <cmath>
#include <cstdlib>

#include "app/command_registry.hpp"
#include "core/format.hpp"

namespace quadtune::app {

void add_mpi_flags(Command* cmd, MpiFlags* f) {
  cmd->add_flag("--mpi", f->on,
                "spread the runs over the ranks of an MPI job: mpirun -np N quadtune ... --mpi "
                "(docs/distributed.md); results do not depend on N");
  cmd->add_option("--mpi-timeout", f->timeout_s,
                  "[s] with --mpi: the longest rank 0 waits for one chunk of runs from another "
                  "rank before it stops the job as hung (0: no limit)")
      ->capture_default_str();
  cmd->add_option("--mpi-chunk", f->chunk,
                  "with --mpi: (candidate, scenario) pairs per chunk handed to a rank (default: 8 "
                  "x its threads); results do not depend on it");
}

bool mpi_built_in() { return QUADTUNE_MPI != 0; }

void check_mpi_usable(const std::string& command, const MpiFlags& f) {
  if (!mpi_built_in())
    throw UsageError(command + " --mpi: this quadtune was built without MPI; install Open MPI "
                     "(scripts/setup does) and configure with -DQUADTUNE_MPI=ON, or leave out --mpi");
  if (!(f.timeout_s >= 0.0) || !std::isfinite(f.timeout_s))
    throw UsageError("--mpi-timeout = " + format_number(f.timeout_s) + ": must be >= 0 [s] (0: no limit)");
  if (f.chunk < 0) throw UsageError("--mpi-chunk = " + std::to_string(f.chunk) + ": must be >= 0 (0: automatic)");
  // A process that no launcher started would become a one-rank "singleton" job: it would
  // run, alone, while the user believes it is spread. So --mpi requires a launcher's mark.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v) != nullptr) return;
  throw UsageError(command + " --mpi: not started by an MPI launcher (none of OMPI_COMM_WORLD_SIZE, "
                   "PMIX_RANK, PMI_RANK is set); run it as `mpirun -np N quadtune " + command +
                   " ... --mpi` (or srun), or leave out --mpi");
}

}  // namespace quadtune::app
