# Distributed solves (an MPI build only): `mpirun --oversubscribe -n P hjc
# compile` against the one-process compile, bitwise, for P = 1..4 and
# splits over one and two axes; and the faults: MPI failing to start, a rank
# killed mid-solve, a full disk during the parallel write, Ctrl-C. The tests
# set OMPI_ALLOW_RUN_AS_ROOT themselves (CI runs as root).
# One mpirun at a time (RESOURCE_LOCK): each job oversubscribes the cores already.
# A sanitized build: the ranks' environment (cmake/HjcSanitize.cmake).
set(HJC_TEST_ENVIRONMENT ${HJC_MPI_TEST_ENVIRONMENT})
hjc_add_gtest(test_mpi_bitwise LABELS mpi e2e SOURCES test_bitwise.cpp LIBS hjc::hjc
              FILTER "-*Slow*" PROPERTIES RESOURCE_LOCK mpirun)
hjc_add_gtest(test_mpi_bitwise_slow LABELS mpi e2e slow SOURCES test_bitwise.cpp LIBS hjc::hjc
              FILTER "*Slow*" PROPERTIES RESOURCE_LOCK mpirun TIMEOUT 1200)
hjc_add_gtest(test_mpi_faults LABELS mpi e2e SOURCES test_faults.cpp LIBS hjc::hjc
              PROPERTIES RESOURCE_LOCK mpirun)
foreach(t test_mpi_bitwise test_mpi_bitwise_slow test_mpi_faults)
  target_compile_definitions(${t} PRIVATE HJC_MPIRUN="${MPIEXEC_EXECUTABLE}")
endforeach()
