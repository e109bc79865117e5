#pragma once
// hjc over MPI: the rt::Communicator of an MPI communicator, and the
// session that initializes and finalizes MPI. Built only with MPI
// (HJC_MPI, CMake); the public header is <hjc/mpi.hpp>.

#include "runtime/communicator.hpp"

#include <mpi.h>

#include <memory>

namespace hjc::mpi {

/// MPI for the life of the object: MPI_Init_thread (MPI_THREAD_FUNNELED:
/// only the solving thread talks to MPI) unless MPI is initialized already,
/// and MPI_Finalize at the end if this object initialized it.
class Session {
 public:
  Session(int* argc, char*** argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
  int rank() const;
  int size() const;

 private:
  bool owns_ = false;
};

/// An rt::Communicator over a duplicate of `comm` (hjc's messages never meet
/// the caller's), for SolveOptions::communicator.
std::shared_ptr<const rt::Communicator> communicator(MPI_Comm comm = MPI_COMM_WORLD);

}  // namespace hjc::mpi
