#pragma once
// MPI's C API, and only it: Open MPI's and MPICH's mpi.h also pull in the C++ bindings (removed
// from MPI-3, and a library quadtune does not link) unless told not to.
#ifndef OMPI_SKIP_MPICXX
#define OMPI_SKIP_MPICXX 1
#endif
#ifndef MPICH_SKIP_MPICXX
#define MPICH_SKIP_MPICXX 1
#endif
#include <mpi.h>
