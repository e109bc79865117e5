#pragma once
// How `hjc` runs: one process, or one rank of `mpirun -n P hjc ...` (with
// MPI built in, cmake -DHJC_MPI). Under mpirun every rank runs the command;
// rank 0 alone speaks: the others' stdout is dropped and their stderr kept
// aside, shown only when their run ends differently from rank 0's. A rank
// that fails while the others wait for it in the solve (a NaN in its part of
// a field, say) ends the whole job after a grace period (MPI_Abort), so
// that nothing hangs. Without mpirun MPI is never initialized.

#include "runtime/communicator.hpp"

#include <memory>
#include <string>

namespace hjc::cli {

/// Starts MPI when the process was launched by mpirun (and MPI is built in).
void launch(int* argc, char*** argv);
/// Ends the run: every rank's exit code agreed on, MPI finalized. Returns
/// the code this process exits with.
int finish(int code);
/// The communicator of all ranks, or null when not under mpirun.
std::shared_ptr<const rt::Communicator> world();
/// "MPI (Open MPI v4.1.4, ...)" or "no MPI", for --version.
std::string mpi_description();

}  // namespace hjc::cli
