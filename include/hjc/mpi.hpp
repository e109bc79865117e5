#pragma once
// hjc over MPI: distributed solves (an hjc built with MPI: cmake -DHJC_MPI,
// find_package(hjc COMPONENTS mpi), target hjc::mpi).
//
//   hjc::mpi::Session mpi(&argc, &argv);                 // MPI_Init_thread .. MPI_Finalize
//   hjc::SolveOptions opts{.threads = 4};
//   opts.communicator = hjc::mpi::communicator();        // MPI_COMM_WORLD (duplicated)
//   hjc::Solution sol = hjc::solve(model, plan, opts);   // every rank, the same arguments
//   sol.save("out.h5");                                  // collective: parallel HDF5
//
// Each rank solves its box of the grid (runtime/decomposition.hpp) and
// holds only that box of every array; the file is the one a single process
// writes, dataset for dataset, and the values are bitwise the same.

#include "hjc/hjc.hpp"
#include "runtime/mpi/mpi_communicator.hpp"
