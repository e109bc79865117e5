# The `hjc` executable: one command per file (cmd_<name>.cpp), on top of the
# whole library (hjc::hjc), the behaviour (simulate, certify, monitor) and,
# when built, the plots.
add_executable(hjc
  cmd_bench.cpp
  cmd_certify.cpp
  cmd_check.cpp
  cmd_compile.cpp
  cmd_eval.cpp
  cmd_export.cpp
  cmd_monitor.cpp
  cmd_plan.cpp
  cmd_simulate.cpp
  command.cpp
  launch.cpp
  point_args.cpp
  main.cpp
)
target_link_libraries(hjc PRIVATE hjc::hjc hjc::behaviour hjc::compiler CLI11::CLI11)
if(HJC_PLOT)
  target_sources(hjc PRIVATE cmd_plot.cpp)
  target_link_libraries(hjc PRIVATE hjc::plot)
  target_compile_definitions(hjc PRIVATE HJC_WITH_PLOT=1)
endif()
if(HJC_WITH_MPI)
  target_link_libraries(hjc PRIVATE hjc::mpi)  # mpirun -n P hjc compile (cli/launch.cpp)
endif()
# HDF5's static archive, without the S3 driver's libcurl and TLS stack (cmake/HjcHdf5Link.cmake)
hjc_link_static_hdf5(hjc)
hjc_set_warnings(hjc)
