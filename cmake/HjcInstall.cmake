# Install and export rules: `find_package(hjc)` then `target_link_libraries(app
# PRIVATE hjc::hjc)`.
#
# Layout under the prefix:
#   include/hjc/hjc.hpp                 the public header
#   include/hjc/{grammar,compiler,runtime,behaviour}/*.hpp   the headers it includes
#   lib/libhjc_{grammar,compiler,runtime,behaviour}.a
#   lib/cmake/hjc/hjcConfig.cmake, hjcConfigVersion.cmake, hjcTargets.cmake
#   lib/pkgconfig/hjc.pc                for pkg-config (relocatable)
#   bin/hjc, bin/hjc-plot (`hjc plot`, which hjc runs from beside it)
#   lib/python3.X/site-packages/hjc/    the Python module (python/, when built)
# Installed targets: hjc::grammar, hjc::compiler, hjc::runtime, hjc::behaviour and the umbrella
# hjc::hjc over them (INSTALL_INTERFACE include dirs: include and include/hjc,
# so the sources' "runtime/grid.hpp" style includes work unchanged).
include(CMakePackageConfigHelpers)

set(HJC_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/hjc" CACHE STRING
    "Where hjcConfig.cmake is installed, relative to the prefix")

set_target_properties(hjc_grammar PROPERTIES EXPORT_NAME grammar)
set_target_properties(hjc_compiler PROPERTIES EXPORT_NAME compiler)
set_target_properties(hjc_runtime PROPERTIES EXPORT_NAME runtime)
set_target_properties(hjc_behaviour PROPERTIES EXPORT_NAME behaviour)
set_target_properties(hjc_hjc PROPERTIES EXPORT_NAME hjc)
set(hjc_exported hjc_grammar hjc_runtime hjc_compiler hjc_behaviour hjc_hjc)
if(HJC_WITH_MPI)
  set_target_properties(hjc_mpi PROPERTIES EXPORT_NAME mpi)  # find_package(hjc COMPONENTS mpi): hjc::mpi
  list(APPEND hjc_exported hjc_mpi)
  install(FILES ${PROJECT_SOURCE_DIR}/include/hjc/mpi.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hjc)
endif()

install(TARGETS ${hjc_exported}
  EXPORT hjcTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS hjc RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET hjc-plot)
  install(TARGETS hjc-plot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})  # `hjc plot`: run from beside hjc
endif()

# Headers keep their folder: include/hjc/<folder>/<file>.hpp. The internal
# headers of a pass (its working state: *_internal.hpp, the planner's
# plan_builder.hpp; runtime/io/h5.hpp, the value files' HDF5 helpers, and the
# headers that include it) are not part of the library; the CLI's (cli/) neither.
# runtime/mpi/ (it includes mpi.h) only with MPI
set(hjc_mpi_headers "")
if(NOT HJC_WITH_MPI)
  set(hjc_mpi_headers PATTERN "mpi" EXCLUDE)
endif()
foreach(dir grammar compiler runtime behaviour)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/
    DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hjc/${dir}
    FILES_MATCHING PATTERN "*.hpp"
    PATTERN "*_internal.hpp" EXCLUDE
    PATTERN "plan_builder.hpp" EXCLUDE
    PATTERN "h5.hpp" EXCLUDE
    PATTERN "value_file_layout.hpp" EXCLUDE
    PATTERN "reserved_file.hpp" EXCLUDE
    ${hjc_mpi_headers})
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/include/hjc/hjc.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hjc)

install(EXPORT hjcTargets
  NAMESPACE hjc::
  DESTINATION ${HJC_INSTALL_CMAKEDIR})

if(HJC_WITH_MPI)
  set(HJC_WITH_MPI_FOUND TRUE)
else()
  set(HJC_WITH_MPI_FOUND FALSE)
endif()
configure_package_config_file(
  ${PROJECT_SOURCE_DIR}/cmake/hjcConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hjcConfig.cmake
  INSTALL_DESTINATION ${HJC_INSTALL_CMAKEDIR})
# 0.x: a minor release may change the API, so only the same minor matches.
write_basic_package_version_file(
  ${PROJECT_BINARY_DIR}/hjcConfigVersion.cmake
  VERSION ${PROJECT_VERSION}
  COMPATIBILITY SameMinorVersion)
install(FILES
  ${PROJECT_BINARY_DIR}/hjcConfig.cmake
  ${PROJECT_BINARY_DIR}/hjcConfigVersion.cmake
  DESTINATION ${HJC_INSTALL_CMAKEDIR})

# pkg-config: `pkg-config --cflags --libs hjc` (add -std=c++20). The paths
# are relative to the .pc file's folder (${pcfiledir}) unless the install
# directories were given as absolute paths.
set(HJC_PC_DIR "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
if(IS_ABSOLUTE "${HJC_PC_DIR}")
  set(HJC_PC_PREFIX_FROM_PCDIR "")
  set(HJC_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
  set(HJC_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
else()
  file(RELATIVE_PATH HJC_PC_PREFIX_FROM_PCDIR "/hjc-prefix/${HJC_PC_DIR}" "/hjc-prefix")
  string(REGEX REPLACE "/$" "" HJC_PC_PREFIX_FROM_PCDIR "${HJC_PC_PREFIX_FROM_PCDIR}")
  set(HJC_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(HJC_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
  else()
    set(HJC_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  endif()
endif()
if(HJC_WITH_MPI)
  set(HJC_PC_HDF5 "hdf5-openmpi ompi-c")
  set(HJC_PC_MPI_CFLAGS " -DOMPI_SKIP_MPICXX=1 -DHJC_WITH_MPI=1")
  set(HJC_PC_MPI_LIB " -lhjc_mpi")
else()
  set(HJC_PC_HDF5 "hdf5-serial")
  set(HJC_PC_MPI_CFLAGS "")
  set(HJC_PC_MPI_LIB "")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/hjc.pc.in ${PROJECT_BINARY_DIR}/hjc.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/hjc.pc DESTINATION ${HJC_PC_DIR})
