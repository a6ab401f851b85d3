// The processes of a data-parallel training job: MPI's world when an MPI launcher
// (mpirun, mpiexec, srun) started this process, this process alone otherwise.
#pragma once

#include "lib/comm.hpp"

namespace mice::deep {

/// MPI_COMM_WORLD when this process was started by an MPI launcher and the build has
/// MPI (MPI is initialized on the first call, finalized at exit); serial_comm()
/// otherwise. Throws InputError when a launcher started several processes but this build
/// has no MPI (each would train the whole run).
Comm& world_comm();

/// Whether this build was linked with MPI (libopenmpi-dev found at configure time).
bool built_with_mpi();

/// Whether the launcher's environment names this process a rank other than 0, before
/// any communicator exists (such ranks keep error messages to themselves: rank 0 prints
/// the same one).
bool secondary_rank_from_environment();

}  // namespace mice::deep
