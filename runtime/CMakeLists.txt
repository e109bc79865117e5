# hjc::runtime: numerical stage problems -> value functions. Never includes
# grammar/ or compiler/.
add_library(hjc_runtime
  aligned.cpp
  boundary.cpp
  edge_bounds.cpp
  local_bounds.cpp
  derivatives/derivatives.cpp
  grid.cpp
  hamiltonian.cpp
  input_set.cpp
  interpolate.cpp
  io/chunk_filter.cpp
  io/h5.cpp
  io/value_file.cpp
  io/value_file_read.cpp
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
target_link_libraries(hjc_runtime PRIVATE $<BUILD_INTERFACE:HDF5::HDF5> "$<INSTALL_INTERFACE:${HDF5_C_LIBRARIES}>")
# zlib: io/chunk_filter.cpp deflates the value-array chunks itself (on several threads)
target_link_libraries(hjc_runtime PRIVATE ZLIB::ZLIB)
hjc_set_warnings(hjc_runtime)
hjc_set_numeric_flags(hjc_runtime)
