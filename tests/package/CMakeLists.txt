# Consumer tests: a tiny C++-only project (consumer/, `project(consumer CXX)`)
# built against hjc the ways a user does. package_install installs this
# build into a scratch prefix (the fixture); against it:
#   package_find_package       find_package(hjc), as a C++-only project
#   package_find_package_hdf5  a project that found HDF5 (C, C++) itself first
#   package_pkg_config         pkg-config --cflags --libs hjc and the compiler
# and without it:
#   package_add_subdirectory_configure   hjc's sources in the consumer's tree, configured
#   package_add_subdirectory   the same built and run (slow: it compiles the whole library again)
#   package_version            `hjc --version` names the version and the commit
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/prefix)
set(consumer ${CMAKE_CURRENT_SOURCE_DIR}/consumer)
set(run_consumer ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)

add_test(NAME package_install
  COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${prefix} --config $<CONFIG>)
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP hjc_installed LABELS package)

add_test(NAME package_find_package
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${consumer} -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/consumer-find-package
    -DGENERATOR=${CMAKE_GENERATOR} -DPREFIX=${prefix} -P ${run_consumer})
# an MPI build links parallel HDF5: a consumer with HDF5 of its own takes the same
set(hdf5_args -DHJC_CONSUMER_FIND_HDF5=ON)
if(HJC_WITH_MPI)
  list(APPEND hdf5_args -DHDF5_PREFER_PARALLEL=ON)
endif()
string(REPLACE ";" "\\;" hdf5_args "${hdf5_args}")
add_test(NAME package_find_package_hdf5
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${consumer} -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/consumer-find-package-hdf5
    -DGENERATOR=${CMAKE_GENERATOR} -DPREFIX=${prefix} "-DCONSUMER_ARGS=${hdf5_args}" -P ${run_consumer})
set_tests_properties(package_find_package package_find_package_hdf5 PROPERTIES
  FIXTURES_REQUIRED hjc_installed LABELS package TIMEOUT 300)
if(HJC_WITH_MPI)
  # find_package(hjc COMPONENTS mpi): hjc::mpi, a solve split over MPI_COMM_SELF's one rank
  # and over the ranks of mpirun (the consumer checks the value on every rank)
  add_test(NAME package_find_package_mpi
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${consumer} -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/consumer-find-package-mpi
      -DGENERATOR=${CMAKE_GENERATOR} -DPREFIX=${prefix} -DCONSUMER_ARGS=-DHJC_CONSUMER_MPI=ON
      "-DLAUNCH=${MPIEXEC_EXECUTABLE};--oversubscribe;-n;2" -P ${run_consumer})
  set_tests_properties(package_find_package_mpi PROPERTIES FIXTURES_REQUIRED hjc_installed LABELS package TIMEOUT 300
    RESOURCE_LOCK mpirun
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

find_program(HJC_PKG_CONFIG NAMES pkg-config pkgconf)
if(HJC_PKG_CONFIG)
  add_test(NAME package_pkg_config
    COMMAND ${CMAKE_COMMAND} -DSOURCE=${consumer} -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/consumer-pkg-config
      -DPREFIX=${prefix} -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DCXX=${CMAKE_CXX_COMPILER} -DPKG_CONFIG=${HJC_PKG_CONFIG}
      -DVERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_pkg_config.cmake)
  set_tests_properties(package_pkg_config PROPERTIES FIXTURES_REQUIRED hjc_installed LABELS package TIMEOUT 300)
endif()

add_test(NAME package_add_subdirectory_configure
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${consumer} -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/consumer-add-subdirectory-configure
    -DGENERATOR=${CMAKE_GENERATOR} -DHJC_SOURCE=${PROJECT_SOURCE_DIR} -DSTEPS=configure -P ${run_consumer})
set_tests_properties(package_add_subdirectory_configure PROPERTIES LABELS package TIMEOUT 300)

add_test(NAME package_add_subdirectory
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${consumer} -DBUILD=${CMAKE_CURRENT_BINARY_DIR}/consumer-add-subdirectory
    -DGENERATOR=${CMAKE_GENERATOR} -DHJC_SOURCE=${PROJECT_SOURCE_DIR} -P ${run_consumer})
set_tests_properties(package_add_subdirectory PROPERTIES LABELS "package;slow" TIMEOUT 1200)

add_test(NAME package_version
  COMMAND ${CMAKE_COMMAND} -DHJC=$<TARGET_FILE:hjc> -DVERSION=${PROJECT_VERSION} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DMPI=${HJC_WITH_MPI} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_version.cmake)
set_tests_properties(package_version PROPERTIES LABELS package)

# a sanitized build: the consumers' programs link the sanitized libraries
get_property(package_tests DIRECTORY PROPERTY TESTS)
list(REMOVE_ITEM package_tests package_find_package_mpi)
hjc_test_environment(${package_tests})
if(HJC_WITH_MPI)
  hjc_test_environment(MPI package_find_package_mpi)
endif()
