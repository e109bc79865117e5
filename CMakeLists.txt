cmake_minimum_required(VERSION 3.25)
project(hjc VERSION 0.1.0 DESCRIPTION "Compiler from timed STL to Hamilton-Jacobi reachability value functions" LANGUAGES C CXX)

# Tests and install are on by default only when hjc is the top-level project
# (a consumer that add_subdirectory()s hjc gets just the targets).
string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" HJC_IS_TOP_LEVEL)
option(HJC_BUILD_TESTS "Build the hjc test suite" ${HJC_IS_TOP_LEVEL})
option(HJC_BUILD_BENCH "Build the hjc benchmarks (Google Benchmark)" ${HJC_IS_TOP_LEVEL})
option(HJC_INSTALL "Generate install and export rules" ${HJC_IS_TOP_LEVEL})
# `hjc plot` needs PLplot; a project that add_subdirectory()s hjc for the
# library does not, unless it asks.
option(HJC_PLOT "Build `hjc plot` (needs PLplot: libplplot-dev, plplot-driver-cairo)" ${HJC_IS_TOP_LEVEL})
# The Python module `hjc` (python/): AUTO builds it when pybind11 and the
# Python headers are found, ON requires them, OFF skips it.
if(HJC_IS_TOP_LEVEL)
  set(hjc_python_default AUTO)
else()
  set(hjc_python_default OFF)
endif()
set(HJC_PYTHON ${hjc_python_default} CACHE STRING "Build the Python module hjc (AUTO: when pybind11 is found; ON; OFF)")
set_property(CACHE HJC_PYTHON PROPERTY STRINGS AUTO ON OFF)
# MPI (distributed solves, runtime/mpi/): AUTO builds it when Open MPI and
# parallel HDF5 (libopenmpi-dev, libhdf5-openmpi-dev) are found, ON requires
# them, OFF builds the one-process tool with serial HDF5 (libhdf5-dev).
set(HJC_MPI AUTO CACHE STRING "Distributed solves with MPI and parallel HDF5 (AUTO, ON, OFF)")
set_property(CACHE HJC_MPI PROPERTY STRINGS AUTO ON OFF)
option(HJC_NATIVE "Tune the numerical kernels for this machine (-march=native)" ON)
# AddressSanitizer + UBSan for every target, the tests run under them
# (cmake/HjcSanitize.cmake; scripts/test-sanitized.sh builds build-asan/).
option(HJC_SANITIZE "Build with AddressSanitizer and UBSan (the sanitized test suite, robustness runs)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(HjcWarnings)
include(GNUInstallDirs)

find_package(Threads REQUIRED)
find_package(fmt 9 REQUIRED)          # formatting of messages, printers
find_package(pegtl 3.2 REQUIRED)      # the spec-language grammar
find_package(Eigen3 3.4 REQUIRED NO_MODULE)  # small dense vectors/matrices in the API
find_package(CLI11 REQUIRED)          # command-line parsing of `hjc`
find_package(nlohmann_json 3 REQUIRED) # plan JSON, `hjc eval --json`
include(HjcMpi)                        # HJC_WITH_MPI: MPI and parallel HDF5, or serial HDF5
find_package(ZLIB REQUIRED)           # deflate of the value arrays (libhdf5-dev depends on zlib1g-dev)
include(HjcHdf5Link)                   # hjc_hdf5: the executable links HDF5's static archive, the rest the shared one

include(HjcSanitize)                   # HJC_SANITIZE: the flags, and the tests' environment

add_subdirectory(grammar)
add_subdirectory(runtime)
add_subdirectory(compiler)
add_subdirectory(behaviour)
if(HJC_PLOT)
  add_subdirectory(plot)
endif()

# hjc::hjc: the whole library, what an embedding program links (through
# find_package(hjc) or add_subdirectory). One public header, hjc/hjc.hpp.
add_library(hjc_hjc INTERFACE)
add_library(hjc::hjc ALIAS hjc_hjc)
target_include_directories(hjc_hjc INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hjc_hjc INTERFACE hjc::behaviour hjc::compiler hjc::runtime hjc::grammar Eigen3::Eigen)
# The public headers are C++20 (designated initializers, std::span): a
# consumer gets at least that standard without setting CMAKE_CXX_STANDARD.
target_compile_features(hjc_hjc INTERFACE cxx_std_20)
hjc_sanitize_interface(hjc_hjc)  # a sanitized hjc's static libraries need the runtimes in their programs

# The `hjc` executable, on top of everything above.
add_subdirectory(cli)

if(HJC_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

if(HJC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# After the tests: python/ adds its pytest runs to the suite.
if(NOT HJC_PYTHON STREQUAL "OFF")
  add_subdirectory(python)
endif()

if(HJC_INSTALL)
  include(HjcInstall)
endif()
