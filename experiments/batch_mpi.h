// The processes of an MPI job as a BatchTransport (experiments/batch.h): `mpirun -n K geodesic
// batch ...` splits the problems across the ranks and rank 0 writes the file.
#pragma once

#include <memory>

#include "experiments/batch.h"

namespace geo {

/// Under mpirun (OpenMPI's or a PMI launcher's environment) and in a build with MPI: starts MPI
/// (MPI_Init_thread, funneled: only the calling thread talks to MPI) and returns the ranks of
/// MPI_COMM_WORLD; MPI is finalised when the transport is destroyed. Otherwise one process.
std::unique_ptr<BatchTransport> make_batch_transport(int* argc, char*** argv);

}  // namespace geo
