# A program that embeds hjc, the way a user's project does: a C++-only
# project (no C language, no CMAKE_CXX_STANDARD: hjc::hjc asks for C++20)
# against an installed hjc (find_package) or with hjc's sources in its tree
# (add_subdirectory). tests/package/ builds it those ways, and once with
# HJC_CONSUMER_FIND_HDF5: a consumer that found HDF5 (C and C++) itself
# before hjc, and uses it.
cmake_minimum_required(VERSION 3.25)
project(consumer CXX)

set(HJC_CONSUMER_SOURCE "" CACHE PATH "hjc source tree to add_subdirectory() (empty: find_package)")
option(HJC_CONSUMER_FIND_HDF5 "Find and use HDF5's C++ API before finding hjc" OFF)
option(HJC_CONSUMER_MPI "Solve over MPI: find_package(hjc COMPONENTS mpi), hjc::mpi" OFF)

if(HJC_CONSUMER_FIND_HDF5)
  enable_language(C)  # FindHDF5 test-compiles in C
  find_package(HDF5 REQUIRED COMPONENTS C CXX)
  set(consumer_hdf5_libraries "${HDF5_LIBRARIES}")
endif()

if(HJC_CONSUMER_SOURCE)
  add_subdirectory(${HJC_CONSUMER_SOURCE} hjc EXCLUDE_FROM_ALL)
elseif(HJC_CONSUMER_MPI)
  find_package(hjc 0.1 REQUIRED COMPONENTS mpi)
else()
  find_package(hjc 0.1 REQUIRED)
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hjc::hjc)
if(HJC_CONSUMER_MPI)
  target_link_libraries(consumer PRIVATE hjc::mpi)
  target_compile_definitions(consumer PRIVATE HJC_CONSUMER_MPI=1)
endif()

if(HJC_CONSUMER_FIND_HDF5)
  # Finding hjc left this project's HDF5 as it found it.
  if(NOT HDF5_LIBRARIES STREQUAL consumer_hdf5_libraries OR NOT HDF5_CXX_LIBRARIES)
    message(FATAL_ERROR "find_package(hjc) changed HDF5_LIBRARIES:\n  before: ${consumer_hdf5_libraries}\n  after: ${HDF5_LIBRARIES}")
  endif()
  target_include_directories(consumer PRIVATE ${HDF5_INCLUDE_DIRS})
  target_link_libraries(consumer PRIVATE ${HDF5_LIBRARIES})
  target_compile_definitions(consumer PRIVATE HJC_CONSUMER_HDF5=1 ${HDF5_DEFINITIONS})
  if(HDF5_IS_PARALLEL)  # its headers include mpi.h
    find_package(MPI REQUIRED COMPONENTS C)
    target_link_libraries(consumer PRIVATE MPI::MPI_C)
    target_compile_definitions(consumer PRIVATE OMPI_SKIP_MPICXX=1)
  endif()
endif()
