# How a target links HDF5: `hjc_hdf5`, which the runtime links instead of
# HDF5::HDF5.
#
# Debian's HDF5 (both flavours) is built with its read-only S3 driver, so
# its shared library loads libcurl and, under it, OpenSSL, GnuTLS, Kerberos,
# LDAP and SASL: 28 of the executable's 57 libraries, none of which hjc
# calls. Each process maps and relocates them, and GnuTLS initializes itself
# at load time: 7 MiB of resident memory per process (a 5-node solve peaks
# at 21.1 MiB with them, 14.1 MiB without) and half of the start-up time
# (`hjc --version`: 19-23 ms against 10 ms).
#
# The -dev packages also ship HDF5's static archive. An executable that sets
# the target property HJC_STATIC_HDF5 links that archive instead: the linker
# takes only the objects hjc reaches, the S3 driver is not among them, and
# neither libcurl nor libcrypto is needed. Every other target (the tests,
# the Python module, which cannot take the non-PIC archive, and installed
# consumers) links the shared library. The archive is the same HDF5 of the
# same flavour, so files and values do not depend on which one a program
# links.
#
# HJC_STATIC_HDF5 (cache): AUTO uses the archive where it exists, ON
# requires it, OFF never uses it.
set(HJC_STATIC_HDF5 AUTO CACHE STRING "Link the hjc executable with HDF5's static archive (AUTO, ON, OFF)")

add_library(hjc_hdf5_static INTERFACE)
set(hjc_hdf5_archive "")
if(NOT HJC_STATIC_HDF5 STREQUAL "OFF")
  set(hjc_static_libs "")
  foreach(lib IN LISTS HDF5_C_LIBRARIES)
    get_filename_component(name "${lib}" NAME_WE)
    if(name STREQUAL "libhdf5" OR name STREQUAL "libhdf5_serial" OR name STREQUAL "libhdf5_openmpi")
      string(REGEX REPLACE "\\.so(\\.[0-9.]*)?$" ".a" archive "${lib}")
      if(EXISTS "${archive}")
        set(hjc_hdf5_archive "${archive}")
        list(APPEND hjc_static_libs "${archive}")
      endif()
    elseif(NOT name STREQUAL "libcurl" AND NOT name STREQUAL "libcrypto")  # the S3 driver's, left out
      list(APPEND hjc_static_libs "${lib}")
    endif()
  endforeach()
  if(hjc_hdf5_archive STREQUAL "" AND HJC_STATIC_HDF5 STREQUAL "ON")
    message(FATAL_ERROR "HJC_STATIC_HDF5=ON, but no static archive beside '${HDF5_C_LIBRARIES}'")
  endif()
endif()
if(NOT hjc_hdf5_archive STREQUAL "")
  get_target_property(hjc_hdf5_includes HDF5::HDF5 INTERFACE_INCLUDE_DIRECTORIES)
  get_target_property(hjc_hdf5_definitions HDF5::HDF5 INTERFACE_COMPILE_DEFINITIONS)
  target_include_directories(hjc_hdf5_static INTERFACE ${hjc_hdf5_includes})
  if(hjc_hdf5_definitions)
    target_compile_definitions(hjc_hdf5_static INTERFACE ${hjc_hdf5_definitions})
  endif()
  target_link_libraries(hjc_hdf5_static INTERFACE ${hjc_static_libs} ZLIB::ZLIB ${CMAKE_DL_LIBS} m)
  if(HJC_WITH_MPI)
    target_link_libraries(hjc_hdf5_static INTERFACE MPI::MPI_C)
  endif()
  message(STATUS "hjc: the hjc executable links HDF5's static archive ${hjc_hdf5_archive}")
else()
  target_link_libraries(hjc_hdf5_static INTERFACE HDF5::HDF5)
endif()

# The consumer's property picks the archive or the shared library (the
# generator expression is evaluated for the target being linked).
add_library(hjc_hdf5 INTERFACE)
target_link_libraries(hjc_hdf5 INTERFACE "$<IF:$<BOOL:$<TARGET_PROPERTY:HJC_STATIC_HDF5>>,hjc_hdf5_static,HDF5::HDF5>")

# Marks an executable to link HDF5's static archive (where this build found one).
function(hjc_link_static_hdf5 target)
  set_target_properties(${target} PROPERTIES HJC_STATIC_HDF5 ON)
endfunction()
