# hjc::runtime: numerical stage problems -> value functions. Never includes
# grammar/ or compiler/.
add_library(hjc_runtime
  aligned.cpp
  boundary.cpp
  communicator.cpp
  decomposition.cpp
  edge_bounds.cpp
  local_bounds.cpp
  derivatives/derivatives.cpp
  grid.cpp
  hamiltonian.cpp
  block_coefficients.cpp
  sub_field.cpp
  convergence.cpp
  input_set.cpp
  interpolate.cpp
  io/chunk_filter.cpp
  io/fletcher32.cpp
  io/input_path.cpp
  io/h5.cpp
  io/value_file.cpp
  io/value_file_read.cpp
  io/value_file_stream.cpp
  io/pending_files.cpp
  io/output_target.cpp
  io/atomic_file.cpp
  io/file_size_limit.cpp
  io/reserved_file.cpp
  io/control_table_file.cpp
  io/value_file_write.cpp
  memory.cpp
  parallel.cpp
  pointwise.cpp
  problem.cpp
  sources.cpp
  group_setup.cpp
  stage_solver.cpp
)
add_library(hjc::runtime ALIAS hjc_runtime)
target_include_directories(hjc_runtime PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hjc>)
target_link_libraries(hjc_runtime PUBLIC fmt::fmt Threads::Threads)
# HDF5 (C API) only inside runtime/io/ (h5.hpp, internal, and the .cpp files that
# include it); its headers are not part of the API.
# The installed package names the libraries this build linked (absolute
# paths) instead of HDF5::HDF5: find_package(hjc) then needs no FindHDF5,
# which fails in a consumer without the C language and would overwrite the
# HDF5_* variables of a consumer that found HDF5 itself.
# In the build, hjc_hdf5 (cmake/HjcHdf5Link.cmake): the shared library, or the
# static archive for an executable that asks for it.
target_link_libraries(hjc_runtime PRIVATE $<BUILD_INTERFACE:hjc_hdf5> "$<INSTALL_INTERFACE:${HDF5_C_LIBRARIES}>")
# zlib: io/chunk_filter.cpp deflates the value-array chunks itself (on several threads)
target_link_libraries(hjc_runtime PRIVATE ZLIB::ZLIB)
hjc_set_warnings(hjc_runtime)
hjc_set_numeric_flags(hjc_runtime)
# The local bounds' reach sums c_k * rise_k over the axes. With contraction
# the vectorized loop and its scalar remainder rounded those sums differently
# (one ulp), so a node's clip depended on where its row began: a rank whose
# box splits the unit-stride axis then differed from one process. Without
# contraction each node's arithmetic is the same wherever it falls.
set_source_files_properties(local_bounds.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# The edge ceilings, stored or recomputed per block (lazy, traced), must be
# the same bit for bit whichever loop computes them: without contraction a
# vectorized loop rounds as its scalar twin does, and without trapping math
# GCC turns their selects (a non-finite slope counts as 0, min, max) into
# blends, so that the lazy ceilings' loops vectorize (they were scalar, a
# compare and branch per value).
set_source_files_properties(edge_bounds.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math")

# hjc::mpi: the rt::Communicator over MPI (runtime/mpi/), with MPI only.
# Parallel HDF5 (the only HDF5 of an MPI build, cmake/HjcMpi.cmake) writes
# the value files of a distributed solve collectively (io/value_file_parallel.cpp).
if(HJC_WITH_MPI)
  add_library(hjc_mpi mpi/mpi_communicator.cpp)
  add_library(hjc::mpi ALIAS hjc_mpi)
  # MPI by its paths once installed, as HDF5 (a consumer needs no FindMPI)
  target_link_libraries(hjc_mpi PUBLIC hjc_runtime $<BUILD_INTERFACE:MPI::MPI_C> "$<INSTALL_INTERFACE:${MPI_C_LIBRARIES}>")
  target_include_directories(hjc_mpi SYSTEM PUBLIC "$<INSTALL_INTERFACE:${MPI_C_INCLUDE_DIRS}>")
  hjc_set_warnings(hjc_mpi)
  target_sources(hjc_runtime PRIVATE io/value_file_parallel.cpp)
  target_link_libraries(hjc_runtime PRIVATE $<BUILD_INTERFACE:MPI::MPI_C> "$<INSTALL_INTERFACE:${MPI_C_LIBRARIES}>")
  target_compile_definitions(hjc_runtime PUBLIC HJC_WITH_MPI=1)
  # mpi.h from C++ without the C++ bindings (removed from MPI-3; Open MPI
  # still declares them, and a consumer would need libmpi_cxx to link)
  target_compile_definitions(hjc_runtime PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
