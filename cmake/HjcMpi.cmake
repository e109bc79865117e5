# MPI and the HDF5 that goes with it. Sets HJC_WITH_MPI (ON/OFF) and finds
# HDF5 (C): the parallel build (libhdf5-openmpi-dev, through h5pcc) with MPI,
# the serial one (libhdf5-dev, through h5cc) without. One flavour for the
# whole build: a value file is written by the same library whatever the
# rank count. Debian installs both side by side; FindHDF5 takes h5pcc when
# HDF5_PREFER_PARALLEL is set, h5cc otherwise. What it found is cached, so
# a build directory that switches flavour forgets the other's HDF5_* entries.

# Forgets FindHDF5's cached results (a search for the other flavour follows).
function(hjc_forget_hdf5)
  get_cmake_property(cached CACHE_VARIABLES)
  foreach(v IN LISTS cached)
    if(v MATCHES "^HDF5_")
      unset(${v} CACHE)
    endif()
  endforeach()
endfunction()

# Finds HDF5 of the flavour `want` (parallel or serial); sets `found` in the caller.
macro(hjc_find_hdf5 want found)
  if(NOT HJC_HDF5_FLAVOUR STREQUAL "${want}")  # another flavour's search, or one from before this file
    hjc_forget_hdf5()
  endif()
  if("${want}" STREQUAL "parallel")
    set(HDF5_PREFER_PARALLEL TRUE)
  else()
    set(HDF5_PREFER_PARALLEL FALSE)
  endif()
  find_package(HDF5 QUIET COMPONENTS C)
  set(${found} FALSE)
  if(HDF5_FOUND)
    if(("${want}" STREQUAL "parallel" AND HDF5_IS_PARALLEL) OR ("${want}" STREQUAL "serial" AND NOT HDF5_IS_PARALLEL))
      set(${found} TRUE)
    endif()
  endif()
  if(${found})
    set(HJC_HDF5_FLAVOUR "${want}" CACHE INTERNAL "The HDF5 flavour the cached HDF5_* entries are")
  else()
    set(HJC_HDF5_FLAVOUR "none" CACHE INTERNAL "")
  endif()
endmacro()

set(HJC_WITH_MPI OFF)
if(NOT HJC_MPI STREQUAL "OFF")
  if(HJC_MPI STREQUAL "ON")
    find_package(MPI REQUIRED COMPONENTS C)
  else()
    find_package(MPI QUIET COMPONENTS C)
  endif()
  if(MPI_C_FOUND)
    hjc_find_hdf5(parallel hjc_parallel_hdf5)
    if(hjc_parallel_hdf5)
      set(HJC_WITH_MPI ON)
      # parallel HDF5's headers include mpi.h: whatever uses HDF5 needs MPI's
      # (without MPI's C++ bindings, which Open MPI still declares)
      target_link_libraries(HDF5::HDF5 INTERFACE MPI::MPI_C)
      target_compile_definitions(HDF5::HDF5 INTERFACE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
    elseif(HJC_MPI STREQUAL "ON")
      message(FATAL_ERROR "HJC_MPI=ON needs parallel HDF5 (Debian: libhdf5-openmpi-dev)")
    endif()
  elseif(HJC_MPI STREQUAL "ON")
    message(FATAL_ERROR "HJC_MPI=ON needs MPI (Debian: libopenmpi-dev openmpi-bin)")
  endif()
endif()
if(NOT HJC_WITH_MPI)
  hjc_find_hdf5(serial hjc_serial_hdf5)
  if(NOT hjc_serial_hdf5)
    message(FATAL_ERROR "hjc needs serial HDF5 (Debian: libhdf5-dev) when built without MPI; found "
                        "'${HDF5_C_LIBRARIES}' (parallel: ${HDF5_IS_PARALLEL})")
  endif()
endif()
message(STATUS "hjc: MPI ${HJC_WITH_MPI} (HDF5 ${HDF5_VERSION}: ${HDF5_C_LIBRARIES})")
